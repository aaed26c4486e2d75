"""PyBullet speed / fidelity trade-off of the fig9 walk (issue 12 item 1).

Run ``python benchmarks/pybullet_tradeoff.py [--processes K] [--rows NAME ...] [--out DIR]``;
writes ``pybullet_tradeoff.md``: per setting (:data:`ROWS`, changes to the default
:class:`~zmpbench.sim.settings.WalkSettings`) the fig9 walk's real-time factor in CPU time
(``time.process_time`` of the whole :func:`~zmpbench.sim.simulate_walk` call) as best / median /
worst over ``K`` fresh processes (this VM runs the same code up to 1.5x apart from one process to
the next), the share of single-support samples with the measured ZMP inside the support sole,
the measured max |jerk| (both deterministic: checked equal in every process), and the same with
the stance foot's largest tilt for the convolution sum up the 15° slope (once per row, in the
first process: a flat walk does not show what a solver does with friction on an incline). The
deviations are from two references:

* **the earlier default**: PyBullet's sequential-impulse solver (``contact.solver = "si"``) at
  100 iterations and 1 ms, the reference of issue 12's tolerances (share within +-0.2 points, jerk
  within +-10 %, same completion); the default now is the direct solver with a CFM of 1e-6 and
  the friction anchor at 2.5 ms, the upper body locked
  (:data:`~zmpbench.sim.engine_defaults.ENGINE_DEFAULTS`);
* **converged**: the same solver at 1000 iterations, where the rigid pads' forces have
  converged (400 iterations give the same share and a jerk 2 % off): what a faster setting
  should approach, not the 100-iteration solver's residual.

Rows marked ``once`` (the slow converged reference) run in the first process only.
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

from zmpbench.sim.engine_defaults import PYBULLET_EARLIER_DEFAULT, PYBULLET_SEQUENTIAL_IMPULSE

OUT = Path(__file__).resolve().parent / "results"
SI = PYBULLET_SEQUENTIAL_IMPULSE
EARLIER = PYBULLET_EARLIER_DEFAULT  # SI, 1 ms, every joint servoed
COMPLIANT = {**SI, "contact.stiffness": 20000.0, "contact.damping": 500.0}
LOCK = {"servo.lock_upper_body": True}
UNLOCK = {"servo.lock_upper_body": False}
#: Larger physics steps: 2.5 ms keeps the 5 ms IK period; 2 ms needs a 4 ms one.
MS2 = {"timing.physics_dt": 0.002, "timing.ik_dt": 0.004}
MS25 = {"timing.physics_dt": 0.0025}
MS1 = {"timing.physics_dt": 0.001}
MS3 = {"timing.physics_dt": 0.003, "timing.ik_dt": 0.006}


def dantzig(cfm: float, anchor: bool = False) -> dict:
    return {"contact.solver": "dantzig", "contact.cfm": cfm, "contact.friction_anchor": anchor}


DEFAULT = "si 100 it, 1 ms (the earlier default)"
CONVERGED = "si 1000 it, 1 ms (converged)"
#: name -> (changes to the default settings, run in the first process only)
ROWS: dict[str, tuple[dict, bool]] = {
    DEFAULT: (EARLIER, False),
    CONVERGED: ({**EARLIER, "contact.solver_iterations": 1000}, True),
    "si 400 it, 1 ms": ({**EARLIER, "contact.solver_iterations": 400}, True),
    "si 100 it, 1 ms, lock": ({**SI, **LOCK, **MS1}, False),
    "si 80 it, 1 ms, lock": ({**SI, **LOCK, **MS1, "contact.solver_iterations": 80}, False),
    "si 200 it, 1 ms, lock": ({**SI, **LOCK, **MS1, "contact.solver_iterations": 200}, False),
    "si 200 it, 2 ms, lock": ({**SI, **LOCK, **MS2, "contact.solver_iterations": 200}, False),
    "si 300 it, 2.5 ms, lock": ({**SI, **LOCK, **MS25, "contact.solver_iterations": 300}, False),
    "si 100 it, 2 ms, lock": ({**SI, **LOCK, **MS2}, False),
    "compliant, si 20 it, 2 ms, lock": (
        {**COMPLIANT, **LOCK, **MS2, "contact.solver_iterations": 20},
        False,
    ),  # fmt: skip
    "dantzig cfm 0, 1 ms": ({**dantzig(0.0), **UNLOCK, **MS1}, False),
    "dantzig cfm 1e-6, 1 ms": ({**dantzig(1e-6), **UNLOCK, **MS1}, False),
    "dantzig cfm 1e-5, 1 ms": ({**dantzig(1e-5), **UNLOCK, **MS1}, False),
    "dantzig cfm 1e-5, 1 ms, lock": ({**dantzig(1e-5), **LOCK, **MS1}, False),
    "dantzig cfm 1e-5, 2 ms, lock": ({**dantzig(1e-5), **LOCK, **MS2}, False),
    "dantzig cfm 1e-5, 2.5 ms, lock": ({**dantzig(1e-5), **LOCK, **MS25}, False),
    "dantzig cfm 1e-6, 1 ms, lock, anchor": ({**dantzig(1e-6, True), **LOCK, **MS1}, False),
    "dantzig cfm 1e-6, 2 ms, lock, anchor": ({**dantzig(1e-6, True), **LOCK, **MS2}, False),
    "dantzig cfm 1e-6, 2.5 ms, lock, anchor (the default)": ({}, False),
    "dantzig cfm 1e-5, 2.5 ms, lock, anchor": ({**dantzig(1e-5, True), **LOCK, **MS25}, False),
    "dantzig cfm 1e-6, 3 ms, lock, anchor": ({**dantzig(1e-6, True), **LOCK, **MS3}, False),
}
#: Issue 12's tolerances: ZMP-in-sole share [percentage points], measured max jerk [%].
ZMP_TOL_POINTS, JERK_TOL_PCT = 0.2, 10.0


def measure(changes: dict, slope: bool) -> dict:
    """The fig9 walk (convolution sum) with ``changes``: CPU time, RTF and the two metrics;
    with ``slope``, the 15° slope walk's metrics and stance tilt under ``"slope"``."""
    from analysis.terrain_walks import terrain_walk
    from analysis.walk_metrics import walk_summary
    from zmpbench.sim import JerkFilter, paper_plan, simulate_walk
    from zmpbench.sim.settings import WalkSettings
    from zmpbench.sim.walk import PAPER_GENERATOR_DT_S
    from zmpbench.terrain import get_terrain

    settings = WalkSettings().replace(changes)
    t0 = time.process_time()
    res = simulate_walk(
        paper_plan(), "convolution_sum", generator_dt=PAPER_GENERATOR_DT_S, settings=settings
    )
    cpu = time.process_time() - t0
    s = walk_summary(res, JerkFilter())
    out = {
        "cpu_s": cpu,
        "simulated_s": res.duration,
        "steps": len(res),
        "share": 100.0 * s["meas_zmp_inside_share_ss"],
        "jerk": s["meas_jerk_max_abs_m_s3"],
        "completed": bool(res.completed),
    }
    if slope:
        sl = walk_summary(terrain_walk(get_terrain("slope_up", angle_deg=15.0), settings=settings))
        out["slope"] = {
            "share": 100.0 * sl["meas_zmp_inside_share_ss"],
            "jerk": sl["meas_jerk_max_abs_m_s3"],
            "tilt": sl["meas_stance_tilt_max_ss_deg"],
            "completed": bool(sl["completed"]),
        }
    return out


def one_process(names: list[str], first: bool, reverse: bool) -> dict:
    """What one child measures, by row name (a warm-up walk first)."""
    warnings.filterwarnings("ignore")
    from zmpbench.sim import paper_plan, simulate_walk

    simulate_walk(paper_plan(n_steps=1), "convolution_sum")
    order = [n for n in names if first or not ROWS[n][1]]
    return {n: measure(ROWS[n][0], first) for n in (reversed(order) if reverse else order)}


def _dev(r: dict, ref: dict) -> tuple[float, float, bool]:
    ds = r["share"] - ref["share"]
    dj = 100.0 * (r["jerk"] / ref["jerk"] - 1.0)
    ok = abs(ds) <= ZMP_TOL_POINTS and abs(dj) <= JERK_TOL_PCT
    return ds, dj, ok and r["completed"] == ref["completed"]


def table(names: list[str], runs: list[dict]) -> list[str]:
    """The Markdown table of the children's results."""
    lines = [
        "| setting | RTF (CPU) best / median / worst | CPU per step, median [us] "
        "| ZMP in sole, SS [%] | max jerk [m/s^3] | vs default: d share [pp], d jerk [%] "
        "| within issue 12's tolerances | vs converged: d share [pp], d jerk [%] |",
        "|---|---|---|---|---|---|---|---|",
    ]
    ref, conv = runs[0][DEFAULT], runs[0][CONVERGED]
    for name in names:
        rs = [run[name] for run in runs if name in run]
        r = rs[0]
        for o in rs[1:]:  # deterministic: the same numbers in every process
            if (o["share"], o["jerk"], o["steps"]) != (r["share"], r["jerk"], r["steps"]):
                raise RuntimeError(f"{name}: the metrics differ between processes")
        rtf = sorted(x["simulated_s"] / x["cpu_s"] for x in rs)
        per_step = statistics.median(1e6 * x["cpu_s"] / x["steps"] for x in rs)
        ds, dj, ok = _dev(r, ref)
        cs, cj, _ = _dev(r, conv)
        lines.append(
            f"| {name} | {rtf[-1]:.2f} / {statistics.median(rtf):.2f} / {rtf[0]:.2f} "
            f"| {per_step:.0f} | {r['share']:.2f} | {r['jerk']:.2f} | {ds:+.2f}, {dj:+.1f} "
            f"| {'yes' if ok else 'no'}{'' if r['completed'] else ' (fell)'} | {cs:+.2f}, {cj:+.1f} |"
        )
    return lines


def slope_table(names: list[str], first: dict) -> list[str]:
    """The 15° slope walk per row (first process), against the two references."""
    lines = [
        "| setting | ZMP in sole, SS [%] | max jerk [m/s^3] | stance tilt, max [deg] "
        "| vs default: d share [pp], d jerk [%] | vs converged: d share [pp], d jerk [%] |",
        "|---|---|---|---|---|---|",
    ]
    ref, conv = first[DEFAULT]["slope"], first[CONVERGED]["slope"]
    for name in names:
        r = first[name]["slope"]
        ds, dj, _ = _dev(r, ref)
        cs, cj, _ = _dev(r, conv)
        fell = "" if r["completed"] else " (fell)"
        lines.append(
            f"| {name}{fell} | {r['share']:.2f} | {r['jerk']:.2f} | {r['tilt']:.3f} "
            f"| {ds:+.2f}, {dj:+.1f} | {cs:+.2f}, {cj:+.1f} |"
        )
    return lines


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--processes", type=int, default=3, metavar="K")
    ap.add_argument("--rows", nargs="*", default=list(ROWS), help="row names (default all)")
    ap.add_argument("--out", type=Path, default=OUT)
    ap.add_argument("--child", help=argparse.SUPPRESS)
    args = ap.parse_args(argv)
    unknown = [n for n in args.rows if n not in ROWS]
    if unknown:
        ap.error(f"unknown rows {unknown}; the rows are {list(ROWS)}")
    names = [DEFAULT, CONVERGED] + [n for n in args.rows if n not in (DEFAULT, CONVERGED)]
    if args.child:
        first, reverse = json.loads(args.child)
        print(json.dumps(one_process(names, first, reverse)))
        return 0
    load = os.getloadavg()[0]
    t0 = time.perf_counter()
    runs = []
    for i in range(max(1, args.processes)):
        child = json.dumps([i == 0, bool(i % 2)])
        done = subprocess.run(
            [sys.executable, __file__, "--child", child, "--rows", *names], check=True,
            capture_output=True, text=True, cwd=Path(__file__).resolve().parents[1],
        )  # fmt: skip
        runs.append(json.loads(done.stdout.strip().splitlines()[-1]))
        print(f"process {i + 1} of {args.processes} done", file=sys.stderr, flush=True)
    import pybullet

    text = "\n".join([
        "# PyBullet fig9 walk: real-time factor against fidelity (issue 12 item 1)", "",
        f"Written by `python benchmarks/pybullet_tradeoff.py --processes {args.processes}`. "
        f"Machine: {platform.machine()}, {os.cpu_count()} cores, Python "
        f"{platform.python_version()}, PyBullet API {pybullet.getAPIVersion()}; load average at "
        f"the start {load:.2f}, {time.perf_counter() - t0:.0f} s in all. The fig9 walk "
        "(`convolution_sum`, open loop, 18.6 s simulated) once per row in each fresh process "
        "(the converged references in the first only); RTF = simulated s / CPU s of the whole "
        "`simulate_walk` (plan, IK ahead, loop with physics). Deviations against the "
        "default (issue 12's tolerances: +-0.2 points, +-10 %, same completion) and against "
        "the converged solver (module docstring).", "",
        *table(names, runs), "",
        "The convolution sum up the 15° slope (`slope_up`, the terrain runs' walk), first "
        "process:", "",
        *slope_table(names, runs[0]), "",
    ])  # fmt: skip
    args.out.mkdir(parents=True, exist_ok=True)
    (args.out / "pybullet_tradeoff.md").write_text(text)
    print(text)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
