"""The zmpbench command through its real entry point: every subcommand, exit codes, bad input."""

from __future__ import annotations

import json
import subprocess
import sys
from importlib.metadata import EntryPoint, EntryPoints

import pytest

import analysis.cli
import analysis.cli_plugins
from analysis.cli import Command, main
from analysis.runs import PlanSettings, RunSpec
from analysis.sweep import JOURNAL, read_table
from tests.cli.conftest import PYPROJECT, declared_commands, tomllib
from zmpbench import generator_class, list_generators

SHORT = ["--steps", "1", "--initial-rest", "0.5", "--final-rest", "0.5"]


def test_generators_lists_the_registry_with_defaults(capsys):
    assert main(["generators", "--json"]) == 0
    data = json.loads(capsys.readouterr().out)
    assert sorted(data["generators"]) == list_generators()
    for name, info in data["generators"].items():
        defaults = {k: p["default"] for k, p in info["parameters"].items()}
        # JSON has no tuples: a tuple default (herdt_mpc's step_x) is listed as a list
        assert defaults == json.loads(json.dumps(generator_class(name).parameters()))
    assert "flat" in data["terrains"]


@pytest.mark.parametrize("command", ["generators", "run", "compare", "sweep", "figures"])
def test_help_everywhere(command, capsys):
    assert main([command, "--help"]) == 0
    assert "--out" in capsys.readouterr().out


def test_run_model_writes_the_row_of_its_spec(tmp_path, capsys):
    out = tmp_path / "run"
    argv = ["run", "linear_mpc", "--mode", "model", "--param", "horizon=24", "--out", str(out)]
    assert main(argv + SHORT) == 0
    row = json.loads((out / "run.json").read_text())
    plan = PlanSettings(n_steps=1, initial_rest=0.5, final_rest=0.5)
    spec = RunSpec.make("linear_mpc", {"horizon": 24}, plan=plan)
    assert row["key"] == spec.key and row["param.horizon"] == 24 and row["status"] == "planned"
    assert read_table(out)[0]["key"] == spec.key
    assert (out / "report.md").exists() and (out / "overlay_flat_linear.png").exists()
    assert "model only" in capsys.readouterr().out


@pytest.mark.parametrize(
    "extra, message",
    [
        (
            ["--param", "horizon=-3"],
            r"linear_mpc.horizon = -3 is not accepted: expected an integer [1, 2000]",
        ),
        (["--param", "horizn=3"], "horizn"),
        (["--param", "horizon"], "NAME=VALUE"),
        (["--param", "horizon=abc"], "type int"),
        (["--max-jerk", "0.5"], "max_jerk = 0.5"),
        (["--dsp-duration", "2"], "plan.dsp_duration = 2.0"),
        (["--terrain", "moon"], "terrain = 'moon'"),
        (["--mode", "walk"], "invalid choice"),
    ],
)
def test_run_bad_arguments_exit_2_with_a_message(extra, message, tmp_path, capsys):
    argv = ["run", "linear_mpc", "--mode", "model", "--out", str(tmp_path)] + extra
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert message in err and "Traceback" not in err


def test_unknown_generator_lists_the_known_ones(capsys):
    assert main(["run", "nope", "--mode", "model"]) == 2
    err = capsys.readouterr().err
    assert "unknown generator 'nope'" in err and "convolution_sum" in err


def test_gui_without_a_display_is_a_clear_error(monkeypatch, capsys):
    monkeypatch.delenv("DISPLAY", raising=False)
    monkeypatch.delenv("WAYLAND_DISPLAY", raising=False)
    assert main(["run", "convolution_sum", "--mode", "sim", "--gui"]) == 2
    assert "--gui needs a display" in capsys.readouterr().err


def test_params_files_toml_and_yaml_equal_the_options(tmp_path):
    toml = tmp_path / "p.toml"
    toml.write_text("[linear_mpc]\nhorizon = 24\nzmp_weight = 1e3\n[plan]\nn_steps = 1\n")
    yaml = tmp_path / "p.yaml"
    yaml.write_text("linear_mpc:\n  horizon: 24\n  zmp_weight: 1e3\nplan:\n  n_steps: 1\n")
    keys = []
    for f in (toml, yaml):
        out = tmp_path / f.suffix[1:]
        assert main(["run", "linear_mpc", "--mode", "model", "--params-file", str(f),
                     "--out", str(out), "--quiet", "--no-plots"]) == 0  # fmt: skip
        keys.append(json.loads((out / "run.json").read_text())["key"])
    out = tmp_path / "opts"
    assert main(["run", "linear_mpc", "--mode", "model", "--param", "horizon=24", "--param",
                 "zmp_weight=1000", "--steps", "1", "--out", str(out), "--quiet",
                 "--no-plots"]) == 0  # fmt: skip
    assert keys == [json.loads((out / "run.json").read_text())["key"]] * 2


def test_params_file_errors(tmp_path, capsys):
    bad = tmp_path / "p.toml"
    bad.write_text("[moon]\nx = 1\n")
    assert main(["run", "linear_mpc", "--mode", "model", "--params-file", str(bad)]) == 2
    assert "[moon]" in capsys.readouterr().err
    js = tmp_path / "p.json"
    js.write_text("{}")
    assert main(["run", "linear_mpc", "--mode", "model", "--params-file", str(js)]) == 2
    assert "a .toml, .yaml or .yml file" in capsys.readouterr().err


def test_compare_model_table_report_and_plots(tmp_path):
    out = tmp_path / "cmp"
    argv = ["compare", "-g", "convolution_sum,preview_control", "-t", "flat", "--mode", "model",
            "--executor", "serial", "--out", str(out), "--quiet"] + SHORT  # fmt: skip
    assert main(argv) == 0
    rows = read_table(out)
    assert {(r["generator"], r["shape"]) for r in rows} == {
        (g, s) for g in ("convolution_sum", "preview_control") for s in ("linear", "switch")
    }
    report = (out / "report.md").read_text()
    assert "DSP design lowers jerk against the instant switch (planned)" in report
    assert (out / "metrics.png").exists() and (out / "overlay_flat_switch.png").exists()
    assert main(["compare", "-g", "nope", "--mode", "model"]) == 2


def test_sweep_resumes_without_recomputing(tmp_path, capsys):
    out = tmp_path / "sw"
    argv = ["sweep", "-g", "linear_mpc,convolution_sum", "--grid", "max_jerk=15,30",
            "--grid", "param.horizon=8,16", "--executor", "serial", "--out", str(out),
            "--no-plots"] + SHORT  # fmt: skip
    assert main(argv) == 0
    assert "6 runs executed, 0 found done" in capsys.readouterr().out
    journal = (out / JOURNAL).read_text()
    assert main(argv) == 0
    assert "0 runs executed, 6 found done" in capsys.readouterr().out
    assert (out / JOURNAL).read_text() == journal
    assert main(["sweep", "--grid", "max_jerkk=1", "--out", str(out)]) == 2
    assert "max_jerkk" in capsys.readouterr().err
    assert main(["sweep", "--out", str(out)]) == 2
    assert main(["sweep", "--grid", "dt=0.05", "--workers", "0", "--out", str(out)]) == 2


def test_figures_runs_the_paper_scripts(tmp_path):
    assert main(["figures", "--only", "fig2,fig3", "--out", str(tmp_path), "--quiet"]) == 0
    for name in ("fig2", "fig3"):
        for ext in ("png", "svg", "json"):
            assert (tmp_path / f"{name}.{ext}").exists()
    assert main(["figures", "--only", "fig99", "--out", str(tmp_path)]) == 2


def test_the_command_and_the_figures_plug_in_are_declared():
    """The console script is analysis.cli:main; paper_repro adds ``figures`` as a plug-in."""
    data = tomllib.loads(PYPROJECT.read_text(encoding="utf-8"))
    assert data["project"]["scripts"] == {"zmpbench": "analysis.cli:main"}
    assert declared_commands() == {"figures": "paper_repro.commands:FIGURES"}
    assert isinstance(EntryPoint("figures", declared_commands()["figures"], "g").load(), Command)


def _hello(args):
    print(f"hello {args.name} -> {args.out}")
    return 0


HELLO = Command(
    help="say hello",
    description="A plug-in of the tests.",
    add_arguments=lambda ap: ap.add_argument("--name", default="world"),
    run=_hello,
)


def test_plug_in_commands_load_and_broken_ones_are_skipped(monkeypatch, capsys):
    """A plug-in runs with the common options; a broken one, a non-Command and one named like a
    built-in are skipped with a warning naming them, and the other subcommands still work."""
    group = analysis.cli.COMMANDS_GROUP
    eps = EntryPoints(
        EntryPoint(n, v, group)
        for n, v in [
            ("hello", "tests.cli.test_cli:HELLO"),
            ("broken", "tests.cli.no_such_module:X"),
            ("notacommand", "tests.cli.test_cli:_hello"),
            ("run", "tests.cli.test_cli:HELLO"),
        ]
    )
    monkeypatch.setattr(analysis.cli_plugins, "entry_points", lambda group: eps)
    with pytest.warns(UserWarning) as record:
        cmds = analysis.cli.plugin_commands()
    assert list(cmds) == ["hello"]
    text = " ".join(str(w.message) for w in record)
    assert "'broken'" in text and "'notacommand'" in text and "'run'" in text
    with pytest.warns(UserWarning):
        assert main(["hello", "--name", "you", "--out", "x"]) == 0
    assert capsys.readouterr().out == "hello you -> x\n"
    with pytest.warns(UserWarning):
        assert main(["hello", "--help"]) == 0
    assert "--quiet" in capsys.readouterr().out
    with pytest.warns(UserWarning):
        assert main(["run", "nope", "--mode", "model"]) == 2  # still the built-in run


def test_python_dash_m_entry_point(tmp_path):
    """``python -m analysis`` (the command's module): a sweep on the process pool, then a
    parameter error."""
    out = tmp_path / "sub"
    ok = subprocess.run(
        [sys.executable, "-m", "analysis", "sweep", "-g", "preview_control", "--grid",
         "dt=0.05,0.02", "--workers", "2", "--out", str(out), "--quiet", "--no-plots"] + SHORT,
        capture_output=True, text=True, timeout=120,
    )  # fmt: skip
    assert ok.returncode == 0, ok.stderr
    assert len(read_table(out)) == 2
    bad = subprocess.run(
        [sys.executable, "-m", "analysis", "run", "preview_control", "--mode", "model",
         "--param", "preview_time=-1"],
        capture_output=True, text=True, timeout=60,
    )  # fmt: skip
    assert bad.returncode == 2
    assert "preview_control.preview_time = -1.0" in bad.stderr and "(0, 60] s" in bad.stderr
    assert "Traceback" not in bad.stderr


@pytest.mark.slow
def test_run_sim_short_walk(tmp_path, capsys):
    """A 2-swing walk in PyBullet; a fall would be a result (exit 0), not a failure."""
    out = tmp_path / "sim"
    assert main(["run", "convolution_sum", "--mode", "sim", "--out", str(out)] + SHORT) == 0
    row = json.loads((out / "run.json").read_text())
    assert row["status"] in ("walked", "fell", "stopped")
    assert row["steps_planned"] == 2 and row["real_time_factor"] > 0
    assert row["meas_jerk_max_abs_m_s3"] is not None
    assert (out / "overlay_flat_linear.png").exists()


@pytest.mark.parametrize(
    ("extra", "message"),
    [
        (["--set", "swing.heigth=0.03"], "swing.heigth"),
        (["--set", "swing.height=abc"], "swing.height = 'abc'"),
        (["--set", "swing.height=0.5"], "swing.height = 0.5"),
        (["--set", "feedback.mode=closed"], "feedback.mode = 'closed'"),
        (["--set", "swing.window=0.1"], "swing.window = '0.1'"),
        (["--set", "swing.height"], "NAME=VALUE"),
    ],
)
def test_bad_walk_settings_exit_2_naming_the_setting(extra, message, tmp_path, capsys):
    argv = ["run", "convolution_sum", "--mode", "sim", "--out", str(tmp_path)] + SHORT + extra
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert message in err and "Traceback" not in err


def test_walk_settings_from_set_and_from_a_walk_table_give_the_same_run_spec(tmp_path):
    """``--set PATH=VALUE``, a nested [walk] table, its dotted keys and the old [sim] table with
    flat names describe the same settings: the same RunSpec key."""
    from analysis.cli import _inputs, _parser

    files = {
        "nested.toml": "[walk.swing]\nheight = 0.03\nwindow = [0.1, 0.25]\n[walk.feedback]\nestimator = 'ground_truth'\n",
        "dotted.yaml": "walk:\n  swing.height: 0.03\n  swing.window: [0.1, 0.25]\n  feedback.estimator: ground_truth\n",
        "old.toml": "[sim]\nswing_height = 0.03\nswing_window = [0.1, 0.25]\n[walk]\nfeedback.estimator = 'ground_truth'\n",
    }
    settings = []
    for name, text in files.items():
        (tmp_path / name).write_text(text)
        args = _parser().parse_args(
            ["run", "convolution_sum", "--params-file", str(tmp_path / name)]
        )
        settings.append(_inputs(args, ["convolution_sum"], None).sim)
    args = _parser().parse_args(["run", "convolution_sum", "--set", "swing.height=0.03",
                                      "--set", "swing.window=0.1,0.25",
                                      "--set", "feedback.estimator=ground_truth"])  # fmt: skip
    settings.append(_inputs(args, ["convolution_sum"], None).sim)
    assert all(s == settings[0] for s in settings)
    assert settings[0].swing.window == (0.1, 0.25)
    keys = {RunSpec.make("convolution_sum", mode="sim", sim=s).key for s in settings}
    assert len(keys) == 1
    assert RunSpec.make("convolution_sum", mode="sim").key not in keys


def test_run_walks_a_plan_file_and_its_key_follows_the_plan(tmp_path):
    from zmpbench.plan_file import load_plan, save_plan

    example = PYPROJECT.parent / "docs" / "examples" / "turn_left_45.yaml"
    plan = load_plan(example)
    rows = []
    for name, p in (
        ("a.yaml", plan),
        ("b.json", plan),
        ("c.yaml", plan.with_dsp_durations([0.3] * len(plan.dsp_durations))),
    ):
        save_plan(p, tmp_path / name)
        out = tmp_path / name.split(".")[0]
        assert main(["run", "preview_control", "--mode", "model", "--plan-file",
                     str(tmp_path / name), "--out", str(out), "--quiet", "--no-plots"]) == 0  # fmt: skip
        rows.append(json.loads((out / "run.json").read_text()))
    assert rows[0]["steps_planned"] == plan.n_swings
    assert rows[0]["key"] == rows[1]["key"] != rows[2]["key"]
    assert main(["run", "preview_control", "--mode", "model", "--plan-file", str(tmp_path)]) == 2
