"""Plan files (YAML, JSON, TOML): round trips, the turning example, and a typed error per bad input."""

from __future__ import annotations

import json
import math
import os
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

from zmpbench import (
    FootShape,
    Footstep,
    FootstepPlan,
    PlanError,
    ValidationError,
    plan_file,
    polygon_margin,
    zmp_reference,
)
from zmpbench.plan_file import (
    MAX_FILE_BYTES,
    MAX_FOOTSTEPS,
    PlanFileError,
    load_plan,
    plan_from_dict,
    plan_to_dict,
    save_plan,
)

EXAMPLE = Path(__file__).resolve().parents[2] / "docs" / "examples" / "turn_left_45.yaml"
SUFFIXES = (".yaml", ".yml", ".json", ".toml")


def assert_same_plan(a: FootstepPlan, b: FootstepPlan) -> None:
    """Equal, but for angles, which pass through degrees: within 4 ulps."""
    assert len(a.footsteps) == len(b.footsteps)
    for fa, fb in zip(a.footsteps, b.footsteps, strict=True):
        assert (fa.foot, fa.position) == (fb.foot, fb.position)
        for name in ("yaw", "roll", "pitch"):
            x, y = getattr(fa, name), getattr(fb, name)
            assert abs(x - y) <= 4 * math.ulp(x), (name, x, y)
    exact = replace(b, footsteps=a.footsteps)
    assert exact == a  # timing, rests, foot shape, ZMP speed limit: bit for bit


def turning_plan() -> FootstepPlan:
    """A turning walk with per-swing timing from the jerk bound, tilted soles and a speed limit."""
    steps = [Footstep("left", (0.0, 0.039, 0.0)), Footstep("right", (0.0, -0.039, 0.0))]
    for k in range(1, 9):
        th = math.radians(-7.0 * k)  # turning right, 56 deg over 8 steps
        foot = "left" if k % 2 else "right"
        side = 0.039 if foot == "left" else -0.039
        x, y = 0.6 * math.sin(-th), -(0.6 - 0.6 * math.cos(th))
        pos = (x - side * math.sin(th), y + side * math.cos(th), 0.001 * k)
        steps.append(Footstep(foot, pos, yaw=th, roll=0.01 * k, pitch=-0.003 * k))
    n = len(steps) - 2
    plan = FootstepPlan(
        tuple(steps),
        (0.7,) * n,
        (0.1,) * (n + 1),
        initial_rest=0.5,
        final_rest=1.25,
        foot_shape=FootShape(0.1, 0.06),
    )
    return plan.with_dsp_from_jerk_bound(20.0, 0.2, 0.23)


# -- round trips -----------------------------------------------------------------------------------
@pytest.mark.parametrize("suffix", SUFFIXES)
def test_turning_plan_round_trips(tmp_path, suffix):
    plan = turning_plan()
    assert len(set(plan.dsp_durations)) > 1  # written as lists, not one step_duration
    path = save_plan(plan, tmp_path / f"walk{suffix}")
    assert_same_plan(load_plan(path), plan)


@pytest.mark.parametrize("suffix", SUFFIXES)
def test_example_round_trips_exactly(tmp_path, suffix):
    """Yaws given in degrees come back bit for bit; uniform timing stays step_duration."""
    plan = load_plan(EXAMPLE)
    path = save_plan(plan, tmp_path / f"walk{suffix}")
    assert load_plan(path) == plan
    assert "step_duration" in path.read_text()


def test_dict_round_trip_and_json_compatibility():
    plan = turning_plan()
    d = plan_to_dict(plan)
    assert_same_plan(plan_from_dict(d), plan)
    assert_same_plan(plan_from_dict(json.loads(json.dumps(d, allow_nan=False))), plan)
    assert d["version"] == 1 and "yaw_deg" in d["footsteps"][2] and "yaw" not in d["footsteps"][2]


def _random_plan(rng: np.random.Generator) -> FootstepPlan:
    """Finite values over many magnitudes, positive SSPs, DSPs and rests possibly 0."""

    def value(scale_lo=-9, scale_hi=6):
        return float(rng.choice([-1, 1]) * 10.0 ** rng.uniform(scale_lo, scale_hi))

    n_steps = int(rng.integers(2, 30))
    first = str(rng.choice(["left", "right"]))
    feet = [first, "right" if first == "left" else "left"]
    steps = tuple(
        Footstep(
            feet[i % 2],
            (value(), value(), value() if rng.random() < 0.5 else 0.0),
            yaw=value(-9, 3),
            roll=value(-9, 1) if rng.random() < 0.5 else 0.0,
            pitch=value(-9, 1) if rng.random() < 0.5 else 0.0,
        )
        for i in range(n_steps)
    )
    n = n_steps - 2

    def dur(zero_ok: bool) -> float:
        if zero_ok and rng.random() < 0.2:
            return 0.0
        return float(10.0 ** rng.uniform(-6, 3))

    limit = None if rng.random() < 0.5 else (dur(False), dur(False))
    return FootstepPlan(
        steps,
        tuple(dur(False) for _ in range(n)),
        tuple(dur(True) for _ in range(n + 1)),
        initial_rest=dur(True),
        final_rest=dur(True),
        foot_shape=FootShape(dur(False), dur(False)),
        zmp_speed_limit=limit,
    )


def test_any_finite_plan_round_trips(tmp_path):
    """Property (seeded): 40 random finite plans x 3 formats round-trip."""
    rng = np.random.default_rng(7)
    for i in range(40):
        plan = _random_plan(rng)
        for suffix in (".yaml", ".json", ".toml"):
            assert_same_plan(load_plan(save_plan(plan, tmp_path / f"p{i}{suffix}")), plan)


# -- the turning example ---------------------------------------------------------------------------
def test_example_turns_45_degrees():
    plan = load_plan(EXAMPLE)
    yaws = np.degrees([f.yaw for f in plan.footsteps])
    assert plan.n_swings == 9  # 8 turning steps and the closing one
    assert yaws[-1] - yaws[0] == pytest.approx(45.0, abs=1e-12)
    np.testing.assert_allclose(np.diff(yaws[1:10]), 5.625, atol=1e-12)  # 8 equal turns
    assert yaws[-1] == yaws[-2]  # the closing step faces the same way
    np.testing.assert_allclose(plan.step_durations(), 0.8)


@pytest.mark.parametrize("plan_source", ["example", "turning_plan"])
def test_turning_reference_zmp_inside_support_polygon(tmp_path, plan_source):
    """Invariant: the ZMP reference of a loaded turning walk is inside its support polygon."""
    if plan_source == "example":
        plans = [load_plan(EXAMPLE)]
    else:
        plans = [load_plan(save_plan(turning_plan(), tmp_path / f"t{s}")) for s in SUFFIXES]
    for plan in plans:
        ref = zmp_reference(plan, 0.05)
        margins = [polygon_margin(ref.polygon(k), ref.zmp[k])[0] for k in range(len(ref))]
        assert min(margins) > 0.02  # the ZMP stays well inside, 2 cm from every edge or more


# -- bad content: a typed error naming file, key path and accepted range --------------------------
STANCE = (
    "footsteps:\n"
    "  - {foot: right, position: [0, -0.04, 0]}\n"
    "  - {foot: left, position: [0, 0.04, 0]}\n"
    "  - {foot: right, position: [0.1, -0.04, 0], yaw_deg: 5}\n"
    "  - {foot: left, position: [0.1, 0.04, 0], yaw_deg: 5}\n"
)
TIMING = "step_duration: 0.8\ndsp_duration: 0.2\n"
JSON_STEPS = '"footsteps": [{"foot": "right", "position": [0, -1, 0]}, {"foot": "left", "position": [0, 1, 0]}]'
GOOD = TIMING + STANCE


def _swap(old: str, new: str, text: str = GOOD) -> str:
    assert old in text
    return text.replace(old, new, 1)


# (case id, file content (YAML unless a suffix is given), key path, accepted text)
BAD_CONTENT = [
    ("unknown-top-key", "step_duratoin: 1\n" + GOOD, "step_duratoin", "did you mean 'step_duration'"),
    ("unknown-step-key", _swap("yaw_deg: 5}", "yaw: 5}"), "footsteps[2].yaw", "write yaw_deg"),
    ("unknown-shape-key", "foot_shape: {len: 1}\n" + GOOD, "foot_shape.len", "length, width"),
    ("non-text-key", "1: 2\n" + GOOD, "1", "a text key"),
    ("missing-footsteps", TIMING, "footsteps", "is missing"),
    ("missing-position", _swap("position: [0, 0.04, 0]", "yaw_deg: 0"), "footsteps[1].position", "3 finite numbers"),
    ("missing-foot", _swap("foot: left, ", ""), "footsteps[1].foot", "'left' or 'right'"),
    ("missing-timing", STANCE, "step_duration", "ssp_durations and dsp_durations"),
    ("missing-dsp", "step_duration: 0.8\n" + STANCE, "dsp_duration", "is missing"),
    ("missing-ssp-list", "dsp_durations: [0.1, 0.1, 0.1]\n" + STANCE, "ssp_durations", "is missing"),
    ("both-timings", "ssp_durations: [1, 1]\n" + GOOD, "ssp_durations", "either step_duration"),
    ("top-not-mapping", "- 1\n- 2\n", "", "a mapping"),
    ("footsteps-not-list", TIMING + "footsteps: 3\n", "footsteps", "a list of 2 to 10000"),
    ("footstep-not-mapping", _swap("- {foot: left, position: [0, 0.04, 0]}", "- 7"), "footsteps[1]", "a mapping"),
    ("position-text", _swap("[0, 0.04, 0]", "abc"), "footsteps[1].position", "3 finite numbers"),
    ("position-mapping", _swap("[0, 0.04, 0]", "{x: 1}"), "footsteps[1].position", "3 finite numbers"),
    ("foot-number", _swap("foot: left", "foot: 3"), "footsteps[1].foot", "'left' or 'right'"),
    ("foot-unknown", _swap("foot: left", "foot: middle"), "footsteps[1].foot", "'left' or 'right'"),
    ("feet-not-alternating", _swap("foot: left, position: [0.1", "foot: right, position: [0.1"), "footsteps[3].foot", "the other foot"),
    ("one-footstep", TIMING + "footsteps:\n  - {foot: left, position: [0, 0, 0]}\n", "footsteps", "a list of 2 to"),
    ("yaml-nan", _swap("yaw_deg: 5}", "yaw_deg: .nan}"), "footsteps[2].yaw_deg", "a finite number"),
    ("yaml-inf", _swap("0.8", ".inf"), "step_duration", "a finite number > 0"),
    ("json-nan", ("json", '{"step_duration": 0.8, "dsp_duration": 0.2, "footsteps": [{"foot": "right", "position": [0, NaN, 0]}, {"foot": "left", "position": [0, 1, 0]}]}'), "footsteps[0].position[1]", "a finite number"),
    ("json-infinity", ("json", '{"step_duration": Infinity, "dsp_duration": 0.2, ' + JSON_STEPS + "}"), "step_duration", "a finite number > 0"),
    ("json-huge-int", ("json", '{"step_duration": 1' + "0" * 400 + ', "dsp_duration": 0.2, ' + JSON_STEPS + "}"), "step_duration", "too large for a float"),
    ("toml-inf", ("toml", "step_duration = inf\ndsp_duration = 0.2\n[[footsteps]]\nfoot = 'left'\nposition = [0, 0, 0]\n[[footsteps]]\nfoot = 'right'\nposition = [0, 0, 0]\n"), "step_duration", "a finite number > 0"),
    ("toml-nan-yaw", ("toml", "step_duration = 1\ndsp_duration = 0.2\n[[footsteps]]\nfoot = 'left'\nposition = [0, 0, 0]\nyaw_deg = nan\n[[footsteps]]\nfoot = 'right'\nposition = [0, 0, 0]\n"), "footsteps[0].yaw_deg", "a finite number"),
    ("negative-dsp", _swap("dsp_duration: 0.2", "dsp_duration: -0.2"), "dsp_duration", ">= 0"),
    ("zero-step", _swap("step_duration: 0.8", "step_duration: 0"), "step_duration", "> 0"),
    ("dsp-not-below-step", _swap("dsp_duration: 0.2", "dsp_duration: 0.8"), "dsp_duration", "a duration < step_duration = 0.8 s"),
    ("negative-ssp-item", "ssp_durations: [0.6, -0.6]\ndsp_durations: [0.2, 0.2, 0.2]\n" + STANCE, "ssp_durations[1]", "> 0"),
    ("negative-dsp-item", "ssp_durations: [0.6, 0.6]\ndsp_durations: [0.2, -1, 0.2]\n" + STANCE, "dsp_durations[1]", ">= 0"),
    ("negative-initial-rest", "initial_rest: -1\n" + GOOD, "initial_rest", ">= 0"),
    ("negative-final-rest", "final_rest: -0.5\n" + GOOD, "final_rest", ">= 0"),
    ("bool-position", _swap("[0, 0.04, 0]", "[true, 0.04, 0]"), "footsteps[1].position[0]", "true/false is not a number"),
    ("bool-duration", _swap("0.8", "true"), "step_duration", "true/false is not a number"),
    ("bool-version", "version: true\n" + GOOD, "version", "1 (the only plan file version)"),
    ("version-2", "version: 2\n" + GOOD, "version", "1 (the only plan file version)"),
    ("number-as-text", _swap("0.8", "'0.8'"), "step_duration", "text, not a number: drop the quotes"),
    ("yaml-1e3-is-text", _swap("yaw_deg: 5}", "yaw_deg: 1e3}"), "footsteps[2].yaw_deg", "write 1.0e3"),
    ("position-two", _swap("[0, 0.04, 0]", "[0, 0.04]"), "footsteps[1].position", "2 given"),
    ("position-four", _swap("[0, 0.04, 0]", "[0, 0.04, 0, 1]"), "footsteps[1].position", "3 finite numbers"),
    ("ssp-list-short", "ssp_durations: [0.6]\ndsp_durations: [0.2, 0.2, 0.2]\n" + STANCE, "ssp_durations", "a list of 2 positive"),
    ("dsp-list-long", "ssp_durations: [0.6, 0.6]\ndsp_durations: [0.2, 0.2, 0.2, 0.2]\n" + STANCE, "dsp_durations", "a list of 3 finite durations"),
    ("ssp-not-list", "ssp_durations: 0.6\ndsp_durations: [0.2, 0.2, 0.2]\n" + STANCE, "ssp_durations", "a list of 2"),
    ("speed-limit-three", "zmp_speed_limit: [1, 1, 1]\n" + GOOD, "zmp_speed_limit", "2 positive finite speeds"),
    ("speed-limit-zero", "zmp_speed_limit: [1, 0]\n" + GOOD, "zmp_speed_limit[1]", "> 0"),
    ("shape-zero-length", "foot_shape: {length: 0, width: 0.06}\n" + GOOD, "foot_shape.length", "> 0"),
    ("shape-text-width", "foot_shape: {width: wide}\n" + GOOD, "foot_shape.width", "a finite number > 0"),
    ("shape-not-mapping", "foot_shape: [0.1, 0.06]\n" + GOOD, "foot_shape", "a mapping"),
]  # fmt: skip


def _write(tmp_path: Path, content, name: str = "plan") -> Path:
    suffix, text = ("yaml", content) if isinstance(content, str) else content
    path = tmp_path / f"{name}.{suffix}"
    path.write_text(text, encoding="utf-8")
    return path


def _check(exc: pytest.ExceptionInfo, path: Path, key: str, accepted: str) -> None:
    e = exc.value
    msg = str(e)
    assert type(e) is PlanFileError and isinstance(e, PlanError) and isinstance(e, ValidationError)
    assert not isinstance(e, (KeyError, TypeError))
    assert "\n" not in msg and len(msg) < 400, msg
    assert str(path) in msg and e.source == str(path), msg
    assert e.name == key, msg
    if key:
        assert f": {key} " in msg, msg
    assert accepted in msg, msg
    rest = msg.replace(str(path), "")
    assert "Traceback" not in rest and "Error" not in rest, msg  # no parser exception names


def test_good_content_loads(tmp_path):
    plan = load_plan(_write(tmp_path, GOOD))
    assert plan.n_swings == 2 and plan.footsteps[2].yaw == pytest.approx(math.radians(5))


@pytest.mark.parametrize(
    ("content", "key", "accepted"),
    [c[1:] for c in BAD_CONTENT],
    ids=[c[0] for c in BAD_CONTENT],
)
def test_bad_content_is_a_typed_error_with_the_key_path(tmp_path, content, key, accepted):
    path = _write(tmp_path, content)
    with pytest.raises(PlanFileError) as exc:
        load_plan(path)
    _check(exc, path, key, accepted)


# -- bad files ----------------------------------------------------------------------------------
def _make_bad_file(kind: str, tmp_path: Path) -> Path:
    p = tmp_path / "plan.yaml"
    if kind == "directory":
        p.mkdir()
    elif kind == "missing":
        pass
    elif kind == "binary":
        p.write_bytes(b"\x89PNG\r\n\x1a\n\x00\x00\x00\rIHDR")
    elif kind == "not-utf8":
        p.write_bytes(b"footsteps: \xff\xfe\n")
    elif kind == "empty":
        p.write_bytes(b"")
    elif kind == "blank":
        p.write_text("  \n\n\t\n")
    elif kind == "comment-only":
        p.write_text("# nothing here\n")
    elif kind == "too-large":
        p.write_text("# " + "x" * MAX_FILE_BYTES + "\n" + GOOD)
    elif kind == "yaml-syntax":
        p.write_text("footsteps: [1, 2\nstep_duration: : 3\n")
    elif kind == "json-syntax":
        p = tmp_path / "plan.json"
        p.write_text('{"footsteps": [1, 2,}')
    elif kind == "toml-syntax":
        p = tmp_path / "plan.toml"
        p.write_text("step_duration = = 1\n")
    elif kind == "json-deep":
        p = tmp_path / "plan.json"
        p.write_text("[" * 200_000 + "]" * 200_000)
    elif kind == "unknown-suffix":
        p = tmp_path / "plan.txt"
        p.write_text(GOOD)
    elif kind == "no-suffix":
        p = tmp_path / "plan"
        p.write_text(GOOD)
    elif kind == "yaml-duplicate-key":
        p.write_text(GOOD.replace("dsp_duration: 0.2\n", "dsp_duration: 0.2\nstep_duration: 0.9\n"))
    elif kind == "json-duplicate-key":
        p = tmp_path / "plan.json"
        p.write_text(
            json.dumps(plan_to_dict(load_plan(EXAMPLE))).replace(
                '"foot": "left"', '"foot": "left", "foot": "right"', 1
            )
        )
    elif kind == "toml-duplicate-key":
        p = tmp_path / "plan.toml"
        p.write_text("step_duration = 1\nstep_duration = 2\n")
    elif kind == "fifo":
        p = tmp_path / "plan.json"
        os.mkfifo(p)
    return p


BAD_FILES = [
    ("directory", "a file (it is a directory)"),
    ("missing", "an existing file"),
    ("binary", "a UTF-8 text file (it holds NUL bytes: binary?)"),
    ("not-utf8", "a UTF-8 text file (byte 11 is not UTF-8: binary?)"),
    ("empty", "a plan (the file is empty)"),
    ("blank", "a plan (the file is empty)"),
    ("comment-only", "a plan (the file holds no value)"),
    ("too-large", "at most 1,000,000 bytes (1 MB)"),
    ("yaml-syntax", "valid YAML (line 2 column"),
    ("json-syntax", "valid JSON (line 1 column"),
    ("toml-syntax", "valid TOML"),
    ("json-deep", "valid JSON (nested too deeply)"),
    ("unknown-suffix", "a .yaml, .yml, .json or .toml file (suffix '.txt')"),
    ("no-suffix", "a .yaml, .yml, .json or .toml file (no suffix)"),
    ("yaml-duplicate-key", "valid YAML (line 3 column 1: duplicate key 'step_duration')"),
    ("json-duplicate-key", "valid JSON (duplicate key 'foot')"),
    ("toml-duplicate-key", "valid TOML"),
    ("fifo", "a regular file"),
]


@pytest.mark.parametrize(("kind", "accepted"), BAD_FILES, ids=[k for k, _ in BAD_FILES])
def test_bad_file_is_a_typed_error_naming_the_file(tmp_path, kind, accepted):
    if kind == "fifo" and not hasattr(os, "mkfifo"):
        pytest.skip("no FIFOs here")
    path = _make_bad_file(kind, tmp_path)
    with pytest.raises(PlanFileError) as exc:
        load_plan(path)
    _check(exc, path, "", accepted)


def test_unreadable_file(tmp_path, monkeypatch):
    """Permission denied on open (simulated: the tests may run as root, who reads anything)."""
    path = _write(tmp_path, GOOD)

    def denied(*args, **kwargs):
        raise PermissionError(13, "Permission denied")

    monkeypatch.setattr(plan_file, "open", denied, raising=False)
    with pytest.raises(PlanFileError) as exc:
        load_plan(path)
    _check(exc, path, "", "a readable file (Permission denied)")


@pytest.mark.skipif(not hasattr(os, "geteuid") or os.geteuid() == 0, reason="root reads anything")
def test_unreadable_file_by_mode(tmp_path):
    path = _write(tmp_path, GOOD)
    path.chmod(0)
    try:
        with pytest.raises(PlanFileError) as exc:
            load_plan(path)
    finally:
        path.chmod(0o600)
    _check(exc, path, "", "a readable file")


def _many_steps(n: int) -> str:
    steps = [
        {"foot": "left" if i % 2 else "right", "position": [0.05 * (i // 2), 0.04, 0]}
        for i in range(n)
    ]
    return json.dumps({"step_duration": 0.5, "dsp_duration": 0.1, "footsteps": steps})


def test_footstep_limit(tmp_path):
    ok = _write(tmp_path, ("json", _many_steps(MAX_FOOTSTEPS)), "ok")
    assert os.path.getsize(ok) < MAX_FILE_BYTES
    assert len(load_plan(ok).footsteps) == MAX_FOOTSTEPS
    path = _write(tmp_path, ("json", _many_steps(MAX_FOOTSTEPS + 1)), "big")
    with pytest.raises(PlanFileError) as exc:
        load_plan(path)
    _check(exc, path, "footsteps", "a list of 2 to 10000 footsteps (too many)")


def test_file_at_the_size_limit_loads(tmp_path):
    path = tmp_path / "plan.yaml"
    pad = MAX_FILE_BYTES - len(GOOD.encode()) - 3
    path.write_text("#" + "x" * pad + "\n" + GOOD)
    assert os.path.getsize(path) <= MAX_FILE_BYTES
    assert load_plan(path).n_swings == 2


# -- the dict API and saving -----------------------------------------------------------------------
def test_plan_from_dict_errors_name_the_key_without_a_file():
    d = plan_to_dict(load_plan(EXAMPLE))
    d["footsteps"][3]["position"] = [0.0, float("nan"), 0.0]
    with pytest.raises(PlanFileError, match=r"^plan: footsteps\[3\]\.position\[1\] = nan") as exc:
        plan_from_dict(d)
    assert exc.value.source == "<dict>"
    with pytest.raises(PlanFileError, match=r"^plan is not accepted: expected a mapping"):
        plan_from_dict(["not", "a", "mapping"])


def test_save_refuses_bad_targets(tmp_path):
    plan = load_plan(EXAMPLE)
    with pytest.raises(PlanFileError, match=r"a \.yaml, \.yml, \.json or \.toml file"):
        save_plan(plan, tmp_path / "plan.csv")
    (tmp_path / "d.json").mkdir()
    with pytest.raises(PlanFileError, match=r"d\.json.*a writable file path"):
        save_plan(plan, tmp_path / "d.json")
    with pytest.raises(PlanError, match="a FootstepPlan"):
        save_plan({"footsteps": []}, tmp_path / "p.yaml")
    with pytest.raises(PlanFileError, match="a path"):
        load_plan(3)


def test_yaml_anchors_and_merge_keys(tmp_path):
    """A merged mapping may override its base's keys (that is not a duplicate key)."""
    text = (
        TIMING + "footsteps:\n"
        "  - &r {foot: right, position: [0, -0.04, 0]}\n"
        "  - {foot: left, position: [0, 0.04, 0]}\n"
        "  - {<<: *r, yaw_deg: 10}\n"
    )
    plan = load_plan(_write(tmp_path, text))
    assert plan.footsteps[2].position == plan.footsteps[0].position
    assert plan.footsteps[2].yaw == pytest.approx(math.radians(10))


def test_the_documented_example_loads(tmp_path):
    """docs/plans.md's YAML block is a valid plan."""
    doc = (EXAMPLE.parents[1] / "plans.md").read_text()
    block = doc.split("```yaml\n", 1)[1].split("```", 1)[0]
    plan = load_plan(_write(tmp_path, block))
    assert plan.n_swings == 2 and plan.footsteps[3].yaw == pytest.approx(math.radians(5.625))
