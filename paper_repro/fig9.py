"""Seed paper Fig. 9: the measured CoM in x of the simulated walk and its jerk, with the bound.

Run ``python -m paper_repro.fig9 [--generator NAME] [--out DIR]``; writes ``fig9.png``, ``.svg``
and ``.json``. The walk is the paper's (:func:`zmpbench.sim.paper_plan`: 10 steps of 0.1 m in 1.5 s,
generator period 50 ms, DSPs from the 20 m/s^3 jerk bound) on the PyBullet HOAP-2
(:func:`zmpbench.sim.simulate_walk`, the engine's default physics step). The jerk is that of the CoM measured from the
links' states, by the stated filter (:mod:`zmpbench.sim.signals`); the JSON says whether the
paper's claims hold (:func:`analysis.walk_metrics.walk_summary`).
"""

from __future__ import annotations

import argparse
from collections.abc import Sequence
from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np

from analysis.walk_metrics import measured_jerk, walk_summary
from paper_repro._common import DEFAULT_OUT, RC, save_figure
from zmpbench.sim import JerkFilter, WalkResult, paper_plan, simulate_walk
from zmpbench.sim.settings import ENGINE_TITLES
from zmpbench.sim.walk import PAPER_GENERATOR_DT_S

NAME = "fig9"
#: Decimation of the series written to the JSON (1 kHz -> 100 Hz).
JSON_EVERY = 10


def parse_args(argv: Sequence[str] | None, description: str) -> argparse.Namespace:
    """``--generator NAME`` (default ``convolution_sum``) and ``--out DIR`` (default ``figures``)."""
    ap = argparse.ArgumentParser(description=description)
    ap.add_argument("--generator", default="convolution_sum", help="a registered generator name")
    ap.add_argument(
        "--out", type=Path, default=DEFAULT_OUT, help="output folder (default figures/)"
    )
    return ap.parse_args(argv)


def paper_walk(generator: str) -> WalkResult:
    """The paper's walk with ``generator`` (defaults of :func:`simulate_walk`)."""
    return simulate_walk(paper_plan(), generator, generator_dt=PAPER_GENERATOR_DT_S)


def status_line(s: dict) -> str:
    """One line: walked / fell, steps, distance and the claims."""
    walk = (
        f"fell at t = {s['time_of_fall_s']:.2f} s ({s['fall_reason']})"
        if s["time_of_fall_s"]
        else "no fall"
    )
    c = s["claims"]
    marks = ", ".join(f"{k.replace('_', ' ')}: {'yes' if v else 'NO'}" for k, v in c.items())
    return f"{walk}; {s['steps_completed']} steps, {s['distance_m']:.3f} m\n{marks}"


def main(argv: Sequence[str] | None = None) -> list[Path]:
    """Simulate the walk, draw Fig. 9 into ``--out``; returns the files written."""
    args = parse_args(argv, __doc__.splitlines()[0])
    res = paper_walk(args.generator)
    jf = JerkFilter()
    s = walk_summary(res, jf)
    jerk = measured_jerk(res, jf)
    t = res.times
    traj = res.trajectory
    bound = s["jerk_bound_m_s3"]
    with plt.rc_context(RC):
        fig, axes = plt.subplots(2, 1, sharex=True, figsize=(7.5, 6.0), layout="constrained")
        ax = axes[0]
        ax.plot(
            traj.times,
            traj.com[:, 0],
            color="0.6",
            lw=2.2,
            label=f"planned CoM ({res.generator}, {1000 * res.generator_dt:g} ms samples)",
        )
        engine = ENGINE_TITLES[res.settings.engine]
        measured = f"measured CoM ({engine}, {1.0 / res.physics_dt:g} Hz)"
        ax.plot(t, res.com[:, 0], color="C0", lw=1.0, label=measured)
        ax.set_ylabel("$x_{com}$ [m]")
        ax.legend(loc="upper left")
        ax = axes[1]
        ax.step(
            traj.times, traj.com_jerk[:, 0], where="post", color="0.6", lw=1.2, label="planned jerk"
        )
        ax.plot(t, jerk[:, 0], color="C3", lw=0.9, label="measured jerk")
        for sign in (1, -1):
            ax.axhline(
                sign * bound,
                color="k",
                ls="--",
                lw=1.0,
                label=f"$\\pm${bound:g} m/s$^3$ bound" if sign > 0 else None,
            )
        ax.set_ylabel(r"$\dddot{x}_{com}$ [m/s$^3$]")
        ax.set_xlabel("time [s]")
        lim = max(
            2.0 * bound,
            1.1 * float(np.nanmax(np.abs(jerk[:, 0]))) if np.any(np.isfinite(jerk)) else 0.0,
        )
        ax.set_ylim(-lim, lim)
        ax.legend(loc="lower left", ncols=3)
        ax.text(
            0.99, 0.97,
            f"measured max |jerk x| = {s['meas_jerk_max_abs_x_m_s3']:.1f} m/s$^3$ (y: {s['meas_jerk_max_abs_y_m_s3']:.1f})\n"
            f"filter: {s['jerk_filter']}",
            transform=ax.transAxes, ha="right", va="top", fontsize=7.5,
            bbox={"facecolor": "white", "edgecolor": "0.8", "alpha": 0.9},
        )  # fmt: skip
        ax.set_xlim(0.0, float(t[-1]) if t.size else 1.0)
        fig.suptitle(
            f"Fig. 9 (seed paper): CoM x and its jerk, simulated HOAP-2, {res.generator}\n"
            f"H = {res.com_height:.4f} m, step 0.1 m / 1.5 s, $T_s$ = {res.generator_dt * 1e3:g} ms; "
            + status_line(s).replace("\n", "\n"),
            fontsize=8.5,
        )
    k = slice(None, None, JSON_EVERY)
    data = dict(s)
    data["series"] = {
        "decimation": f"every {JSON_EVERY} physics steps",
        "time_s": np.round(t[k], 6).tolist(),
        "com_x_m": np.round(res.com[k, 0], 7).tolist(),
        "jerk_x_m_s3": [round(float(v), 4) for v in jerk[k, 0]],  # NaN: null in the JSON
        "planned_time_s": np.round(traj.times, 6).tolist(),
        "planned_com_x_m": np.round(traj.com[:, 0], 7).tolist(),
        "planned_jerk_x_m_s3": np.round(traj.com_jerk[:, 0], 4).tolist(),
    }
    return save_figure(fig, data, args.out, NAME)


if __name__ == "__main__":
    main()
