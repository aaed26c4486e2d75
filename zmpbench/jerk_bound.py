"""The seed paper's jerk-bounded double support (Sec. II-C, Eqs. 9-12): the largest ZMP speed
that keeps the CoM jerk within a bound, and the shortest double support that moves the ZMP across
a support displacement at that speed. :class:`~zmpbench.plan.FootstepPlan` uses them to lengthen
double supports (``with_jerk_bounded_dsp``).
"""

from __future__ import annotations

import math

from zmpbench.checks import as_float, non_negative, positive
from zmpbench.errors import JerkBoundError, PlanError
from zmpbench.lipm import GRAVITY


def max_zmp_speed(
    com_height: float, max_jerk: float, max_com_speed: float, gravity: float = GRAVITY
) -> float:
    """Largest ZMP speed that keeps the CoM jerk within ``max_jerk`` [m/s] (seed paper, Eq. 9).

    ``max|x_zmp'| = (H / g) * max|x_com'''| - max|x_com'|``. With the paper's numbers
    (H = 0.313 m, 20 m/s^3, 0.2 m/s, g = 9.8066) this is 0.4383 m/s.

    Raises:
        JerkBoundError: the bound has no positive solution, ``(H / g) * max_jerk <= max_com_speed``.
    """
    H = positive("com_height", com_height, JerkBoundError)
    j = positive("max_jerk", max_jerk, JerkBoundError)
    v = non_negative("max_com_speed", max_com_speed, JerkBoundError)
    g = positive("gravity", gravity, JerkBoundError)
    speed = H / g * j - v
    if not math.isfinite(speed):
        raise JerkBoundError(
            "max_jerk", max_jerk, "a bound with a finite (H / g) * max_jerk",
            f"com_height = {H:g} m times max_jerk overflows",
        )  # fmt: skip
    if speed <= 0.0:
        raise JerkBoundError(
            "max_jerk",
            max_jerk,
            f"a bound > g * max_com_speed / H = {g * v / H:.4g} m/s^3",
            f"Eq. 9 has no positive ZMP speed: (H/g) * max_jerk = {H / g * j:.4g} m/s "
            f"<= max_com_speed = {v:.4g} m/s",
        )
    return speed


def dsp_duration(
    delta_x: float,
    delta_y: float,
    com_height: float,
    max_jerk: float,
    max_com_speed: float,
    gravity: float = GRAVITY,
) -> float:
    """Shortest DSP for a support displacement (delta_x, delta_y) [s] (seed paper, Eqs. 11-12).

    The larger of ``|dx| / max|x_zmp'|`` and ``|dy| / max|y_zmp'|``, with the same speed bound on
    both axes (Eq. 9). The paper's first step, 0 -> 0.08 m, gives 182.5 ms.
    """
    dx = as_float("delta_x", delta_x, JerkBoundError)
    dy = as_float("delta_y", delta_y, JerkBoundError)
    speed = max_zmp_speed(com_height, max_jerk, max_com_speed, gravity)
    return max(abs(dx), abs(dy)) / speed


def _peak_factor(value: float) -> float:
    """A transfer shape's peak-to-mean speed ratio: a finite number >= 1 (1: constant speed)."""
    v = as_float("peak_factor", value, PlanError)
    if v < 1.0:
        raise PlanError(
            "peak_factor",
            value,
            "a number >= 1",
            "the peak speed of a transfer is at least its mean",
        )
    return v
