"""Open-loop replay of the walk recorded on the real HOAP-2 (Webots' ``walk.csv``) on the simulated model.

``python -m zmpbench.robots.hoap2.replay [--csv PATH] [--set PATH=VALUE ...] [--start webots|first_row]
[--wait S] [--all] [--json PATH] [--figure PNG]``

The replay runs in the engine world that :func:`zmpbench.sim.engines.make_world` builds from a
:class:`~zmpbench.sim.settings.WalkSettings` (``engine``, ``contact.sole``, ``contact.stiffness``
/ ``contact.damping``, ``servo.model``, ``timing.physics_dt``, ...), through the
:class:`~zmpbench.sim.world.World` interface only. ``--all`` runs every combination of
:data:`COMBINATIONS` (pads / box sole x rigid / Webots contact x stiff / Webots servo) and prints
the table (:mod:`zmpbench.robots.hoap2.replay_report`).

As in Webots' controller ``hoap2.c``: the robot stands :data:`WEBOTS_WAIT_S` = 2.5 s (50 control
steps of 50 ms) in its zero pose (``start="webots"``: the proto's joints at 0, straight legs, arms
forward; no target is sent before the wait), then every 50th row of the 1 kHz file (every 5th of
this 100 Hz copy) is commanded and held for 50 ms, with no feedback; the first command is the row
at 50 ms. ``start="first_row"`` stands in the file's first pose instead.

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

import math
import os
import sys
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from zmpbench.errors import ParameterError
from zmpbench.robots.hoap2.kinematics import decompose_zxy, rot_x, rot_y, rot_z
from zmpbench.robots.hoap2.params import JOINT_NAMES
from zmpbench.sim.engine_defaults import PYBULLET_SEQUENTIAL_IMPULSE
from zmpbench.sim.settings import WEBOTS_CONTACT_DAMPING, WEBOTS_CONTACT_STIFFNESS, WalkSettings

RELATIVE_CSV = Path("robots/hoap2/recorded/walk_100hz.csv")
ENV_VAR = "ZMPBENCH_SHARED"
CSV_RATE_HZ = 100.0
ROWS_PER_COMMAND = 5  # 50 ms control step of the Webots controller
#: Webots' controller waits 50 control steps before it plays the file (``hoap2.c``).
WEBOTS_WAIT_S = 2.5
START_POSES = ("webots", "first_row")
#: The replay's combinations (``--all``): name -> settings changes. "webots" contact is the ODE
#: soft constraint of the HOAP-2 world (20 kN/m, 500 N s/m per contact point), on PyBullet's
#: sequential-impulse solver (the direct solver has no contact spring). Every joint is servoed:
#: the recording moves the arms too.
COMBINATIONS: dict[str, dict[str, Any]] = {}
for _sole in ("pads", "box"):
    for _contact in ("rigid", "webots"):
        for _servo in ("stiff", "webots"):
            COMBINATIONS[f"{_sole}/{_contact}/{_servo}"] = {
                "contact.sole": _sole,
                "contact.stiffness": None if _contact == "rigid" else WEBOTS_CONTACT_STIFFNESS,
                "contact.damping": None if _contact == "rigid" else WEBOTS_CONTACT_DAMPING,
                "servo.model": _servo,
                "servo.lock_upper_body": False,
                **({} if _contact == "rigid" else PYBULLET_SEQUENTIAL_IMPULSE),
            }
#: The combination whose every contact and servo figure is Webots'.
WEBOTS_COMBINATION = "box/webots/webots"

#: Foot contact hysteresis (fraction of body weight): on above, off below.
CONTACT_ON_FRACTION = 0.10
CONTACT_OFF_FRACTION = 0.02
#: The stance ZMP within this distance of the sensor rectangle's edge counts as tipping [m]
#: (the loaded sensors' ZMP cannot leave that rectangle).
EDGE_MARGIN_M = 0.003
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
            steps walked; ``touchdown_times``: each with the foot (``"R"``/``"L"``).
        fell: whether the robot fell; ``fall_time`` when, ``fall_reason`` why (None if not).
        duration: simulated playback time; ``completed``: the file played to its end, no fall.
        distance: forward (x) travel of the pelvis; ``lateral``: y drift; ``yaw_deg``: heading
            drift (final minus initial pelvis yaw).
        zmp: the sensor ZMP of the stance foot in single support relative to its sole centre
            (``x_mean`` ...), ``inside_share`` (share of single-support samples inside the stance
            sole; the loaded sensors' ZMP cannot leave their rectangle, so this is 1 by
            construction and ``edge_share`` says more: the share within 3 mm of that rectangle's
            edge, the foot tipping), ``single_support_fraction``.
        settings: the settings changes (dotted paths) of the world it ran in.
        samples: time series at 100 Hz: ``t``, ``zmp`` (n, 2), ``com`` (n, 3), ``force`` (n, 2:
            right, left), ``soles`` (n, 2, 3: right, left sole centre x, y and yaw).
    """

    steps: int
    touchdown_times: list[tuple[float, str]]
    fell: bool
    fall_time: float | None
    fall_reason: str | None
    duration: float
    completed: bool
    distance: float
    lateral: float
    yaw_deg: float
    zmp: dict[str, float]
    settings: dict[str, Any] = field(default_factory=dict)
    samples: dict[str, np.ndarray] = field(repr=False, default_factory=dict)

    def summary(self) -> str:
        """Human-readable multi-line summary."""
        z = self.zmp
        return "\n".join([
            f"steps walked (touchdowns): {self.steps}",
            f"fell: {self.fell}"
            + (f" at t = {self.fall_time:.2f} s ({self.fall_reason})" if self.fell else ""),
            f"played: {self.duration:.2f} s; pelvis travel x = {self.distance:.3f} m, "
            f"y = {self.lateral:.3f} m, heading drift = {self.yaw_deg:.1f} deg",
            f"single support: {z['single_support_fraction'] * 100:.0f}% of samples; stance-foot "
            f"sensor ZMP - sole centre: x mean {z['x_mean'] * 1000:.1f} mm "
            f"({z['x_min'] * 1000:.1f}..{z['x_max'] * 1000:.1f}), y mean {z['y_mean'] * 1000:.1f} "
            f"mm ({z['y_min'] * 1000:.1f}..{z['y_max'] * 1000:.1f}); inside the sole "
            f"{z['inside_share'] * 100:.1f}%, at the sensor edge (tipping) "
            f"{z['edge_share'] * 100:.1f}%",
        ])  # fmt: skip


def _sole_centres(pads: np.ndarray, n_pads: int) -> np.ndarray:
    """(2, 3) x, y, yaw of the right and left sole centres from the sensor points (left first in
    a Measurement): their mean, and the heading of front minus rear."""
    out = np.zeros((2, 3))
    for k, sl in enumerate((slice(n_pads, 2 * n_pads), slice(0, n_pads))):  # R, L
        pts = pads[sl]
        d = pts[:2].mean(axis=0) - pts[2:].mean(axis=0)  # FL, FR ahead of RL, RR
        out[k] = (*pts.mean(axis=0)[:2], math.atan2(d[1], d[0]))
    return out


def _yaw(quat: tuple[float, float, float, float]) -> float:
    x, y, z, w = quat
    return math.atan2(2.0 * (w * z + x * y), 1.0 - 2.0 * (y * y + z * z))


def replay(
    csv: str | Path | None = None,
    settings: WalkSettings | None = None,
    wait: float = WEBOTS_WAIT_S,
    start: str = "webots",
    verbose: bool = False,
) -> ReplayResult:
    """Replay the recorded walk open-loop and measure it.

    Args:
        csv: CSV path (default: see :func:`find_recorded_walk`).
        settings: the world's settings (default: the engine's defaults with every joint servoed,
            ``servo.lock_upper_body`` False, as the recording moves the arms);
            ``timing.physics_dt`` must divide the 50 ms control step.
        wait: standing time (s) before the first command (Webots: 2.5).
        start: the pose of that wait, one of :data:`START_POSES` (module docstring).
        verbose: print the summary.

    Raises:
        RecordedWalkNotFoundError: the CSV is not found.
        ParameterError: a bad ``wait``, ``start``, a physics step that does not divide 50 ms,
            or a locked upper body.
    """
    from zmpbench.robots import get_robot
    from zmpbench.sim.engines import make_world

    if settings is None:
        settings = WalkSettings().replace({"servo.lock_upper_body": False})
    if not isinstance(settings, WalkSettings):
        raise ParameterError("settings", type(settings).__name__, "a WalkSettings")
    if start not in START_POSES:
        raise ParameterError("start", start, f"one of {list(START_POSES)}")
    if not (isinstance(wait, (int, float)) and 0.0 <= wait <= 60.0):
        raise ParameterError("wait", wait, "a time in [0, 60] s")
    dt = settings.timing.physics_dt
    steps_per_cmd = round(ROWS_PER_COMMAND / CSV_RATE_HZ / dt)
    if abs(steps_per_cmd * dt - ROWS_PER_COMMAND / CSV_RATE_HZ) > 1e-9:
        raise ParameterError("timing.physics_dt", dt, "a divisor of the 50 ms control step")
    if settings.servo.lock_upper_body:
        raise ParameterError(
            "servo.lock_upper_body", True, "False: the recorded walk moves every joint"
        )
    sample_every = max(1, round(1.0 / CSV_RATE_HZ / dt))
    path = _require_csv(csv)
    walk = load_walk(path)
    n_rows = len(walk["t_s"])
    rows = [{k: v[i] for k, v in walk.items()} for i in range(n_rows)]
    robot = get_robot(settings.robot)
    n_pads = len(robot.sole.pad_names)
    half_l, half_w = robot.sole.length / 2, robot.sole.width / 2

    with make_world(settings, robot) as w:
        pose = dict.fromkeys(w.joint_names, 0.0) if start == "webots" else webots_to_model(rows[0])
        w.reset_pose(pose)
        w.set_joint_targets(pose)
        w.step(round(wait / dt))
        m = w.read()
        weight = float(m.pad_forces.sum())  # the standing load [N]
        on, off = CONTACT_ON_FRACTION * weight, CONTACT_OFF_FRACTION * weight
        start_xy, start_yaw = np.array(m.base_position[:2]), _yaw(m.base_orientation)
        state = {"R": True, "L": True}
        lift_time = {"R": -math.inf, "L": -math.inf}
        touchdowns: list[tuple[float, str]] = []
        fell, fall_time, fall_reason = False, None, None
        ts, zs, coms, forces, soles, offs, inside, edge = [], [], [], [], [], [], [], []
        hx = max(abs(o[0]) for o in robot.sole.pad_offsets)
        hy = max(abs(o[1]) for o in robot.sole.pad_offsets)
        k = 0
        for i in range(ROWS_PER_COMMAND, n_rows, ROWS_PER_COMMAND):
            w.set_joint_targets(webots_to_model(rows[i]))
            for _ in range(steps_per_cmd // sample_every):
                w.step(sample_every)
                k += sample_every
                t = k * dt
                m = w.read()
                f = m.pad_forces
                fr = {"L": float(f[:n_pads].sum()), "R": float(f[n_pads:].sum())}
                for foot in ("R", "L"):
                    if state[foot] and fr[foot] < off:
                        state[foot], lift_time[foot] = False, t
                    elif not state[foot] and fr[foot] > on:
                        state[foot] = True
                        if t - lift_time[foot] >= MIN_AIRBORNE_S:
                            touchdowns.append((t, foot))
                loaded = f > 1e-3  # the loop's sensor ZMP: the loaded sensors
                zmp = (
                    f[loaded] @ m.pad_positions[loaded, :2] / f[loaded].sum()
                    if loaded.any() else np.full(2, np.nan)
                )  # fmt: skip
                sc = _sole_centres(m.pad_positions, n_pads)
                ts.append(t)
                zs.append(zmp)
                coms.append(m.com)
                forces.append([fr["R"], fr["L"]])
                soles.append(sc)
                if state["R"] != state["L"]:
                    foot = 0 if state["R"] else 1
                    sl = slice(n_pads, 2 * n_pads) if foot == 0 else slice(0, n_pads)
                    fl = np.where(loaded[sl], f[sl], 0.0)
                    if fl.sum() > 0.0:
                        z = fl @ m.pad_positions[sl, :2] / fl.sum()
                        c, s_ = math.cos(sc[foot, 2]), math.sin(sc[foot, 2])
                        d = z - sc[foot, :2]
                        o = np.array([c * d[0] + s_ * d[1], -s_ * d[0] + c * d[1]])
                        offs.append(o)
                        inside.append(abs(o[0]) <= half_l and abs(o[1]) <= half_w)
                        edge.append(min(hx - abs(o[0]), hy - abs(o[1])) < EDGE_MARGIN_M)
                x, y, _, _ = m.base_orientation
                tilt = math.degrees(math.acos(max(-1.0, min(1.0, 1.0 - 2.0 * (x * x + y * y)))))
                if tilt > 45.0 or m.base_position[2] < 0.12 or m.illegal_contact is not None:
                    fell, fall_time = True, t
                    fall_reason = (
                        f"pelvis tilt {tilt:.0f} deg, height {m.base_position[2]:.3f} m"
                        + (f", ground contact of {m.illegal_contact}" if m.illegal_contact else "")
                    )
                    break
            if fell:
                break
        duration = k * dt
    o = np.array(offs) if offs else np.full((1, 2), np.nan)
    zmp_stats = {
        "single_support_fraction": len(offs) / max(1, len(ts)),
        "x_mean": float(np.mean(o[:, 0])), "x_min": float(np.min(o[:, 0])),
        "x_max": float(np.max(o[:, 0])), "y_mean": float(np.mean(o[:, 1])),
        "y_min": float(np.min(o[:, 1])), "y_max": float(np.max(o[:, 1])),
        "inside_share": float(np.mean(inside)) if inside else float("nan"),
        "edge_share": float(np.mean(edge)) if edge else float("nan"),
    }  # fmt: skip
    end_xy = np.array(m.base_position[:2])
    result = ReplayResult(
        steps=len(touchdowns), touchdown_times=touchdowns, fell=fell, fall_time=fall_time,
        fall_reason=fall_reason, duration=duration, completed=not fell,
        distance=float(end_xy[0] - start_xy[0]), lateral=float(end_xy[1] - start_xy[1]),
        yaw_deg=math.degrees(math.remainder(_yaw(m.base_orientation) - start_yaw, 2 * math.pi)),
        zmp=zmp_stats, settings=settings.changes(),
        samples={"t": np.array(ts), "zmp": np.array(zs), "com": np.array(coms),
                 "force": np.array(forces), "soles": np.array(soles)},
    )  # fmt: skip
    if verbose:
        print(f"recorded walk: {path}")
        print(result.summary())
    return result


def main(argv: list[str] | None = None) -> int:
    """Command-line entry point; returns the exit status (2 if the CSV is missing)."""
    from zmpbench.robots.hoap2.replay_report import run_cli

    return run_cli(argv)


if __name__ == "__main__":
    sys.exit(main())
