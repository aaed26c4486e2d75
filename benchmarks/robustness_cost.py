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

CELL = ("generator", "mode", "terrain", "phase", "direction_deg")


def read_rows(folders: list[Path]) -> list[dict]:
    rows = []
    for folder in folders:
        for r in read_journal(folder / "runs.jsonl").values():
            if "phase" in r:
                rows.append(dict(r, search=r.get("search") or "bisection"))
    return rows


def costs(rows: list[dict]) -> tuple[dict, dict, dict]:
    """Per (search, engine, mode, kind): CPU s of each searched cell, CPU s of each group's
    lead-in, walks of each searched cell."""
    cells: dict[tuple, list[float]] = {}
    heads: dict[tuple, list[float]] = {}
    walks: dict[tuple, list[int]] = {}
    groups: dict[tuple, list[dict]] = {}
    for r in rows:
        k = (r["search"], r["generator"], r["mode"], r["terrain"], r["phase"], r["onset_s"])
        groups.setdefault(k, []).append(r)
    for (search, _, m, t, _, _), rs in groups.items():
        kind = "standing" if t == "standing" else "walking"
        if rs[0]["status"] == "unpushed_fails":
            kind = "walking, fails unpushed"
        key = (search, rs[0]["engine"], m, kind)
        for r in (r for r in rs if "group_cpu_s" in r):  # one per task: CPU minus its cells'
            heads.setdefault(key, []).append(r["group_cpu_s"] - sum(x["cpu_s"] for x in rs))
        cells.setdefault(key, []).extend(r["cpu_s"] for r in rs if r["walks"])
        walks.setdefault(key, []).extend(r["walks"] for r in rs if r["walks"])
    return cells, heads, walks


def projection(per_group: dict, search: str) -> tuple[float, set] | None:
    """CPU s of the full preset's groups on MuJoCo under ``search`` (each group at its mode's
    measured CPU per 8-direction group; one not measured at the same mode's costliest kind)."""
    mj = {k[2:]: v for k, v in per_group.items()
          if k[:2] == (search, "mujoco") and "fails" not in k[3]}  # fmt: skip
    if not mj:
        return None
    total, guessed = 0.0, set()
    for g in preset("full").groups():
        kind = "standing" if g["terrain"] == "standing" else "walking"
        cost = mj.get((g["mode"], kind))
        if cost is None:
            same = [v for (m, _), v in mj.items() if m == g["mode"]]
            cost = max(same) if same else max(mj.values())
            guessed.add((g["mode"], kind))
        total += cost
    return total, guessed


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
    wp = statistics.fmean(p["walks"] for p, _ in pairs)
    wg = statistics.fmean(g["walks"] for _, g in pairs)
    return ["## Guided search against plain bisection, cell by cell", "",
            f"{len(pairs)} cells under both: same status in {status}; of the {len(both)} "
            f"bracketed under both, the answers `[value, upper]` overlap in {overlap}, the values "
            f"differ by at most the stopping width (max(5 %, 0.05 N s)) in {within} (largest "
            f"difference {max(diffs, default=0.0):.3f} N s), the same `failed_by` in {fb}. Walks "
            f"per cell: plain {wp:.2f}, guided {wg:.2f} ({wg / wp:.0%}).", ""]  # fmt: skip


def main(argv: list[str] | None = None) -> Path:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("folders", nargs="+", type=Path)
    ap.add_argument("--out", type=Path, default=Path("benchmarks/results"))
    args = ap.parse_args(argv)
    rows = read_rows(args.folders)
    cells, heads, walks = costs(rows)
    lines = ["# The robustness study's cost (`benchmarks/robustness_cost.py`)", "",
             f"Machine: {os.cpu_count()} cores, shared with other work (load average "
             f"{os.getloadavg()[0]:.1f} when this was written; the CPU times below are the "
             "workers' own). Folders: " + ", ".join(str(f) for f in args.folders) + ".", "",
             "| search | engine | mode, kind | cells | walks per cell (mean, min, max) | CPU s "
             "per cell (mean, min, max) | groups | CPU s per group lead-in (mean) | CPU s per "
             "8-direction group |", "| --- | --- | --- | --- | --- | --- | --- | --- | --- |"]  # fmt: skip
    per_group = {}
    for key in sorted(set(cells) | set(heads)):
        cs, hs, ws = cells.get(key, []), heads.get(key, [0.0]), walks.get(key, [])
        c = statistics.fmean(cs) if cs else 0.0
        per_group[key] = statistics.fmean(hs) + 8 * c
        lines.append(f"| {key[0]} | {key[1]} | {key[2]}, {key[3]} | {len(cs)} | "
                     + (f"{statistics.fmean(ws):.2f}, {min(ws)}, {max(ws)} | "
                        f"{c:.2f}, {min(cs):.2f}, {max(cs):.2f}" if cs else "- | -")
                     + f" | {len(hs)} | {statistics.fmean(hs):.2f} | {per_group[key]:.1f} |")  # fmt: skip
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
    for search in ("bisection", "guided"):
        proj = projection(per_group, search)
        if proj is None:
            continue
        total, guessed = proj
        lines += [f"Projection, {search}, full preset ({len(full.cells())} cells, "
                  f"{len(full.groups())} groups) on MuJoCo with 2 workers: {total / 2 / 60:.0f} "
                  "min of a free machine (each group at its mode's measured CPU per group"
                  + (f"; not measured, taken from the same mode's other kind: "
                     f"{sorted(guessed)}" if guessed else "") + "), plus the random sets.", ""]  # fmt: skip
    out = args.out / "robustness_cost.md"
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text("\n".join(lines))
    print(out.read_text())
    return out


if __name__ == "__main__":
    main()
