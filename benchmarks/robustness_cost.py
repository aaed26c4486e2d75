"""What the robustness study costs: per-cell CPU and simulated time from the journals of study
folders (``zmpbench robustness ... --out DIR``), and the projection of the full preset's table on
2 workers.

Run ``python benchmarks/robustness_cost.py DIR [DIR ...] [--out benchmarks/results]``; writes
``robustness_cost.md``. CPU time (``time.process_time`` in the worker) is what the projection
uses: other processes on a shared machine inflate wall time, not CPU time. A group's lead-in (the
unpushed walk up to the onset, its snapshot and the unpushed window) is counted in its cells'.
"""

from __future__ import annotations

import argparse
import os
import statistics
from pathlib import Path

from analysis.robustness.cells import preset
from analysis.sweep import read_journal


def main(argv: list[str] | None = None) -> Path:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("folders", nargs="+", type=Path)
    ap.add_argument("--out", type=Path, default=Path("benchmarks/results"))
    args = ap.parse_args(argv)
    cells: dict[tuple[str, str, str], list[float]] = {}  # CPU s of each bisected cell
    heads: dict[tuple[str, str, str], list[float]] = {}  # CPU s of each group's lead-in
    walks, sims = [], []
    for folder in args.folders:
        rows = [r for r in read_journal(folder / "runs.jsonl").values() if "phase" in r]
        groups: dict[tuple, list[dict]] = {}
        for r in rows:
            groups.setdefault((r["generator"], r["mode"], r["terrain"], r["phase"]), []).append(r)
        for (_, m, t, _), rs in groups.items():
            kind = "standing" if t == "standing" else "walking"
            if rs[0]["status"] == "unpushed_fails":
                kind = "walking, fails unpushed"
            key = (rs[0]["engine"], m, kind)
            first = [r for r in rs if "group_cpu_s" in r]
            if first:  # the rows of one task: its CPU minus its cells' is the lead-in
                task = [r for r in rs if r.get("onset_s") == first[0].get("onset_s")]
                heads.setdefault(key, []).append(
                    first[0]["group_cpu_s"] - sum(r["cpu_s"] for r in task)
                )
            cells.setdefault(key, []).extend(r["cpu_s"] for r in rs if r["walks"])
            walks += [r["walks"] for r in rs if r["walks"]]
            sims += [r["sim_s"] for r in rs if r["walks"]]
    lines = ["# The robustness study's cost (`benchmarks/robustness_cost.py`)", "",
             f"Machine: {os.cpu_count()} cores, shared with other work (load average "
             f"{os.getloadavg()[0]:.1f} when this was written; the CPU times below are the "
             "workers' own). Folders: " + ", ".join(str(f) for f in args.folders) + ".", "",
             "| engine | mode, kind | cells | CPU s per cell (mean, min, max) | groups | CPU s "
             "per group lead-in (mean) | CPU s per 8-direction group |",
             "| --- | --- | --- | --- | --- | --- | --- |"]  # fmt: skip
    per_group = {}
    for key in sorted(set(cells) | set(heads)):
        cs, hs = cells.get(key, []), heads.get(key, [0.0])
        c = statistics.fmean(cs) if cs else 0.0
        per_group[key] = statistics.fmean(hs) + 8 * c
        lines.append(f"| {key[0]} | {key[1]}, {key[2]} | {len(cs)} | "
                     + (f"{c:.2f}, {min(cs):.2f}, {max(cs):.2f}" if cs else "-")
                     + f" | {len(hs)} | {statistics.fmean(hs):.2f} | {per_group[key]:.1f} |")  # fmt: skip
    if walks:
        lines += ["", f"Walks per bisected cell: mean {statistics.fmean(walks):.1f} (min "
                  f"{min(walks)}, max {max(walks)}); simulated time per cell: mean "
                  f"{statistics.fmean(sims):.1f} s.", ""]  # fmt: skip
    full = preset("full")
    mj = {k: v for k, v in per_group.items() if k[0] == "mujoco" and "fails" not in k[2]}
    if mj:
        total, guessed = 0.0, set()
        for g in full.groups():
            kind = "standing" if g["terrain"] == "standing" else "walking"
            cost = mj.get(("mujoco", g["mode"], kind))
            if cost is None:  # not measured: the mode's costliest measured group, else the max
                same = [v for (e, m, k), v in mj.items() if m == g["mode"]]
                cost = max(same) if same else max(mj.values())
                guessed.add((g["mode"], kind))
            total += cost
        lines += [f"Projection, full preset ({len(full.cells())} cells, {len(full.groups())} "
                  f"groups) on MuJoCo with 2 workers: {total / 2 / 60:.0f} min of a free machine "
                  "(each group at its mode's measured CPU per group"
                  + (f"; not measured, taken from the same mode's other kind: "
                     f"{sorted(guessed)}" if guessed else "") + "), plus the random sets.", ""]  # fmt: skip
    out = args.out / "robustness_cost.md"
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text("\n".join(lines))
    print(out.read_text())
    return out


if __name__ == "__main__":
    main()
