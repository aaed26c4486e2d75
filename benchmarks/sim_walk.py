"""Benchmark of the fig9 walk: real-time factor and cost over bare physics.

Run ``python benchmarks/sim_walk.py [--generator NAME] [--out benchmarks/results]``; writes
``sim_walk.md``. Two numbers (issue 3):

* real-time factor = simulated seconds / wall seconds of the whole :func:`simulate_walk` call
  (generation, IK, servo targets, physics, measurements, fall checks);
* overhead ratio = that wall time / the wall time of bare ``stepSimulation`` of the same world
  (same :class:`HoapWorld` settings, same initial pose, constant targets) for the same number of
  physics steps. Target: <= 1.30.

Each is the median of ``--repeat`` runs (default 3) after the walk has been run once to warm up
(imports, URDF parsing). The two runs are sequential, on an otherwise idle machine.
"""

from __future__ import annotations

import argparse
import platform
import statistics
import time
import warnings
from pathlib import Path

import pybullet

from zmpbench.robots.hoap2.world import HoapWorld
from zmpbench.sim import paper_plan, simulate_walk
from zmpbench.sim.controller import WalkingController
from zmpbench.sim.walk import PAPER_GENERATOR_DT_S


def bare_physics(ctrl: WalkingController, n_steps: int, position_gain: float) -> float:
    """Wall time [s] of ``n_steps`` bare physics steps of the same world, from the same pose."""
    with HoapWorld(timestep=ctrl.physics_dt, position_gain=position_gain) as w:
        w.reset_pose(ctrl.initial_joint_angles(), base_pose=ctrl.initial_base())
        step = w.client.stepSimulation
        t0 = time.perf_counter()
        for _ in range(n_steps):
            step()
        return time.perf_counter() - t0


def main(argv: list[str] | None = None) -> str:
    """Run the benchmark and write the Markdown table; returns it."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--generator", default="convolution_sum")
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--out", type=Path, default=Path(__file__).with_name("results"))
    args = ap.parse_args(argv)
    warnings.filterwarnings("ignore")
    plan = paper_plan()
    simulate_walk(plan, args.generator, generator_dt=PAPER_GENERATOR_DT_S)  # warm-up
    walks, bares = [], []
    for _ in range(args.repeat):
        res = simulate_walk(plan, args.generator, generator_dt=PAPER_GENERATOR_DT_S)
        assert res.completed and not res.fell, res.fall_reason
        walks.append(res)
        ctrl = WalkingController(plan, args.generator, generator_dt=PAPER_GENERATOR_DT_S)
        bares.append(bare_physics(ctrl, len(res), res.settings["position_gain"]))
    wall = statistics.median(r.wall_time_s for r in walks)
    bare = statistics.median(bares)
    sim_t = walks[0].duration
    parts = {k: statistics.median(r.timings[k] for r in walks) for k in walks[0].timings}
    n = len(walks[0])
    lines = [
        "# Benchmark: the fig9 walk (`benchmarks/sim_walk.py`)",
        "",
        f"Generator `{args.generator}`, paper walk ({walks[0].plan.n_swings} swings, "
        f"{sim_t:.3f} s simulated, {n} physics steps of {walks[0].physics_dt * 1e3:g} ms), "
        f"median of {args.repeat} runs. Machine: {platform.machine()}, Python "
        f"{platform.python_version()}, PyBullet {pybullet.getAPIVersion()}.",
        "",
        "| quantity | value |",
        "| --- | --- |",
        f"| walk wall time (whole `simulate_walk`) | {wall:.2f} s |",
        f"| real-time factor (simulated s / wall s) | {sim_t / wall:.2f} |",
        f"| bare physics, same world, same steps | {bare:.2f} s ({bare / n * 1e6:.0f} us/step) |",
        f"| walk / bare physics | {wall / bare:.3f} (target <= 1.30) |",
        f"| of which: generation | {parts['generation']:.3f} s |",
        f"| of which: IK (5 ms knots) and splines | {parts['ik']:.3f} s |",
        f"| of which: physics loop with targets and measurements | {parts['simulation']:.2f} s |",
        "",
    ]
    text = "\n".join(lines)
    args.out.mkdir(parents=True, exist_ok=True)
    (args.out / "sim_walk.md").write_text(text)
    print(text)
    return text


if __name__ == "__main__":
    main()
