"""Benchmark: MuJoCo's real-time factor on the fig9 walk, spread over fresh processes (issue 12
item 2: 10 or more at a 1 ms step, 20 or more at the largest step within the tolerances).

Run ``python benchmarks/mujoco_rtf.py [--processes K] [--out benchmarks/results]``; writes
``mujoco_rtf.md``. Each of ``K`` fresh Python processes walks the fig9 walk (``convolution_sum``,
open loop) once per row of :data:`ROWS` after a warm-up walk, in alternating row order, and
reports the CPU time (``time.process_time``) of the whole :func:`simulate_walk` (planning, the
IK ahead, the loop with physics) and the engine's passive step (bare ``mj_step`` of the standing
robot, constant targets). On this VM the same code measures up to 1.5-2x apart from one process
to the next with nothing else running (``benchmarks/results/mpc_daqp_spread.md``), so the table
gives the best, the median and the worst process. The metrics (ZMP inside the support sole in
single support, measured max jerk) are deterministic and checked equal in every process; each
row's deviation is against the first row, the default model, with issue 12's tolerances (ZMP
share within +-0.2 points, jerk within +-10 %).
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import statistics
import subprocess
import sys
import time
import warnings
from pathlib import Path

#: (label, settings changes on top of ``engine = "mujoco"``). A ``"contact_time_s"`` entry is
#: not a setting: the stiff contact's time constant [s] for that row (``STIFF_TIME_STEPS`` set to
#: it over the step, then restored), to separate what a larger step does from what the contact's
#: time constant, which MuJoCo keeps at 2 steps or more, does; ``"refsafe": False`` turns that
#: floor off for the row (``mujoco_model.REFSAFE``), to try time constants under 2 steps.
ROWS: tuple[tuple[str, dict], ...] = (
    ("1 ms (default)", {}),
    ("1 ms, upper body locked", {"servo.lock_upper_body": True}),
    ("1 ms, no-slip solver off", {"contact.noslip_iterations": 0}),
    (
        "1 ms, upper body locked, no-slip off",
        {"servo.lock_upper_body": True, "contact.noslip_iterations": 0},
    ),
    ("1.25 ms", {"timing.physics_dt": 0.00125}),
    ("1.25 ms, upper body locked", {"timing.physics_dt": 0.00125, "servo.lock_upper_body": True}),
    ("1 ms, contact time constant 2.5 ms (1.25 ms's)", {"contact_time_s": 0.0025}),
    ("1 ms, contact time constant 5 ms (2.5 ms's)", {"contact_time_s": 0.005}),
    (
        "1.25 ms, contact time constant 2 ms (refsafe off)",
        {"timing.physics_dt": 0.00125, "contact_time_s": 0.002, "refsafe": False},
    ),
    (
        "1.67 ms, contact time constant 2 ms (refsafe off)",
        {"timing.physics_dt": 0.005 / 3, "contact_time_s": 0.002, "refsafe": False},
    ),
    (
        "2.5 ms, contact time constant 2.5 ms (refsafe off)",
        {"timing.physics_dt": 0.0025, "contact_time_s": 0.0025, "refsafe": False},
    ),
    ("2.5 ms", {"timing.physics_dt": 0.0025}),
    ("2.5 ms, upper body locked", {"timing.physics_dt": 0.0025, "servo.lock_upper_body": True}),
)
#: Issue 12's tolerances: ZMP-in-sole share [percentage points], measured max jerk [share].
ZMP_TOL_POINTS, JERK_TOL = 0.2, 0.10


def one_process(reverse: bool) -> dict:
    """What one child measures (module docstring), by row label."""
    warnings.filterwarnings("ignore")
    import mujoco

    from analysis.walk_metrics import walk_summary
    from zmpbench.robots import get_robot
    from zmpbench.sim import mujoco_model, paper_plan, simulate_walk
    from zmpbench.sim.engines import make_world
    from zmpbench.sim.settings import WalkSettings

    plan = paper_plan()
    base = WalkSettings().replace({"engine": "mujoco"})
    simulate_walk(paper_plan(n_steps=1), "convolution_sum", settings=base)  # warm-up
    out = {}
    for label, changes in reversed(ROWS) if reverse else ROWS:
        changes = dict(changes)
        tau = changes.pop("contact_time_s", None)
        refsafe = changes.pop("refsafe", True)
        s = base.replace(changes)
        steps = mujoco_model.STIFF_TIME_STEPS
        if tau is not None:
            mujoco_model.STIFF_TIME_STEPS = tau / s.timing.physics_dt
        mujoco_model.REFSAFE = refsafe
        try:
            c0 = time.process_time()
            res = simulate_walk(plan, "convolution_sum", settings=s)
            cpu = time.process_time() - c0
        finally:
            mujoco_model.STIFF_TIME_STEPS = steps
            mujoco_model.REFSAFE = True
        summ = walk_summary(res)
        robot = get_robot(s.robot)
        with make_world(s, robot) as w:
            w.reset_pose(robot.standing_pose())
            w.step(100)
            m, d, n = w.model, w.data, 2000
            t0 = time.process_time()
            for _ in range(n):
                mujoco.mj_step(m, d)
            bare = (time.process_time() - t0) / n
        out[label] = {
            "cpu_s": cpu, "simulated_s": res.duration, "steps": len(res),
            "physics_dt": s.timing.physics_dt, "completed": res.completed,
            "t_fall": res.time_of_fall,
            "zmp_share": summ["meas_zmp_inside_share_ss"],
            "jerk": summ["meas_jerk_max_abs_m_s3"], "bare_step_s": bare,
        }  # fmt: skip
    return out


def table(runs: list[dict]) -> list[str]:
    """The Markdown table of the children's results."""
    first = runs[0]
    ref = first[ROWS[0][0]]
    lines = [
        "| row | completed | RTF (CPU) best / median / worst | CPU per physics step, median "
        "| bare mj_step (passive), median | ZMP in sole (SS) | max jerk | within tolerance |",
        "| --- | --- | --- | --- | --- | --- | --- | --- |",
    ]
    for label, _ in ROWS:
        r = first[label]
        for other in runs[1:]:  # deterministic: the same numbers in every process
            o = other[label]
            if (o["zmp_share"], o["jerk"], o["steps"]) != (r["zmp_share"], r["jerk"], r["steps"]):
                raise RuntimeError(f"{label}: the metrics differ between processes")
        rtf = sorted(x[label]["simulated_s"] / x[label]["cpu_s"] for x in runs)
        per_step = statistics.median(x[label]["cpu_s"] / x[label]["steps"] for x in runs)
        bare = statistics.median(x[label]["bare_step_s"] for x in runs)
        head = (
            f"| {label} | {r['completed']} | {rtf[-1]:.1f} / {statistics.median(rtf):.1f} / "
            f"{rtf[0]:.1f} | {per_step * 1e6:.0f} us | {bare * 1e6:.0f} us | "
        )
        if not r["completed"]:  # a fall: no metrics to compare
            lines.append(head + f"fell at {r['t_fall']:.2f} s | - | no |")
            continue
        d_zmp = 100 * (r["zmp_share"] - ref["zmp_share"])
        d_jerk = r["jerk"] / ref["jerk"] - 1.0
        ok = abs(d_zmp) <= ZMP_TOL_POINTS and abs(d_jerk) <= JERK_TOL
        lines.append(
            head + f"{100 * r['zmp_share']:.2f} % ({d_zmp:+.2f}) | {r['jerk']:.1f} m/s^3 "
            f"({100 * d_jerk:+.1f} %) | {'yes' if ok else 'no'} |"
        )
    return lines


def main(argv: list[str] | None = None) -> str:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--processes", type=int, default=8, metavar="K")
    ap.add_argument("--child", choices=("forward", "reverse"), help=argparse.SUPPRESS)
    ap.add_argument("--out", type=Path, default=Path(__file__).with_name("results"))
    args = ap.parse_args(argv)
    if args.child:
        print(json.dumps(one_process(args.child == "reverse")))
        return ""
    load = os.getloadavg()[0]
    t0 = time.perf_counter()
    runs = []
    for i in range(args.processes):
        order = "reverse" if i % 2 else "forward"
        done = subprocess.run(
            [sys.executable, __file__, "--child", order], check=True, capture_output=True,
            text=True, cwd=Path(__file__).resolve().parents[1],
        )  # fmt: skip
        runs.append(json.loads(done.stdout.strip().splitlines()[-1]))
    import mujoco

    text = "\n".join([
        "# Benchmark: MuJoCo's real-time factor, spread over processes "
        "(`benchmarks/mujoco_rtf.py`)", "",
        f"Generated by `python benchmarks/mujoco_rtf.py --processes {args.processes}`. "
        f"Machine: {platform.machine()}, {os.cpu_count()} cores, Python "
        f"{platform.python_version()}, MuJoCo {mujoco.__version__}; load average at the start "
        f"{load:.2f}, {time.perf_counter() - t0:.0f} s in all. The fig9 walk "
        "(`convolution_sum`, open loop, 18.6 s simulated), one walk per row in each of "
        f"{args.processes} fresh processes; RTF = simulated s / CPU s of the whole "
        "`simulate_walk`. Deviations against the first row; tolerances +-0.2 points, +-10 %.",
        "",
        *table(runs),
        "",
    ])  # fmt: skip
    args.out.mkdir(parents=True, exist_ok=True)
    (args.out / "mujoco_rtf.md").write_text(text)
    print(text)
    return text


if __name__ == "__main__":
    main()
