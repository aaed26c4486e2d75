"""The study's Markdown report (``report.md``) and its polar plots (``plots/polar_<generator>_
<mode>.png``, one per generator and mode: the largest impulse survived per direction, one line
per terrain and phase, the ankle-strategy bound dashed).

Each table cell is ``value / bound`` [N s]; ``*`` marks a value above the bound (the robot did
more than an ankle strategy: a step, the hip, or a push long enough for the feedback to act
during it), ``**`` a value above even the bound of a push of that duration with the
ZMP on the edge throughout (:func:`~.bounds.finite_push_factor`), ``>`` a value at the bracket's top (survived ``high``), ``-`` a cell whose unpushed
walk already fails, ``(ik)`` a limit set by an IK stop rather than a fall.

**Baseline flag** (issue 13, section 0): under each table, the scenarios (mode and direction at
that terrain and phase) where a negative-control baseline (``Capabilities.baseline``, e.g.
``smoothed_reference``, no dynamics) survives at least the largest impulse of every pattern
generator in the same mode, less the search's stopping width at that value
(:func:`~.bisection.tolerance`): there the study does not tell a pattern generator from none
(:func:`non_discriminating`).
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from typing import Any

from analysis.robustness.cells import STANDING, StudyConfig
from analysis.tables import atomic_write_bytes


def _cell(r: dict[str, Any] | None) -> str:
    if r is None:
        return ""
    if r["status"] == "unpushed_fails":
        return f"- ({r['failed_by']})"
    v, b = r["impulse_ns"], r["bound_ns"]
    mark = ">" if r["status"] == "above_bracket" else ""
    star = ("**" if r.get("above_finite_bound") else "*") if r.get("above_bound") else ""
    ik = " (ik)" if r.get("failed_by") == "ik" else ""
    return f"{mark}{v:.2f}{star} / {b:.2f}{ik}"


def _table(rows: Sequence[dict], directions: Sequence[float], label: str) -> list[str]:
    by = {}
    for r in rows:
        by.setdefault((r["generator"], r["mode"]), {})[r["direction_deg"]] = r
    head = f"| {label} | " + " | ".join(f"{d:g} deg" for d in directions) + " |"
    out = [head, "| --- " * (len(directions) + 1) + "|"]
    for (g, m), cells in by.items():
        out.append(f"| {g}, {m} | " + " | ".join(_cell(cells.get(d)) for d in directions) + " |")
    return out


def _baselines(rows: Sequence[dict]) -> set[str]:
    """The generators of ``rows`` that are negative-control baselines (``Capabilities.baseline``),
    looked up once per generator, not per row."""
    from zmpbench.registry import generator_class

    names = {r["generator"] for r in rows}
    return {g for g in names if generator_class(g).capabilities.baseline}


def non_discriminating(
    rows: Sequence[dict], rel_tol: float, abs_tol: float
) -> list[tuple[str, str, str, float]]:
    """``(terrain, phase, mode, direction)`` where a baseline's largest impulse survived is at
    least the best pattern generator's in that mode less the stopping width at the best value;
    only scenarios with a searched value for the baseline and at least one pattern generator."""
    from analysis.robustness.bisection import tolerance

    best: dict[tuple, float] = {}
    base: dict[tuple, float] = {}
    baselines = _baselines(rows)
    for r in rows:
        v = r.get("impulse_ns")
        if v is None or r["status"] == "unpushed_fails":
            continue
        key = (r["terrain"], r["phase"], r["mode"], r["direction_deg"])
        into = base if r["generator"] in baselines else best
        into[key] = max(into.get(key, v), v)
    return [k for k, v in best.items()
            if k in base and base[k] >= v - tolerance(v, rel_tol, abs_tol)]  # fmt: skip


def _flag_line(flags: Sequence[tuple], terrain: str, phase: str) -> list[str]:
    mine = [(m, d) for t, ph, m, d in flags if (t, ph) == (terrain, phase)]
    if not mine:
        return []
    by: dict[str, list[float]] = {}
    for m, d in mine:
        by.setdefault(m, []).append(d)
    text = "; ".join(f"{m} at " + ", ".join(f"{d:g}" for d in sorted(ds)) + " deg"
                     for m, ds in by.items())  # fmt: skip
    return [f"Does not discriminate (the baseline survives as much as every pattern generator, "
            f"within the stopping width): {text}.", ""]  # fmt: skip


#: The re-planning modes compared with open loop: their sections' titles and their names in a
#: sentence.
COMPARED = {
    "replan": ("Re-planning", "re-planning"),
    "replan_clamp": ("Re-planning with clamped IK", "re-planning with clamped IK"),
}


def _compare(rows: Sequence[dict], directions: Sequence[float]) -> list[str]:
    """Each re-planning mode against open loop, per generator, terrain, phase and direction."""
    out: list[str] = []
    for mode, (title, name) in COMPARED.items():
        out += _compare_mode(rows, directions, mode, title, name)
    return out


def _compare_mode(rows: Sequence[dict], directions: Sequence[float], mode: str, title: str,
                  name: str) -> list[str]:  # fmt: skip
    idx = {(r["generator"], r["mode"], r["terrain"], r["phase"], r["direction_deg"]): r
           for r in rows}  # fmt: skip
    out = []
    pairs = sorted({(r["generator"], r["terrain"], r["phase"]) for r in rows
                    if r["mode"] == mode})  # fmt: skip
    if not pairs:
        return out
    out += [f"## {title} vs open loop", "",
            f"Largest impulse survived {name} minus open loop [N s] (positive: {name} "
            "survives more).", "",
            "| generator, terrain, phase | " + " | ".join(f"{d:g}" for d in directions) + " |",
            "| --- " * (len(directions) + 1) + "|"]  # fmt: skip
    for g, t, ph in pairs:
        cells = []
        for d in directions:
            a, b = idx.get((g, mode, t, ph, d)), idx.get((g, "open_loop", t, ph, d))
            ok = a and b and a["impulse_ns"] is not None and b["impulse_ns"] is not None
            cells.append(f"{a['impulse_ns'] - b['impulse_ns']:+.2f}" if ok else "")
        out.append(f"| {g}, {t}, {ph} | " + " | ".join(cells) + " |")
    return out + [""]


def polar_lines(rows: Sequence[dict], generator: str, mode: str, directions: Sequence[float]
                ) -> list[tuple[str, list[float], list[float], list[float]]]:  # fmt: skip
    """One polar plot's lines: ``(label, directions [deg], values, bounds)`` [N s] per terrain
    and phase, in ``directions``' order; a cell without a value (its unpushed walk fails) is NaN,
    a gap in the line rather than a zero, and a terrain and phase with no value at all has no
    line."""
    import math

    mine = [r for r in rows if (r["generator"], r["mode"]) == (generator, mode)]
    out = []
    for t, ph in sorted({(r["terrain"], r["phase"]) for r in mine}):
        sel = {r["direction_deg"]: r for r in mine if (r["terrain"], r["phase"]) == (t, ph)}
        ds = [d for d in directions if d in sel]
        val = [math.nan if sel[d]["impulse_ns"] is None else sel[d]["impulse_ns"] for d in ds]
        if ds and not all(math.isnan(v) for v in val):
            label = t if t == STANDING else f"{t}, {ph}"
            out.append((label, ds, val, [sel[d]["bound_ns"] for d in ds]))
    return out


def polar_plots(folder: Path, rows: Sequence[dict], directions: Sequence[float]) -> list[Path]:
    import io
    import math

    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    paths = []
    colors = plt.get_cmap("tab20")  # 20 colours: no two lines of a plot share one
    combos = sorted({(r["generator"], r["mode"]) for r in rows})
    for g, m in combos:
        fig = plt.figure(figsize=(5.5, 5.5))
        ax = fig.add_subplot(projection="polar")
        for i, (label, ds, val, bnd) in enumerate(polar_lines(rows, g, m, directions)):
            th = [math.radians(d) for d in ds] + [math.radians(ds[0])]
            color = colors(i % colors.N)
            ax.plot(th, val + val[:1], marker="o", ms=3, color=color, label=label)
            ax.plot(th, bnd + bnd[:1], ls="--", lw=0.8, color=color)
        ax.set_title(f"{g}, {m}: largest impulse survived [N s]\n(dashed: ankle-strategy bound)",
                     fontsize=9)  # fmt: skip
        if ax.get_lines():
            ax.legend(fontsize=6, loc="upper left", bbox_to_anchor=(1.02, 1.0))
        buf = io.BytesIO()
        fig.savefig(buf, format="png", dpi=90, bbox_inches="tight")
        plt.close(fig)
        paths.append(atomic_write_bytes(folder / "plots" / f"polar_{g}_{m}.png", buf.getvalue()))
    return paths


def render(config: StudyConfig, bis: Sequence[dict], rnd: Sequence[dict], plots: Sequence[Path]
           ) -> str:  # fmt: skip
    from analysis.robustness.random_sets import summarise

    dirs = config.directions
    walks = sum(r.get("walks", 0) for r in bis)
    sim = sum(r.get("sim_s", 0.0) for r in bis)
    wall = sum(r.get("wall_s", 0.0) + r.get("group_lead_in_s", 0.0) for r in bis)
    cpu = sum(r.get("cpu_s", 0.0) for r in bis) + sum(
        r.get("group_cpu_s", 0.0) - r.get("cpu_s", 0.0) for r in bis if "group_cpu_s" in r
    )
    search = ("plain bisection" if config.search == "bisection" else
              f"guided search (from {config.guess_factor:g} x the bound, galloping by "
              f"{config.gallop_ratio:g}, then bisection)")  # fmt: skip
    lines = [
        "# Push recovery: the largest impulse survived", "",
        f"Engine {config.engine}; push at the pelvis for {config.duration:g} s; {search} in "
        f"[{config.bracket[0]:g}, {config.bracket[1]:g}] N s to max({config.rel_tol:.0%}, "
        f"{config.abs_tol:g} N s); survived = no fall, IK stop or generator failure within 3 s "
        "after the push ends; every search walk starts from a state saved just before the "
        "push. Bound: m omega d, the ankle strategy's limit (standing: ZMP at the feet's "
        "midpoint, the pads' hull; walking: the planned capture point and the support polygon "
        "at the onset). Modes: open_loop, replan (from the measured CoM), stabilizer "
        f"({config.stabilizer})"
        + (", replan_clamp (re-planning, leg targets held within the leg's limits instead of "
           "an IK stop)" if "replan_clamp" in config.modes else "")
        + "."
        + "".join(f" {g} built with " + ", ".join(f"{k} = {v!r}" for k, v in ps) + "."
                  for g, ps in config.generator_params), "",
        "Cells: `value / bound` [N s]; `*` above the bound (an impulse at rest), `**` above "
        f"even the bound of a {config.duration:g} s push with the ZMP on the edge throughout "
        "(the bound times wT e^wT / (e^wT - 1), 1.36 at 0.1 s), `>` survived the bracket's top, "
        "`-` the unpushed walk fails, `(ik)` the limit is an IK stop.", "",
        f"Cost: {len(bis)} cells, {walks} walks, {sim:.0f} s simulated, {wall:.0f} s of worker "
        f"wall time ({wall / max(len(bis), 1):.1f} s per cell), {cpu:.0f} s of CPU time "
        f"({cpu / max(len(bis), 1):.1f} s per cell).", "",
    ]  # fmt: skip
    flags = non_discriminating(bis, config.rel_tol, config.abs_tol)
    places = []
    for r in bis:
        if (r["terrain"], r["phase"]) not in places:
            places.append((r["terrain"], r["phase"]))
    for t, ph in places:
        sel = [r for r in bis if (r["terrain"], r["phase"]) == (t, ph)]
        lines += [f"## {t}" + ("" if t == STANDING else f", {ph}") +
                  ("" if t == STANDING else f" (swing {sel[0]['step']}, onset {sel[0]['onset_s']:g} s)"),
                  ""] + _table(sel, dirs, "generator, mode") + [""]  # fmt: skip
        lines += _flag_line(flags, t, ph)
    above = [r for r in bis if r.get("above_bound")]
    above2 = [r for r in bis if r.get("above_finite_bound")]
    lines += [
        f"Above the bound: {len(above)} of {len(bis)} cells; above the finite-push bound: "
        f"{len(above2)}.",
        "",
    ]
    baselines = _baselines(bis)
    scen = {(r["terrain"], r["phase"], r["mode"], r["direction_deg"]) for r in bis
            if r.get("impulse_ns") is not None and r["generator"] in baselines}  # fmt: skip
    if scen:
        lines += [f"Scenarios where the baseline does as well as every pattern generator: "
                  f"{len(flags)} of the {len(scen)} the baseline was searched in (the study does "
                  "not discriminate there).", ""]  # fmt: skip
    lines += _compare(bis, dirs)
    if rnd:
        lines += ["## Random disturbance sets", "",
                  f"Per seed {config.random.walks} walks, one push each: impulse ~ "
                  f"U[{config.random.impulse_low:g}, {config.random.impulse_high:g}] N s, "
                  "direction ~ U[0, 360) deg, phase uniform over the four of the middle swing. "
                  "Survival rate over seeds:", "",
                  "| generator, mode, terrain | seeds | mean | std | min | max |",
                  "| --- | --- | --- | --- | --- | --- |"]  # fmt: skip
        for s in summarise(rnd):
            lines.append(f"| {s['generator']}, {s['mode']}, {s['terrain']} | {s['seeds']} | "
                         f"{s['rate_mean']:.2f} | {s['rate_std']:.2f} | {s['rate_min']:.2f} | "
                         f"{s['rate_max']:.2f} |")  # fmt: skip
        lines.append("")
    if plots:
        lines += ["## Polar plots", ""] + [f"![{p.stem}](plots/{p.name})" for p in plots] + [""]
    return "\n".join(lines)


def write_report(folder: Path, config: StudyConfig, bis: Sequence[dict], rnd: Sequence[dict]
                 ) -> list[Path]:  # fmt: skip
    plots = polar_plots(folder, bis, config.directions) if bis else []
    text = render(config, bis, rnd, plots)
    return [*plots, atomic_write_bytes(folder / "report.md", text.encode())]
