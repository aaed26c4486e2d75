"""The measured state the control loop feeds back: :class:`StateEstimate`, from an estimator.

Two estimators, chosen by ``settings.feedback.estimator``:

* :class:`KinematicEstimator` (the default for feedback) uses only what a robot has. The stance
  foot is the one whose four force sensors carry more load; its sole is taken to be where the plan
  put it (the commanded pose at this time: a robot knows where it stepped, as
  lipm_walking_controller's contact-anchored estimate does). The pelvis orientation comes from an
  IMU-like reading of the pelvis link; its position from the stance leg's joint encoders through
  the leg kinematics (``p_pelvis = p_sole - R_pelvis R_leg^T ...``, i.e. the sole pose times the
  inverse of the leg's forward kinematics, re-oriented by the IMU); the CoM from the robot's
  model CoM at the measured joint angles. The ZMP is the force sensors' centre of pressure.
* :class:`GroundTruthEstimator` reads the simulated body's CoM: a labelled option for studies
  that want to separate estimation from control, never the silent default.

Both differentiate the CoM position by a backward difference between updates, smoothed by a
first-order filter of time constant ``settings.feedback.velocity_filter``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from zmpbench.sim.world import Measurement, World

#: Total pad force [N] below which a foot counts as unloaded.
CONTACT_THRESHOLD_N = 1e-3


@dataclass(frozen=True)
class StateEstimate:
    """The estimated state at one time (world frame).

    Attributes:
        time: [s]. com: CoM (3,) [m]. com_velocity: (3,) [m/s].
        zmp: the force sensors' centre of pressure (2,) [m] (NaN without contact).
        contacts: (left, right) foot loaded.
        source: ``"kinematic"`` or ``"ground_truth"``.
        pad_forces: the force sensors' readings (2 n,) [N], left pads then right (None when
            not given); pad_positions: the pads' positions (2 n, 3) [m] (a foot's centre of
            pressure, for a stabilizer's foot damping control).
    """

    time: float
    com: np.ndarray
    com_velocity: np.ndarray
    zmp: np.ndarray
    contacts: tuple[bool, bool]
    source: str
    pad_forces: np.ndarray | None = None
    pad_positions: np.ndarray | None = None


class _Estimator:
    source = ""

    def __init__(self, velocity_filter: float) -> None:
        self.tau = float(velocity_filter)
        self._last: tuple[float, np.ndarray] | None = None
        self._vel = np.zeros(3)

    def _com(self, t: float, meas: Measurement, world: World) -> np.ndarray:
        raise NotImplementedError

    def update(self, t: float, meas: Measurement, world: World) -> StateEstimate:
        """The estimate at time ``t`` [s] from the measurement after the last step."""
        com = self._com(t, meas, world)
        if self._last is not None and t > self._last[0]:
            dt = t - self._last[0]
            raw = (com - self._last[1]) / dt
            a = 1.0 if self.tau <= 0.0 else 1.0 - math.exp(-dt / self.tau)
            self._vel = self._vel + a * (raw - self._vel)
        self._last = (t, com)
        f = meas.pad_forces
        loaded = f > CONTACT_THRESHOLD_N
        zmp = np.full(2, np.nan)
        if loaded.any():
            zmp = f[loaded] @ meas.pad_positions[loaded, :2] / f[loaded].sum()
        n = f.size // 2
        contacts = (bool(loaded[:n].any()), bool(loaded[n:].any()))
        return StateEstimate(
            t, com, self._vel.copy(), zmp, contacts, self.source,
            np.array(f, dtype=float), np.array(meas.pad_positions, dtype=float),
        )  # fmt: skip


class GroundTruthEstimator(_Estimator):
    """The simulated body's CoM (module docstring)."""

    source = "ground_truth"

    def _com(self, t: float, meas: Measurement, world: World) -> np.ndarray:
        return np.asarray(meas.com, dtype=float).copy()


class KinematicEstimator(_Estimator):
    """Encoders, force sensors and an IMU (module docstring).

    Args:
        robot: the :class:`~zmpbench.robots.Robot`.
        controller: the walking controller (the commanded sole poses, :meth:`sole_pose`).
        joint_names: the column order of the measured joint angles.
        velocity_filter: time constant [s] of the velocity filter.
    """

    source = "kinematic"

    def __init__(self, robot: Any, controller: Any, joint_names, velocity_filter: float) -> None:
        super().__init__(velocity_filter)
        self.robot = robot
        self.controller = controller
        self.names = tuple(joint_names)
        self.legs = {s: [self.names.index(n) for n in robot.leg_joint_names(s)] for s in "RL"}
        ahead = np.eye(4)
        ahead[0, 3] = robot.sole.centre_ahead
        self._centre_to_sole = np.linalg.inv(ahead)

    def _com(self, t: float, meas: Measurement, world: World) -> np.ndarray:
        f = meas.pad_forces
        n = f.size // 2
        side = "L" if f[:n].sum() >= f[n:].sum() else "R"
        q = meas.joint_angles
        leg = self.robot.leg_fk(side, q[self.legs[side]])  # sole frame in the pelvis frame
        sole = self.controller.sole_pose("left" if side == "L" else "right", t)
        sole = sole @ self._centre_to_sole  # the plan's sole centre -> the sole frame
        r_imu, _ = world.imu()
        pelvis_p = sole[:3, 3] - r_imu @ leg[:3, 3]
        base = np.eye(4)
        base[:3, :3], base[:3, 3] = r_imu, pelvis_p
        pose = dict(zip(self.names, q.tolist(), strict=True))  # floats: what the CoM reads
        return np.asarray(self.robot.whole_body_com(pose, base), dtype=float)


def make_estimator(name: str, robot: Any, controller: Any, joint_names, velocity_filter: float):
    """The estimator ``settings.feedback.estimator`` names."""
    if name == "ground_truth":
        return GroundTruthEstimator(velocity_filter)
    return KinematicEstimator(robot, controller, joint_names, velocity_filter)
