"""The largest impulse survived, by bisection within a stated bracket (:func:`largest_survived`).

Survival is taken to be monotone in the impulse (a push that is survived is survived weaker).
The bracket ``[low, high]`` is checked first: a walk that does not survive ``low`` gives 0
(``"below_bracket"``), one that survives ``high`` gives ``high`` (``"above_bracket"``: at least
that). Otherwise ``lower`` (survived) and ``upper`` (not survived) close in on the limit until
``upper - lower <= max(rel_tol * lower, abs_tol)``; the answer is ``lower``, so the limit lies in
``[value, value + tolerance]``. Each evaluation is one walk: ``ceil(log2((high - low) / tol))``
of them plus the two ends.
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
#: Most evaluations of one bisection (the two ends included).
MAX_EVALUATIONS = 40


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


def largest_survived(
    survives: Callable[[float], tuple[bool, str | None]],
    low: float,
    high: float,
    rel_tol: float = REL_TOL,
    abs_tol: float = ABS_TOL,
) -> Bisection:
    """Bisect ``survives(impulse) -> (survived, how it ended or None)`` on ``[low, high]``
    (module docstring)."""
    lo, hi = check_bracket(low, high)
    rt = as_float("rel_tol", rel_tol, ParameterError)
    at = as_float("abs_tol", abs_tol, ParameterError)
    if not 0.0 <= rt < 1.0:
        raise ParameterError("rel_tol", rel_tol, "in [0, 1)")
    if not 0.0 < at <= hi - lo:
        raise ParameterError("abs_tol", abs_tol, f"in (0, high - low = {hi - lo:g}] N s")
    evals: list[tuple[float, bool, str | None]] = []

    def run(j: float) -> tuple[bool, str | None]:
        ok, how = survives(j)
        evals.append((j, bool(ok), how))
        return bool(ok), how

    ok, how = run(lo)
    if not ok:
        return Bisection(0.0, None, lo, "below_bracket", how, tuple(evals))
    ok, how_hi = run(hi)
    if ok:
        return Bisection(hi, hi, None, "above_bracket", None, tuple(evals))
    lower, upper, failed = lo, hi, how_hi
    while upper - lower > tolerance(lower, rt, at) and len(evals) < MAX_EVALUATIONS:
        mid = 0.5 * (lower + upper)
        ok, how = run(mid)
        if ok:
            lower = mid
        else:
            upper, failed = mid, how
    return Bisection(lower, lower, upper, "bracketed", failed, tuple(evals))


def evaluations_needed(low: float, high: float, abs_tol: float = ABS_TOL) -> int:
    """Upper bound of the walks one bisection takes (the two ends included)."""
    lo, hi = check_bracket(low, high)
    return 2 + max(0, math.ceil(math.log2((hi - lo) / abs_tol)))
