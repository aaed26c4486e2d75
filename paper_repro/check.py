"""Do the committed figures equal what the code produces? Regenerate and compare every number.

``python -m paper_repro.check [--figures fig2 fig9 ...] [--against DIR] [--tolerance T]
[--workers N]`` runs each ``python -m paper_repro.figN --out TMP`` (default: every figure, in a
temporary folder that is deleted afterwards) and compares ``TMP/figN.json`` with the committed
``DIR/figN.json`` (default ``figures/``, relative to the working directory like the scripts):
every number within ``T`` (default 1e-9: ``|a - b| <= T * max(1, |a|, |b|)``; ``0``: exact), every
other value exactly, wall time and the machine ignored (:mod:`analysis.json_check`). It prints
the differing keys and exits with 1 when a figure differs or its script fails, 0 when all agree.
The PNG and SVG files are not compared (they follow from the JSON's numbers and the matplotlib
build).
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
import tempfile
import time
from collections.abc import Sequence
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

from analysis.json_check import TOLERANCE, differences, report
from paper_repro._common import DEFAULT_OUT
from paper_repro.commands import figure_modules


def regenerate(name: str, out: Path) -> tuple[subprocess.CompletedProcess, float]:
    """``python -m paper_repro.<name> --out <out>`` in a fresh interpreter; (result, seconds)."""
    t0 = time.perf_counter()
    res = subprocess.run(
        [sys.executable, "-m", f"paper_repro.{name}", "--out", str(out)],
        capture_output=True,
        text=True,
    )
    return res, time.perf_counter() - t0


def compare_figure(name: str, produced: Path, committed: Path, tol: float = TOLERANCE) -> list[str]:
    """The differences between ``committed/<name>.json`` and ``produced/<name>.json``."""
    want, got = committed / f"{name}.json", produced / f"{name}.json"
    if not want.exists():
        return [f"{want} is not committed"]
    if not got.exists():
        return [f"{got} was not written"]
    return differences(
        json.loads(want.read_text(encoding="utf-8")), json.loads(got.read_text(encoding="utf-8")),
        tol,
    )  # fmt: skip


def main(argv: Sequence[str] | None = None) -> int:
    """Regenerate and compare (module docstring); returns the exit code."""
    known = figure_modules()
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--figures", nargs="+", choices=known, default=known, metavar="FIG",
                    help=f"figures to check (default: all of {' '.join(known)})")  # fmt: skip
    ap.add_argument("--against", type=Path, default=DEFAULT_OUT,
                    help=f"folder of the committed JSON files (default {DEFAULT_OUT}/)")  # fmt: skip
    ap.add_argument("--tolerance", type=float, default=TOLERANCE,
                    help="T of |a - b| <= T * max(1, |a|, |b|) (default 1e-9; 0: exact)")  # fmt: skip
    ap.add_argument("--workers", type=int, default=1,
                    help="figure scripts run at the same time (default 1)")  # fmt: skip
    args = ap.parse_args(argv)
    if args.tolerance < 0 or args.workers < 1:
        ap.error("--tolerance must be >= 0 and --workers >= 1")
    failed = []
    with tempfile.TemporaryDirectory(prefix="paper_repro_check_") as tmp:
        out = Path(tmp)
        with ThreadPoolExecutor(max_workers=args.workers) as pool:
            runs = {n: pool.submit(regenerate, n, out) for n in args.figures}
            for name, fut in runs.items():
                res, seconds = fut.result()
                if res.returncode != 0:
                    failed.append(name)
                    print(f"{name}: python -m paper_repro.{name} failed ({res.returncode}):\n"
                          f"{res.stderr.strip()}", flush=True)  # fmt: skip
                    continue
                diffs = compare_figure(name, out, args.against, args.tolerance)
                if diffs:
                    failed.append(name)
                print(report(name, diffs, note=f"({seconds:.0f} s)"), flush=True)
    if failed:
        print(f"differ from {args.against}/: {', '.join(failed)} (regenerate with "
              f"python -m paper_repro.<name> and commit, or fix the code)")  # fmt: skip
        return 1
    print(f"{len(args.figures)} figure(s) equal to {args.against}/ (tolerance {args.tolerance:g})")
    return 0


if __name__ == "__main__":
    sys.exit(main())
