"""Seed paper Fig. 8: the measured ZMP of the simulated walk against the reference, x and y,
with the upper and lower stability bounds given by the foot size.

Run ``python -m paper_repro.fig8 [--generator NAME] [--out DIR]``; writes ``fig8.png``, ``.svg``
and ``.json``. Same walk as Fig. 9 (:func:`paper_repro.fig9.paper_walk`). The bounds at each
instant are the extent of the planned support polygon along the axis: the support sole in single
support, the hull of both soles in double support (sole 0.098 x 0.063 m). The ZMP is the
force-sensor ZMP (four sensors per sole, read by the engine world, :mod:`zmpbench.sim.pybullet_world`).
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np

from analysis.walk_metrics import reference_rows, single_support, walk_summary
from paper_repro._common import RC, save_figure
from paper_repro.fig9 import JSON_EVERY, paper_walk, parse_args, status_line
from zmpbench.sim import WalkResult

NAME = "fig8"


def support_bounds(result: WalkResult) -> np.ndarray:
    """Lower and upper bound of the planned support polygon per recorded sample, (n, 2, 2) [m].

    ``out[k, axis] = (min, max)`` of the polygon's vertices along ``axis`` (0 = x, 1 = y).
    """
    ref = result.reference_fine
    ext = np.array([[[p[:, a].min(), p[:, a].max()] for a in (0, 1)] for p in ref.polygons])
    return ext[ref.support_index[reference_rows(result)]]


def main(argv: Sequence[str] | None = None) -> list[Path]:
    """Simulate the walk, draw Fig. 8 into ``--out``; returns the files written."""
    args = parse_args(argv, __doc__.splitlines()[0])
    res = paper_walk(args.generator)
    s = walk_summary(res)
    t = res.times
    bounds = support_bounds(res)
    ref = res.reference_fine.zmp[reference_rows(res)]
    ss = single_support(res)
    with plt.rc_context(RC):
        fig, axes = plt.subplots(2, 1, sharex=True, figsize=(7.5, 6.5), layout="constrained")
        for a, ax in enumerate(axes):
            name = "xy"[a]
            ax.fill_between(
                t,
                -1,
                1,
                where=ss,
                color="0.93",
                lw=0,
                label="single support",
                transform=ax.get_xaxis_transform(),
            )
            ax.plot(t, bounds[:, a, 1], color="k", ls="--", lw=0.9, label="upper bound (foot size)")
            ax.plot(t, bounds[:, a, 0], color="k", ls=":", lw=0.9, label="lower bound (foot size)")
            ax.plot(t, ref[:, a], color="C0", lw=1.8, label="reference ZMP")
            ax.plot(t, res.zmp[:, a], color="C3", lw=0.6, label="measured ZMP (force sensors)")
            ax.set_ylabel(f"$p_{name}$ [m]")
            lo, hi = np.nanmin(bounds[:, a, 0]), np.nanmax(bounds[:, a, 1])
            pad = 0.1 * (hi - lo)
            ax.set_ylim(lo - pad, hi + pad)
        axes[0].legend(loc="upper left", ncols=2)
        axes[1].set_xlabel("time [s]")
        axes[1].set_xlim(0.0, float(t[-1]) if t.size else 1.0)
        axes[0].text(
            0.99, 0.03,
            f"single support: measured ZMP inside the sole {100 * (s['meas_zmp_inside_share_ss'] or 0):.1f} % "
            f"of the time (min margin {1e3 * (s['meas_zmp_margin_min_ss_m'] or float('nan')):.1f} mm)\n"
            f"RMS error x {1e3 * s['meas_zmp_error_rms_x_m']:.1f} mm, y {1e3 * s['meas_zmp_error_rms_y_m']:.1f} mm",
            transform=axes[0].transAxes, ha="right", va="bottom", fontsize=7.5,
            bbox={"facecolor": "white", "edgecolor": "0.8", "alpha": 0.9},
        )  # fmt: skip
        fig.suptitle(
            f"Fig. 8 (seed paper): measured ZMP vs reference, simulated HOAP-2, {res.generator}\n"
            f"H = {res.com_height:.4f} m, step 0.1 m / 1.5 s, $T_s$ = {res.generator_dt * 1e3:g} ms; "
            + status_line(s),
            fontsize=8.5,
        )
    k = slice(None, None, JSON_EVERY)
    data = dict(s)
    data["series"] = {
        "decimation": f"every {JSON_EVERY} physics steps",
        "time_s": np.round(t[k], 6).tolist(),
        # a sample without contact is NaN: null in the JSON (analysis.jsonio)
        "zmp_measured_m": [[round(float(v), 6) for v in row] for row in res.zmp[k]],
        "zmp_reference_m": np.round(ref[k], 6).tolist(),
        "bounds_x_m": np.round(bounds[k, 0], 6).tolist(),
        "bounds_y_m": np.round(bounds[k, 1], 6).tolist(),
    }
    return save_figure(fig, data, args.out, NAME)


if __name__ == "__main__":
    main()
