"""Running a study (:func:`run_study`): tasks on a sweep executor, rows journalled as each task
finishes (``runs.jsonl``, the sweep's journal), so an interrupted study resumes and a finished one
does no work again; then the tables (``bisection.csv/.parquet``, ``random.csv/.parquet``,
``random_summary.csv``) and the report (:mod:`analysis.robustness.report`).

``study.json`` holds the configuration; a folder holding another configuration's study is
refused (its rows would be taken for this one's).
"""

from __future__ import annotations

import dataclasses
import json
import os
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from analysis.robustness.cells import StudyConfig, cell_key
from analysis.sweep import Journal, read_journal, to_parquet_bytes
from analysis.tables import atomic_write_bytes, to_csv
from zmpbench.errors import ParameterError

JOURNAL = "runs.jsonl"
CONFIG = "study.json"


@dataclass
class StudyOutcome:
    """What :func:`run_study` did: the rows (bisection, random), how many cells it ran now and
    found done, the files written."""

    bisection: list[dict[str, Any]]
    random: list[dict[str, Any]]
    executed: int
    skipped: int
    paths: list[Path]


def run_task(task: tuple[str, Any]) -> list[dict[str, Any]]:
    """One executor task: ``("bisect", (config, group, directions))`` or ``("random", (config,
    item))``."""
    kind, payload = task
    if kind == "bisect":
        from analysis.robustness.walks import run_group

        return run_group(payload)
    from analysis.robustness.random_sets import run_random

    return run_random(payload)


def config_doc(config: StudyConfig) -> dict[str, Any]:
    """The configuration as ``study.json`` holds it; ``generator_params`` only when set (the
    studies written before it existed hold the same document)."""
    doc = json.loads(json.dumps(dataclasses.asdict(config)))
    if not doc["generator_params"]:
        del doc["generator_params"]
    return doc


def plan_tasks(config: StudyConfig, done: dict[str, Any]) -> tuple[list, int, int]:
    """The tasks still to run, the cells they hold and the cells already done."""
    tasks, todo, skipped = [], 0, 0
    for group in config.groups():
        dirs = tuple(d for d in config.directions
                     if cell_key(dict(group, direction_deg=d)) not in done)  # fmt: skip
        skipped += len(config.directions) - len(dirs)
        if dirs:
            tasks.append(("bisect", (config, group, dirs)))
            todo += len(dirs)
    for item in config.random_tasks():
        if cell_key(item) in done:
            skipped += 1
        else:
            tasks.append(("random", (config, item)))
            todo += 1
    return tasks, todo, skipped


def run_study(
    config: StudyConfig,
    out: str | os.PathLike[str],
    executor: Any = None,
    progress: bool | None = None,
    report: bool = True,
) -> StudyOutcome:
    """Run ``config`` into folder ``out`` (module docstring); ``executor`` default: a process
    pool (:func:`analysis.sweep_executors.make_executor`); ``progress``: a tqdm bar on stderr
    (default when stderr is a terminal)."""
    import sys

    from tqdm import tqdm

    from analysis.sweep_executors import make_executor

    if not isinstance(config, StudyConfig):
        raise ParameterError("config", config, "a StudyConfig")
    folder = Path(out)
    folder.mkdir(parents=True, exist_ok=True)
    doc = config_doc(config)
    cfg_path = folder / CONFIG
    if cfg_path.exists():
        old = json.loads(cfg_path.read_text())
        if old != doc:
            raise ParameterError("out", str(folder), "an empty folder or one holding this "
                                 "configuration's study (study.json differs)")  # fmt: skip
    else:
        atomic_write_bytes(cfg_path, json.dumps(doc, indent=1).encode())
    done = read_journal(folder / JOURNAL)
    tasks, todo, skipped = plan_tasks(config, done)
    executed = 0
    if tasks:
        own = executor is None
        executor = make_executor("process") if own else executor
        show = progress if progress is not None else sys.stderr.isatty()
        bar = tqdm(total=todo + skipped, initial=skipped, unit="cell", disable=not show,
                   dynamic_ncols=True)  # fmt: skip
        try:
            with Journal(folder / JOURNAL) as journal:
                for rows in executor.imap_unordered(run_task, tasks):
                    for row in rows:
                        journal.append(row)
                        done[row["key"]] = row
                    executed += len(rows)
                    bar.update(len(rows))
        finally:
            bar.close()
            if own:
                executor.close()
    keys = [cell_key(c) for c in config.cells()]
    bis = [done[k] for k in keys if k in done]
    rnd = [done[cell_key(i)] for i in config.random_tasks() if cell_key(i) in done]
    paths = write_tables(folder, bis, rnd)
    if report:
        from analysis.robustness.report import write_report

        paths += write_report(folder, config, bis, rnd)
    return StudyOutcome(bis, rnd, executed, skipped, paths)


def _columns(rows: list[dict[str, Any]]) -> list[str]:
    seen: dict[str, None] = {}
    for r in rows:
        for k in r:
            seen.setdefault(k, None)
    return list(seen)


def write_tables(folder: Path, bis: list, rnd: list) -> list[Path]:
    from analysis.robustness.random_sets import summarise

    paths = []
    for name, rows in (("bisection", bis), ("random", rnd), ("random_summary", summarise(rnd))):
        if not rows:
            continue
        cols = _columns(rows)
        paths.append(atomic_write_bytes(folder / f"{name}.csv", to_csv(rows, cols).encode()))
        paths.append(atomic_write_bytes(folder / f"{name}.parquet", to_parquet_bytes(rows, cols)))
    return paths
