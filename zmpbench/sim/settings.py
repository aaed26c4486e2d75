"""One frozen, validated settings object for a simulated walk: :class:`WalkSettings`.

Nested by concern, each part a frozen dataclass whose ``__post_init__`` checks every field and
raises :class:`~zmpbench.errors.ParameterError` naming the setting (by its dotted path, e.g.
``swing.height``), the value and the accepted range:

========================  ==============================================================
``timing``                generator, control, IK and physics periods; settle and end times
``swing``                 swing-foot clearance, travel windows, toe pitch and heel-off
``com_height``            the CoM height H, its passage over uneven terrain, the pelvis rule
``servo``                 the position servos
``contact``               ground friction and the contact solver
``feedback``              open loop or re-planning from the measured state; estimator, stabilizer
``disturbances``          pushes and sensor noise
``fall``                  when the walk counts as a fall
========================  ==============================================================

plus the ZMP reference's transfer shape, whether each step is planned in its own T frame, the
robot and the physics engine. The same object is used by :func:`zmpbench.sim.simulate_walk`,
the run descriptions of ``analysis`` (and so sweeps), the command line's ``--set`` and parameter
files; every walk records it (:attr:`~zmpbench.sim.WalkResult.settings`).

Any setting is addressed by its dotted path: :meth:`WalkSettings.replace` takes
``{"swing.height": 0.03, "feedback.mode": "replan"}``; :meth:`WalkSettings.from_dict` reads a
nested or dotted mapping and :meth:`WalkSettings.to_dict` writes the nested one. The flat keyword
names of earlier versions (``swing_height``, ``solver_iterations``, ...) are listed in
:data:`FLAT_NAMES` and still accepted by ``simulate_walk``, ``WalkingController`` and parameter
files; they map to exactly one dotted path each.

A few defaults depend on the engine (the physics step, the contact solver, the upper-body lock):
they are listed once in :data:`zmpbench.sim.engine_defaults.ENGINE_DEFAULTS` and filled in for the
walk's engine, so ``WalkSettings().timing.physics_dt`` is PyBullet's 2.5 ms and
``WalkSettings(engine="mujoco").timing.physics_dt`` MuJoCo's 1 ms.
"""

from __future__ import annotations

import dataclasses
import functools
import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any

from zmpbench.errors import ParameterError
from zmpbench.sim.engine_defaults import ENGINE_DEFAULT, ENGINE_DEFAULTS, is_engine_default
from zmpbench.sim.settings_contact import ContactSettings
from zmpbench.sim.settings_disturbances import DisturbanceSettings, Push  # noqa: F401
from zmpbench.sim.settings_options import servo_gain, split_flat, with_options
from zmpbench.sim.settings_parts import (  # noqa: F401  (re-exported)
    DEFAULT_NOSLIP_ITERATIONS,
    DEFAULT_SERVO_BANDWIDTH,
    ENGINE_TITLES,
    ENGINES,
    ESTIMATORS,
    FEEDBACK_MODES,
    MAX_PHYSICS_STEPS,
    MAX_PUSHES,
    MAX_SIMULATED_TIME_S,
    PELVIS_MODES,
    PYBULLET_SOLVERS,
    REFERENCE_SHAPES,
    SERVO_MODELS,
    SOLES,
    WEBOTS_CONTACT_DAMPING,
    WEBOTS_CONTACT_STIFFNESS,
    WEBOTS_MOTOR_P,
    WEBOTS_SOFT_CFM,
    WEBOTS_SOFT_ERP,
    WEBOTS_STEP_S,
    ComHeightSettings,
    FallCriteria,
    FeedbackSettings,
    ServoSettings,
    SwingSettings,
    TimingSettings,
    _choice,
    _multiple,
    in_range,
)

_PARTS: dict[str, type] = {
    "timing": TimingSettings,
    "swing": SwingSettings,
    "com_height": ComHeightSettings,
    "servo": ServoSettings,
    "contact": ContactSettings,
    "feedback": FeedbackSettings,
    "disturbances": DisturbanceSettings,
    "fall": FallCriteria,
}


#: Contact settings only one engine has: name -> that engine. Every other engine must keep its
#: own default of the setting (its ENGINE_DEFAULTS entry, else the field's default).
_ENGINE_ONLY: dict[str, str] = {
    "noslip_iterations": "mujoco",
    "solver": "pybullet",
    "cfm": "pybullet",
    "friction_anchor": "pybullet",
}
_CONTACT_FIELD_DEFAULTS = {f.name: f.default for f in dataclasses.fields(ContactSettings)}


@dataclass(frozen=True)
class WalkSettings:
    """Every setting of a simulated walk (module docstring).

    Attributes:
        timing, swing, com_height, servo, contact, feedback, disturbances, fall: the parts.
        reference_shape: ZMP transfer shape of :func:`zmpbench.zmp_reference`.
        plan_per_step: True: each step in its own T frame (the paper); False: the whole walk in
            T of the first support foot.
        robot: a registered robot (:func:`zmpbench.robots.list_robots`).
        engine: the physics engine.
    """

    timing: TimingSettings = field(default_factory=TimingSettings)
    swing: SwingSettings = field(default_factory=SwingSettings)
    com_height: ComHeightSettings = field(default_factory=ComHeightSettings)
    servo: ServoSettings = field(default_factory=ServoSettings)
    contact: ContactSettings = field(default_factory=ContactSettings)
    feedback: FeedbackSettings = field(default_factory=FeedbackSettings)
    disturbances: DisturbanceSettings = field(default_factory=DisturbanceSettings)
    fall: FallCriteria = field(default_factory=FallCriteria)
    reference_shape: str = "linear"
    plan_per_step: bool = True
    robot: str = "hoap2"
    engine: str = "pybullet"

    def __post_init__(self) -> None:
        for name, cls in _PARTS.items():
            part = getattr(self, name)
            if isinstance(part, Mapping):
                object.__setattr__(self, name, _build(cls, name, part))
            elif not isinstance(part, cls):
                raise ParameterError(name, part, f"a {cls.__name__} or a mapping of its fields")
        _choice("reference_shape", self.reference_shape, REFERENCE_SHAPES)
        if not isinstance(self.plan_per_step, bool):
            raise ParameterError("plan_per_step", self.plan_per_step, "True or False")
        if not isinstance(self.robot, str) or not self.robot:
            raise ParameterError("robot", self.robot, "a registered robot name")
        _choice("engine", self.engine, ENGINES)
        self._fill_engine_defaults()
        for name, engine in _ENGINE_ONLY.items():
            value = getattr(self.contact, name)
            default = ENGINE_DEFAULTS[self.engine].get(
                f"contact.{name}", _CONTACT_FIELD_DEFAULTS[name]
            )
            if self.engine != engine and value != default:
                raise ParameterError(
                    f"contact.{name}", value,
                    f"{default!r} (the default) with engine != {engine!r} ({ENGINE_TITLES[engine]} only)",
                )  # fmt: skip
        if self.engine == "pybullet" and self.contact.solver == "dantzig":
            if self.contact.stiffness is not None:
                raise ParameterError(
                    "contact.stiffness", self.contact.stiffness,
                    "None with contact.solver = 'dantzig' (Bullet's direct solver ignores contact "
                    "springs and solves the contact as rigid; set contact.solver = 'si', "
                    "contact.cfm = 0 and contact.friction_anchor = False for a compliant contact)",
                )  # fmt: skip

    def _fill_engine_defaults(self) -> None:
        """Every field left at ENGINE_DEFAULT gets its engine's value (validated again)."""
        fills: dict[str, dict[str, Any]] = {}
        for path, value in ENGINE_DEFAULTS[self.engine].items():
            head, _, name = path.partition(".")
            if is_engine_default(getattr(getattr(self, head), name)):
                fills.setdefault(head, {})[name] = value
        for head, values in fills.items():
            object.__setattr__(self, head, dataclasses.replace(getattr(self, head), **values))

    # -- dotted paths ------------------------------------------------------------------------
    @classmethod
    def paths(cls) -> tuple[str, ...]:
        """Every setting's dotted path, e.g. ``"swing.height"``."""
        out = []
        for f in dataclasses.fields(cls):
            if f.name in _PARTS:
                out += [f"{f.name}.{g.name}" for g in dataclasses.fields(_PARTS[f.name])]
            else:
                out.append(f.name)
        return tuple(out)

    @classmethod
    def types(cls) -> dict[str, Any]:
        """Every setting's dotted path and its type (for parsing command-line values)."""
        import typing

        out: dict[str, Any] = {}
        hints = typing.get_type_hints(cls)
        for f in dataclasses.fields(cls):
            if f.name in _PARTS:
                part = typing.get_type_hints(_PARTS[f.name])
                out.update({f"{f.name}.{k}": v for k, v in part.items()})
            else:
                out[f.name] = hints[f.name]
        return out

    def changes(self) -> dict[str, Any]:
        """The settings that differ from the defaults, by dotted path (what a run's key and
        identity columns record, so that adding a setting changes no existing key): from the
        defaults of the walk's engine, and ``engine`` itself when it is not PyBullet."""
        default = _default(self.engine)
        return {
            p: self.get(p) for p in self.paths()
            if self.get(p) != default.get(p) or (p == "engine" and self.engine != "pybullet")
        }  # fmt: skip

    def get(self, path: str) -> Any:
        """The value at a dotted (or flat, :data:`FLAT_NAMES`) path."""
        path = _resolve(path)
        obj: Any = self
        for part in path.split("."):
            obj = getattr(obj, part)
        return obj

    def __getitem__(self, path: str) -> Any:
        return self.get(path)

    def replace(self, changes: Mapping[str, Any] | None = None, **more: Any) -> WalkSettings:
        """A copy with the settings at dotted (or flat) paths changed; validated again."""
        nested: dict[str, Any] = {}
        typed: dict[str, str] = {}  # dotted path -> the flat name the caller used
        for key, value in {**dict(changes or {}), **more}.items():
            path = _resolve(key)
            if path != key:
                typed[path] = key
            head, _, tail = path.partition(".")
            if tail:
                nested.setdefault(head, {})[tail] = value
            else:
                nested[head] = value
        engine = nested.get("engine", self.engine)
        if isinstance(engine, str) and engine != self.engine and engine in ENGINE_DEFAULTS:
            # the old engine's defaults that were not set here follow the engine
            for path, old in ENGINE_DEFAULTS[self.engine].items():
                head, _, tail = path.partition(".")
                given = nested.get(head, {})
                if isinstance(given, Mapping) and tail not in given and self.get(path) == old:
                    nested.setdefault(head, {})[tail] = ENGINE_DEFAULT
        try:
            return dataclasses.replace(self, **self._parts(nested))
        except ParameterError as exc:
            flat = typed.get(exc.name)
            if flat is None:
                raise
            raise ParameterError(flat, exc.value, exc.accepted, f"the setting {exc.name}") from None

    def _parts(self, nested: Mapping[str, Any]) -> dict[str, Any]:
        kwargs: dict[str, Any] = {}
        for head, value in nested.items():
            if head in _PARTS and isinstance(value, Mapping):
                base = getattr(self, head)
                unknown = sorted(set(value) - {f.name for f in dataclasses.fields(base)})
                if unknown:
                    raise ParameterError(
                        f"{head}.{unknown[0]}", value[unknown[0]], "a known setting"
                    )
                kwargs[head] = dataclasses.replace(base, **value)
            else:
                kwargs[head] = value
        return kwargs

    @classmethod
    def from_dict(cls, data: Mapping[str, Any] | None) -> WalkSettings:
        """Settings from a nested mapping (as :meth:`to_dict` writes), dotted or flat keys."""
        if data is None:
            return cls()
        if not isinstance(data, Mapping):
            raise ParameterError("settings", data, "a mapping of settings")
        flat: dict[str, Any] = {}
        for key, value in data.items():
            if key in _PARTS and isinstance(value, Mapping):
                flat.update({f"{key}.{k}": v for k, v in value.items()})
            else:
                flat[key] = value
        return cls().replace(flat)

    def to_dict(self) -> dict[str, Any]:
        """The nested mapping of every setting (tuples as lists, pushes as mappings)."""
        return _plain(dataclasses.asdict(self))


#: Flat keyword names of earlier versions and the dotted path each means.
FLAT_NAMES: dict[str, str] = {
    "generator_dt": "timing.generator_dt",
    "physics_dt": "timing.physics_dt",
    "control_dt": "timing.control_dt",
    "ik_dt": "timing.ik_dt",
    "settle_time": "timing.settle_time",
    "max_time": "timing.max_time",
    "swing_height": "swing.height",
    "swing_window": "swing.window",
    "swing_toe_pitch_deg": "swing.toe_pitch_deg",
    "swing_toe_peak": "swing.toe_peak",
    "swing_toe_end": "swing.toe_end",
    "heel_off_share": "swing.heel_off_share",
    "swing_rise_end": "swing.rise_end",
    "com_height": "com_height.height",
    "com_rise_fraction": "com_height.rise_fraction",
    "com_blend_share": "com_height.blend_share",
    "swing_up_com_lift": "com_height.swing_up_lift",
    "swing_down_com_lift": "com_height.swing_down_lift",
    "pelvis_mode": "com_height.pelvis_mode",
    "servo_bandwidth": "servo.bandwidth",
    "position_gain": "servo.position_gain",
    "lateral_friction": "contact.lateral_friction",
    "solver_iterations": "contact.solver_iterations",
    "feedback": "feedback.mode",
    "pushes": "disturbances.pushes",
    "sensor_noise_n": "disturbances.sensor_noise_n",
    "seed": "disturbances.seed",
}


@functools.cache
def _default(engine: str) -> WalkSettings:
    """The default settings of ``engine`` (made once per engine)."""
    return WalkSettings(engine=engine)


@functools.cache
def _known_paths() -> frozenset[str]:
    """:meth:`WalkSettings.paths` as a set, made once (every ``get`` resolves its path)."""
    return frozenset(WalkSettings.paths())


def _resolve(key: str) -> str:
    if not isinstance(key, str):
        raise ParameterError("setting", key, "a dotted setting name")
    path = FLAT_NAMES.get(key, key)
    if path not in _known_paths() and path not in _PARTS:
        raise ParameterError(
            "setting", key, f"one of {list(WalkSettings.paths())} (or a flat name of FLAT_NAMES)"
        )
    return path


def _build(cls: type, name: str, values: Mapping[str, Any]) -> Any:
    known = {f.name for f in dataclasses.fields(cls)}
    for key in values:
        if key not in known:
            raise ParameterError(f"{name}.{key}", values[key], f"a setting among {sorted(known)}")
    return cls(**values)


def _plain(value: Any) -> Any:
    if isinstance(value, dict):
        return {k: _plain(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_plain(v) for v in value]
    if isinstance(value, float) and not math.isfinite(value):
        return None
    return value


__all__ = [
    "MAX_PHYSICS_STEPS",
    "MAX_PUSHES",
    "MAX_SIMULATED_TIME_S",
    "SERVO_MODELS",
    "SOLES",
    "WEBOTS_CONTACT_DAMPING",
    "WEBOTS_CONTACT_STIFFNESS",
    "WEBOTS_MOTOR_P",
    "ComHeightSettings",
    "ContactSettings",
    "DisturbanceSettings",
    "FLAT_NAMES",
    "FallCriteria",
    "FeedbackSettings",
    "Push",
    "ServoSettings",
    "SwingSettings",
    "TimingSettings",
    "WalkSettings",
    "servo_gain",
    "split_flat",
    "with_options",
]
