"""Swing-foot trajectory by raised-cosine interpolation (seed paper, Sec. III).

The swing foot moves from its lift-off pose to its landing pose during one single support of
duration ``D``. With the phase ``u = (t - t_liftoff) / D`` in [0, 1] and the raised cosine
``s(u) = (1 - cos(pi u)) / 2``:

* horizontal and vertical travel: ``p(u) = p0 + (p1 - p0) s(u)``;
* clearance: ``+ h (1 - cos(2 pi u)) / 2`` along the trajectory frame's z (against gravity), so on
  flat ground the foot peaks at height ``h`` (the *swing height*, which the paper does not give)
  at mid-swing;
* ankle roll, pitch (and yaw, relative to T): ``a(u) = a0 + (a1 - a0) s(u)``, i.e. sinusoidally
  from the lift-off orientation to the landing orientation (the terrain's gradient at the landing
  site).

Every term has zero velocity at ``u = 0`` and ``u = 1``, so the foot leaves and lands at rest.

On uneven terrain (:func:`terrain_swing_positions`) the travel from lift-off to landing (all three
coordinates) follows the raised cosine over ``[w0, 1 - w1]`` of the swing only (the *travel
windows*), while the clearance bump spans the whole swing: the foot can rise before it moves
forward (toe clearance over a riser ahead, stairs up) and come down almost vertically onto the
landing site (heel clearance over the edge behind it, stairs down). The caller chooses the bump
height (the controller raises it until the sole clears the terrain, see
:mod:`zmpbench.sim.controller`). Without windows it is exactly :func:`swing_positions`. The
positions are those of the frame the caller chose (the trajectory frame T of the step, see
:mod:`zmpbench.frames`); all arrays are vectorised over ``u``.

A swing *up* (landing higher than lift-off: stairs, upslopes) can also finish its vertical travel
early: with ``rise_end`` the height goes from lift-off to landing over ``[0, rise_end]`` of the
swing (raised cosine), the horizontal travel keeps its window. The foot is then already at the
landing height when its toe crosses the next riser's edge, so the clearance bump can stay at
``swing_height`` instead of growing (on 30 mm / 125 mm stairs it grew to 60-85 mm, folding the
swing leg past its knee, hip-pitch and ankle-roll limits).

The sole's toe-down pitch (:func:`toe_off_bump`, :func:`pitch_about`) is the caller's: the
controller pitches the foot about its front pads, heel up, from the end of the double support
through the first part of the swing.
"""

from __future__ import annotations

import math

import numpy as np

from zmpbench.checks import non_negative, positive
from zmpbench.errors import ValidationError


def _phase(u: np.ndarray | float) -> np.ndarray:
    uu = np.atleast_1d(np.asarray(u, dtype=float))
    if not np.all(np.isfinite(uu)) or np.any(uu < 0.0) or np.any(uu > 1.0):
        bad = uu[~((uu >= 0.0) & (uu <= 1.0))]
        raise ValidationError("u", float(bad[0]), "a swing phase in [0, 1]")
    return uu


def raised_cosine(u: np.ndarray | float) -> tuple[np.ndarray, np.ndarray]:
    """``s(u) = (1 - cos(pi u)) / 2`` and ``ds/du = (pi / 2) sin(pi u)``, for ``u`` in [0, 1]."""
    uu = _phase(u)
    return 0.5 - 0.5 * np.cos(math.pi * uu), 0.5 * math.pi * np.sin(math.pi * uu)


def clearance(u: np.ndarray | float) -> tuple[np.ndarray, np.ndarray]:
    """Unit clearance bump ``c(u) = (1 - cos(2 pi u)) / 2`` (peak 1 at u = 0.5) and ``dc/du``."""
    uu = _phase(u)
    return 0.5 - 0.5 * np.cos(2.0 * math.pi * uu), math.pi * np.sin(2.0 * math.pi * uu)


def swing_positions(
    start: np.ndarray, end: np.ndarray, height: float, u: np.ndarray | float
) -> np.ndarray:
    """Foot positions (n, 3) [m] at phases ``u`` between ``start`` and ``end`` (3,) [m].

    ``height`` [m] >= 0 is the clearance added along z (module docstring).
    """
    h = non_negative("swing_height", height)
    p0, p1 = _vec3("start", start), _vec3("end", end)
    s, _ = raised_cosine(u)
    c, _ = clearance(u)
    out = p0 + np.outer(s, p1 - p0)
    out[:, 2] += h * c
    return out


def terrain_swing_positions(
    start: np.ndarray,
    end: np.ndarray,
    height: float,
    u: np.ndarray | float,
    window: tuple[float, float] = (0.0, 0.0),
    rise_end: float | None = None,
) -> np.ndarray:
    """Foot positions (n, 3) [m] over uneven terrain (module docstring).

    ``p(u) = p0 + (p1 - p0) s(v) + height c(u) e_z`` with ``v = (u - w0) / (1 - w0 - w1)``
    clipped to [0, 1]: the travel (horizontal and vertical) is confined to ``[w0, 1 - w1]``, the
    clearance bump is not. With ``rise_end`` the vertical travel is ``(z1 - z0) s(u / rise_end)``
    instead (``u / rise_end`` clipped to [0, 1]): done by ``rise_end`` of the swing.

    Args:
        start, end: lift-off and landing positions (3,) [m].
        height: the clearance bump's peak [m], >= 0.
        u: swing phases in [0, 1].
        window: shares of the swing without travel after lift-off and before landing, each >= 0,
            summing to < 1.
        rise_end: share of the swing in (0, 1] by which the vertical travel is done; None: the
            travel window's.
    """
    h = non_negative("swing_height", height)
    p0, p1 = _vec3("start", start), _vec3("end", end)
    uu = _phase(u)
    w0, w1 = (float(w) for w in window)
    if not (w0 >= 0.0 and w1 >= 0.0 and w0 + w1 < 1.0):
        raise ValidationError("window", window, "two shares >= 0 summing to < 1")
    s, _ = raised_cosine(np.clip((uu - w0) / (1.0 - w0 - w1), 0.0, 1.0))
    c, _ = clearance(uu)
    out = p0 + np.outer(s, p1 - p0)
    if rise_end is not None:
        r = float(rise_end)
        if not 0.0 < r <= 1.0:
            raise ValidationError("rise_end", rise_end, "a share of the swing in (0, 1]")
        sz, _ = raised_cosine(np.clip(uu / r, 0.0, 1.0))
        out[:, 2] = p0[2] + sz * (p1[2] - p0[2])
    out[:, 2] += h * c
    return out


def toe_off_bump(
    u: np.ndarray | float, start: float = 0.0, peak: float = 0.3, end: float = 1.0
) -> np.ndarray:
    """Unit bump of a toe-down (heel-up) pitch over the phases ``u`` (any real numbers).

    0 up to ``start``, ``sin^2(pi (u - start) / (2 (peak - start)))`` up to ``peak`` (where it is
    1), ``cos^2(pi (u - peak) / (2 (end - peak)))`` down to 0 at ``end``, 0 after: continuous with
    a continuous slope (C1). ``start`` may be negative (before lift-off: a heel-off in the double
    support). Needs ``start < peak < end``.
    """
    if not (start < peak < end):
        raise ValidationError(
            "toe-off phases", (start, peak, end), "start < peak < end (shares of the swing)"
        )
    uu = np.asarray(u, dtype=float)
    rise = np.sin(0.5 * math.pi * np.clip((uu - start) / (peak - start), 0.0, 1.0)) ** 2
    fall = np.cos(0.5 * math.pi * np.clip((uu - peak) / (end - peak), 0.0, 1.0)) ** 2
    return np.where(uu <= peak, rise, fall)


def pitch_about(
    position: np.ndarray, rotation: np.ndarray, angle: np.ndarray, pivot_ahead: float
) -> tuple[np.ndarray, np.ndarray]:
    """Sole poses pitched toe-down by ``angle`` (n,) [rad] about the sole's own y axis through
    the point ``pivot_ahead`` [m] ahead of the sole centre, on the sole.

    ``position`` (n, 3) and ``rotation`` (n, 3, 3) are the sole-centre poses before the pitch; the
    pivot point keeps its place: ``p' = p + R e - R Ry(angle) e`` with ``e = (pivot_ahead, 0, 0)``.
    Returns the new positions (n, 3) and rotations (n, 3, 3).
    """
    a = np.atleast_1d(np.asarray(angle, dtype=float))
    c, s = np.cos(a), np.sin(a)
    ry = np.zeros((a.size, 3, 3))
    ry[:, 0, 0], ry[:, 0, 2], ry[:, 1, 1], ry[:, 2, 0], ry[:, 2, 2] = c, s, 1.0, -s, c
    rot = np.asarray(rotation, dtype=float)
    new_rot = rot @ ry
    e = np.array([float(pivot_ahead), 0.0, 0.0])
    return np.asarray(position, dtype=float) + rot @ e - new_rot @ e, new_rot


def swing_velocities(
    start: np.ndarray, end: np.ndarray, height: float, u: np.ndarray | float, duration: float
) -> np.ndarray:
    """Foot velocities (n, 3) [m/s] at phases ``u`` for a swing lasting ``duration`` [s]."""
    h = non_negative("swing_height", height)
    d = positive("duration", duration)
    p0, p1 = _vec3("start", start), _vec3("end", end)
    _, ds = raised_cosine(u)
    _, dc = clearance(u)
    out = np.outer(ds, p1 - p0)
    out[:, 2] += h * dc
    return out / d


def swing_angles(start: np.ndarray, end: np.ndarray, u: np.ndarray | float) -> np.ndarray:
    """Angles (n, k) [rad] interpolated sinusoidally from ``start`` to ``end`` (k,) [rad]."""
    a0 = np.atleast_1d(np.asarray(start, dtype=float))
    a1 = np.atleast_1d(np.asarray(end, dtype=float))
    if a0.shape != a1.shape or a0.ndim != 1:
        raise ValidationError("end", a1.tolist(), f"angles of the same shape as start {a0.shape}")
    s, _ = raised_cosine(u)
    return a0 + np.outer(s, a1 - a0)


def _vec3(name: str, v: np.ndarray) -> np.ndarray:
    a = np.asarray(v, dtype=float).reshape(-1)
    if a.shape != (3,) or not np.all(np.isfinite(a)):
        raise ValidationError(name, a.tolist(), "3 finite numbers [m]")
    return a
