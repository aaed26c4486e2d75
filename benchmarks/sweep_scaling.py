"""Throughput of a model-only sweep against the number of workers (local pool, Dask).

Run ``python benchmarks/sweep_scaling.py [--out benchmarks/results] [--repeats 3]``; writes
``sweep_scaling.md``. The sweep: every registered generator on the paper's 10-step walk at a 10 ms
generator period, over ``max_jerk = 15, 20, 30, 40`` x ``step_length = 0.06, 0.08, 0.1`` x
``param.horizon = 16, 32`` (the MPC's); each executor runs it into a fresh folder (journal, traces,
tables included, so this is the throughput a user sees), the best of ``--repeats``.
Pool start-up is included: it is part of what a sweep costs.
"""

from __future__ import annotations

import argparse
import os
import shutil
import tempfile
import time
from pathlib import Path

from analysis.report import machine
from analysis.runs import PlanSettings
from analysis.sweep import DaskExecutor, ProcessExecutor, SerialExecutor, grid_specs, run_sweep
from analysis.tables import to_markdown, write_markdown
from zmpbench import list_generators

GRID = {
    "max_jerk": ["15", "20", "30", "40"],
    "step_length": ["0.06", "0.08", "0.1"],
    "param.horizon": ["16", "32"],
}


def timed(make, specs, repeats: int) -> float:
    best = float("inf")
    for _ in range(repeats):
        folder = Path(tempfile.mkdtemp(prefix="zmpbench-scaling-"))
        try:
            t0 = time.perf_counter()
            ex = make()
            run_sweep(specs, folder, ex, progress=False)
            ex.close()
            best = min(best, time.perf_counter() - t0)
        finally:
            shutil.rmtree(folder)
    return best


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", type=Path, default=Path("benchmarks/results"))
    ap.add_argument("--repeats", type=int, default=3)
    args = ap.parse_args()
    specs = grid_specs(list_generators(), grid=GRID, plan=PlanSettings(dt=0.01))
    rows = []
    cases = [
        ("serial", 1, SerialExecutor),
        ("process", 1, lambda: ProcessExecutor(1)),
        ("process", 2, lambda: ProcessExecutor(2)),
    ]
    for name, workers, make in cases:
        t = timed(make, specs, args.repeats)
        rows.append({"executor": name, "workers": workers, "runs": len(specs), "wall_s": t,
                     "runs_per_s": len(specs) / t})  # fmt: skip
        print(rows[-1])
    from distributed import Client, LocalCluster

    for workers in (1, 2):
        with (
            LocalCluster(
                n_workers=workers, processes=True, threads_per_worker=1, dashboard_address=None
            ) as cluster,  # fmt: skip
            Client(cluster) as client,
        ):
            t = timed(lambda c=client: DaskExecutor(c), specs, args.repeats)
        rows.append({"executor": "dask LocalCluster", "workers": workers, "runs": len(specs),
                     "wall_s": t, "runs_per_s": len(specs) / t})  # fmt: skip
        print(rows[-1])
    base = rows[0]["runs_per_s"]
    for r in rows:
        r["speed-up vs serial"] = r["runs_per_s"] / base
    info = machine()
    pre = (
        f"`python benchmarks/sweep_scaling.py`: {len(specs)} model-only runs (every generator, "
        f"grid {GRID}, 10-step paper walk at dt = 10 ms), best of {args.repeats}; Dask cluster "
        "start-up excluded, pool start-up included.\n\n"
        + to_markdown([{"item": k, "value": v} for k, v in info.items()])
        + f"\nCPU count seen by Python: {os.cpu_count()}.\n"
    )
    write_markdown(rows, args.out / "sweep_scaling.md", title="Sweep throughput vs workers",
                   preamble=pre)  # fmt: skip


if __name__ == "__main__":
    main()
