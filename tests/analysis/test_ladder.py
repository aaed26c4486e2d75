"""The speed ladder (:mod:`analysis.ladder`): ordering, stop logic and discrimination on a cheap
fake run; bad input; one short simulated climb."""

from __future__ import annotations

import pytest

from analysis import ladder
from analysis.cli import main
from analysis.ladder_report import ladder_markdown
from analysis.sweep_executors import SerialExecutor
from zmpbench.errors import ParameterError, UnknownNameError
from zmpbench.sim.settings import WalkSettings

DURATIONS = (1.5, 1.0, 0.7, 0.5, 0.4)
LENGTHS = (0.1, 0.15, 0.2, 0.25)


def fake_run(spec):
    """preview_control walks T >= 0.5 s and L <= 0.2 m (falls beyond); the baseline walks
    T >= 0.7 s and every length; linear_mpc walks T >= 1.0 s and stops on IK at L >= 0.15 m."""
    t, length, g = spec.plan.step_duration, spec.plan.step_length, spec.generator
    status, reason = "walked", None
    if g == "preview_control" and (t < 0.5 or length > 0.2):
        status, reason = "fell", "pelvis tilt"
    elif g == "smoothed_reference" and t < 0.7:
        status, reason = "fell", "pelvis tilt"
    elif g == "linear_mpc" and length >= 0.15:
        status, reason = "stopped", "ik: unreachable"
    elif g == "linear_mpc" and t < 1.0:
        status, reason = "fell", "pelvis tilt"
    row = {**spec.identity(), "status": status, "fall_reason": reason, "time_of_fall_s": None}
    return row, None


def _config(**kw):
    base = dict(
        variants=ladder.variants(["preview_control", "smoothed_reference", "linear_mpc"]),
        durations=DURATIONS, lengths=LENGTHS, n_steps=3,
    )  # fmt: skip
    return ladder.LadderConfig(**{**base, **kw})


def _climb(tmp_path, config=None, run=fake_run):
    return ladder.climb(config or _config(), tmp_path, SerialExecutor(), run=run, progress=False)


@pytest.fixture(scope="module")
def climbed(tmp_path_factory):
    """One fake climb (its folder, its rows), shared by the tests that only read it."""
    folder = tmp_path_factory.mktemp("ladder")
    return folder, _climb(folder)


def test_each_chain_climbs_in_order_and_stops_at_its_first_failure(climbed):
    rows = climbed[1]
    best = ladder.fastest(rows)
    pc = best[("flat", "duration", "open_loop", "preview_control")]
    assert pc["best"]["ladder.step_duration"] == 0.5
    assert pc["stop"]["ladder.step_duration"] == 0.4 and pc["stop"]["ladder.outcome"] == "fell"
    assert pc["rungs"] == 5
    base = best[("flat", "duration", "open_loop", "smoothed_reference")]
    assert base["best"]["ladder.step_duration"] == 0.7 and base["rungs"] == 4  # 0.4 s not run
    for chain in {ladder._chain_key(r) for r in rows}:
        mine = sorted((r for r in rows if ladder._chain_key(r) == chain),
                      key=lambda r: r["ladder.rung"])  # fmt: skip
        assert [r["ladder.rung"] for r in mine] == list(range(len(mine)))
        assert all(r["ladder.outcome"] == "walked" for r in mine[:-1])
        speeds = [r["ladder.speed"] for r in mine]
        assert speeds == sorted(speeds) and len(set(speeds)) == len(speeds)
    top = best[("flat", "length", "open_loop", "smoothed_reference")]
    assert top["stop"] is None and top["best"]["ladder.step_length"] == 0.25


def test_an_ik_stop_is_counted_apart_from_a_fall(climbed):
    rows = climbed[1]
    entry = ladder.fastest(rows)[("flat", "length", "open_loop", "linear_mpc")]
    assert entry["stop"]["ladder.outcome"] == "ik"
    assert entry["best"]["ladder.step_length"] == 0.1
    assert ladder.outcome({"status": "stopped", "fall_reason": "ik: x"}) == "ik"
    assert ladder.outcome({"status": "fell", "fall_reason": "pelvis tilt"}) == "fell"
    assert ladder.outcome({"status": "error", "fall_reason": None}) == "error"
    assert "IK stop at 0.15 m" in ladder_markdown(rows)


def test_replan_runs_only_for_generators_that_replan_from_the_state(climbed):
    rows = climbed[1]
    replan = {r["ladder.label"] for r in rows if r["ladder.mode"] == "replan"}
    assert replan == {"preview_control", "linear_mpc"}
    assert {r["sim.feedback.mode"] for r in rows if r["ladder.mode"] == "replan"} == {"replan"}
    assert {r.get("sim.feedback.stabilizer") for r in rows if r["ladder.mode"] == "com_zmp"} == {
        "com_zmp"
    }


def test_rungs_the_baseline_walks_are_flagged_as_not_discriminating(climbed):
    rows = climbed[1]
    flags = ladder.non_discriminating(rows)
    for k, t in enumerate(DURATIONS):
        want = "baseline walks" if t >= 0.7 else (None if t >= 0.5 else "none walks")
        assert flags.get(("flat", "duration", "open_loop", k)) == want, t
    # replan: the baseline cannot replan; compared with the baseline open loop
    assert flags[("flat", "duration", "replan", 0)] == "baseline walks"
    assert ("flat", "duration", "replan", 3) not in flags
    report = ladder_markdown(rows)
    assert "no (baseline walks)" in report and "<= baseline" in report
    alone = ladder_markdown([r for r in rows if r["ladder.label"] != "smoothed_reference"])
    assert "n/a (no baseline)" in alone and "baseline walks" not in alone


def test_a_ladder_resumes_from_its_journal(climbed):
    folder, first = climbed

    def refuse(spec):
        raise AssertionError(f"ran {spec.key} again")

    again = _climb(folder, run=refuse)
    strip = [(r["key"], r["ladder.axis"], r["ladder.outcome"]) for r in first]
    assert sorted(strip) == sorted((r["key"], r["ladder.axis"], r["ladder.outcome"]) for r in again)


def test_the_double_support_is_the_stated_share_of_each_step(tmp_path):
    config = _config(ds_fraction=0.25)
    rows = _climb(tmp_path, config)
    for r in rows:
        assert r["plan.dsp_duration"] == pytest.approx(0.25 * r["plan.step_duration"], abs=1e-12)
        assert r["plan.n_steps"] == 3


@pytest.mark.parametrize(
    ("change", "name"),
    [
        ({"durations": (1.0, 1.2)}, "durations"), ({"durations": ()}, "durations"),
        ({"durations": (1.0, -0.5)}, "durations"), ({"durations": "1.0"}, "durations"),
        ({"lengths": (0.1, 0.1)}, "lengths"), ({"lengths": (0.1, 1.5)}, "lengths"),
        ({"ds_fraction": 0.6}, "ds_fraction"), ({"ds_fraction": float("nan")}, "ds_fraction"),
        ({"n_steps": 1}, "n_steps"), ({"modes": ("fast",)}, "modes"), ({"modes": ()}, "modes"),
        ({"axes": ("width",)}, "axes"), ({"variants": ()}, "generators"),
        ({"durations": tuple(1.0 - 0.001 * i for i in range(101))}, "len(durations)"),
    ],
)  # fmt: skip
def test_bad_ladder_settings_are_parameter_errors_naming_them(change, name):
    with pytest.raises(ParameterError) as err:
        _config(**change)
    assert err.value.name == name


def test_bad_generators_and_variants_are_refused():
    with pytest.raises(UnknownNameError):
        ladder.variants(["no_such_generator"])
    with pytest.raises(ParameterError, match="linear_mpc.zmp_margin"):
        ladder.variants([], [("linear_mpc", {"zmp_margin": -0.01})])
    with pytest.raises(ParameterError, match="once"):
        ladder.variants(["linear_mpc", "linear_mpc"])
    assert ladder.variants([], [("linear_mpc", {"zmp_margin": "0.01"})])[0][0] == (
        "linear_mpc[zmp_margin=0.01]"
    )


@pytest.mark.parametrize(
    ("argv", "needle"),
    [
        (["--durations", "1.0,1.2"], "--durations"), (["--modes", "fast"], "--modes"),
        (["--ds-fraction", "0.9"], "--ds-fraction"), (["--steps", "x"], "--steps"),
        (["--variant", "linear_mpc"], "--variant"), (["--set", "engine=webots"], "--set"),
        (["-g", "nope"], "--generators"),
    ],
)  # fmt: skip
def test_the_command_refuses_bad_options_with_exit_code_2(argv, needle, tmp_path, capsys):
    code = main(["ladder", "--out", str(tmp_path / "out"), "--quiet", *argv])
    assert code == 2
    err = capsys.readouterr().err
    assert needle in err and "\n" == err[-1] and err.count("\n") == 1
    assert not (tmp_path / "out").exists()


@pytest.mark.slow
def test_a_short_simulated_climb(tmp_path):
    """preview_control, open loop, MuJoCo, two steps: the 1.2 s rung walks; the row records the
    rung's plan (DS 0.2 T) and engine; a rung runs only above a walked one."""
    config = ladder.LadderConfig(
        variants=ladder.variants(["preview_control"]), modes=("open_loop",), axes=("duration",),
        durations=(1.2, 0.25), n_steps=2, sim=WalkSettings().replace({"engine": "mujoco"}),
    )  # fmt: skip
    rows = ladder.climb(config, tmp_path, SerialExecutor(), progress=False)
    assert rows[0]["ladder.outcome"] == "walked" and rows[0]["status"] == "walked"
    assert rows[0]["plan.dsp_duration"] == pytest.approx(0.24)
    assert all(r["sim.engine"] == "mujoco" for r in rows)
    assert len(rows) == 2 and rows[1]["ladder.outcome"] == ladder.outcome(rows[1])
