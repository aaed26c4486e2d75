"""The guided search of the robustness study (no simulator): on monotone survival functions with
a known limit it finds what plain bisection finds (the limit within the stopping rule, the same
handling outside the bracket), never walks outside the bracket, and with a guess within 30 % of
the limit takes no more walks than plain bisection."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from analysis.cli import main
from analysis.robustness.bisection import (
    GALLOP_RATIO,
    MAX_EVALUATIONS,
    check_guess_factor,
    check_ratio,
    largest_survived,
    tolerance,
)
from analysis.robustness.cells import StudyConfig, preset
from zmpbench.errors import ParameterError

LOW, HIGH = preset("full").bracket


def threshold(limit: float, calls: list):
    """Survives up to ``limit`` N s (monotone); every impulse walked is appended to ``calls``."""

    def fn(j: float):
        calls.append(j)
        return (j <= limit, None if j <= limit else "fall")

    return fn


def search(limit: float, guess: float | None, low=LOW, high=HIGH, ratio=GALLOP_RATIO, **tol):
    calls: list[float] = []
    b = largest_survived(threshold(limit, calls), low, high, guess=guess, ratio=ratio, **tol)
    assert len(calls) == len(b.evaluations)
    return b, calls


def assert_finds(b, calls, limit, low, high, rel=0.05, abs_tol=0.05):
    assert all(low <= j <= high for j in calls), "walked outside the bracket"
    ok = [j for j, s, _ in b.evaluations if s]
    bad = [j for j, s, _ in b.evaluations if not s]
    if ok and bad:
        assert max(ok) < min(bad)  # a monotone function: a consistent bracket
    if limit < low:
        assert (b.status, b.value, b.lower, b.upper) == ("below_bracket", 0.0, None, low)
        assert b.failed_by == "fall"
    elif limit >= high:
        assert (b.status, b.value, b.lower, b.upper) == ("above_bracket", high, high, None)
    else:
        assert b.status == "bracketed" and b.failed_by == "fall"
        assert b.lower == b.value <= limit < b.upper
        assert b.upper - b.lower <= tolerance(b.lower, rel, abs_tol) + 1e-12


@settings(max_examples=300, deadline=None)
@given(
    limit=st.one_of(st.floats(0.01, 0.099), st.floats(0.1, 5.99), st.floats(6.0, 40.0)),
    guess=st.one_of(st.floats(0.0, 100.0), st.sampled_from([0.0, LOW, HIGH, 1e-9, 1e6])),
    ratio=st.floats(1.01, 10.0),
    rel=st.floats(0.0, 0.2),
    abs_tol=st.floats(0.01, 0.5),
)
def test_guided_search_finds_the_limit_within_the_bracket(limit, guess, ratio, rel, abs_tol):
    b, calls = search(limit, guess, ratio=ratio, rel_tol=rel, abs_tol=abs_tol)
    assert_finds(b, calls, limit, LOW, HIGH, rel, abs_tol)
    assert len(calls) <= MAX_EVALUATIONS + 1
    # the first walk is the guess, clipped into the bracket (a guess at/below low: plain)
    assert calls[0] == (min(guess, HIGH) if guess > LOW else LOW)


@settings(max_examples=300, deadline=None)
@given(limit=st.floats(LOW, HIGH, exclude_max=True), error=st.floats(0.7, 1.3))
def test_a_guess_within_30_percent_takes_no_more_walks_than_bisection(limit, error):
    guided, calls = search(limit, limit * error)
    plain, plain_calls = search(limit, None)
    assert_finds(guided, calls, limit, LOW, HIGH)
    assert len(calls) <= len(plain_calls)


def test_guided_search_saves_walks_over_the_measured_spread():
    """Limits 0.7-1.5 x the bound (docs/robustness.md), bounds 0.8-6.3 N s (the full preset's):
    the guided search takes at most 2/3 of plain bisection's walks on average."""
    rng = np.random.default_rng(0)
    bounds = rng.uniform(0.8, 6.3, 500)
    limits = bounds * np.exp(rng.uniform(math.log(0.7), math.log(1.5), 500))
    guided = sum(len(search(L, B)[1]) for L, B in zip(limits, bounds, strict=True))
    plain = sum(len(search(L, None)[1]) for L in limits)
    assert guided <= 2 / 3 * plain, (guided / 500, plain / 500)


@pytest.mark.parametrize(
    "limit, guess",
    [(2.0, 0.11), (2.0, 50.0), (5.5, 0.11), (0.12, 5.9), (0.05, 3.0), (0.05, 0.1),
     (7.0, 3.0), (7.0, 6.0), (2.0, 0.0), (6.0, 6.0), (0.1, 0.1)],
)  # fmt: skip
def test_guesses_far_off_and_at_the_ends(limit, guess):
    b, calls = search(limit, guess)
    assert_finds(b, calls, limit, LOW, HIGH)


def test_a_guess_on_an_end_walks_it_first():
    b, calls = search(7.0, 6.0)  # survives the high end: one walk
    assert calls == [HIGH] and b.status == "above_bracket"
    b, calls = search(0.05, 0.1)  # the low end, not survived: one walk, as plain bisection
    assert calls == [LOW] and b.status == "below_bracket"


def test_a_tiny_ratio_still_ends_and_finds_the_limit():
    b, calls = search(5.0, 0.2, ratio=1.0001)
    assert_finds(b, calls, 5.0, LOW, HIGH)
    assert len(calls) <= MAX_EVALUATIONS


def test_no_guess_is_plain_bisection():
    b, calls = search(2.0, None)
    assert calls[:3] == [LOW, HIGH, 0.5 * (LOW + HIGH)]


@pytest.mark.parametrize(
    "kwargs, name",
    [({"guess": -0.1}, "guess"), ({"guess": math.nan}, "guess"), ({"guess": "1"}, "guess"),
     ({"guess": 1.0, "ratio": 1.0}, "gallop_ratio"), ({"guess": 1.0, "ratio": 0.5}, "gallop_ratio"),
     ({"guess": 1.0, "ratio": 11.0}, "gallop_ratio"),
     ({"guess": 1.0, "ratio": math.inf}, "gallop_ratio")],
)  # fmt: skip
def test_bad_search_parameters_are_typed_errors(kwargs, name):
    with pytest.raises(ParameterError) as err:
        largest_survived(threshold(1.0, []), LOW, HIGH, **kwargs)
    assert err.value.name == name
    assert err.value.value is kwargs["guess" if name == "guess" else "ratio"]


@pytest.mark.parametrize(
    "field, value, accepted",
    [("search", "bisect", "one of ['guided', 'bisection']"), ("guess_factor", 0.0, "(0, 100]"),
     ("guess_factor", -1.0, "(0, 100]"), ("guess_factor", "1", "a finite number"),
     ("gallop_ratio", 1.0, "(1, 10]"), ("gallop_ratio", 0.9, "(1, 10]"),
     ("gallop_ratio", math.nan, "a finite number")],
)  # fmt: skip
def test_bad_study_search_settings_name_value_and_range(field, value, accepted):
    with pytest.raises(ParameterError) as err:
        StudyConfig(**{field: value})
    assert err.value.name == field and accepted in err.value.accepted
    assert err.value.value is value


def test_checks_return_the_floats():
    assert check_ratio(2) == 2.0 and check_guess_factor(np.float32(0.5)) == 0.5
    assert StudyConfig().search == "guided" and StudyConfig(search="bisection").search


@pytest.mark.parametrize(
    "argv", [["--search", "plain"], ["--guess-factor", "0"], ["--gallop-ratio", "1"],
             ["--gallop-ratio", "fast"]],
)  # fmt: skip
def test_command_bad_search_input_exit_code_2(argv, tmp_path, capsys):
    assert main(["robustness", "--out", str(tmp_path / "o"), *argv]) == 2
    assert not (tmp_path / "o").exists()
