"""Figures of a comparison (matplotlib, Agg). They only draw: the numbers come from the rows and the
traces :func:`analysis.runs.execute_with_traces` returns.

* :func:`terrain_overlays`: per terrain and ZMP transfer shape, the ZMP (measured in sim mode, the
  model's otherwise) and the CoM of every generator overlaid, x and y against time, with the
  reference ZMP.
* :func:`metric_panels`: per metric one panel, generators side by side (bars) across terrains.
"""

from __future__ import annotations

import io
import math
import os
import statistics
from collections import defaultdict
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from analysis.metric_defs import METRICS as METRIC_DEFS  # noqa: E402
from analysis.metric_defs import names, select  # noqa: E402
from analysis.tables import atomic_write_bytes  # noqa: E402

RC = {
    "svg.hashsalt": "zmpbench",
    "font.size": 8,
    "axes.grid": True,
    "grid.alpha": 0.3,
    "axes.spines.top": False,
    "axes.spines.right": False,
    "legend.fontsize": 7,
    "legend.frameon": False,
}


def panel_title(name: str) -> str:
    """A metric's panel title: its registered header, exponents typeset (``m/s$^3$``)."""
    return METRIC_DEFS[name].header.replace("^2", "$^2$").replace("^3", "$^3$")


#: Metrics drawn by :func:`metric_panels`: column -> panel title (the registry's ``"panels"``
#: view, :mod:`analysis.metric_defs`).
METRICS: dict[str, str] = {n: panel_title(n) for n in names(view="panels")}


def _save(fig: Any, path: Path) -> Path:
    buf = io.BytesIO()
    with plt.rc_context(RC):
        fig.savefig(buf, format="png", dpi=130, metadata={"Software": None}, bbox_inches="tight")
    plt.close(fig)
    return atomic_write_bytes(path, buf.getvalue())


def _label(row: Mapping[str, Any], varying: Sequence[str]) -> str:
    extra = ", ".join(f"{c.split('.')[-1]}={row.get(c)}" for c in varying)
    return f"{row['generator']}" + (f" ({extra})" if extra else "")


def terrain_overlays(
    rows: Sequence[Mapping[str, Any]],
    traces: Mapping[str, Mapping[str, np.ndarray]],
    out: str | os.PathLike[str],
    varying: Sequence[str] = (),
) -> list[Path]:
    """One figure per (terrain, shape): ZMP x, ZMP y, CoM x, CoM y of every run overlaid.

    Args:
        rows: the runs; those without traces (errors) are left out.
        traces: per row key, the arrays ``times``, ``zmp``, ``com``, ``zmp_reference``.
        out: folder; files ``overlay_<terrain>_<shape>.png``.
        varying: identity columns to add to the legend labels (a sweep's axes).
    """
    groups: dict[tuple[str, str], list[Mapping[str, Any]]] = defaultdict(list)
    for r in rows:
        if r.get("key") in traces:
            groups[(str(r["terrain"]), str(r["shape"]))].append(r)
    paths = []
    for (terrain, shape), group in sorted(groups.items()):
        with plt.rc_context(RC):
            fig, axes = plt.subplots(2, 2, sharex=True, figsize=(10, 6), layout="constrained")
            mode = group[0].get("mode")
            signal = "measured" if mode == "sim" else "model"
            ref_drawn = False
            for i, r in enumerate(group):
                tr = traces[r["key"]]
                color = f"C{i % 10}"
                label = _label(r, varying)
                if not ref_drawn:
                    for a in (0, 1):
                        axes[0, a].plot(tr["times"], tr["zmp_reference"][:, a], color="k", ls="--",
                                        lw=1.0, zorder=5, label="reference ZMP")  # fmt: skip
                    ref_drawn = True
                for a in (0, 1):
                    axes[0, a].plot(tr["times"], tr["zmp"][:, a], color=color, lw=0.8, label=label)
                    axes[1, a].plot(tr["times"], tr["com"][:, a], color=color, lw=1.0, label=label)
            for a, name in enumerate("xy"):
                axes[0, a].set_ylabel(f"{signal} ZMP {name} [m]")
                axes[1, a].set_ylabel(f"{signal} CoM {name} [m]")
                axes[1, a].set_xlabel("t [s]")
            axes[0, 0].legend(loc="best")
            fig.suptitle(f"terrain {terrain}, ZMP transfer {shape} ({mode} mode)")
        paths.append(_save(fig, Path(out) / f"overlay_{terrain}_{shape}.png"))
    return paths


def metric_panels(
    rows: Sequence[Mapping[str, Any]],
    out: str | os.PathLike[str],
    metrics: Mapping[str, str] | Sequence[str] | None = None,
) -> Path | None:
    """One panel per metric: bars per generator, grouped by terrain (and shape when several).

    ``metrics``: column -> title, or registered names (titled by :func:`panel_title`; old names
    read as :func:`analysis.metric_defs.select` does); default :data:`METRICS`. Several runs in a
    group (a sweep) are drawn as their median, with the range as an error bar. Metrics no row has
    are left out. Writes ``out/metrics.png``; None if nothing to draw.
    """
    if metrics is None:
        metrics = dict(METRICS)
    elif not isinstance(metrics, Mapping):
        metrics = {n: panel_title(n) for n in select(metrics)}
    metrics = dict(metrics)
    ok = [r for r in rows if r.get("status") != "error"]
    metrics = {m: t for m, t in metrics.items() if any(r.get(m) is not None for r in ok)}
    if not ok or not metrics:
        return None
    shapes = sorted({str(r["shape"]) for r in ok})
    groups = sorted({(str(r["terrain"]), str(r["shape"])) for r in ok})
    gens = sorted({str(r["generator"]) for r in ok})
    n = len(metrics)
    ncols = min(n, 2)
    nrows = math.ceil(n / ncols)
    with plt.rc_context(RC):
        fig, axes = plt.subplots(nrows, ncols, figsize=(5.2 * ncols, 2.6 * nrows), squeeze=False,
                                 layout="constrained")  # fmt: skip
        width = 0.8 / max(len(gens), 1)
        x = np.arange(len(groups))
        for ax, (metric, title) in zip(axes.flat, metrics.items(), strict=False):
            for gi, gen in enumerate(gens):
                med, lo, hi = [], [], []
                for g in groups:
                    vals = [
                        r[metric]
                        for r in ok
                        if r["generator"] == gen
                        and (str(r["terrain"]), str(r["shape"])) == g
                        and r.get(metric) is not None
                    ]
                    m = statistics.median(vals) if vals else math.nan
                    med.append(m)
                    lo.append(m - min(vals) if vals else 0.0)
                    hi.append(max(vals) - m if vals else 0.0)
                ax.bar(x + (gi - (len(gens) - 1) / 2) * width, med, width, yerr=[lo, hi],
                       color=f"C{gi % 10}", label=gen, capsize=2)  # fmt: skip
            ax.set_title(title)
            ax.set_xticks(x)
            labels = [t if len(shapes) == 1 else f"{t} ({s})" for t, s in groups]
            ax.set_xticklabels(labels, rotation=35, ha="right", rotation_mode="anchor")
        for ax in list(axes.flat)[n:]:
            ax.set_visible(False)
        handles, names = axes.flat[0].get_legend_handles_labels()
        fig.legend(handles, names, loc="outside upper center", ncols=len(gens))
    return _save(fig, Path(out) / "metrics.png")
