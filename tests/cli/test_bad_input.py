"""Bad input on the command line: every option of every subcommand, each class of bad value.

Each case runs ``zmpbench`` in this process (:func:`analysis.cli.main`) from an empty working
folder and asserts: exit code 2, exactly one line on stderr that names the option, no
traceback, and nothing written anywhere (no file, no empty folder). Classes: wrong type, NaN and
infinities, out of range, huge, empty, and paths that are a file, a directory, missing,
unreadable, binary, a pipe, too large. ``docs/bad-input.md`` lists the checks and the caps.
"""

from __future__ import annotations

import json
import os
import sys
from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from analysis.cli import PLAN_OPTIONS, SIM_OPTIONS, main

QUICK = ["--no-plots", "--quiet"]
RUN = ["run", "convolution_sum", "--mode", "model", "--steps", "1", *QUICK]
SIM_RUN = ["run", "convolution_sum", "--mode", "sim", "--steps", "1", *QUICK]
COMPARE = ["compare", "-g", "convolution_sum", "-t", "flat", "--shapes", "linear", "--mode",
           "model", "--executor", "serial", "--steps", "1", *QUICK]  # fmt: skip
SWEEP = ["sweep", "-g", "convolution_sum", "--grid", "max_jerk=20", "--executor", "serial",
         "--steps", "1", *QUICK]  # fmt: skip
SWEEP_NO_GRID = SWEEP[:3] + SWEEP[5:]
FIGURES = ["figures", "--only", "fig2"]
LADDER = ["ladder", "-g", "smoothed_reference", "--modes", "open_loop", "--axes", "duration",
          "--durations", "1.0", "--steps", "2", "--executor", "serial", "--quiet"]  # fmt: skip
BASES = {"run": RUN, "compare": COMPARE, "sweep": SWEEP}

#: Per walk option: values of each class that apply (wrong type, NaN/inf, out of range, huge,
#: empty). Every one must be refused by run, compare and sweep alike.
WALK_BAD = {
    "--steps": ["abc", "1.5", "nan", "inf", "0", "-3", "1000000000", ""],
    "--step-length": ["abc", "nan", "inf", "-inf", "-2", "1e300", ""],
    "--step-width": ["abc", "nan", "inf", "0", "-0.1", "1e300", ""],
    "--step-duration": ["abc", "nan", "inf", "0", "-1", "1e300", ""],
    "--dsp-duration": ["abc", "nan", "inf", "-0.1", "1.5", "1e300", ""],
    "--max-jerk": ["abc", "nan", "inf", "0", "-20", "1e300", ""],
    "--max-com-speed": ["abc", "nan", "inf", "-0.2", "1e300", ""],
    "--dt": ["abc", "nan", "inf", "0", "-0.05", "10", "1e-9", "1e300", ""],
    "--com-height": ["abc", "nan", "inf", "0", "-0.2", "1e-300", "1e300", ""],
    "--initial-rest": ["abc", "nan", "inf", "-1", "1e300", ""],
    "--final-rest": ["abc", "nan", "inf", "-1", "1e9", ""],
    "--physics-dt": ["abc", "nan", "inf", "0", "10", "1e-300", ""],
    "--swing-height": ["abc", "nan", "inf", "-0.01", "1e300", ""],
    "--sensor-noise": ["abc", "nan", "inf", "-1", "1e300", ""],
}
assert set(WALK_BAD) == set(PLAN_OPTIONS) | set(SIM_OPTIONS)  # every walk option is covered

#: Options of the walk, shared by run, compare and sweep (besides WALK_BAD).
SHARED_BAD = [
    (["--mode", "walk"], "--mode"),
    (["--mode", ""], "--mode"),
    (["--seed", "abc"], "--seed"),
    (["--seed", "1.5"], "--seed"),
    (["--seed", "-1"], "--seed"),
    (["--seed", str(2**64)], "--seed"),
    (["--seed", ""], "--seed"),
    (["--set", "swing.height"], "--set"),
    (["--set", "=0.03"], "--set"),
    (["--set", "swing.heigth=0.03"], "--set"),
    (["--set", "swing.height=nan"], "--set"),
    (["--set", "swing.height=inf"], "--set"),
    (["--set", "swing.height=abc"], "--set"),
    (["--set", "swing.height=1e300"], "--set"),
    (["--set", "swing.height="], "--set"),
    (["--set", "timing.settle_time=1e9"], "--set"),
    (["--set", "feedback.mode=closed"], "--set"),
    (["--param", "truncation"], "--param"),
    (["--param", "=3"], "--param"),
    (["--param", "nope=3"], "--param"),
    (["--param", "tail_tolerance=abc"], "--param"),
    (["--param", "tail_tolerance=nan"], "--param"),
    (["--param", "tail_tolerance=inf"], "--param"),
    (["--param", "tail_tolerance=-1"], "--param"),
    (["--param", "tail_tolerance="], "--param"),
    (["--param", "linear_mpc.horizon=3"], "--param"),  # a generator not being run
    (["--metrics", "nope"], "--metrics"),
    (["--metrics", ""], "--metrics"),
    (["--metrics", ","], "--metrics"),
    (["--params-file", ""], "--params-file"),
    (["--params-file", "{missing}.toml"], "--params-file"),
    (["--params-file", "{folder}"], "--params-file"),
    (["--params-file", "{bin_toml}"], "--params-file"),
    (["--params-file", "{nul_yaml}"], "--params-file"),
    (["--params-file", "{latin1_toml}"], "--params-file"),
    (["--params-file", "{big_toml}"], "--params-file"),
    (["--params-file", "{fifo_toml}"], "--params-file"),
    (["--params-file", "{bad_yaml}"], "--params-file"),
    (["--params-file", "{bad_toml}"], "--params-file"),
    (["--params-file", "{deep_yaml}"], "--params-file"),
    (["--params-file", "{list_yaml}"], "--params-file"),
    (["--params-file", "{intkey_yaml}"], "--params-file"),
    (["--params-file", "{json}"], "--params-file"),
    (["--params-file", "{moon_toml}"], "--params-file"),
    (["--params-file", "{plan_field_toml}"], "--params-file"),
    (["--params-file", "{plan_huge_toml}"], "--params-file"),
    (["--params-file", "{plan_nan_yaml}"], "--params-file"),
    (["--params-file", "{walk_nan_toml}"], "--params-file"),
    (["--params-file", "{report_toml}"], "--params-file"),
    (["--params-file", "{param_inf_toml}"], "--params-file"),
    (["--out", ""], "--out"),
    (["--out", "{plainfile}"], "--out"),
    (["--out", "{plainfile}/sub"], "--out"),
    (["--out", "a\0b"], "--out"),
    (["--quiet=yes"], "--quiet"),
    (["--no-plots=1"], "--no-plots"),
    (["--nope"], "--nope"),
]

RUN_BAD = [
    (["run"], "generator"),
    (["run", "", "--mode", "model"], "generator"),
    (["run", "nope", "--mode", "model"], "generator"),
    (["run", "convolution_sum,linear_mpc", "--mode", "model"], "generator"),
    (RUN + ["--terrain", ""], "--terrain"),
    (RUN + ["--terrain", "moon"], "--terrain"),
    (RUN + ["--terrain-param", "height"], "--terrain-param"),
    (RUN + ["--terrain-param", "=1"], "--terrain-param"),
    (RUN + ["--terrain-param", "x=1"], "--terrain-param"),
    (RUN + ["--terrain", "stairs_up", "--terrain-param", "height=nan"], "--terrain-param"),
    (RUN + ["--terrain", "stairs_up", "--terrain-param", "height=inf"], "--terrain-param"),
    (RUN + ["--terrain", "stairs_up", "--terrain-param", "height=1e400"], "--terrain-param"),
    (RUN + ["--terrain", "stairs_up", "--terrain-param", "n_steps=abc"], "--terrain-param"),
    (RUN + ["--terrain", "rough", "--terrain-param", "seed=-1"], "--terrain-param"),
    (RUN + ["--plan-file", ""], "--plan-file"),
    (RUN + ["--plan-file", "{missing}.yaml"], "--plan-file"),
    (RUN + ["--plan-file", "{folder}"], "--plan-file"),
    (RUN + ["--plan-file", "{nul_yaml}"], "--plan-file"),
    (RUN + ["--plan-file", "{bad_yaml}"], "--plan-file"),
    (RUN + ["--plan-file", "{empty_yaml}"], "--plan-file"),
    (RUN + ["--plan-file", "{fifo_yaml}"], "--plan-file"),
    (RUN + ["--plan-file", "{plainfile}"], "--plan-file"),
    (RUN + ["--plan-file", "{plan_steps_yaml}"], "--plan-file"),
    (RUN + ["--shape", ""], "--shape"),
    (RUN + ["--shape", "nope"], "--shape"),
    (RUN + ["--gui"], "--gui"),  # model mode: nothing to watch
    (RUN + ["--video", "walk.mp4"], "--video"),  # model mode: nothing to record
    (SIM_RUN + ["--video", ""], "--video"),
    (SIM_RUN + ["--video", "walk.avi"], "--video"),
    (SIM_RUN + ["--video", "{missing}/walk.mp4"], "--video"),
    (SIM_RUN + ["--video", "{folder}"], "--video"),
    # typed errors that only the run finds: exit 2 too, and nothing written
    (["run", "linear_mpc", "--mode", "model", "--steps", "1", "--dt", "0.3", *QUICK], "--dt"),
]

MANY_BAD = [
    (["-g", ""], "--generators"),
    (["-g", ","], "--generators"),
    (["-g", "nope"], "--generators"),
    (["-t", ""], "--terrains"),
    (["-t", "moon"], "--terrains"),
    (["--executor", "nope"], "--executor"),
    (["--executor", ""], "--executor"),
    (["--workers", "abc"], "--workers"),
    (["--workers", "0"], "--workers"),
    (["--workers", "-2"], "--workers"),
    (["--workers", "100000"], "--workers"),
    (["--workers", ""], "--workers"),
    (["--scheduler", ""], "--scheduler"),
    (["--scheduler", "nope"], "--scheduler"),
    (["--scheduler", "tcp://10.0.0.1"], "--scheduler"),
    (["--scheduler", "ftp://10.0.0.1:8786"], "--scheduler"),
    (["--scheduler", "tcp://10.0.0.1:99999"], "--scheduler"),
    (["--scheduler", "tcp://a b:8786"], "--scheduler"),
    (["--scheduler", "tcp://10.0.0.1:8786", "--executor", "serial"], "--scheduler"),
    (["--executor", "dask"], "--scheduler"),  # and no scheduler to send the runs to
    (["--max-runs", "0"], "--max-runs"),
    (["--max-runs", "-1"], "--max-runs"),
    (["--max-runs", "abc"], "--max-runs"),
    (["--max-runs", "1e3"], "--max-runs"),
    (["--max-runs", str(10**12)], "--max-runs"),
    (["--max-runs", ""], "--max-runs"),
]
COMPARE_BAD = [
    (["--videos"], "--videos"),  # model mode: nothing to record
    (["--shapes", ""], "--shapes"),
    (["--shapes", "nope"], "--shapes"),
    (["--shapes", "linear,switch", "--max-runs", "1"], "--max-runs"),  # 2 runs
]
SWEEP_BAD = [
    (["--grid", "dt"], "--grid"),
    (["--grid", "dt="], "--grid"),
    (["--grid", "dt=,"], "--grid"),
    (["--grid", "=1"], "--grid"),
    (["--grid", "max_jerk=30"], "--grid"),  # the same axis twice
    (["--grid", "nope=1"], "--grid"),
    (["--grid", "dt=abc"], "--grid"),
    (["--grid", "dt=nan"], "--grid"),
    (["--grid", "dt=10"], "--grid"),
    (["--grid", "n_steps=1000000000"], "--grid"),
    (["--grid", "step_length=inf"], "--grid"),
    (["--grid", "seed=-1"], "--grid"),
    (["--grid", "seed=abc"], "--grid"),
    (["--grid", "shape=nope"], "--grid"),
    (["--grid", "param.nope=1"], "--grid"),
    (["--grid", "param.linear_mpc.horizon=8"], "--grid"),
    (["--grid", "param.truncation=abc"], "--grid"),
    (["--grid", "sim.nope=1"], "--grid"),
    (["--grid", "sim.swing.height=nan"], "--grid"),
    (["--grid", "terrain.x=1"], "--grid"),
    (["--grid", "terrain.height=nan"], "--grid"),
    (["--shape", "nope"], "--shape"),
    (["--shape", ""], "--shape"),
    (["--max-runs", "2", "--grid", "dt=0.05,0.04,0.03"], "--max-runs"),
]
OTHER_BAD = [
    (["sweep", "--out", "{out}"], "--grid"),  # no grid at all
    (["nope"], "COMMAND"),
    ([], "COMMAND"),
    (["--version=1"], "--version"),
    (["generators", "--json=1"], "--json"),
    (["generators", "--quiet=1"], "--quiet"),
    (FIGURES + ["--quiet=1"], "--quiet"),
    (["generators", "--out", "{plainfile}"], "--out"),
    (["generators", "--out", ""], "--out"),
    (FIGURES + ["--only", ""], "--only"),
    (FIGURES + ["--only", ","], "--only"),
    (FIGURES + ["--only", "fig99"], "--only"),
    (FIGURES + ["--generator", "nope"], "--generator"),
    (FIGURES + ["--generator", ""], "--generator"),
    (FIGURES + ["--out", "{plainfile}"], "--out"),
    (FIGURES + ["--out", ""], "--out"),
    (FIGURES + ["--out", "{plainfile}/x"], "--out"),
]
LADDER_BAD = [
    (["-g", "nope"], "--generators"),
    (["--generators", ""], "--generators"),
    (["--variant", "linear_mpc"], "--variant"),
    (["--variant", "linear_mpc:horizon=abc"], "--variant"),
    (["--variant", "nope:x=1"], "--variant"),
    (["-t", "nope"], "--terrains"),
    (["--terrains", ""], "--terrains"),
    (["--modes", "fast"], "--modes"),
    (["--modes", ""], "--modes"),
    (["--axes", "width"], "--axes"),
    (["--durations", "1.0,1.2"], "--durations"),
    (["--durations", "abc"], "--durations"),
    (["--durations", "nan"], "--durations"),
    (["--lengths", "0.1,0.1"], "--lengths"),
    (["--lengths", "2"], "--lengths"),
    (["--ds-fraction", "0.9"], "--ds-fraction"),
    (["--ds-fraction", "abc"], "--ds-fraction"),
    (["--steps", "1"], "--steps"),
    (["--steps", "1.5"], "--steps"),
    (["--set", "engine=webots"], "--set"),
    (["--set", "nope=1"], "--set"),
    (["--set", "x"], "--set"),
    (["--workers", "0"], "--workers"),
    (["--executor", "nope"], "--executor"),
    (["--scheduler", "nope"], "--scheduler"),
    (["--max-runs", "0"], "--max-runs"),
    (["--durations", "1.0,0.5", "--max-runs", "1"], "--max-runs"),
    (["--no-plots=1"], "--no-plots"),
    (["--quiet=1"], "--quiet"),
    (["--out", "{plainfile}"], "--out"),
]


def _cases() -> list[tuple[list[str], str]]:
    cases: list[tuple[list[str], str]] = []
    for name, base in BASES.items():
        for opt, values in WALK_BAD.items():
            if name != "run" and opt == "--steps":
                values = values[:3] + values[4:]  # base has --steps 1: the later one wins
            cases += [(base + [opt, v], opt) for v in values]
        cases += [(base + extra, opt) for extra, opt in SHARED_BAD]
    cases += RUN_BAD
    cases += [(base + extra, opt) for base in (COMPARE, SWEEP) for extra, opt in MANY_BAD]
    cases += [(COMPARE + extra, opt) for extra, opt in COMPARE_BAD]
    cases += [(SWEEP + extra, opt) for extra, opt in SWEEP_BAD]
    cases += OTHER_BAD
    cases += [(LADDER + extra, opt) for extra, opt in LADDER_BAD]
    return cases


CASES = _cases()


def _bad_files(root: Path) -> dict[str, str]:
    """Bad input files, by the placeholder the cases use."""
    root.mkdir()
    f: dict[str, Path] = {
        "missing": root / "missing",
        "folder": root / "folder.toml",
        "plainfile": root / "plainfile",
        "bin_toml": root / "bin.toml",
        "nul_yaml": root / "nul.yaml",
        "latin1_toml": root / "latin1.toml",
        "big_toml": root / "big.toml",
        "bad_yaml": root / "bad.yaml",
        "bad_toml": root / "bad.toml",
        "deep_yaml": root / "deep.yaml",
        "list_yaml": root / "list.yaml",
        "intkey_yaml": root / "intkey.yaml",
        "json": root / "p.json",
        "moon_toml": root / "moon.toml",
        "plan_field_toml": root / "plan_field.toml",
        "plan_huge_toml": root / "plan_huge.toml",
        "plan_nan_yaml": root / "plan_nan.yaml",
        "walk_nan_toml": root / "walk_nan.toml",
        "report_toml": root / "report.toml",
        "param_inf_toml": root / "param_inf.toml",
        "empty_yaml": root / "empty.yaml",
        "plan_steps_yaml": root / "plan_steps.yaml",
        "fifo_toml": root / "fifo.toml",
        "fifo_yaml": root / "fifo.yaml",
    }
    f["folder"].mkdir()
    f["plainfile"].write_text("x")
    f["bin_toml"].write_bytes(bytes(range(256)) * 4)
    f["nul_yaml"].write_bytes(b"a: 1\n\x00\x01")
    f["latin1_toml"].write_bytes("name = 'caf\xe9'\n".encode("latin-1"))
    f["big_toml"].write_text("# padding\n" * 150_000)
    f["bad_yaml"].write_text("a: [1\n b: 2\n")
    f["bad_toml"].write_text("[a\n")
    f["deep_yaml"].write_text("[" * 100_000 + "]" * 100_000)
    f["list_yaml"].write_text("- 1\n- 2\n")
    f["intkey_yaml"].write_text("1: 2\n")
    f["json"].write_text("{}")
    f["moon_toml"].write_text("[moon]\nx = 1\n")
    f["plan_field_toml"].write_text("[plan]\nfoo = 1\n")
    f["plan_huge_toml"].write_text("[plan]\nmax_jerk = 1e300\n")
    f["plan_nan_yaml"].write_text("plan:\n  step_length: .nan\n")
    f["walk_nan_toml"].write_text("[walk.swing]\nheight = nan\n")
    f["report_toml"].write_text("[report]\nmetrics = 3\n")
    f["param_inf_toml"].write_text("tail_tolerance = inf\n")
    f["empty_yaml"].write_text("")
    f["plan_steps_yaml"].write_text("footsteps: 3\n")
    for k in ("fifo_toml", "fifo_yaml"):
        os.mkfifo(f[k])
    return {k: str(v) for k, v in f.items()}


def _tree(root: Path) -> list[str]:
    return sorted(str(p.relative_to(root)) for p in root.rglob("*"))


@pytest.fixture(scope="module")
def bad_files(tmp_path_factory):
    root = tmp_path_factory.mktemp("bad-input")
    return root, _bad_files(root / "in")


@pytest.fixture
def place(tmp_path, monkeypatch, bad_files):
    """An empty working folder (so a default output folder would show), the bad files beside."""
    in_root, files = bad_files
    cwd = tmp_path / "cwd"
    cwd.mkdir()
    monkeypatch.chdir(cwd)
    files = {**files, "out": str(tmp_path / "out")}
    return tmp_path, files | {"_in": str(in_root)}


def assert_refused(argv: list[str], opt: str, root: Path, capsys, also: Path | None = None) -> str:
    def trees() -> list[list[str]]:
        return [_tree(root)] + ([_tree(also)] if also is not None else [])

    before = trees()
    code = main(argv)
    out, err = capsys.readouterr()
    lines = err.splitlines()
    assert code == 2, f"exit {code} for {argv}: {err}"
    assert len(lines) == 1 and lines[0].strip(), f"not one line for {argv}: {err!r}"
    assert "Traceback" not in err
    assert opt.lower() in err.lower(), f"{opt} not named for {argv}: {err}"
    assert trees() == before, f"{argv} wrote something"
    return lines[0]


@pytest.mark.skipif(not hasattr(os, "mkfifo"), reason="needs os.mkfifo")
@pytest.mark.parametrize(("argv", "opt"), CASES, ids=[" ".join(a)[-70:] for a, _ in CASES])
def test_a_bad_input_is_one_line_and_exit_code_2(argv, opt, place, capsys):
    root, files = place
    argv = [a.format(**files) for a in argv]
    if "--out" not in argv and argv and argv[0] in ("run", "compare", "sweep", "figures", "ladder"):
        argv += ["--out", files["out"]]
    assert_refused(argv, opt, root, capsys, also=Path(files["_in"]))


def test_the_table_covers_every_option_of_every_subcommand():
    """Each option a subcommand's parser has appears in a bad case of that subcommand."""
    from analysis.cli import _parser, plugin_commands

    sub = next(a for a in _parser(plugin_commands())._actions if a.dest == "command")
    for name, parser in sub.choices.items():
        options = {s for a in parser._actions for s in a.option_strings if s.startswith("--")}
        options -= {"--help"}
        tried = {x for argv, _ in CASES if argv[:1] == [name] for x in argv}
        tried |= {opt for argv, opt in CASES if argv[:1] == [name]}
        long_of = {s: a.option_strings[-1] for a in parser._actions for s in a.option_strings}
        tried |= {long_of[x] for x in tried if x in long_of}
        assert options <= tried, f"{name}: no bad case for {sorted(options - tried)}"


def test_unreadable_files_are_refused(place, capsys, monkeypatch):
    """A parameter or plan file that cannot be read (as root, where permissions do not stop a
    read, the read itself is made to fail with EACCES)."""
    root, files = place
    (root / "in").mkdir()
    secret = {Path(root / "in" / "secret.toml"), Path(root / "in" / "secret.yaml")}
    for p in secret:
        p.write_text("")
        p.chmod(0)
    if os.geteuid() == 0:
        import builtins

        real_open = builtins.open

        def deny(file, *a, **kw):
            if isinstance(file, (str, os.PathLike)) and Path(file) in secret:
                raise PermissionError(13, "Permission denied", str(file))
            return real_open(file, *a, **kw)

        monkeypatch.setattr(builtins, "open", deny)
    out = ["--out", files["out"]]
    line = assert_refused(RUN + ["--params-file", str(root / "in" / "secret.toml")] + out,
                          "--params-file", root, capsys)  # fmt: skip
    assert "a readable file" in line
    line = assert_refused(RUN + ["--plan-file", str(root / "in" / "secret.yaml")] + out,
                          "--plan-file", root, capsys)  # fmt: skip
    assert "readable" in line


@pytest.mark.skipif(sys.platform != "linux", reason="needs a folder where mkdir fails (/proc)")
def test_an_out_that_cannot_be_created_is_refused(place, capsys):
    root, _ = place
    line = assert_refused(RUN + ["--out", "/proc/zmpbench-test/out"], "--out", root, capsys)
    assert "/proc/zmpbench-test/out" in line


def test_a_million_runs_are_refused_at_once_naming_the_size_and_the_cap(place, capsys):
    import time

    root, files = place
    values = ",".join(f"{20 + i / 1000:g}" for i in range(1000))
    lengths = ",".join(f"{0.05 + i / 20000:g}" for i in range(1000))
    argv = SWEEP_NO_GRID + ["--grid", f"max_jerk={values}", "--grid", f"step_length={lengths}",
                            "--out", files["out"]]  # fmt: skip
    t0 = time.perf_counter()
    line = assert_refused(argv, "--max-runs", root, capsys)
    assert time.perf_counter() - t0 < 10
    assert "grid size = 1000000" in line and "at most 10,000 runs" in line
    assert "1000 max_jerk x 1000 step_length" in line
    line = assert_refused(argv + ["--max-runs", "2000000"], "--max-runs", root, capsys)
    assert "[1, 1000000]" in line


def test_max_runs_raises_the_cap_on_purpose(tmp_path, capsys):
    out = tmp_path / "sw"
    argv = SWEEP_NO_GRID + ["--grid", "max_jerk=20,30,40", "--out", str(out)]
    assert main(argv + ["--max-runs", "2"]) == 2
    assert "grid size = 3" in capsys.readouterr().err and not out.exists()
    assert main(argv + ["--max-runs", "3"]) == 0
    assert len((out / "runs.jsonl").read_text().splitlines()) == 3


# -- run-time outcomes of valid runs --------------------------------------------------------------
def _patch_run(monkeypatch, fn):
    import analysis.runs

    monkeypatch.setattr(analysis.runs, "execute_with_traces", fn)


def test_a_failed_valid_run_is_exit_1_one_line_and_whole_files(tmp_path, monkeypatch, capsys):
    import analysis.runs
    from zmpbench.errors import SolverError

    def fail(spec):
        raise SolverError(1.25, "primal infeasible", "osqp")

    monkeypatch.setattr(analysis.runs, "_run_model", fail)
    out = tmp_path / "run"
    assert main(RUN + ["--out", str(out)]) == 1
    err = capsys.readouterr().err
    assert len(err.splitlines()) == 1 and "primal infeasible" in err and "Traceback" not in err
    row = json.loads((out / "run.json").read_text())
    assert row["status"] == "error" and (out / "report.md").exists()
    out = tmp_path / "sweep"
    assert main(SWEEP_NO_GRID + ["--grid", "dt=0.05,0.04", "--out", str(out)]) == 1
    err = capsys.readouterr().err
    assert len(err.splitlines()) == 1 and "2 of 2 runs failed" in err
    assert (out / "results.csv").read_text().count("primal infeasible") == 2


def test_a_bad_value_found_by_a_sweep_run_is_exit_2_with_its_rows_kept(tmp_path, capsys):
    """linear_mpc's period must be a multiple of the generator's dt: only the run knows."""
    out = tmp_path / "sw"
    argv = ["sweep", "-g", "linear_mpc", "--grid", "dt=0.05,0.3", "--executor", "serial",
            "--steps", "1", "--out", str(out), *QUICK]  # fmt: skip
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert len(err.splitlines()) == 1 and "1 refused a value" in err and "period" in err
    assert len((out / "runs.jsonl").read_text().splitlines()) == 2


@pytest.mark.parametrize("status", ["fell", "stopped"])
def test_a_fall_or_an_ik_stop_is_a_result(status, tmp_path, monkeypatch, capsys):
    from analysis.runs import execute_with_traces as real

    def walked(spec, **kw):
        row, traces = real(spec)
        return {**row, "status": status}, traces

    _patch_run(monkeypatch, walked)
    out = tmp_path / "run"
    assert main(RUN + ["--out", str(out)]) == 0
    assert json.loads((out / "run.json").read_text())["status"] == status


def test_an_unexpected_error_is_one_line_exit_1(tmp_path, monkeypatch, capsys):
    def bug(spec, **kw):
        raise ValueError("shapes (3,) and (4,) not aligned\nsecond line")

    _patch_run(monkeypatch, bug)
    assert main(RUN + ["--out", str(tmp_path / "run")]) == 1
    err = capsys.readouterr().err
    assert len(err.splitlines()) == 1 and "internal error ValueError" in err
    assert "Traceback" not in err and not (tmp_path / "run").exists()


def test_a_full_disk_is_one_line_exit_1(tmp_path, monkeypatch, capsys):
    import analysis.tables

    def full(path, data):
        raise OSError(28, "No space left on device", str(path))

    monkeypatch.setattr(analysis.tables, "atomic_write_bytes", full)
    assert main(RUN + ["--out", str(tmp_path / "run")]) == 1
    err = capsys.readouterr().err
    assert len(err.splitlines()) == 1 and "No space left on device" in err


def test_a_row_the_tables_cannot_hold_writes_no_file(tmp_path, monkeypatch, capsys):
    """The row's payloads are made before the first write (here Parquet refuses it)."""
    import analysis.sweep

    def refuse(rows, columns):
        raise OverflowError("Python int too large to convert to C long")

    monkeypatch.setattr(analysis.sweep, "to_parquet_bytes", refuse)
    out = tmp_path / "run"
    assert main(RUN + ["--out", str(out)]) == 1
    assert len(capsys.readouterr().err.splitlines()) == 1
    assert not any(out.iterdir())


# -- properties -----------------------------------------------------------------------------------
FLOAT_OPTIONS = [o for o in WALK_BAD if o != "--steps"]
_not_finite = st.sampled_from(["nan", "-nan", "NaN", "inf", "-inf", "Infinity", "1e400", "-1e400"])
_huge = st.floats(min_value=1e7, max_value=1e308).map(repr)
_text = st.text(
    st.characters(blacklist_categories=("Cs",), blacklist_characters="\x00"), min_size=1
).filter(lambda t: _not_a_number(t))


def _not_a_number(text: str) -> bool:
    try:
        float(text)
    except ValueError:
        return True
    return False


@settings(
    max_examples=60, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture]
)
@given(opt=st.sampled_from(FLOAT_OPTIONS), value=st.one_of(_not_finite, _huge, _text))
def test_property_no_float_option_takes_garbage(opt, value, tmp_path, capsys):
    """Any text that is no number, any non-finite or huge number, for any float walk option."""
    root = tmp_path / "p"
    root.mkdir(exist_ok=True)
    assert_refused(RUN + [opt, value, "--out", str(root / "out")], opt, root, capsys)


@settings(
    max_examples=40, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture]
)
@given(data=st.binary(max_size=200), suffix=st.sampled_from([".toml", ".yaml"]))
def test_property_any_parameter_file_runs_or_is_refused_in_one_line(data, suffix, tmp_path, capsys):
    """Arbitrary bytes as a parameter file: a run (exit 0) or one line and exit 2, never more."""
    root = tmp_path / "p"
    root.mkdir(exist_ok=True)
    path = root / f"params{suffix}"
    path.write_bytes(data)
    code = main(RUN + ["--params-file", str(path), "--out", str(root / "out")])
    err = capsys.readouterr().err
    assert code in (0, 2), err
    assert "Traceback" not in err
    if code == 2:
        assert len(err.splitlines()) == 1 and "--params-file" in err
