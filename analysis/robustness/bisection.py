"""The largest impulse survived within a stated bracket (:func:`largest_survived`): plain
bisection, or a search guided by a guess (the cell's physical bound times a factor).

Survival is taken to be monotone in the impulse (a push that is survived is survived weaker).
Both searches end the same way: a walk that does not survive ``low`` gives 0 (``"below_bracket"``),
one that survives ``high`` gives ``high`` (``"above_bracket"``: at least that); otherwise
``lower`` (survived) and ``upper`` (not survived) close in on the limit by halving until
``upper - lower <= max(rel_tol * lower, abs_tol)``; the answer is ``lower``, so the limit lies in
``[value, value + tolerance]``. Each evaluation is one walk.

* ``"bisection"`` (no guess): ``low`` first, then ``high``, then halves:
  ``ceil(log2((high - low) / tol))`` walks plus the two ends (8 for the study's [0.1, 6] N s and
  a limit near 2 N s).
* ``"guided"`` (a guess): the guess, clipped into ``[low, high]``, is walked first; from it the
  search gallops outward by ``ratio`` (up while survived: ``x ratio``; down while not:
  ``/ ratio``; never past ``low`` or ``high``; the ratio is squared after the third step, so a
  guess far off costs a few walks, not dozens) until a survived and a failed impulse are
  neighbours, then halves as above. A guess within 30 % of the limit takes 4-6 walks, never more
  than plain bisection on [0.1, 6] N s (``tests/analysis/test_robustness_search.py``); the ends
  are walked only when the gallop reaches them (or after ``MAX_EVALUATIONS // 2`` walks, when it
  jumps to the end it gallops towards). A guess at or below ``low`` (a bound of 0) gives the
  plain bisection.

Where survival is not monotone (``docs/robustness.md``: some walking cells) the two searches may
stop on different survive/fall transitions; each answer is a survived impulse with a failed one
within the stopping width above it.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field

from zmpbench.checks import as_float
from zmpbench.errors import ParameterError

#: Defaults of the issue: 5 % or 0.05 N s, whichever is larger.
REL_TOL = 0.05
ABS_TOL = 0.05
#: Most evaluations of one search (the two ends included).
MAX_EVALUATIONS = 40
#: The searches (:func:`search_method`); the default of the study.
METHODS = ("guided", "bisection")
#: Default gallop ratio of the guided search (each gallop step multiplies or divides by it):
#: a survived/failed pair 19 % apart is two halvings from the 5 % stopping width (0.19 / 4 <
#: 0.05, with room for rounding; 1.2 would sit on the edge and 1.25 take a third halving).
GALLOP_RATIO = 1.19
#: Default guess factor of the study: guess = factor x the cell's impulsive bound ``m omega d``
#: (measured limits are 0.7-1.5 times it, ``docs/robustness.md``).
GUESS_FACTOR = 1.0


@dataclass(frozen=True)
class Bisection:
    """What :func:`largest_survived` found.

    Attributes:
        value: the largest impulse survived [N s] (0 below the bracket).
        lower: largest survived seen (None: none). upper: smallest not survived (None: none).
        status: ``"bracketed"``, ``"below_bracket"`` or ``"above_bracket"``.
        failed_by: what ended the walk at ``upper`` (e.g. ``"fall"``, ``"ik"``), or None.
        evaluations: (impulse, survived, how) of each walk, in order.
    """

    value: float
    lower: float | None
    upper: float | None
    status: str
    failed_by: str | None
    evaluations: tuple = field(default=())


def check_bracket(low: float, high: float) -> tuple[float, float]:
    """``(low, high)`` as floats, ``0 < low < high <= 200`` N s; a ParameterError otherwise."""
    lo = as_float("bracket.low", low, ParameterError)
    hi = as_float("bracket.high", high, ParameterError)
    if not 0.0 < lo < hi <= 200.0:
        raise ParameterError("bracket", (low, high), "0 < low < high <= 200 N s")
    return lo, hi


def tolerance(lower: float, rel_tol: float = REL_TOL, abs_tol: float = ABS_TOL) -> float:
    """The stopping width at ``lower`` [N s]: ``max(rel_tol * lower, abs_tol)``."""
    return max(rel_tol * lower, abs_tol)


def check_tolerances(rel_tol: float, abs_tol: float, lo: float, hi: float) -> tuple[float, float]:
    """``(rel_tol, abs_tol)`` as floats, ``0 <= rel_tol < 1``, ``0 < abs_tol <= hi - lo``."""
    rt = as_float("rel_tol", rel_tol, ParameterError)
    at = as_float("abs_tol", abs_tol, ParameterError)
    if not 0.0 <= rt < 1.0:
        raise ParameterError("rel_tol", rel_tol, "in [0, 1)")
    if not 0.0 < at <= hi - lo:
        raise ParameterError("abs_tol", abs_tol, f"in (0, high - low = {hi - lo:g}] N s")
    return rt, at


def check_ratio(ratio: float) -> float:
    """The gallop ratio as a float in (1, 10]; a ParameterError otherwise."""
    r = as_float("gallop_ratio", ratio, ParameterError)
    if not 1.0 < r <= 10.0:
        raise ParameterError("gallop_ratio", ratio, "a number in (1, 10]")
    return r


def check_guess_factor(factor: float) -> float:
    """The guess factor (guess = factor x the cell's bound) as a float in (0, 100]."""
    f = as_float("guess_factor", factor, ParameterError)
    if not 0.0 < f <= 100.0:
        raise ParameterError("guess_factor", factor, "a number in (0, 100]")
    return f


def search_method(method: str) -> str:
    """``method`` if it is one of :data:`METHODS`, else a ParameterError listing them."""
    if not isinstance(method, str) or method not in METHODS:
        raise ParameterError("search", method, f"one of {list(METHODS)}")
    return method


def largest_survived(
    survives: Callable[[float], tuple[bool, str | None]],
    low: float,
    high: float,
    rel_tol: float = REL_TOL,
    abs_tol: float = ABS_TOL,
    guess: float | None = None,
    ratio: float = GALLOP_RATIO,
) -> Bisection:
    """Search ``survives(impulse) -> (survived, how it ended or None)`` on ``[low, high]``:
    plain bisection when ``guess`` is None, else the guided search from ``guess`` [N s] (any
    finite number >= 0: clipped into the bracket) galloping by ``ratio`` (module docstring)."""
    lo, hi = check_bracket(low, high)
    rt, at = check_tolerances(rel_tol, abs_tol, lo, hi)
    if guess is not None:
        g = as_float("guess", guess, ParameterError)
        if g < 0.0:
            raise ParameterError("guess", guess, "a finite number >= 0 N s")
        r = check_ratio(ratio)
    evals: list[tuple[float, bool, str | None]] = []

    def run(j: float) -> tuple[bool, str | None]:
        ok, how = survives(j)
        evals.append((j, bool(ok), how))
        return bool(ok), how

    if guess is None or g <= lo:  # plain (a guess at or below low: nothing to guide)
        ok, how = run(lo)
        if not ok:
            return Bisection(0.0, None, lo, "below_bracket", how, tuple(evals))
        ok, how_hi = run(hi)
        if ok:
            return Bisection(hi, hi, None, "above_bracket", None, tuple(evals))
        lower, upper, failed = lo, hi, how_hi
    else:
        lower, upper, failed = _gallop(run, min(g, hi), lo, hi, r, len(evals))
        if upper is None:
            return Bisection(hi, hi, None, "above_bracket", None, tuple(evals))
        if lower is None:
            return Bisection(0.0, None, lo, "below_bracket", failed, tuple(evals))
    while upper - lower > tolerance(lower, rt, at) and len(evals) < MAX_EVALUATIONS:
        mid = 0.5 * (lower + upper)
        ok, how = run(mid)
        if ok:
            lower = mid
        else:
            upper, failed = mid, how
    return Bisection(lower, lower, upper, "bracketed", failed, tuple(evals))


def _gallop(
    run: Callable[[float], tuple[bool, str | None]],
    start: float,
    lo: float,
    hi: float,
    ratio: float,
    done: int,
) -> tuple[float | None, float | None, str | None]:
    """From ``start`` outward by ``ratio`` (squared after each step past the third) until a
    survived ``lower`` and a failed ``upper`` neighbour, or an end of ``[lo, hi]`` is walked
    with the result of the start (``upper`` None: ``hi`` survived; ``lower`` None: ``lo`` did
    not). After ``MAX_EVALUATIONS // 2`` walks (``done`` counted) it jumps to that end."""
    ok, how = run(start)
    lower, upper, failed = (start, None, None) if ok else (None, start, how)
    step, n = ratio, done + 1
    while (upper if ok else lower) is None:
        if ok and lower >= hi or not ok and upper <= lo:
            break
        far = n >= MAX_EVALUATIONS // 2
        j = (hi if far else min(lower * step, hi)) if ok else (lo if far else max(upper / step, lo))
        n += 1
        if n - done > 3:
            step *= step
        survived, how = run(j)
        if survived:
            lower = j
        else:
            upper, failed = j, how
    return lower, upper, failed


def evaluations_needed(low: float, high: float, abs_tol: float = ABS_TOL) -> int:
    """Upper bound of the walks one plain bisection takes (the two ends included)."""
    lo, hi = check_bracket(low, high)
    return 2 + max(0, math.ceil(math.log2((hi - lo) / abs_tol)))
