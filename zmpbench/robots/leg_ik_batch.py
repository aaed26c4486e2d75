"""Leg IK of many sole poses at once: :func:`leg_ik_many`, the angles of
:meth:`~zmpbench.robots.kinematics.LegKinematics.leg_ik` for a stack of poses, bit for bit.

A walk solves both legs at every 5 ms IK knot before it starts (3,728 knots for the paper's walk);
one pose at a time that was about a quarter of a MuJoCo walk's CPU time. Here every step of the
closed form is one numpy operation over the stack: the same formulas in the same order (numpy's
``+ - * /`` and ``sqrt`` round as Python's floats do), the same matrix products stacked, and the
``math`` module's own ``sin``, ``cos``, ``asin``, ``acos``, ``atan2`` and ``hypot`` mapped over the
stack (numpy's may differ from them in the last bit on some builds; ``hypot`` does here), so
the angles are the scalar IK's bit for bit (``tests/robots/test_leg_ik_batch.py``). The checks are the scalar IK's (a proper
rotation, the reach, the knee, the joint ranges, the final FK guard); the first pose that fails
one is solved again by the scalar IK, so its error is exactly the error a pose-by-pose loop
raises, and a disagreement between the two (never seen) would fall back to the scalar IK from
that pose on.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from zmpbench.robots.base import UnreachableError
from zmpbench.robots.kinematics import (
    LIMIT_TOL_RAD,
    REACH_TOL,
    fk_entries,
    hip_from_ankle,
    normalize_side,
)
from zmpbench.robots.model import LEG_JOINT_SUFFIXES


def leg_ik_many(
    kin: Any, side: str, poses: np.ndarray
) -> tuple[np.ndarray, UnreachableError | None]:
    """The leg angles (k, 6) of the leading ``k`` poses of ``poses`` (n, 4, 4) that the leg
    reaches, and the :class:`UnreachableError` of pose ``k`` (None when ``k == n``), as
    ``kin.leg_ik`` gives them one by one. A pose that is not a rotation is a ``ValueError``
    (raised by the scalar IK, as a loop would)."""
    s = normalize_side(side)
    t = np.asarray(poses, dtype=float)
    if t.ndim != 3 or t.shape[1:] != (4, 4):
        raise ValueError(f"poses must be (n, 4, 4), got shape {t.shape}")
    n = t.shape[0]
    rot = t[:, :3, :3]
    px, py, pz = t[:, 0, 3], t[:, 1, 3], t[:, 2, 3]
    ok = np.ones(n, dtype=bool)
    # R^T R = I (atol 1e-9, rtol 1e-5 on the identity's entries), det > 0
    for i in range(3):
        for j in range(3):
            e = rot[:, 0, i] * rot[:, 0, j] + rot[:, 1, i] * rot[:, 1, j]
            e = e + rot[:, 2, i] * rot[:, 2, j]
            want = 1.0 if i == j else 0.0
            ok &= np.abs(e - want) <= 1e-9 + 1e-5 * want
    a00, a01, a02 = rot[:, 0, 0], rot[:, 0, 1], rot[:, 0, 2]
    a10, a11, a12 = rot[:, 1, 0], rot[:, 1, 1], rot[:, 1, 2]
    a20, a21, a22 = rot[:, 2, 0], rot[:, 2, 1], rot[:, 2, 2]
    det = a00 * (a11 * a22 - a12 * a21) - a01 * (a10 * a22 - a12 * a20)
    det = det + a02 * (a10 * a21 - a11 * a20)
    ok &= ~(det < 0)
    h = kin._ankle_to_sole
    hip_y = -kin._hip_y if s == "R" else kin._hip_y
    rows = ((a00, a01, a02), (a10, a11, a12), (a20, a21, a22))
    r0, r1, r2 = hip_from_ankle(rows, (px, py, pz), h, hip_y)
    c = np.sqrt(r0 * r0 + r1 * r1 + r2 * r2)
    a_len, b_len = kin._thigh, kin._shank
    lim = kin._limits_rad[s]
    ok &= ~(c > (a_len + b_len) * (1.0 + REACH_TOL))
    cos_knee = np.minimum((c * c - a_len * a_len - b_len * b_len) / (2.0 * a_len * b_len), 1.0)
    ok &= ~(cos_knee < -1.0)
    # past the reach or folded the angles are NaN or anything: those poses are rejected above
    q4 = _map(math.acos, np.maximum(cos_knee, -1.0))
    ok &= ~(q4 > lim["knee"][1] + LIMIT_TOL_RAD)
    q6 = _map(math.atan2, r1, r2)
    q6 = np.where(q6 > math.pi / 2, q6 - math.pi, np.where(q6 < -math.pi / 2, q6 + math.pi, q6))
    with np.errstate(invalid="ignore", divide="ignore"):
        ratio = a_len * _map(math.sin, math.pi - q4) / c
    clipped = np.nan_to_num(np.maximum(np.minimum(ratio, 1.0), -1.0))  # NaN: a rejected knot
    alpha = np.where(c > 0, _map(math.asin, clipped), 0.0)
    q5 = -_map(math.atan2, r0, np.copysign(_map(math.hypot, r1, r2), r2)) - alpha
    r_hip = rot @ _rot_x(q6).transpose(0, 2, 1) @ _rot_y(q4 + q5).transpose(0, 2, 1)
    q2 = _map(math.asin, np.maximum(-1.0, np.minimum(1.0, r_hip[:, 2, 1])))
    q1 = _map(math.atan2, -r_hip[:, 0, 1], r_hip[:, 1, 1])
    q3 = _map(math.atan2, -r_hip[:, 2, 0], r_hip[:, 2, 2])
    q = np.column_stack([q1, q2, q3, q4, q5, q6])
    for k, suffix in enumerate(LEG_JOINT_SUFFIXES):
        lo, hi = lim[suffix]
        ok &= (lo - LIMIT_TOL_RAD <= q[:, k]) & (q[:, k] <= hi + LIMIT_TOL_RAD)
    ok &= _fk_matches(kin, hip_y, q, t)
    bad = np.flatnonzero(~ok)
    if bad.size == 0:
        return q, None
    first = int(bad[0])
    out = [q[:first]]
    for k in range(first, n):  # the scalar IK from the first rejected pose on
        try:
            out.append(np.array(kin._leg_ik(s, t[k], False)[0])[None, :])
        except UnreachableError as exc:
            return np.concatenate(out), exc
    return np.concatenate(out), None


def _map(fn: Any, *args: np.ndarray) -> np.ndarray:
    """``fn`` (a ``math`` function) of each element (of each tuple of elements)."""
    return np.array(list(map(fn, *(a.tolist() for a in args))), dtype=float)


def _rot_x(a: np.ndarray) -> np.ndarray:
    c, s = _map(math.cos, a), _map(math.sin, a)
    r = np.zeros((a.size, 3, 3))
    r[:, 0, 0] = 1.0
    r[:, 1, 1], r[:, 1, 2], r[:, 2, 1], r[:, 2, 2] = c, -s, s, c
    return r


def _rot_y(a: np.ndarray) -> np.ndarray:
    c, s = _map(math.cos, a), _map(math.sin, a)
    r = np.zeros((a.size, 3, 3))
    r[:, 1, 1] = 1.0
    r[:, 0, 0], r[:, 0, 2], r[:, 2, 0], r[:, 2, 2] = c, s, -s, c
    return r


def _fk_matches(kin: Any, hip_y: float, q: np.ndarray, t: np.ndarray) -> np.ndarray:
    """``kin._fk_matches`` of every row: FK of the angles reproduces the pose to 1e-9."""
    cos, sin = math.cos, math.sin
    c1, s1 = _map(cos, q[:, 0]), _map(sin, q[:, 0])
    c2, s2 = _map(cos, q[:, 1]), _map(sin, q[:, 1])
    c3, s3 = _map(cos, q[:, 2]), _map(sin, q[:, 2])
    knee, ankle = q[:, 2] + q[:, 3], q[:, 2] + q[:, 3] + q[:, 4]
    ck, sk = _map(cos, knee), _map(sin, knee)
    ca, sa = _map(cos, ankle), _map(sin, ankle)
    c6, s6 = _map(cos, q[:, 5]), _map(sin, q[:, 5])
    trig = (c1, s1, c2, s2, c3, s3, ck, sk, ca, sa, c6, s6)
    got = fk_entries(trig, hip_y, kin._thigh, kin._shank, kin._ankle_to_sole)
    ok = np.ones(q.shape[0], dtype=bool)
    for i in range(3):
        for j in range(4):
            ok &= np.abs(got[i][j] - t[:, i, j]) <= 1e-9
    for j, e in enumerate((0.0, 0.0, 0.0, 1.0)):
        ok &= np.abs(t[:, 3, j] - e) <= 1e-9
    return ok
