"""Leg forward kinematics, closed-form leg inverse kinematics and the model-side whole-body CoM of
a biped described by a :class:`~zmpbench.robots.model.BipedDescription`.

Frames (see ``docs/hoap2_model.md``): poses are 4x4 homogeneous transforms in metres. The leg
chain from the pelvis (``ROOT``) is ``T(0, ±hip_y, 0) Rz(hip_yaw) Rx(hip_roll) Ry(hip_pitch)
T(0, 0, -thigh) Ry(knee) T(0, 0, -shank) Ry(ankle_pitch) Rx(ankle_roll) T(0, 0, -ankle_to_sole)``;
the end frame is the sole frame ``RLEGEE``/``LLEGEE``: on the sole surface (ground contact
plane), directly under the ankle axes, axes parallel to the foot.

Angles are radians, in the order hip yaw, hip roll, hip pitch, knee, ankle pitch, ankle roll. Leg
IK never clips: a target that cannot be reached, or needs an angle outside the joint ranges,
raises :class:`~zmpbench.robots.base.UnreachableError`.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence

import numpy as np

from zmpbench.frames import rot_x, rot_y, rot_z
from zmpbench.robots import body_com
from zmpbench.robots.base import Side, UnreachableError
from zmpbench.robots.model import (
    LEG_JOINT_SUFFIXES,
    BipedDescription,
    LinkSpec,
    build_links,
    joint_names,
)

#: Slack (rad) on joint-range checks, for round-off only.
LIMIT_TOL_RAD = 1e-9
#: Relative slack on the straight-knee reach, for round-off only.
REACH_TOL = 1e-12

_ROT = {"X": rot_x, "Y": rot_y, "Z": rot_z}
_EYE3 = np.eye(3)


def _close(a: np.ndarray, b: np.ndarray, atol: float, rtol: float) -> bool:
    """``np.allclose(a, b, rtol, atol)`` for finite arrays (NaN: False), without its overhead."""
    return bool(np.all(np.abs(a - b) <= atol + rtol * np.abs(b)))


def normalize_side(side: str) -> Side:
    """Map ``"R"``, ``"r"``, ``"right"`` -> ``"R"`` and the same for left; else raise ValueError."""
    s = side.strip().lower()
    if s in ("r", "right"):
        return "R"
    if s in ("l", "left"):
        return "L"
    raise ValueError(f"side must be 'R' or 'L' (or 'right'/'left'), got {side!r}")


def decompose_zxy(r: np.ndarray) -> tuple[float, float, float]:
    """Angles (a, b, c) rad with ``r = Rz(a) Rx(b) Ry(c)`` and ``b`` in [-pi/2, pi/2]."""
    b = math.asin(max(-1.0, min(1.0, r[2, 1])))
    a = math.atan2(-r[0, 1], r[1, 1])
    c = math.atan2(-r[2, 0], r[2, 2])
    return a, b, c


def hip_from_ankle(rows: tuple, p: tuple, h: float, hip_y: float) -> tuple:
    """The hip seen from the ankle, in the foot's axes: ``R^T (hip - (p + R [0, 0, h]))`` for
    the sole pose's rotation rows ``rows`` and position ``p`` (floats, or arrays of them), the
    hip at ``(0, hip_y, 0)`` and the ankle ``h`` above the sole."""
    (a00, a01, a02), (a10, a11, a12), (a20, a21, a22) = rows
    px, py, pz = p
    d0 = 0.0 - (px + a02 * h)
    d1 = hip_y - (py + a12 * h)
    d2 = 0.0 - (pz + a22 * h)
    return (a00 * d0 + a10 * d1 + a20 * d2, a01 * d0 + a11 * d1 + a21 * d2,
            a02 * d0 + a12 * d1 + a22 * d2)  # fmt: skip


def fk_entries(trig: tuple, hip_y: float, thigh: float, shank: float, ankle: float) -> tuple:
    """The top three rows (3 x 4 entries) of the sole pose of :meth:`LegKinematics.leg_fk`'s
    chain from the cosines and sines ``(c1, s1, c2, s2, c3, s3, ck, sk, ca, sa, c6, s6)`` of the
    hip yaw, hip roll, hip pitch, hip pitch + knee, that + ankle pitch, and ankle roll: floats
    (the IK's final FK guard) or arrays of them (the batch IK's), the same operations in the same
    order either way."""
    c1, s1, c2, s2, c3, s3, ck, sk, ca, sa, c6, s6 = trig
    # Rz Rx = [[c1, -s1 c2, s1 s2], [s1, c1 c2, -c1 s2], [0, s2, c2]]; a pitch b about y
    # maps z to (sin b, 0, cos b) and x to (cos b, 0, -sin b) in the Rz Rx frame
    zx = ((c1, -s1 * c2, s1 * s2), (s1, c1 * c2, -c1 * s2), (0.0, s2, c2))

    def along(cb, sb, x, y, z) -> tuple:  # Rz Rx Ry(b) (x, y, z)
        u, w = cb * x + sb * z, -sb * x + cb * z
        return tuple(r[0] * u + r[1] * y + r[2] * w for r in zx)

    down_t, down_s = along(c3, s3, 0.0, 0.0, -thigh), along(ck, sk, 0.0, 0.0, -shank)
    fx = along(ca, sa, 1.0, 0.0, 0.0)
    fy = along(ca, sa, 0.0, c6, s6)
    fz = along(ca, sa, 0.0, -s6, c6)
    p = (
        down_t[0] + down_s[0] - ankle * fz[0],
        hip_y + down_t[1] + down_s[1] - ankle * fz[1],
        down_t[2] + down_s[2] - ankle * fz[2],
    )
    return ((fx[0], fy[0], fz[0], p[0]), (fx[1], fy[1], fz[1], p[1]),
            (fx[2], fy[2], fz[2], p[2]))  # fmt: skip


def leg_joint_names_for(side: str) -> tuple[str, ...]:
    """Model joint names of one leg, hip yaw first."""
    p = "rleg" if normalize_side(side) == "R" else "lleg"
    return tuple(f"{p}_{k}" for k in LEG_JOINT_SUFFIXES)


class LegKinematics:
    """The kinematics of one description (module docstring). Immutable after construction.

    Attributes:
        description: the :class:`BipedDescription`.
        links: its link table (:func:`~zmpbench.robots.model.build_links`).
        joint_names: its revolute joints in URDF order.
        total_mass: sum of the link masses [kg].
    """

    def __init__(self, description: BipedDescription) -> None:
        self.description = description
        self.links: tuple[LinkSpec, ...] = build_links(description)
        self.joint_names: tuple[str, ...] = joint_names(self.links)
        self.total_mass: float = float(sum(lk.mass for lk in self.links))
        self._com_plan = body_com.com_plan(self.links)
        self._thigh = description.thigh
        self._shank = description.shank
        self._ankle_to_sole = description.ankle_to_sole
        self._hip_y = description.hip_y
        self._limits_rad = {
            side: {
                k: tuple(math.radians(x) for x in v)
                for k, v in description.leg_limits(side).items()
            }
            for side in ("R", "L")
        }

    def hip_position(self, side: str) -> np.ndarray:
        """Hip joint centre (the meeting point of the three hip axes) in ROOT (m)."""
        s = normalize_side(side)
        return np.array([0.0, -self._hip_y if s == "R" else self._hip_y, 0.0])

    def leg_fk(self, side: str, q: Sequence[float]) -> np.ndarray:
        """Sole-frame pose (4x4, m) relative to ROOT for leg angles ``q`` (6 values, rad, hip yaw
        first)."""
        if len(q) != 6:
            raise ValueError(f"leg_fk needs 6 angles, got {len(q)}")
        q1, q2, q3, q4, q5, q6 = (float(a) for a in q)
        r_hip = rot_z(q1) @ rot_x(q2) @ rot_y(q3)
        r_knee = r_hip @ rot_y(q4)
        r_foot = r_knee @ rot_y(q5) @ rot_x(q6)
        hip, thigh, shank, ankle = self._fk_vectors(side)
        p = hip + r_hip @ thigh + r_knee @ shank + r_foot @ ankle
        t = np.eye(4)
        t[:3, :3] = r_foot
        t[:3, 3] = p
        return t

    def _fk_vectors(self, side: str) -> tuple[np.ndarray, ...]:
        """:meth:`leg_fk`'s constant vectors of a side: the hip position and the thigh, shank
        and ankle-to-sole segments times (0, 0, -1), made once (read-only)."""
        cache = self.__dict__.setdefault("_fk_cache", {})
        out = cache.get(side)
        if out is None:
            down = np.array([0.0, 0.0, -1.0])
            out = (self.hip_position(side), self._thigh * down, self._shank * down,
                   self._ankle_to_sole * down)  # fmt: skip
            for v in out:
                v.setflags(write=False)
            cache[side] = out
        return out

    def leg_ik(self, side: str, pose: np.ndarray) -> np.ndarray:
        """Closed-form leg IK: the 6 angles (rad) that put the sole frame at ``pose`` (4x4, ROOT
        frame).

        The knee is taken bent forward (knee >= 0, the only branch its range allows). Raises
        :class:`UnreachableError` if the ankle is farther from the hip than thigh + shank, if the
        knee would leave its range, if any angle leaves its joint range, or (as a final guard) if
        FK of the result does not reproduce the target to 1e-9.

        The arithmetic is on Python floats (a 3x3 product in numpy costs ~1 us of call overhead,
        and the walk solves two legs at every 5 ms knot): the same formulas, the same ``math``
        functions and the same order of the sums as :meth:`leg_ik_reference`, and its numpy
        products where BLAS rounds differently (tested equal bit for bit on the walks' targets).
        """
        return np.array(self._leg_ik(side, pose, False)[0])

    def leg_ik_clamped(self, side: str, pose: np.ndarray) -> tuple[np.ndarray, bool]:
        """:meth:`leg_ik` that never stops on the leg's limits, and whether it had to clamp: a
        target past the leg's reach moves the ankle towards the hip along their line to the
        stretched leg (knee 0), a knee past its range is held at its end, and each angle is held
        within its joint range (the joint-limit guard of a position-controlled robot, as
        hrpsys-base's ``SoftErrorLimiter`` limits the commanded angles). The sole then misses
        ``pose``; unclamped, the angles are :meth:`leg_ik`'s bit for bit (and its final FK
        guard still raises). A pose whose rotation is not a rotation is still a ``ValueError``."""
        q, clamped = self._leg_ik(side, pose, True)
        return np.array(q), clamped

    def _leg_ik(self, side: str, pose: np.ndarray, clamp: bool) -> tuple[tuple, bool]:
        """The angles of :meth:`leg_ik` (``clamp`` False: raises past a limit) or of
        :meth:`leg_ik_clamped` (``clamp`` True), and whether any was clamped."""
        s = normalize_side(side)
        t = np.asarray(pose, dtype=float)
        if t.shape != (4, 4):
            raise ValueError(f"pose must be a 4x4 matrix, got shape {t.shape}")
        (a00, a01, a02, px), (a10, a11, a12, py), (a20, a21, a22, pz) = t[:3].tolist()
        cols = ((a00, a10, a20), (a01, a11, a21), (a02, a12, a22))
        for i in range(3):  # R^T R = I (atol 1e-9, rtol 1e-5 on the identity's entries)
            for j in range(3):
                e = cols[i][0] * cols[j][0] + cols[i][1] * cols[j][1] + cols[i][2] * cols[j][2]
                want = 1.0 if i == j else 0.0
                if not abs(e - want) <= 1e-9 + 1e-5 * want:
                    raise ValueError("pose rotation is not a proper rotation matrix")
        det = (
            a00 * (a11 * a22 - a12 * a21)
            - a01 * (a10 * a22 - a12 * a20)
            + a02 * (a10 * a21 - a11 * a20)
        )
        if det < 0:
            raise ValueError("pose rotation is not a proper rotation matrix")
        h = self._ankle_to_sole
        hip_y = -self._hip_y if s == "R" else self._hip_y
        rows = ((a00, a01, a02), (a10, a11, a12), (a20, a21, a22))
        r0, r1, r2 = hip_from_ankle(rows, (px, py, pz), h, hip_y)
        c = math.sqrt(r0 * r0 + r1 * r1 + r2 * r2)
        q4, clamped = self._knee(s, t, c, clamp)
        if clamp and c > (self._thigh + self._shank) * (1.0 + REACH_TOL):
            c = self._thigh + self._shank  # the ankle moved towards the hip, stretched
        a_len = self._thigh
        lim = self._limits_rad[s]
        q6 = math.atan2(r1, r2)
        if q6 > math.pi / 2:
            q6 -= math.pi
        elif q6 < -math.pi / 2:
            q6 += math.pi
        alpha = math.asin(max(-1.0, min(1.0, a_len * math.sin(math.pi - q4) / c))) if c > 0 else 0.0
        q5 = -math.atan2(r0, math.copysign(math.hypot(r1, r2), r2)) - alpha
        # the hip rotation by numpy's 3x3 products, as in the reference (a product written out
        # in floats rounds differently from BLAS's in the last bit)
        r_hip = t[:3, :3] @ rot_x(q6).T @ rot_y(q4 + q5).T
        q1, q2, q3 = decompose_zxy(r_hip)
        q = (q1, q2, q3, q4, q5, q6)
        if clamp:  # past a range (beyond leg_ik's tolerance): held at its end
            held = tuple(
                lo if v < lo - LIMIT_TOL_RAD else hi if v > hi + LIMIT_TOL_RAD else v
                for v, (lo, hi) in zip(q, (lim[sf] for sf in LEG_JOINT_SUFFIXES), strict=True)
            )
            if clamped or held != q:
                return held, True
        for k, suffix in enumerate(LEG_JOINT_SUFFIXES):
            lo, hi = lim[suffix]
            if not (lo - LIMIT_TOL_RAD <= q[k] <= hi + LIMIT_TOL_RAD):
                name = leg_joint_names_for(s)[k]
                raise UnreachableError(
                    s,
                    t,
                    name,
                    f"needs {math.degrees(q[k]):.3f} deg outside [{math.degrees(lo):.1f}, {math.degrees(hi):.1f}] deg",
                )
        if not self._fk_matches(hip_y, q, t):
            raise UnreachableError(
                s, t, "geometry", "no exact solution (FK of the IK result differs)"
            )
        return q, False

    def _knee(self, s: Side, t: np.ndarray, c: float, clamp: bool = False) -> tuple[float, bool]:
        """The knee angle [rad] for a hip-ankle distance ``c`` [m] (the law of cosines), and
        whether it was clamped: past the reach, below the folded leg or past the knee's limit an
        :class:`UnreachableError`, or with ``clamp`` the stretched leg (0), the folded one or the
        limit."""
        a_len, b_len = self._thigh, self._shank
        reach = a_len + b_len
        if c > reach * (1.0 + REACH_TOL):
            if clamp:
                return 0.0, True  # stretched
            raise UnreachableError(
                s, t, "reach", f"hip-ankle distance {c:.6f} m > thigh+shank {reach:.6f} m"
            )
        cos_knee = (c * c - a_len * a_len - b_len * b_len) / (2.0 * a_len * b_len)
        cos_knee = min(1.0, cos_knee)  # round-off within REACH_TOL only
        folded = cos_knee < -1.0
        if folded and not clamp:
            raise UnreachableError(s, t, "knee", "hip-ankle distance too short")
        q4 = math.acos(max(-1.0, cos_knee))
        hi = self._limits_rad[s]["knee"][1]
        if q4 > hi + LIMIT_TOL_RAD:
            if clamp:
                return hi, True
            raise UnreachableError(
                s, t, "knee", f"needs knee {math.degrees(q4):.3f} deg > {math.degrees(hi):.1f} deg"
            )
        return q4, folded

    def _fk_matches(self, hip_y: float, q: tuple[float, ...], t: np.ndarray) -> bool:
        """Whether FK of ``q`` (floats, :meth:`leg_fk`'s chain) is ``t`` to 1e-9 (every entry)."""
        c1, s1 = math.cos(q[0]), math.sin(q[0])
        c2, s2 = math.cos(q[1]), math.sin(q[1])
        c3, s3 = math.cos(q[2]), math.sin(q[2])
        ck, sk = math.cos(q[2] + q[3]), math.sin(q[2] + q[3])
        ca, sa = math.cos(q[2] + q[3] + q[4]), math.sin(q[2] + q[3] + q[4])
        c6, s6 = math.cos(q[5]), math.sin(q[5])
        trig = (c1, s1, c2, s2, c3, s3, ck, sk, ca, sa, c6, s6)
        got = fk_entries(trig, hip_y, self._thigh, self._shank, self._ankle_to_sole)
        want = t[:3].tolist()
        tol = 1e-9
        for i in range(3):
            for j in range(4):
                if not abs(got[i][j] - want[i][j]) <= tol:
                    return False
        bottom = t[3].tolist()
        return bottom == [0.0, 0.0, 0.0, 1.0] or all(
            abs(b - e) <= tol for b, e in zip(bottom, (0.0, 0.0, 0.0, 1.0), strict=True)
        )

    def leg_ik_reference(self, side: str, pose: np.ndarray) -> np.ndarray:
        """:meth:`leg_ik` written with numpy 3x3 products (its first form): the reference the
        float version is tested against (the same angles, bit for bit, on the walks' targets)."""
        s = normalize_side(side)
        t = np.asarray(pose, dtype=float)
        if t.shape != (4, 4):
            raise ValueError(f"pose must be a 4x4 matrix, got shape {t.shape}")
        r_foot = t[:3, :3]
        if not _close(r_foot.T @ r_foot, _EYE3, 1e-9, 1e-5) or np.linalg.det(r_foot) < 0:
            raise ValueError("pose rotation is not a proper rotation matrix")
        ankle = t[:3, 3] + r_foot @ np.array([0.0, 0.0, self._ankle_to_sole])
        # hip seen from the ankle, in foot axes
        r = r_foot.T @ (self.hip_position(s) - ankle)
        c = float(np.linalg.norm(r))
        q4, _ = self._knee(s, t, c)
        a_len = self._thigh
        lim = self._limits_rad[s]
        # ankle: roll from the lateral component, pitch from the sagittal one
        q6 = math.atan2(r[1], r[2])
        if q6 > math.pi / 2:
            q6 -= math.pi
        elif q6 < -math.pi / 2:
            q6 += math.pi
        alpha = math.asin(max(-1.0, min(1.0, a_len * math.sin(math.pi - q4) / c))) if c > 0 else 0.0
        q5 = -math.atan2(r[0], math.copysign(math.hypot(r[1], r[2]), r[2])) - alpha
        r_hip = r_foot @ rot_x(q6).T @ rot_y(q4 + q5).T
        q1, q2, q3 = decompose_zxy(r_hip)
        q = np.array([q1, q2, q3, q4, q5, q6])
        names = leg_joint_names_for(s)
        for k, (name, suffix) in enumerate(zip(names, LEG_JOINT_SUFFIXES, strict=True)):
            lo, hi = lim[suffix]
            if not (lo - LIMIT_TOL_RAD <= q[k] <= hi + LIMIT_TOL_RAD):
                raise UnreachableError(
                    s,
                    t,
                    name,
                    f"needs {math.degrees(q[k]):.3f} deg outside [{math.degrees(lo):.1f}, {math.degrees(hi):.1f}] deg",
                )
        check = self.leg_fk(s, q)
        if not _close(check, t, 1e-9, 0.0):
            raise UnreachableError(
                s, t, "geometry", "no exact solution (FK of the IK result differs)"
            )
        return q

    def link_poses(
        self, q: Mapping[str, float] | None = None, base: np.ndarray | None = None
    ) -> dict[str, np.ndarray]:
        """World (or ROOT, if ``base`` is None) 4x4 frames of every link for joint angles ``q``
        (rad). Missing joints are taken as zero (no PyBullet)."""
        q = q or {}
        out: dict[str, np.ndarray] = {}
        for lk in self.links:
            if lk.parent is None:
                out[lk.name] = np.eye(4) if base is None else np.asarray(base, dtype=float).copy()
                continue
            t = np.eye(4)
            t[:3, 3] = lk.origin
            if lk.joint_type == "revolute":
                assert lk.axis is not None and lk.joint is not None
                t[:3, :3] = _ROT[lk.axis](float(q.get(lk.joint, 0.0)))
            out[lk.name] = out[lk.parent] @ t
        return out

    def whole_body_com(
        self, q: Mapping[str, float] | None = None, base: np.ndarray | None = None
    ) -> np.ndarray:
        """Mass-weighted whole-body CoM (m) in ROOT (or world, given the ROOT pose ``base``):
        :func:`zmpbench.robots.body_com.whole_body_com`, equal to
        :meth:`whole_body_com_reference` bit for bit."""
        return body_com.whole_body_com(self._com_plan, q, base)

    def whole_body_com_reference(
        self, q: Mapping[str, float] | None = None, base: np.ndarray | None = None
    ) -> np.ndarray:
        """:meth:`whole_body_com` from :meth:`link_poses` (its first form): the reference the
        faster one is tested against (the same CoM, bit for bit)."""
        frames = self.link_poses(q, base)
        total = 0.0
        acc = np.zeros(3)
        for lk in self.links:
            if lk.mass <= 0.0:
                continue
            f = frames[lk.name]
            acc += lk.mass * (f[:3, :3] @ np.asarray(lk.com) + f[:3, 3])
            total += lk.mass
        return acc / total
