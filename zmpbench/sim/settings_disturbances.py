"""The disturbance part of the walk settings (:class:`DisturbanceSettings`, with :class:`Push`):
pushes, impulses by gait phase, sensor noise and bias, servo latency, a CoM model error, terrain
the planner does not know (a step-height and a slope error), a payload on the torso. Import
them from :mod:`zmpbench.sim.settings`."""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

from zmpbench.checks import finite_vector, integer
from zmpbench.errors import ParameterError
from zmpbench.sim.settings_parts import MAX_PUSHES, in_range


@dataclass(frozen=True)
class Push:
    """An external force on the pelvis (world frame).

    Attributes:
        start: when it starts [s]. duration: how long [s]. force: (fx, fy, fz) [N].
    """

    start: float
    duration: float
    force: tuple[float, float, float]

    def __post_init__(self) -> None:
        object.__setattr__(self, "start", in_range("push.start", self.start, 0.0, 3600.0))
        object.__setattr__(
            self, "duration", in_range("push.duration", self.duration, 0.0, 3600.0, low_open=True)
        )
        force = finite_vector("push.force", self.force, 3, ParameterError)
        if max(abs(f) for f in force) > 1e4:
            raise ParameterError("push.force", self.force, "components within +-1e4 N")
        object.__setattr__(self, "force", force)


@dataclass(frozen=True)
class DisturbanceSettings:
    """What the world does that the plan does not know (:mod:`zmpbench.sim.disturbances`).

    Attributes:
        pushes: external forces on the pelvis (:class:`Push`, or mappings of its fields).
        impulses: pushes given by impulse, direction and gait phase
            (:class:`~zmpbench.sim.disturbances.ImpulsePush`, or mappings of its fields),
            converted to :class:`Push` on the walk's plan and physics grid.
        sensor_noise_n: standard deviation of Gaussian noise on each pad force [N], in [0, 100].
        sensor_bias_n: a bias added to every pad's reading [N], in [-100, 100]. The readings
            are what the recorded ZMP, the contacts and the estimator see.
        sensor_bias_per_pad_n: a further bias per pad [N] (the order of
            ``WalkResult.pad_forces``, as many as the robot has pads, checked at the walk), each
            in [-100, 100]; empty: none.
        servo_latency_ticks: the leg servos receive their targets this many control ticks late,
            an integer in [0, 1000].
        com_model_error_m: model mismatch: the controller's CoM in the pelvis frame is off by
            this vector (x, y, z) [m], each within +-0.05 m, so it places the pelvis for a CoM
            that is not there (the simulated CoM ends up ``-R_pelvis error`` from the command).
        terrain_step_m: step-height error: the simulated surface beyond ``terrain_error_x_m``
            is this much higher than planned [m], in [-0.1, 0.1]
            (:mod:`zmpbench.terrain.mismatch`).
        terrain_slope_deg: slope error: the simulated surface beyond ``terrain_error_x_m`` is
            tilted this much more than planned, rising along +x [deg], in [-15, 15].
        terrain_error_x_m: where the terrain errors start (world x) [m], within +-100 m; the
            planner and the controller keep the planned terrain.
        payload_kg: a point mass on the simulated body only [kg], in [0, 10]
            (:mod:`zmpbench.sim.payload`); the controller's model does not have it.
        payload_offset_m: where, in the frame of ``payload_link`` (x, y, z) [m], each within
            +-0.5 m.
        payload_link: the link carrying it (default ``"TORSO"``, HOAP-2's torso above the waist
            joint), a link of the robot's URDF (checked at the walk).
        seed: seeds the noise (the only random element), an integer >= 0.
    """

    pushes: tuple[Push, ...] = ()
    impulses: tuple = ()
    sensor_noise_n: float = 0.0
    sensor_bias_n: float = 0.0
    sensor_bias_per_pad_n: tuple[float, ...] = ()
    servo_latency_ticks: int = 0
    com_model_error_m: tuple[float, float, float] = (0.0, 0.0, 0.0)
    terrain_step_m: float = 0.0
    terrain_slope_deg: float = 0.0
    terrain_error_x_m: float = 0.3
    payload_kg: float = 0.0
    payload_offset_m: tuple[float, float, float] = (0.0, 0.0, 0.0)
    payload_link: str = "TORSO"
    seed: int = 0

    def __post_init__(self) -> None:
        from zmpbench.sim.disturbances import ImpulsePush

        object.__setattr__(self, "pushes", _records("pushes", self.pushes, Push, "push"))
        object.__setattr__(
            self, "impulses", _records("impulses", self.impulses, ImpulsePush, "impulse")
        )
        object.__setattr__(
            self, "sensor_noise_n",
            in_range("disturbances.sensor_noise_n", self.sensor_noise_n, 0.0, 100.0),
        )  # fmt: skip
        object.__setattr__(
            self, "sensor_bias_n",
            in_range("disturbances.sensor_bias_n", self.sensor_bias_n, -100.0, 100.0),
        )  # fmt: skip
        per = self.sensor_bias_per_pad_n
        if isinstance(per, (str, bytes, Mapping)) or not isinstance(per, Sequence) or len(per) > 64:
            raise ParameterError("disturbances.sensor_bias_per_pad_n", per, "0 to 64 pad biases")
        try:
            per = tuple(in_range("disturbances.sensor_bias_per_pad_n", b, -100.0, 100.0)
                        for b in per)  # fmt: skip
        except ParameterError:
            raise ParameterError(
                "disturbances.sensor_bias_per_pad_n", self.sensor_bias_per_pad_n,
                "pad biases in [-100, 100] N",
            ) from None  # fmt: skip
        object.__setattr__(self, "sensor_bias_per_pad_n", per)
        integer("disturbances.servo_latency_ticks", self.servo_latency_ticks, 0, 1000,
                ParameterError)  # fmt: skip
        err = finite_vector("disturbances.com_model_error_m", self.com_model_error_m, 3,
                            ParameterError)  # fmt: skip
        if max(abs(e) for e in err) > 0.05:
            raise ParameterError(
                "disturbances.com_model_error_m",
                self.com_model_error_m,
                "components within +-0.05 m",
            )
        object.__setattr__(self, "com_model_error_m", tuple(err))
        for name, low, high in (
            ("terrain_step_m", -0.1, 0.1),
            ("terrain_slope_deg", -15.0, 15.0),
            ("terrain_error_x_m", -100.0, 100.0),
            ("payload_kg", 0.0, 10.0),
        ):
            path = f"disturbances.{name}"
            object.__setattr__(self, name, in_range(path, getattr(self, name), low, high))
        off = finite_vector("disturbances.payload_offset_m", self.payload_offset_m, 3,
                            ParameterError)  # fmt: skip
        if max(abs(e) for e in off) > 0.5:
            raise ParameterError(
                "disturbances.payload_offset_m", self.payload_offset_m, "components within +-0.5 m"
            )
        object.__setattr__(self, "payload_offset_m", tuple(off))
        if not isinstance(self.payload_link, str) or not self.payload_link.strip():
            raise ParameterError("disturbances.payload_link", self.payload_link, "a link name")
        integer("disturbances.seed", self.seed, 0, 2**63 - 1, ParameterError)

    def pad_bias(self, n_pads: int):
        """The bias of each of ``n_pads`` pads (n_pads,) [N], or None when there is none; a
        per-pad bias of another length is a :class:`ParameterError`."""
        import numpy as np

        per = self.sensor_bias_per_pad_n
        if per and len(per) != n_pads:
            raise ParameterError(
                "disturbances.sensor_bias_per_pad_n", per, f"{n_pads} values (the robot's pads)"
            )
        if not per and self.sensor_bias_n == 0.0:
            return None
        return np.full(n_pads, self.sensor_bias_n) + (np.array(per) if per else 0.0)


def _records(name: str, values: Any, cls: type, prefix: str) -> tuple:
    """``values`` as a tuple of ``cls`` (each a ``cls`` or a mapping of its fields), errors named
    ``disturbances.<name>[i].<field>``."""
    path = f"disturbances.{name}"
    if isinstance(values, (str, bytes, Mapping)) or not isinstance(values, Sequence):
        raise ParameterError(path, values, f"a sequence of {name}")
    if len(values) > MAX_PUSHES:
        raise ParameterError(
            f"len({path})", len(values), f"at most {MAX_PUSHES} {name} (MAX_PUSHES)"
        )
    out = []
    fields = ", ".join(f.name for f in dataclasses.fields(cls))
    for i, item in enumerate(values):
        if isinstance(item, Mapping):
            try:
                item = cls(**item)
            except ParameterError as exc:
                raise ParameterError(
                    f"{path}[{i}].{exc.name.removeprefix(prefix + '.')}",
                    exc.value, exc.accepted, exc.why,
                ) from None  # fmt: skip
            except TypeError:
                raise ParameterError(f"{path}[{i}]", item, fields) from None
        if not isinstance(item, cls):
            raise ParameterError(f"{path}[{i}]", item, f"a {cls.__name__}")
        out.append(item)
    return tuple(out)
