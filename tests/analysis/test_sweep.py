"""Sweeps: grids, the same table on every executor, resume after an interrupt, whole rows only."""

from __future__ import annotations

import csv
import json

import pytest

from analysis.runs import TIMING_COLUMNS, PlanSettings, execute_with_traces
from analysis.sweep import (
    CSV,
    JOURNAL,
    Journal,
    ProcessExecutor,
    SerialExecutor,
    grid_specs,
    parse_grid,
    read_journal,
    read_table,
    run_sweep,
)
from zmpbench.errors import ParameterError, ValidationError

SHORT = PlanSettings(n_steps=1, initial_rest=0.5, final_rest=0.5)
GENS = ["convolution_sum", "linear_mpc"]
GRID = {"max_jerk": ["15", "30"], "param.horizon": ["8", "16"]}


def specs():
    return grid_specs(GENS, grid=GRID, plan=SHORT)


def comparable(rows):
    """Rows sorted by key without the machine's timings."""
    return sorted(
        ({k: v for k, v in r.items() if k not in TIMING_COLUMNS} for r in rows),
        key=lambda r: r["key"],
    )


def test_parse_grid():
    assert parse_grid(["max_jerk=10, 20", "param.horizon=16"]) == {
        "max_jerk": ["10", "20"],
        "param.horizon": ["16"],
    }
    with pytest.raises(ParameterError, match="NAME=VALUE"):
        parse_grid(["max_jerk"])
    with pytest.raises(ParameterError, match="each axis once"):
        parse_grid(["dt=0.05", "dt=0.01"])


def test_grid_applies_generator_axes_only_where_they_exist():
    s = specs()
    # convolution_sum has no horizon: 2 jerk bounds; linear_mpc: 2 x 2
    assert sum(x.generator == "convolution_sum" for x in s) == 2
    assert sum(x.generator == "linear_mpc" for x in s) == 4
    assert len({x.key for x in s}) == 6
    assert {dict(x.params)["horizon"] for x in s if x.generator == "linear_mpc"} == {8, 16}
    assert {x.plan.max_jerk for x in s} == {15.0, 30.0}


@pytest.mark.parametrize(
    "grid, match",
    [
        ({"max_jerkk": ["1"]}, "max_jerkk"),
        ({"param.nope": ["1"]}, "nope"),
        ({"param.preview_control.horizon": ["1"]}, "preview_control"),
        ({"max_jerk": ["-1"]}, r"plan\.max_jerk = -1"),
        ({"param.horizon": ["0"]}, r"horizon = 0.*\[1, 2000\]"),
        ({"max_jerk": ["0.5"]}, "Eq. 9"),  # no positive ZMP speed: checked before any run
    ],
)
def test_bad_grids_fail_before_running(grid, match):
    with pytest.raises(ValidationError, match=match):
        grid_specs(GENS, grid=grid, plan=SHORT)


def test_same_table_on_every_executor(tmp_path):
    """Serial, a process pool and a Dask LocalCluster give equal tables (timings aside)."""
    from distributed import Client, LocalCluster

    from analysis.sweep import DaskExecutor

    s = specs()
    tables = {}
    for name, ex in [("serial", SerialExecutor()), ("process", ProcessExecutor(2))]:
        run_sweep(s, tmp_path / name, ex, progress=False)
        ex.close()
        tables[name] = read_table(tmp_path / name)
    with (
        LocalCluster(
            n_workers=2, processes=True, threads_per_worker=1, dashboard_address=None
        ) as cluster,
        Client(cluster) as client,
    ):
        ex = DaskExecutor(client)
        assert ex.workers == 2
        run_sweep(s, tmp_path / "dask", ex, progress=False)
        tables["dask"] = read_table(tmp_path / "dask")
    assert len(tables["serial"]) == len(s)
    assert comparable(tables["process"]) == comparable(tables["serial"])
    assert comparable(tables["dask"]) == comparable(tables["serial"])
    # the table follows the specs' order whichever executor finished first
    for rows in tables.values():
        assert [r["key"] for r in rows] == [x.key for x in s]


CALLS: list[str] = []


def interrupting_run(spec):
    """Runs like execute_with_traces, but Ctrl-C arrives during the third run."""
    if len(CALLS) == 2:
        raise KeyboardInterrupt
    CALLS.append(spec.key)
    return execute_with_traces(spec)


def counting_run(spec):
    CALLS.append(spec.key)
    return execute_with_traces(spec)


def _no_temp_files(folder):
    return [p.name for p in folder.rglob("*") if p.name.endswith(".tmp")]


def test_interrupted_sweep_keeps_whole_rows_and_resumes(tmp_path):
    s = specs()
    CALLS.clear()
    with pytest.raises(KeyboardInterrupt):
        run_sweep(s, tmp_path, SerialExecutor(), run=interrupting_run, progress=False)
    lines = (tmp_path / JOURNAL).read_text().splitlines()
    assert len(lines) == 2 and all(json.loads(line)["key"] in CALLS for line in lines)
    with open(tmp_path / CSV, newline="") as fh:
        assert [r["key"] for r in csv.DictReader(fh)] == [x.key for x in s if x.key in CALLS]
    assert len(read_table(tmp_path)) == 2
    assert _no_temp_files(tmp_path) == []
    done_first = list(CALLS)

    CALLS.clear()
    out = run_sweep(s, tmp_path, SerialExecutor(), run=counting_run, progress=False)
    assert out.skipped == 2 and out.executed == len(s) - 2
    assert sorted(CALLS) == sorted(x.key for x in s if x.key not in done_first)
    assert sorted(read_journal(tmp_path / JOURNAL)) == sorted(x.key for x in s)
    assert [r["key"] for r in read_table(tmp_path)] == [x.key for x in s]

    CALLS.clear()
    again = run_sweep(s, tmp_path, SerialExecutor(), run=counting_run, progress=False)
    assert CALLS == [] and again.executed == 0
    assert comparable(again.rows) == comparable(out.rows)


def test_a_torn_journal_line_is_dropped_and_rerun(tmp_path):
    s = specs()[:3]
    run_sweep(s, tmp_path, SerialExecutor(), progress=False)
    path = tmp_path / JOURNAL
    data = path.read_bytes().splitlines(keepends=True)
    path.write_bytes(b"".join(data[:2]) + data[2][: len(data[2]) // 2])  # crash mid-write
    assert len(read_journal(path)) == 2
    CALLS.clear()
    run_sweep(s, tmp_path, SerialExecutor(), run=counting_run, progress=False)
    assert CALLS == [s[2].key]  # serial: the journal lines follow the specs
    assert all(json.loads(line) for line in path.read_text().splitlines())
    assert len(read_journal(path)) == 3


def test_journal_lines_are_whole_json(tmp_path):
    with Journal(tmp_path / "j.jsonl") as j:
        j.append({"key": "a", "x": float("nan"), "y": 1.5})
    assert json.loads((tmp_path / "j.jsonl").read_text()) == {"key": "a", "x": None, "y": 1.5}


def test_every_column_appears_once_in_the_tables(tmp_path):
    """``terrain`` is an identity column and the prefix of ``terrain.<name>``: once in the CSV,
    whether the runs have terrain parameters or not (a compare on every terrain, a sweep)."""
    from analysis.sweep import table_columns, write_tables

    rows = [
        {"key": "a", "generator": "g", "terrain": "flat", "mode": "model", "shape": "linear"},
        {"key": "b", "generator": "g", "terrain": "rough", "terrain.seed": 1, "plan.dt": 0.05},
    ]
    cols = table_columns(rows)
    assert len(cols) == len(set(cols)) and cols[:4] == ["key", "generator", "terrain", "mode"]
    write_tables(rows, tmp_path)
    with open(tmp_path / CSV, newline="") as fh:
        header = next(csv.reader(fh))
    assert len(header) == len(set(header)) and header.count("terrain") == 1
    assert [r["terrain.seed"] for r in read_table(tmp_path)] == [None, 1]


def test_any_walk_setting_is_a_grid_axis():
    """sim.<part>.<field> axes (and the flat names of earlier versions) vary the walk settings of
    sim runs: one spec per value, each recording its value, with distinct keys."""
    from analysis.sweep import grid_specs

    specs = grid_specs(
        ["convolution_sum"], grid={"sim.swing.height": ["0.015", "0.03"],
                                   "sim.feedback.estimator": ["kinematic", "ground_truth"]},
        mode="sim",
    )  # fmt: skip
    assert len(specs) == 4 and len({s.key for s in specs}) == 4
    assert {(s.sim.swing.height, s.sim.feedback.estimator) for s in specs} == {
        (h, e) for h in (0.015, 0.03) for e in ("kinematic", "ground_truth")
    }
    assert {s.identity()["sim.swing.height"] for s in specs} == {0.015, 0.03}
    flat = grid_specs(["convolution_sum"], grid={"sim.swing_height": ["0.015"]}, mode="sim")
    assert flat[0].sim == specs[0].sim.replace({"feedback.estimator": "kinematic"})
    with pytest.raises(ParameterError, match="sim.swing.heigth"):
        grid_specs(["convolution_sum"], grid={"sim.swing.heigth": ["0.1"]}, mode="sim")
    with pytest.raises(ParameterError, match="swing.height"):
        grid_specs(["convolution_sum"], grid={"sim.swing.height": ["1.5"]}, mode="sim")
