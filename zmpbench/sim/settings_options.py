"""Options applied to :class:`~zmpbench.sim.settings.WalkSettings`: :func:`with_options` (flat
names or dotted paths from a caller's keywords), :func:`split_flat` and :func:`servo_gain`.
Import them from :mod:`zmpbench.sim.settings`."""

from __future__ import annotations

from collections.abc import Mapping
from typing import TYPE_CHECKING, Any

from zmpbench.errors import ParameterError

if TYPE_CHECKING:
    from zmpbench.sim.settings import WalkSettings


def with_options(
    settings: WalkSettings | None, options: Mapping[str, Any], label: str = "{name}"
) -> WalkSettings:
    """``settings`` (default :class:`WalkSettings()`) with ``options`` applied, by flat name or
    dotted path; an option that is no setting is a :class:`ParameterError` named by ``label``
    (``"{name}"`` replaced by the option's name)."""
    from zmpbench.sim.settings import WalkSettings

    if settings is None:
        settings = WalkSettings()
    elif not isinstance(settings, WalkSettings):
        raise ParameterError("settings", type(settings).__name__, "a WalkSettings")
    changes, unknown = split_flat(options)
    if unknown:
        name = sorted(unknown)[0]
        raise ParameterError(
            label.format(name=repr(name) if "[" in label else name), unknown[name],
            "a walk setting: a dotted path of WalkSettings.paths() or a flat name of FLAT_NAMES",
        )  # fmt: skip
    return settings.replace(changes) if changes else settings


def split_flat(options: Mapping[str, Any]) -> tuple[dict[str, Any], dict[str, Any]]:
    """``options`` split into (settings changes by flat name or dotted path, the rest)."""
    from zmpbench.sim.settings import FLAT_NAMES, WalkSettings

    changes, rest = {}, {}
    for key, value in options.items():
        if FLAT_NAMES.get(key, key) in WalkSettings.paths():
            changes[key] = value  # resolved by replace(), which names it as given
        else:
            rest[key] = value
    return changes, rest


def servo_gain(settings: WalkSettings) -> float:
    """PyBullet's position gain of the servos: ``bandwidth * physics_dt`` unless set."""
    if settings.servo.position_gain is not None:
        return settings.servo.position_gain
    return settings.servo.bandwidth * settings.timing.physics_dt
