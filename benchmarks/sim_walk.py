"""Benchmark of the fig9 walk: real-time factor and cost over bare physics.

Run ``python benchmarks/sim_walk.py [--generator NAME] [--out benchmarks/results]``; writes
``sim_walk.md``. Two numbers (issue 3):

* real-time factor = simulated seconds / wall seconds of the whole :func:`simulate_walk` call
  (generation, IK, servo targets, physics, measurements, fall checks);
* overhead ratio = that wall time / the wall time of bare ``stepSimulation`` of the same world
  (same :class:`~zmpbench.sim.pybullet_world.PyBulletWorld` settings, same initial pose, constant
  targets) for the same number of physics steps. Target: <= 1.30;
* the control loop's own cost per tick [us] = (the loop's wall time - bare physics) / ticks:
  sensing, targets, recording and fall checks, what a faster engine leaves as the larger share;
* the same ratio and the real-time factor in CPU time (``time.process_time``), which other
  processes on the machine do not inflate the way they inflate wall time.

With ``--contact-models`` a table gives the real-time factor of the walk per contact model of
:data:`CONTACT_MODELS` (today's rigid pads; the Webots-like box sole with 20 kN/m, 500 N s/m per
contact point), wall and CPU, and each model's bare physics per step.

With ``--replan`` a second table does the same for ``linear_mpc`` re-planning from the kinematic
estimate at every MPC tick (``feedback.mode = "replan"``).

With ``--engines`` (issue 11 item 4, issue 12 item 2) a table of the fig9 walk per engine and
contact model (:data:`ENGINE_ROWS`): real-time factor (wall and CPU), the engine's passive step
(the standing robot, constant targets: bare ``mj_step`` / ``stepSimulation``, and MuJoCo's world
step with its servo targets), the walk's cost per physics step and the fig9 metrics (ZMP inside
the support sole in single support, measured max jerk), so that a faster setting can be checked
against the tolerances of issue 12 (ZMP share within +-0.2 points, jerk within +-10 %).

With ``--online`` (issues 12 and 13) a table of the MuJoCo walk per control mode
(:data:`ONLINE_MODES`: open loop, the ``lipm_tracking`` and ``com_zmp`` stabilizers, ``linear_mpc``
re-planning): CPU seconds per walk and per physics step, and the loop's share; ``--steps N``
walks N steps instead of the fig9 walk's 10; ``--profile K`` prints each mode's K costliest
functions (cProfile, by own time); ``--save-arrays DIR`` writes each mode's recorded arrays
(:data:`ARRAYS`) and ``--check-arrays DIR`` compares with them bit for bit (a speed-up must not
move a number).

Each is the median of ``--repeat`` runs (default 3) after the walk has been run once to warm up
(imports, URDF parsing). The two runs are sequential, on an otherwise idle machine.
"""

from __future__ import annotations

import argparse
import os
import platform
import statistics
import time
import warnings
from pathlib import Path

import pybullet

from zmpbench.sim import paper_plan, simulate_walk
from zmpbench.sim.controller import WalkingController
from zmpbench.sim.engine_defaults import PYBULLET_EARLIER_DEFAULT
from zmpbench.sim.pybullet_world import PyBulletWorld
from zmpbench.sim.settings import (
    WEBOTS_CONTACT_DAMPING,
    WEBOTS_CONTACT_STIFFNESS,
    WalkSettings,
    servo_gain,
)


def bare_physics(
    ctrl: WalkingController, n_steps: int, settings: WalkSettings
) -> tuple[float, float]:
    """Wall and CPU time [s] of ``n_steps`` bare physics steps of the same world, same pose."""
    with PyBulletWorld(
        ctrl.robot, timestep=ctrl.physics_dt, position_gain=servo_gain(settings)
    ) as w:
        w.reset_pose(ctrl.initial_joint_angles(), base_pose=ctrl.initial_base())
        step = w.client.stepSimulation
        t0, c0 = time.perf_counter(), time.process_time()
        for _ in range(n_steps):
            step()
        return time.perf_counter() - t0, time.process_time() - c0


def measure(generator: str, settings: WalkSettings, repeat: int) -> dict[str, float]:
    """Medians over ``repeat`` walks (after one warm-up) of the walk and of bare physics."""
    plan = paper_plan()
    simulate_walk(plan, generator, settings=settings)  # warm-up
    walks, bares, cpu_walks, cpu_bares = [], [], [], []
    for _ in range(repeat):
        c0 = time.process_time()
        res = simulate_walk(plan, generator, settings=settings)
        cpu_walks.append(time.process_time() - c0)
        assert res.completed and not res.fell, res.fall_reason
        walks.append(res)
        ctrl = WalkingController(plan, generator, settings=settings)
        wall, cpu = bare_physics(ctrl, len(res), settings)
        bares.append(wall)
        cpu_bares.append(cpu)
    n = len(walks[0])
    out = {k: statistics.median(r.timings[k] for r in walks) for k in walks[0].timings}
    out.update(
        wall=statistics.median(r.wall_time_s for r in walks), bare=statistics.median(bares),
        cpu_walk=statistics.median(cpu_walks), cpu_bare=statistics.median(cpu_bares),
        sim_t=walks[0].duration, n=n, swings=walks[0].plan.n_swings,
        ticks=n / settings.timing.control_every, replans=walks[0].replans,
    )  # fmt: skip
    return out


def table(title: str, m: dict[str, float]) -> list[str]:
    n, wall, bare = m["n"], m["wall"], m["bare"]
    loop_us = (m["simulation"] - bare) / m["ticks"] * 1e6
    return [
        f"## {title}",
        "",
        "| quantity | value |",
        "| --- | --- |",
        f"| walk wall time (whole `simulate_walk`) | {wall:.2f} s |",
        f"| real-time factor (simulated s / wall s) | {m['sim_t'] / wall:.2f} |",
        f"| bare physics, same world, same steps | {bare:.2f} s ({bare / n * 1e6:.0f} us/step) |",
        f"| walk / bare physics | {wall / bare:.3f} (target <= 1.30) |",
        f"| the same in CPU time (robust to other load) | {m['cpu_walk'] / m['cpu_bare']:.3f} "
        f"({m['cpu_walk']:.2f} s / {m['cpu_bare']:.2f} s) |",
        f"| real-time factor in CPU time | {m['sim_t'] / m['cpu_walk']:.2f} |",
        f"| the loop's own cost per control tick | {loop_us:.0f} us ({int(m['ticks'])} ticks) |",
        f"| of which: generation | {m['generation']:.3f} s |",
        f"| of which: IK (5 ms knots) and splines, ahead | {m['ik']:.3f} s |",
        f"| of which: the control loop with physics | {m['simulation']:.2f} s |",
        f"| generator ticks re-planned from the state | {int(m['replans'])} |",
        "",
    ]


#: (label, settings changes) of the ``--engines`` table; soft = Webots' spring and damper, which
#: PyBullet solves with its sequential-impulse solver (SI: its default before the direct one).
_SOFT = {"contact.stiffness": WEBOTS_CONTACT_STIFFNESS, "contact.damping": WEBOTS_CONTACT_DAMPING}
ENGINE_ROWS: tuple[tuple[str, dict], ...] = (
    ("pybullet, pads, rigid, direct solver, 2.5 ms (default)", {}),
    ("pybullet, pads, rigid, SI, 1 ms", PYBULLET_EARLIER_DEFAULT),
    ("pybullet, box, Webots k/c, SI, 1 ms", {"contact.sole": "box", **_SOFT, **PYBULLET_EARLIER_DEFAULT}),
    ("mujoco, pads, stiff, 1 ms", {"engine": "mujoco"}),
    ("mujoco, box, stiff, 1 ms", {"engine": "mujoco", "contact.sole": "box"}),
    ("mujoco, pads, Webots k/c, 1 ms", {"engine": "mujoco", **_SOFT}),
    ("mujoco, box, Webots k/c, 1 ms", {"engine": "mujoco", "contact.sole": "box", **_SOFT}),
    ("mujoco, pads, stiff, 1 ms, servo 250 1/s", {"engine": "mujoco", "servo.bandwidth": 250.0}),
    ("mujoco, pads, stiff, 1.25 ms", {"engine": "mujoco", "timing.physics_dt": 0.00125}),
    ("mujoco, pads, stiff, 2 ms, servo 250 1/s",
     {"engine": "mujoco", "timing.physics_dt": 0.002, "timing.ik_dt": 0.004,
      "servo.bandwidth": 250.0}),
    ("mujoco, pads, stiff, 2.5 ms, servo 200 1/s",
     {"engine": "mujoco", "timing.physics_dt": 0.0025, "servo.bandwidth": 200.0}),
)  # fmt: skip


def passive_step_us(settings: WalkSettings, n: int = 2000) -> tuple[float, float]:
    """Wall time [us] per physics step of the standing robot with constant targets: the engine's
    bare step (``mj_step`` / ``stepSimulation``) and the world's ``step()`` (MuJoCo: with its
    servo targets and saturation check; PyBullet: the same call)."""
    from zmpbench.robots import get_robot
    from zmpbench.sim.engines import make_world

    robot = get_robot(settings.robot)
    with make_world(settings, robot) as w:
        w.reset_pose(robot.standing_pose())
        w.step(100)
        if settings.engine == "mujoco":
            import mujoco

            m, d = w.model, w.data
            bare = lambda: mujoco.mj_step(m, d)  # noqa: E731
        else:
            bare = w.client.stepSimulation
        t0 = time.perf_counter()
        for _ in range(n):
            bare()
        t1 = time.perf_counter()
        for _ in range(n):
            w.step()
        t2 = time.perf_counter()
    return (t1 - t0) / n * 1e6, (t2 - t1) / n * 1e6


def engine_table(generator: str, repeat: int) -> list[str]:
    """The ``--engines`` table (module docstring)."""
    from analysis.walk_metrics import walk_summary

    plan = paper_plan()
    lines = [
        "## Engines and contact models (`--engines`)",
        "",
        f"`{generator}`, open loop, the fig9 walk; median of {repeat} runs after a warm-up; load "
        f"average at the start {os.getloadavg()[0]:.2f} (2 cores shared with other work: wall "
        "times are inflated by the load, CPU times less so).",
        "",
        "| engine, sole, contact, step | completed | RTF wall | RTF CPU | passive step (bare / "
        "world) | walk per step | ZMP in sole (SS) | max jerk | load (1 min) |",
        "| --- | --- | --- | --- | --- | --- | --- | --- | --- |",
    ]
    for label, changes in ENGINE_ROWS:
        s = WalkSettings().replace(changes)
        row_load = os.getloadavg()[0]
        runs, cpus = [], []
        for _ in range(repeat + 1):
            c0 = time.process_time()
            res = simulate_walk(plan, generator, settings=s)
            cpus.append(time.process_time() - c0)
            runs.append(res)
        runs, cpus = runs[1:], cpus[1:]
        wall = statistics.median(r.wall_time_s for r in runs)
        cpu = statistics.median(cpus)
        res = runs[0]
        summ = walk_summary(res)
        bare, world = passive_step_us(s)
        per_step = statistics.median(r.timings["simulation"] for r in runs) / len(res) * 1e6
        share, jerk = summ["meas_zmp_inside_share_ss"], summ["meas_jerk_max_abs_m_s3"]
        lines.append(
            f"| {label} | {res.completed} ({res.steps_completed} steps) | "
            f"{res.duration / wall:.2f} | {res.duration / cpu:.2f} | {bare:.0f} / {world:.0f} us | "
            f"{per_step:.0f} us | {100 * share:.2f} % | {jerk:.1f} m/s^3 | {row_load:.2f} |"
        )
    return lines + [""]


#: (label, generator, settings changes) of the ``--online`` table (all on MuJoCo).
ONLINE_MODES: tuple[tuple[str, str, dict], ...] = (
    ("open loop", "convolution_sum", {}),
    ("lipm_tracking stabilizer", "convolution_sum", {"feedback.stabilizer": "lipm_tracking"}),
    ("com_zmp stabilizer", "convolution_sum", {"feedback.stabilizer": "com_zmp"}),
    ("replan", "linear_mpc", {"feedback.mode": "replan"}),
)
#: The recorded arrays ``--save-arrays`` / ``--check-arrays`` keep and compare.
ARRAYS = ("zmp", "com", "com_target", "joint_angles", "joint_torques", "pad_forces",
          "pad_positions", "sole_positions", "contact")  # fmt: skip


def online_table(
    n_steps: int, repeat: int, profile: int = 0, save: Path | None = None,
    check: Path | None = None,
) -> list[str]:  # fmt: skip
    """The ``--online`` table (module docstring)."""
    import cProfile
    import pstats

    import numpy as np

    plan = paper_plan(n_steps=n_steps)
    lines = [
        f"## Control modes on MuJoCo (`--online`, {n_steps} steps)",
        "",
        f"Median of {repeat} runs after a warm-up, CPU time (`time.process_time`) of the whole "
        "`simulate_walk` (planning, IK ahead, the loop); 2 cores shared with other work.",
        "",
        "| mode | generator | physics steps | CPU s per walk | CPU us per step | of which the "
        "loop (wall) | arrays | load (1 min) |",
        "| --- | --- | --- | --- | --- | --- | --- | --- |",
    ]
    for label, generator, changes in ONLINE_MODES:
        settings = WalkSettings().replace({"engine": "mujoco", **changes})
        load = os.getloadavg()[0]
        simulate_walk(paper_plan(n_steps=1), generator, settings=settings)  # warm-up
        cpus, runs = [], []
        for _ in range(repeat):
            c0 = time.process_time()
            runs.append(simulate_walk(plan, generator, settings=settings))
            cpus.append(time.process_time() - c0)
        res, cpu = runs[0], statistics.median(cpus)
        assert res.completed and not res.fell, (label, res.fall_reason)
        n = len(res)
        loop = statistics.median(r.timings["simulation"] for r in runs)
        key = label.split()[0]
        arrays = {name: np.asarray(getattr(res, name)) for name in ARRAYS}
        verdict = "-"
        if save is not None:
            save.mkdir(parents=True, exist_ok=True)
            np.savez(save / f"{key}_{n_steps}.npz", **arrays)
            verdict = "saved"
        if check is not None:
            ref = np.load(check / f"{key}_{n_steps}.npz")
            same = [np.array_equal(ref[k], v, equal_nan=True) for k, v in arrays.items()]
            verdict = "bit-identical" if all(same) else "DIFFER"
        lines.append(
            f"| {label} | `{generator}` | {n} | {cpu:.2f} | {cpu / n * 1e6:.0f} | {loop:.2f} s | "
            f"{verdict} | {load:.2f} |"
        )
        if profile:
            prof = cProfile.Profile()
            prof.enable()
            simulate_walk(plan, generator, settings=settings)
            prof.disable()
            print(f"### {label}")
            pstats.Stats(prof).sort_stats("tottime").print_stats(profile)
    return lines + [""]


def main(argv: list[str] | None = None) -> str:
    """Run the benchmark and write the Markdown table; returns it."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--generator", default="convolution_sum")
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--replan", action="store_true", help="also linear_mpc re-planning")
    ap.add_argument(
        "--engines",
        action="store_true",
        help="only the engine and contact-model table (sim_walk_engines.md)",
    )
    ap.add_argument("--online", action="store_true", help="only the control-mode table")
    ap.add_argument("--steps", type=int, default=10, help="--online: the walk's steps")
    ap.add_argument("--profile", type=int, default=0, metavar="K", help="--online: top K")
    ap.add_argument("--save-arrays", type=Path, default=None, metavar="DIR")
    ap.add_argument("--check-arrays", type=Path, default=None, metavar="DIR")
    ap.add_argument("--out", type=Path, default=Path(__file__).with_name("results"))
    args = ap.parse_args(argv)
    if args.online:
        warnings.filterwarnings("ignore")
        text = "\n".join([
            "# Benchmark: the walk per control mode (`benchmarks/sim_walk.py --online`)", "",
            f"Machine: {platform.machine()}, {os.cpu_count()} cores, Python "
            f"{platform.python_version()}, MuJoCo {_mujoco_version()}.", "",
            *online_table(args.steps, args.repeat, args.profile, args.save_arrays,
                          args.check_arrays),
        ])  # fmt: skip
        args.out.mkdir(parents=True, exist_ok=True)
        (args.out / f"sim_walk_online_{args.steps}.md").write_text(text)
        print(text)
        return text
    if args.engines:
        warnings.filterwarnings("ignore")
        text = "\n".join([
            "# Benchmark: the fig9 walk per engine (`benchmarks/sim_walk.py --engines`)", "",
            f"Machine: {platform.machine()}, {os.cpu_count()} cores, Python "
            f"{platform.python_version()}, PyBullet {pybullet.getAPIVersion()}, MuJoCo "
            f"{_mujoco_version()}.", "",
            *engine_table(args.generator, args.repeat),
        ])  # fmt: skip
        args.out.mkdir(parents=True, exist_ok=True)
        (args.out / "sim_walk_engines.md").write_text(text)
        print(text)
        return text
    warnings.filterwarnings("ignore")
    m = measure(args.generator, WalkSettings(), args.repeat)
    lines = [
        "# Benchmark: the fig9 walk (`benchmarks/sim_walk.py`)",
        "",
        f"Paper walk ({m['swings']} swings, {m['sim_t']:.3f} s simulated, {m['n']} physics steps "
        f"of 1 ms, control tick every step), median of {args.repeat} runs. Machine: "
        f"{platform.machine()}, {os.cpu_count()} cores, Python {platform.python_version()}, "
        f"PyBullet {pybullet.getAPIVersion()}; load average at the start "
        f"{os.getloadavg()[0]:.2f}.",
        "",
        *table(f"`{args.generator}`, open loop (the paper's scheme)", m),
    ]
    if args.replan:
        settings = WalkSettings().replace({"feedback.mode": "replan"})
        lines += table(
            "`linear_mpc`, re-planning from the kinematic estimate",
            measure("linear_mpc", settings, args.repeat),
        )
    text = "\n".join(lines)
    args.out.mkdir(parents=True, exist_ok=True)
    (args.out / "sim_walk.md").write_text(text)
    print(text)
    return text


def _mujoco_version() -> str:
    from importlib.metadata import version

    return version("mujoco")


if __name__ == "__main__":
    main()
