"""What the robustness study costs: per-cell walks, CPU and simulated time from the journals of
study folders (``zmpbench robustness ... --out DIR``), per search (guided or plain bisection,
``--search``), and the projection of the full preset's table on 2 workers for each.

Run ``python benchmarks/robustness_cost.py DIR [DIR ...] [--out benchmarks/results]``; writes
``robustness_cost.md``. CPU time (``time.process_time`` in the worker) is what the projection
uses: other processes on a shared machine inflate wall time, not CPU time. A group's lead-in (the
unpushed walk up to the onset, its snapshot and the unpushed window) is counted in its cells'.
Rows journalled before the guided search existed (no ``search`` column) are plain bisection. When
the folders hold the same cells under both searches, their limits are compared: the two answers
``[value, upper]`` both hold the limit of a monotone survival, so they must overlap.
"""

from __future__ import annotations

import argparse
import os
import statistics
from pathlib import Path

from analysis.robustness.bisection import tolerance
from analysis.robustness.cells import preset
from analysis.sweep import read_journal
from zmpbench.sim.disturbances import PHASES

CELL = ("generator", "mode", "terrain", "phase", "direction_deg")


def read_rows(folders: list[Path]) -> tuple[list[dict], list[dict]]:
    """The searched cells' rows and the random tasks' rows of the folders' journals."""
    rows, random = [], []
    for folder in folders:
        for r in read_journal(folder / "runs.jsonl").values():
            if "phase" in r:
                rows.append(dict(r, search=r.get("search") or "bisection", folder=str(folder)))
            elif "seed" in r:
                random.append(r)
    return rows, random


def random_cost(random: list[dict]) -> tuple[float, set] | None:
    """CPU s of the full preset's random tasks on MuJoCo (each at its mode's measured mean CPU
    per task; a mode not measured at the costliest measured one); the same for both searches."""
    per: dict[str, list[float]] = {}
    for r in random:
        if r.get("engine") == "mujoco":
            per.setdefault(r["mode"], []).append(r["cpu_s"])
    if not per:
        return None
    mean = {m: statistics.fmean(v) for m, v in per.items()}
    tasks = preset("full").random_tasks()
    missing = {t["mode"] for t in tasks} - set(mean)
    return sum(mean.get(t["mode"], max(mean.values())) for t in tasks), missing


def falls_unpushed(rows: list[dict]) -> dict[tuple, tuple[int, list[float]]]:
    """Per (engine, generator, mode, terrain) whose unpushed walk fell: the earliest phase it
    fell at (an index of ``PHASES``) and the CPU s of each such group. The unpushed walk is the
    same at every phase, so it falls before the window of every later phase too."""
    out: dict[tuple, tuple[int, list[float]]] = {}
    for r in rows:
        if r["status"] == "unpushed_fails" and "group_cpu_s" in r and r["phase"] in PHASES:
            k = (r["engine"], r["generator"], r["mode"], r["terrain"])
            first, cpu = out.get(k, (len(PHASES), []))
            out[k] = (min(first, PHASES.index(r["phase"])), [*cpu, r["group_cpu_s"]])
    return out


def costs(rows: list[dict]) -> dict[tuple, dict[str, list]]:
    """Per (search, engine, mode, terrain): ``cells`` CPU s and ``walks`` of each searched cell,
    ``heads`` CPU s of each group's lead-in, ``groups`` each group's CPU s for 8 directions
    (lead-in + 8 x its cells' mean). A group that falls unpushed runs no search: its search is
    ``"either"`` (it costs the same under both)."""
    out: dict[tuple, dict[str, list]] = {}
    groups: dict[tuple, list[dict]] = {}
    for r in rows:
        k = (r["search"], r["generator"], r["mode"], r["terrain"], r["phase"], r["folder"])
        groups.setdefault(k, []).append(r)
    for (search, _, m, t, _, _), rs in groups.items():
        if rs[0]["status"] == "unpushed_fails":
            search = "either"
        d = out.setdefault((search, rs[0]["engine"], m, t),
                           {"cells": [], "walks": [], "heads": [], "groups": []})  # fmt: skip
        cs = [r["cpu_s"] for r in rs if r["walks"]]
        d["cells"] += cs
        d["walks"] += [r["walks"] for r in rs if r["walks"]]
        for r in (r for r in rs if "group_cpu_s" in r):  # one per task: CPU minus its cells'
            head = r["group_cpu_s"] - sum(x["cpu_s"] for x in rs)
            d["heads"].append(head)
            d["groups"].append(head + (8 * statistics.fmean(cs) if cs else 0.0))
    return out


def projection(measured: dict, fails: dict, search: str) -> tuple[float, set, int] | None:
    """CPU s of the full preset's groups on MuJoCo under ``search``: each group at the mean
    8-direction cost of the groups measured on its mode and terrain; a terrain not measured at
    the mean of the mode's measured walking terrains (standing: the mode's costliest), else the
    costliest of all. Groups that fell unpushed are left out (charged as walking groups that do
    not), but for a generator, mode and terrain whose unpushed walk was measured to fall at an
    earlier or the same phase (:func:`falls_unpushed`): at that measured cost. Also the number
    of groups so charged."""
    per: dict[tuple, list[float]] = {}
    for (s, e, m, t), d in measured.items():
        if e == "mujoco" and s == search:
            per.setdefault((m, t), []).extend(d["groups"])
    if not any(s == search and e == "mujoco" for s, e, _, _ in measured):
        return None
    mean = {k: statistics.fmean(v) for k, v in per.items() if v}
    total, guessed, fell = 0.0, set(), 0
    for g in preset("full").groups():
        m, t = g["mode"], g["terrain"]
        f = fails.get(("mujoco", g["generator"], m, t))
        if f is not None and g["phase"] in PHASES and PHASES.index(g["phase"]) >= f[0]:
            total += statistics.fmean(f[1])
            fell += 1
            continue
        cost = mean.get((m, t))
        if cost is None:
            guessed.add((m, t))
            walking = [v for (mm, tt), v in mean.items() if mm == m and tt != "standing"]
            same = [v for (mm, _), v in mean.items() if mm == m]
            if t != "standing" and walking:
                cost = statistics.fmean(walking)
            else:
                cost = max(same) if same else max(mean.values())
        total += cost
    return total, guessed, fell


def agreement(rows: list[dict]) -> list[str]:
    by: dict[tuple, dict[str, dict]] = {}
    for r in rows:
        by.setdefault(tuple(r[c] for c in CELL), {})[r["search"]] = r
    pairs = [(v["bisection"], v["guided"]) for v in by.values()
             if {"bisection", "guided"} <= set(v) and v["bisection"]["walks"]]  # fmt: skip
    if not pairs:
        return []
    status = sum(p["status"] == g["status"] for p, g in pairs)
    both = [(p, g) for p, g in pairs if p["status"] == g["status"] == "bracketed"]
    overlap = sum(p["impulse_ns"] <= g["upper_ns"] and g["impulse_ns"] <= p["upper_ns"]
                  for p, g in both)  # fmt: skip
    diffs = [abs(p["impulse_ns"] - g["impulse_ns"]) for p, g in both]
    within = sum(abs(p["impulse_ns"] - g["impulse_ns"])
                 <= tolerance(max(p["impulse_ns"], g["impulse_ns"])) + 1e-12 for p, g in both)  # fmt: skip
    fb = sum(p["failed_by"] == g["failed_by"] for p, g in both)
    apart = [(p, g) for p, g in both
             if not (p["impulse_ns"] <= g["upper_ns"] and g["impulse_ns"] <= p["upper_ns"])]  # fmt: skip
    wp = statistics.fmean(p["walks"] for p, _ in pairs)
    wg = statistics.fmean(g["walks"] for _, g in pairs)
    return ["## Guided search against plain bisection, cell by cell", "",
            f"{len(pairs)} cells under both: same status in {status}; of the {len(both)} "
            f"bracketed under both, the answers `[value, upper]` overlap in {overlap}, the values "
            f"differ by at most the stopping width (max(5 %, 0.05 N s)) in {within} (largest "
            f"difference {max(diffs, default=0.0):.3f} N s), the same `failed_by` in {fb}. Walks "
            f"per cell: plain {wp:.2f}, guided {wg:.2f} ({wg / wp:.0%}).", ""] + ([
            "Answers apart: one search survived an impulse the other failed at or below, so "
            "survival is not monotone in the impulse there and each stops on another of its "
            "transitions (survived value / failed upper [N s]):", "",
            "| cell | plain | guided |", "| --- | --- | --- |"] + [
            f"| {' '.join(str(p[c]) for c in CELL)} | {p['impulse_ns']:.3f} / "
            f"{p['upper_ns']:.3f} | {g['impulse_ns']:.3f} / {g['upper_ns']:.3f} |"
            for p, g in apart] + [""] if apart else [])  # fmt: skip


def main(argv: list[str] | None = None) -> Path:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("folders", nargs="+", type=Path)
    ap.add_argument("--out", type=Path, default=Path("benchmarks/results"))
    args = ap.parse_args(argv)
    rows, random = read_rows(args.folders)
    measured, fails = costs(rows), falls_unpushed(rows)
    lines = ["# The robustness study's cost (`benchmarks/robustness_cost.py`)", "",
             f"Machine: {os.cpu_count()} cores, shared with other work (load average "
             f"{os.getloadavg()[0]:.1f} when this was written; the CPU times below are the "
             "workers' own). Folders: " + ", ".join(str(f) for f in args.folders) + ".", "",
             "| search | engine | mode | terrain | cells | walks per cell (mean, min, max) | CPU s "
             "per cell (mean, min, max) | groups | CPU s per group lead-in (mean) | CPU s per "
             "8-direction group (mean) |",
             "| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |"]  # fmt: skip
    for key in sorted(measured):
        d = measured[key]
        cs, ws, hs, gs = d["cells"], d["walks"], d["heads"] or [0.0], d["groups"] or [0.0]
        lines.append(f"| {' | '.join(key)} | {len(cs)} | "
                     + (f"{statistics.fmean(ws):.2f}, {min(ws)}, {max(ws)} | "
                        f"{statistics.fmean(cs):.2f}, {min(cs):.2f}, {max(cs):.2f}"
                        if cs else "- | -")
                     + f" | {len(d['heads'])} | {statistics.fmean(hs):.2f} | "
                       f"{statistics.fmean(gs):.1f} |")  # fmt: skip
    lines.append("")
    for search in ("bisection", "guided"):
        sims = [r["sim_s"] for r in rows if r["search"] == search and r["walks"]]
        ws = [r["walks"] for r in rows if r["search"] == search and r["walks"]]
        if ws:
            lines.append(f"- {search}: walks per searched cell mean {statistics.fmean(ws):.2f} "
                         f"(min {min(ws)}, max {max(ws)}), simulated time per cell mean "
                         f"{statistics.fmean(sims):.1f} s.")  # fmt: skip
    lines.append("")
    lines += agreement(rows)
    full = preset("full")
    rc = random_cost(random)
    if rc is not None:
        lines += [f"Random sets ({len(full.random_tasks())} tasks of 8 walks, the same under both "
                  f"searches): {len(random)} measured, {statistics.fmean(r['cpu_s'] for r in random):.1f} "
                  f"CPU s per task; the full preset's project to {rc[0] / 2 / 60:.1f} min on 2 "
                  "workers" + (f" (modes not measured, at the costliest: {sorted(rc[1])})"
                               if rc[1] else "") + ".", ""]  # fmt: skip
    for search in ("bisection", "guided"):
        proj = projection(measured, fails, search)
        if proj is None:
            continue
        total, guessed, fell = proj
        extra = (f"; with the random sets {(total + rc[0]) / 2 / 60:.0f} min" if rc
                 else ", plus the random sets")  # fmt: skip
        lines += [f"Projection, {search}, full preset ({len(full.cells())} cells, "
                  f"{len(full.groups())} groups) on MuJoCo with 2 workers: {total / 2 / 60:.0f} "
                  "min of a free machine for the table (each group at its mode and terrain's measured "
                  f"CPU per group; {fell} groups whose unpushed walk was measured to fall at "
                  "their cost" + (f"; not measured, taken from the mode's other terrains: "
                                     f"{sorted(guessed)}" if guessed else "") + f"){extra}.", ""]  # fmt: skip
    out = args.out / "robustness_cost.md"
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text("\n".join(lines))
    print(out.read_text())
    return out


if __name__ == "__main__":
    main()
