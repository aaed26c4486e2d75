"""Open-loop replay of the walk recorded on the real HOAP-2 (Webots' ``walk.csv``) on the PyBullet model.

``python -m zmpbench.robots.hoap2.replay [--csv PATH] [--position-gain G] [--settle S]``

The CSV (100 Hz joint targets, Webots conventions) is looked up, in order: ``--csv``; the
environment variable ``ZMPBENCH_SHARED`` (the shared folder; the file is
``$ZMPBENCH_SHARED/robots/hoap2/recorded/walk_100hz.csv``); ``../shared/robots/hoap2/recorded/
walk_100hz.csv`` relative to the current directory (i.e. run from the repo root). It is never
copied into the package.

As in Webots' controller, every 5th row (a 50 ms control step) is commanded and held, with no
feedback. Webots -> model conversion (:func:`webots_to_model`):

* hip: Webots nests yaw (joint 1, Z) -> pitch (joint 3, Y) -> roll (joint 2, X); the model nests
  yaw -> roll -> pitch. The rotation ``Rz(j1) Ry(j3) Rx(j2)`` is built and decomposed as
  ``Rz(yaw) Rx(roll) Ry(pitch)``. Knee, ankle pitch and ankle roll map one to one (same axes, same
  order, same signs on both sides).
* arms: Webots arm joints 1-4 (Y, Z, X, Y) are the model's shoulder pitch, shoulder roll, upper-arm
  yaw and elbow with the same signs and the same zero (arms pointing forward; +90 deg = down).
* waist: Webots' ``body_joint_1`` turns the pelvis about (0, -1, 0) of the chest (its root is the
  chest); the model's ``waist_pitch`` turns the chest about +Y of the pelvis: same motion, same sign.
* hands and neck are not commanded (held at 0).
"""

from __future__ import annotations

import argparse
import math
import os
import sys
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from zmpbench.robots.hoap2 import sensors
from zmpbench.robots.hoap2.kinematics import decompose_zxy, rot_x, rot_y, rot_z
from zmpbench.robots.hoap2.params import JOINT_NAMES, SENSOR_OFFSETS_M, SOLE_CENTRE_AHEAD_M
from zmpbench.robots.hoap2.world import HoapWorld

RELATIVE_CSV = Path("robots/hoap2/recorded/walk_100hz.csv")
ENV_VAR = "ZMPBENCH_SHARED"
CSV_RATE_HZ = 100.0
ROWS_PER_COMMAND = 5  # 50 ms control step of the Webots controller

#: Foot contact hysteresis (fraction of body weight): on above, off below.
CONTACT_ON_FRACTION = 0.10
CONTACT_OFF_FRACTION = 0.02
#: A touchdown counts as a step only after the foot was unloaded at least this long (s).
MIN_AIRBORNE_S = 0.15


class RecordedWalkNotFoundError(FileNotFoundError):
    """The recorded walk CSV is not where it was looked for."""


def find_recorded_walk(csv: str | Path | None = None) -> Path | None:
    """Path of the recorded walk CSV (see the module docstring for the search order), or None."""
    if csv is not None:
        p = Path(csv)
        return p if p.is_file() else None
    env = os.environ.get(ENV_VAR)
    if env:
        p = Path(env) / RELATIVE_CSV
        if p.is_file():
            return p
    p = (Path.cwd().parent / "shared" / RELATIVE_CSV).resolve()
    return p if p.is_file() else None


def _require_csv(csv: str | Path | None) -> Path:
    p = find_recorded_walk(csv)
    if p is None:
        where = (
            str(csv)
            if csv is not None
            else f"${ENV_VAR}/{RELATIVE_CSV} and {(Path.cwd().parent / 'shared' / RELATIVE_CSV)}"
        )
        raise RecordedWalkNotFoundError(
            f"recorded HOAP-2 walk not found (looked at {where}); pass --csv PATH or set {ENV_VAR} "
            "to the shared folder"
        )
    return p


def load_walk(path: str | Path) -> dict[str, np.ndarray]:
    """Read the CSV into ``{column: array}`` (``t_s`` in s, joints in rad, Webots conventions)."""
    with open(path) as fh:
        header = fh.readline().strip().split(",")
    data = np.loadtxt(path, delimiter=",", skiprows=1)
    if data.ndim != 2 or data.shape[1] != len(header):
        raise ValueError(f"{path}: expected {len(header)} columns")
    return {h: data[:, k] for k, h in enumerate(header)}


def webots_to_model(row: Mapping[str, float]) -> dict[str, float]:
    """Convert one row of Webots motor targets (rad) to model joint targets (rad) (see module doc)."""
    q = dict.fromkeys(JOINT_NAMES, 0.0)
    for side in ("r", "l"):
        j = [float(row[f"{side}leg_joint_{k}"]) for k in range(1, 7)]
        r_hip = rot_z(j[0]) @ rot_y(j[2]) @ rot_x(j[1])
        yaw, roll, pitch = decompose_zxy(r_hip)
        q[f"{side}leg_hip_yaw"] = yaw
        q[f"{side}leg_hip_roll"] = roll
        q[f"{side}leg_hip_pitch"] = pitch
        q[f"{side}leg_knee"] = j[3]
        q[f"{side}leg_ankle_pitch"] = j[4]
        q[f"{side}leg_ankle_roll"] = j[5]
        q[f"{side}arm_shoulder_pitch"] = float(row[f"{side}arm_joint_1"])
        q[f"{side}arm_shoulder_roll"] = float(row[f"{side}arm_joint_2"])
        q[f"{side}arm_upper_arm_yaw"] = float(row[f"{side}arm_joint_3"])
        q[f"{side}arm_elbow"] = float(row[f"{side}arm_joint_4"])
    q["waist_pitch"] = float(row["body_joint_1"])
    return q


@dataclass
class ReplayResult:
    """Outcome of a replay. Times in s (0 = first command), distances in m, ZMP in m.

    Attributes:
        steps: touchdowns counted (both feet) after at least ``MIN_AIRBORNE_S`` unloaded, i.e.
            steps walked.
        touchdown_times: time of each touchdown, with the foot (``"R"``/``"L"``).
        fell: whether the robot fell; ``fall_time`` when (None if it did not).
        duration: simulated playback time.
        distance: forward (x) travel of the pelvis; ``lateral``: y drift; ``yaw_deg``: final heading.
        zmp: summary of the sensor ZMP in single support, relative to the stance sole centre.
        samples: time series at 100 Hz: ``t``, ``zmp`` (n, 2), ``com`` (n, 3), ``force`` (n, 2).
    """

    steps: int
    touchdown_times: list[tuple[float, str]]
    fell: bool
    fall_time: float | None
    fall_reason: str | None
    duration: float
    distance: float
    lateral: float
    yaw_deg: float
    zmp: dict[str, float]
    samples: dict[str, np.ndarray] = field(repr=False, default_factory=dict)

    def summary(self) -> str:
        """Human-readable multi-line summary."""
        z = self.zmp
        lines = [
            f"steps walked (touchdowns): {self.steps}",
            f"fell: {self.fell}"
            + (f" at t = {self.fall_time:.2f} s ({self.fall_reason})" if self.fell else ""),
            f"played: {self.duration:.2f} s; pelvis travel x = {self.distance:.3f} m, "
            f"y = {self.lateral:.3f} m, yaw = {self.yaw_deg:.1f} deg",
            f"single support: {z['single_support_fraction'] * 100:.0f}% of samples; ZMP - stance sole centre: "
            f"x mean {z['x_mean'] * 1000:.1f} mm (range {z['x_min'] * 1000:.1f}..{z['x_max'] * 1000:.1f}), "
            f"y mean {z['y_mean'] * 1000:.1f} mm (range {z['y_min'] * 1000:.1f}..{z['y_max'] * 1000:.1f})",
            f"ZMP within 3 mm of the pad rectangle's edge (foot tipping): "
            f"{z['edge_fraction'] * 100:.0f}% of single-support samples",
        ]
        return "\n".join(lines)


def _stance_offset(world: HoapWorld, foot: str, zmp: np.ndarray) -> np.ndarray:
    """ZMP (xy) in the stance foot's sole-centre frame, ignoring the foot's tilt (m)."""
    t = world.link_pose(f"{foot}LEGEE")
    centre = t[:3, 3] + t[:3, 0] * SOLE_CENTRE_AHEAD_M
    yaw = math.atan2(t[1, 0], t[0, 0])
    d = zmp - centre[:2]
    c, s = math.cos(yaw), math.sin(yaw)
    return np.array([c * d[0] + s * d[1], -s * d[0] + c * d[1]])


def replay(
    csv: str | Path | None = None,
    position_gain: float | None = None,
    settle: float = 1.0,
    timestep: float = 1e-3,
    verbose: bool = False,
    **world_kwargs: float,
) -> ReplayResult:
    """Replay the recorded walk open-loop and measure it.

    Args:
        csv: CSV path (default: see :func:`find_recorded_walk`).
        position_gain: PyBullet motor position gain (default: Webots-equivalent, 10 1/s x timestep).
        settle: time (s) standing in the first row's pose before the first command.
        timestep: physics step (s); must divide the 50 ms control step.
        verbose: print the summary.

    Raises:
        RecordedWalkNotFoundError: the CSV is not found.
    """
    path = _require_csv(csv)
    walk = load_walk(path)
    n_rows = len(walk["t_s"])
    steps_per_cmd = round(ROWS_PER_COMMAND / CSV_RATE_HZ / timestep)
    if abs(steps_per_cmd * timestep - ROWS_PER_COMMAND / CSV_RATE_HZ) > 1e-12:
        raise ValueError(f"timestep {timestep} s does not divide the 50 ms control step")
    sample_every = max(1, round(1.0 / CSV_RATE_HZ / timestep))
    rows = [{k: v[i] for k, v in walk.items()} for i in range(n_rows)]

    with HoapWorld(timestep=timestep, position_gain=position_gain, **world_kwargs) as w:
        w.reset_pose(webots_to_model(rows[0]))
        w.step(round(settle / timestep))
        weight = w.total_mass * 9.81
        on, off = CONTACT_ON_FRACTION * weight, CONTACT_OFF_FRACTION * weight
        start = w.base_pose()
        w.steps = 0
        state = {f: True for f in sensors.FEET}
        lift_time = dict.fromkeys(sensors.FEET, -math.inf)
        touchdowns: list[tuple[float, str]] = []
        fell, fall_time, fall_reason = False, None, None
        ts, zs, coms, forces, offs, edge = [], [], [], [], [], []
        hx = max(abs(o[0]) for o in SENSOR_OFFSETS_M)
        hy = max(abs(o[1]) for o in SENSOR_OFFSETS_M)
        for i in range(ROWS_PER_COMMAND, n_rows, ROWS_PER_COMMAND):
            w.set_joint_targets(webots_to_model(rows[i]))
            for _ in range(steps_per_cmd // sample_every):
                w.step(sample_every)
                r = sensors.sensor_zmp(w)
                fr = {f: float(r.forces[f].sum()) for f in sensors.FEET}
                for f in sensors.FEET:
                    if state[f] and fr[f] < off:
                        state[f] = False
                        lift_time[f] = w.time
                    elif not state[f] and fr[f] > on:
                        state[f] = True
                        if w.time - lift_time[f] >= MIN_AIRBORNE_S:
                            touchdowns.append((w.time, f))
                ts.append(w.time)
                zs.append(r.both)
                coms.append(w.com())
                forces.append([fr["R"], fr["L"]])
                if state["R"] != state["L"]:
                    foot = "R" if state["R"] else "L"
                    o = _stance_offset(w, foot, r.left if foot == "L" else r.right)
                    if np.all(np.isfinite(o)):
                        offs.append(o)
                        edge.append(min(hx - abs(o[0]), hy - abs(o[1])) < 0.003)
                base = w.base_pose()
                tilt = math.degrees(math.acos(max(-1.0, min(1.0, base[2, 2]))))
                others = [
                    n for n in sensors.non_foot_contacts(w) if not n.endswith(("LEG6", "LEG5"))
                ]
                if tilt > 45.0 or base[2, 3] < 0.12 or others:
                    fell = True
                    fall_time = w.time
                    fall_reason = f"pelvis tilt {tilt:.0f} deg, height {base[2, 3]:.3f} m" + (
                        f", ground contact of {', '.join(others)}" if others else ""
                    )
                    break
            if fell:
                break
        end = w.base_pose()
        duration = w.time
    d = end[:3, 3] - start[:3, 3]
    yaw = math.degrees(math.atan2(end[1, 0], end[0, 0]) - math.atan2(start[1, 0], start[0, 0]))
    o = np.array(offs) if offs else np.full((1, 2), np.nan)
    zmp = {
        "single_support_fraction": len(offs) / max(1, len(ts)),
        "x_mean": float(np.mean(o[:, 0])),
        "x_min": float(np.min(o[:, 0])),
        "x_max": float(np.max(o[:, 0])),
        "y_mean": float(np.mean(o[:, 1])),
        "y_min": float(np.min(o[:, 1])),
        "y_max": float(np.max(o[:, 1])),
        "edge_fraction": float(np.mean(edge)) if edge else float("nan"),
    }
    result = ReplayResult(
        steps=len(touchdowns),
        touchdown_times=touchdowns,
        fell=fell,
        fall_time=fall_time,
        fall_reason=fall_reason,
        duration=duration,
        distance=float(d[0]),
        lateral=float(d[1]),
        yaw_deg=yaw,
        zmp=zmp,
        samples={
            "t": np.array(ts),
            "zmp": np.array(zs),
            "com": np.array(coms),
            "force": np.array(forces),
        },
    )
    if verbose:
        print(f"recorded walk: {path}")
        print(result.summary())
    return result


def main(argv: list[str] | None = None) -> int:
    """Command-line entry point; returns the exit status (2 if the CSV is missing)."""
    ap = argparse.ArgumentParser(
        description="Replay the recorded HOAP-2 walk on the PyBullet model."
    )
    ap.add_argument("--csv", type=Path, default=None, help="path of walk_100hz.csv")
    ap.add_argument("--position-gain", type=float, default=None, help="PyBullet position gain")
    ap.add_argument("--settle", type=float, default=1.0, help="standing time before playback (s)")
    args = ap.parse_args(argv)
    try:
        replay(args.csv, position_gain=args.position_gain, settle=args.settle, verbose=True)
    except RecordedWalkNotFoundError as e:
        print(f"error: {e}", file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":
    sys.exit(main())
