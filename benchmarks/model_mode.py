"""Model mode (generator only, no simulation): plans per second per generator, where a plan's time
goes, and the scaling from 1 to 2 workers on the process pool and on Dask.

Run ``python benchmarks/model_mode.py [--out benchmarks/results] [--plans 1000]``; writes
``model_mode.md``. The plans: ``--plans`` 10-step walks at dt = 50 ms with step lengths evenly
spaced over 0.05-0.10 m (every one a different plan; DSPs from the jerk bound), one model-mode run
each (:func:`analysis.runs.execute_with_traces`: plan, reference, generator, metrics, traces).

* per generator, in this process: plans/s with the set-up cache on (the default) and off, and the
  mean time per plan of each stage (:func:`stages`): building the plan, its ZMP reference, the
  generator's set-up and compute, the metrics and the row;
* the sweep (:func:`analysis.sweep.run_sweep`, journal and tables included) of a quarter of the
  plans per generator on ``ProcessExecutor(1)``, ``(2)`` and a Dask ``LocalCluster`` of 1 and 2
  single-threaded worker processes (cluster start-up excluded, pool start-up included).

The machine is shared: the load average is recorded beside each row; the best of ``--repeats``.
"""

from __future__ import annotations

import argparse
import os
import shutil
import tempfile
import time
from pathlib import Path

import numpy as np

from analysis.benchmark import machine_info
from analysis.metrics import summary
from analysis.runs import (
    PlanSettings,
    _finish,
    _height,
    _metrics_of,
    build_plan,
    execute_with_traces,
)
from analysis.sweep import DaskExecutor, ProcessExecutor, grid_specs, run_sweep
from analysis.tables import write_markdown
from zmpbench import LIPM, zmp_reference
from zmpbench.registry import SETUP_CACHE, get_generator, list_generators

DT = 0.05
TARGETS = {"linear_mpc": 20.0}  # plans/s per worker; 200 for the others
#: The generators the model-mode target names (issue 12): the NMPC and Herdt's MPC solve one
#: nonlinear program or QP per period and are timed per solve in ``analysis.benchmark``.
ISSUE_GENERATORS = ("convolution_sum", "convolution_sum_recursive", "preview_control", "linear_mpc")


def specs_for(generator: str, plans: int) -> list:
    lengths = [f"{x:.6f}" for x in np.linspace(0.05, 0.10, plans)]
    return grid_specs([generator], grid={"step_length": lengths}, plan=PlanSettings(dt=DT))


def load() -> str:
    return ", ".join(f"{x:.2f}" for x in os.getloadavg())


def plans_per_s(specs, repeats: int) -> tuple[float, float]:
    """Plans per second of wall time and of this thread's CPU time (best of the repeats)."""
    best, best_cpu = float("inf"), float("inf")
    for _ in range(repeats):
        c0, t0 = time.thread_time(), time.perf_counter()
        for s in specs:
            execute_with_traces(s)
        best = min(best, time.perf_counter() - t0)
        best_cpu = min(best_cpu, time.thread_time() - c0)
    return len(specs) / best, len(specs) / best_cpu


def stages(specs) -> dict[str, float]:
    """Mean time per plan [ms] of each stage of a model-mode run (as ``analysis.runs`` runs it)."""
    acc = dict.fromkeys(("plan", "reference", "set-up", "compute", "metrics + row"), 0.0)
    for spec in specs:
        t0 = time.perf_counter()
        plan = build_plan(spec)
        t1 = time.perf_counter()
        ref = zmp_reference(plan, spec.plan.dt, spec.plan.shape)
        t2 = time.perf_counter()
        traj = get_generator(spec.generator, **dict(spec.params)).generate(ref, LIPM(_height(spec)))
        t3 = time.perf_counter()
        row = _metrics_of(summary(traj, include_params=False), ("model", "walk"))
        _finish(spec, row, traj.params)
        t4 = time.perf_counter()
        acc["plan"] += t1 - t0
        acc["reference"] += t2 - t1
        acc["set-up"] += traj.setup_time
        acc["compute"] += t3 - t2 - traj.setup_time
        acc["metrics + row"] += t4 - t3
    return {k: v / len(specs) * 1e3 for k, v in acc.items()}


def sweep_rate(make, specs, repeats: int) -> float:
    best = float("inf")
    for _ in range(repeats):
        folder = Path(tempfile.mkdtemp(prefix="zmpbench-model-mode-"))
        try:
            t0 = time.perf_counter()
            ex = make()
            run_sweep(specs, folder, ex, progress=False)
            ex.close()
            best = min(best, time.perf_counter() - t0)
        finally:
            shutil.rmtree(folder)
    return len(specs) / best


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", type=Path, default=Path("benchmarks/results"))
    ap.add_argument("--plans", type=int, default=1000)
    ap.add_argument("--repeats", type=int, default=2)
    ap.add_argument(
        "--generators",
        nargs="+",
        default=list(ISSUE_GENERATORS),
        help="registered names (default: the four the target names; 'all' for every one)",
    )
    args = ap.parse_args()
    info = machine_info()
    gens = list_generators() if args.generators == ["all"] else args.generators
    unknown = sorted(set(gens) - set(list_generators()))
    if unknown:
        ap.error(f"unknown generators {unknown}; registered: {list_generators()}")
    per_gen = []
    for g in gens:
        specs = specs_for(g, args.plans)
        execute_with_traces(specs[0])  # imports, first set-up
        row = {"generator": g, "plans": len(specs)}
        row["plans_per_s"], row["plans_per_cpu_s"] = plans_per_s(specs, args.repeats)
        SETUP_CACHE.enabled = False
        quarter = specs[: max(1, len(specs) // 4)]
        row["plans_per_s_no_cache"], row["plans_per_cpu_s_no_cache"] = plans_per_s(quarter, 1)
        SETUP_CACHE.enabled = True
        row |= {f"{k}_ms": v for k, v in stages(specs[: max(1, len(specs) // 4)]).items()}
        target = TARGETS.get(g, 200.0)
        ok = {k: row[k] >= target for k in ("plans_per_s", "plans_per_cpu_s")}
        row["target"] = (
            f"wall {'PASS' if ok['plans_per_s'] else 'FAIL'}, "
            f"CPU {'PASS' if ok['plans_per_cpu_s'] else 'FAIL'} (>= {target:g}/s)"
        )
        row["load"] = load()
        per_gen.append(row)
        print(row, flush=True)
    mixed = [s for g in gens for s in specs_for(g, max(1, args.plans // 4))]
    scaling = []
    for name, workers, make in (
        ("process", 1, lambda: ProcessExecutor(1)),
        ("process", 2, lambda: ProcessExecutor(2)),
    ):
        scaling.append({"executor": name, "workers": workers, "runs": len(mixed),
                        "runs_per_s": sweep_rate(make, mixed, args.repeats), "load": load()})  # fmt: skip
        print(scaling[-1], flush=True)
    from distributed import Client, LocalCluster

    for workers in (1, 2):
        with (
            LocalCluster(
                n_workers=workers, processes=True, threads_per_worker=1, dashboard_address=None
            ) as cluster,  # fmt: skip
            Client(cluster) as client,
        ):
            rate = sweep_rate(lambda c=client: DaskExecutor(c), mixed, args.repeats)
        scaling.append({"executor": "dask LocalCluster", "workers": workers, "runs": len(mixed),
                        "runs_per_s": rate, "load": load()})  # fmt: skip
        print(scaling[-1], flush=True)
    for r in scaling:
        one = next(s for s in scaling if s["executor"] == r["executor"] and s["workers"] == 1)
        r["speed-up vs 1 worker"] = r["runs_per_s"] / one["runs_per_s"]
    info["load average (1, 5, 15 min) at end"] = load()
    pre = "\n".join(
        [
            f"Generated by `python benchmarks/model_mode.py --plans {args.plans} --repeats "
            f"{args.repeats}`: {args.plans} model-mode runs per generator (10-step walks at dt = "
            f"{DT * 1e3:g} ms, step lengths 0.05-0.10 m), best of the repeats. Targets (issue 12): "
            ">= 200 plans/s per worker for the convolution sums and preview control, >= 20 for "
            "the MPC. `plans_per_cpu_s`: per second of this thread's CPU time (`time.thread_time`), "
            "what one worker gives on an idle core; the wall figure is what it gave on this "
            "shared, loaded machine. Stage times (wall): mean per plan over a quarter of the "
            "plans.",
            "",
            *(f"- {k}: {v}" for k, v in info.items()),
        ]
    )
    out = args.out / "model_mode.md"
    write_markdown(per_gen, out, title="Model mode: plans per second", preamble=pre)
    with open(out, "a", encoding="utf-8") as fh:
        from analysis.tables import to_markdown

        fh.write(f"\n## Scaling ({len(mixed)} runs, a quarter of the plans per generator)\n\n")
        fh.write(to_markdown(scaling))


if __name__ == "__main__":
    main()
