"""Shared helpers of the figure scripts: the command line, the Agg backend, atomic PNG + SVG + JSON.

Every script is run as ``python -m paper_repro.<name> [--out DIR]`` and writes
``DIR/<name>.png``, ``DIR/<name>.svg`` and ``DIR/<name>.json`` (the numbers drawn and the headline
metrics). ``DIR`` defaults to ``figures`` (relative to the working directory: run from the repo
root to refresh the committed figures). Files are written atomically; SVG and PNG carry no date,
so re-rendering unchanged numbers gives unchanged files.
"""

from __future__ import annotations

import argparse
import io
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt  # noqa: E402
from matplotlib.figure import Figure  # noqa: E402

from analysis.jsonio import write_json  # noqa: E402
from analysis.paper import ZmpResponse  # noqa: E402
from analysis.tables import atomic_write_bytes  # noqa: E402

DEFAULT_OUT = Path("figures")

#: House style of the figures (fixed SVG ids for reproducible files).
RC = {
    "svg.hashsalt": "zmpbench",
    "figure.dpi": 100,
    "savefig.dpi": 150,
    "font.size": 9,
    "axes.grid": True,
    "grid.alpha": 0.3,
    "axes.spines.top": False,
    "axes.spines.right": False,
    "legend.fontsize": 8,
    "legend.frameon": False,
}


def parse_args(argv: Sequence[str] | None, description: str) -> argparse.Namespace:
    """``--out DIR`` (default ``figures``)."""
    parser = argparse.ArgumentParser(description=description)
    parser.add_argument(
        "--out",
        type=Path,
        default=DEFAULT_OUT,
        help=f"folder for <name>.png, .svg and .json (default: {DEFAULT_OUT}/)",
    )
    return parser.parse_args(argv)


def save_figure(fig: Figure, data: Mapping[str, Any], out: Path, name: str) -> list[Path]:
    """Write ``out/name.png``, ``out/name.svg`` and ``out/name.json`` atomically, print each path
    written, close ``fig``; return the paths."""
    out = Path(out)
    paths = []
    for ext, meta in (("png", {"Software": None}), ("svg", {"Date": None})):
        buf = io.BytesIO()
        with plt.rc_context(RC):  # svg.hashsalt applies at save time
            fig.savefig(buf, format=ext, metadata=meta, bbox_inches="tight")
        paths.append(atomic_write_bytes(out / f"{name}.{ext}", buf.getvalue()))
    plt.close(fig)
    paths.append(write_json(out / f"{name}.json", data))
    for path in paths:
        print(path)
    return paths


def draw_response(
    resp: ZmpResponse,
    title: str,
    jerk_note: str,
    jerk_bound: float | None = None,
    note_at_top: bool = True,
) -> Figure:
    """Four stacked panels on a shared time axis: ZMP reference (and the model ZMP of the
    generated CoM), CoM position, CoM acceleration, CoM jerk."""
    p = resp.parameters
    with plt.rc_context(RC):
        fig, axes = plt.subplots(4, 1, sharex=True, figsize=(7.0, 8.0), layout="constrained")
        t = resp.times
        ax = axes[0]
        ax.plot(t, resp.zmp_reference, color="C0", lw=1.6, label="reference ZMP")
        ax.plot(t, resp.zmp_model, color="C3", lw=1.0, ls="--", label="model ZMP of the CoM")
        ax.set_ylabel("$x_{zmp}$ [m]")
        ax.legend(loc="upper left")
        ax = axes[1]
        ax.plot(t, resp.zmp_reference, color="0.7", lw=1.0, label="reference ZMP")
        ax.plot(t, resp.com, color="C1", lw=1.6, label="CoM")
        ax.set_ylabel("$x_{com}$ [m]")
        ax.legend(loc="upper left")
        ax = axes[2]
        ax.plot(t, resp.com_acceleration, color="C2", lw=1.4)
        ax.set_ylabel(r"$\ddot{x}_{com}$ [m/s$^2$]")
        ax = axes[3]
        ax.plot(t, resp.com_jerk, color="C4", lw=1.4, label="CoM jerk")
        if jerk_bound is not None:
            for sign in (1, -1):
                ax.axhline(
                    sign * jerk_bound,
                    color="0.4",
                    ls=":",
                    lw=1.0,
                    label="design bound" if sign > 0 else None,
                )
            ax.legend(loc="upper left", ncols=2)
            ax.set_ylim(-1.7 * jerk_bound, 1.7 * jerk_bound)
        ax.set_ylabel(r"$\dddot{x}_{com}$ [m/s$^3$]")
        ax.text(
            0.99,
            0.95 if note_at_top else 0.05,
            jerk_note + "\n(derivatives: central differences of the CoM samples)",
            transform=ax.transAxes,
            ha="right",
            va="top" if note_at_top else "bottom",
            fontsize=8,
            bbox={"facecolor": "white", "edgecolor": "0.8", "alpha": 0.9},
        )
        ax.set_xlabel("time [s]")
        ax.set_xlim(t[0], t[-1])
        fig.suptitle(
            f"{title}\n{p['generator']}: $T_s$ = {p['dt_s'] * 1e3:g} ms, "
            f"H = $l$ = {p['com_height_m']:g} m, $\\lambda = \\sqrt{{|g|/l}}$ = {p['lambda_1_s']:.4f} 1/s, "
            f"|g| = {p['gravity_m_s2']:g} m/s$^2$",
            fontsize=9.5,
        )
    return fig
