"""Where the next foot may land: the footstep region of a robot, derived from its leg IK.

**The static double-support check** (:func:`landing_reachable`). The support foot's sole centre
is at the origin, flat, heading +x; the landing foot's sole centre at ``(dx, ±dy, dz)``, flat,
turned by ``±dyaw`` (the sign: towards the swing foot's side, so the region is the same for
either support foot). As in the terrain planner's ``pair_reachable``, the CoM is put at each
phase of :data:`DSP_PHASES` of the way from the support to the landing sole centre along the
feet's mean heading (midway between them across it), at the walking height: ``H`` (the robot's
:meth:`~zmpbench.robots.base.Robot.walking_com_height`) above the lower foot plus
:data:`COM_RISE_FRACTION` of the height difference (the walking controller's rule); the pelvis
has the standing pose's CoM offset and tilt, turned by the mean heading; both legs are solved
by the closed-form IK. A landing is reachable if every phase is, with either foot as support.

**The region** (:func:`derive_footstep_region`), a box in (x, y, yaw, z) around the nominal
landing ``(0, hip_spacing, 0, 0)``:

1. along each axis, in each direction, the farthest reachable landing from the nominal one,
   others nominal (steps of :data:`SEARCH_STEPS` outward to the first unreachable one, then
   bisection to :data:`SEARCH_TOL`);
2. each of those eight extents is cut to ``1 - margin`` of itself (``margin`` =
   :data:`REGION_MARGIN`, 25 %: the room a walk needs beyond the static check, for the CoM's
   sideways sway, its dynamic lead over the static phases and the IK along the swing);
3. the step itself comes first: the (x, y) box at yaw 0 and level ground must have its nine
   points (corners, edge midpoints, centre) reachable, else x and y are cut by 10 % until it has;
4. yaw and z then get the largest common share ``f`` of their extents (bisection to 1/64) for
   which the whole box's 81 points (its 16 corners, the edge and face midpoints, the centre) are
   reachable: a box's corners combine the longest, widest, most turned and highest step, so
   ``f`` is small (HOAP-2: about 0.1);
5. ``y``'s lower end is raised, if needed, so that the two soles cannot overlap at any yaw of
   the box: ``dy >= w/2 + (w/2) cos(yaw) + (l/2) sin|yaw| + SOLE_GAP`` (sole ``l`` x ``w``,
   :data:`SOLE_GAP`); the 81 points of step 4 are those of this final box.

What it promises, and what the tests check: every corner of the box (and the 81 points) is a
reachable landing at the walking height in the sense above, for both support feet; the box is
a convex under-approximation of a non-convex reachable set, not the set itself. HOAP-2 (0.2 m
legs, the 70 deg crouch): see ``docs/robots.md`` for the numbers; the paper's step (0.1 m
forward, 0.078 m wide) is inside.
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Sequence

import numpy as np

from zmpbench.robots.base import FootstepRegion, Robot, UnreachableError

#: CoM phases (share of the way from the support to the landing foot) checked in double
#: support, as the terrain planner's (landing at about 0.2, lift-off at about 0.8).
DSP_PHASES = (0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8)
#: Share of the feet's height difference the CoM has risen in double support (the walking
#: controller's default rule: ``H`` above the lower foot plus this share).
COM_RISE_FRACTION = 0.35
#: Share of each static extent left out of the region (module docstring, step 2).
REGION_MARGIN = 0.25
#: Clearance between the two soles at the region's inner edge [m].
SOLE_GAP = 0.005
#: Outward search step per axis (x, y, yaw, z) [m, m, rad, m] and the bisection's tolerance.
SEARCH_STEPS = (0.01, 0.01, math.radians(5.0), 0.01)
SEARCH_TOL = (1e-4, 1e-4, 1e-3, 1e-4)
_AXES = ("x", "y", "yaw", "z")


def _rz(a: float) -> np.ndarray:
    c, s = math.cos(a), math.sin(a)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def _feet(robot: Robot, dx: float, dy: float, dyaw: float, dz: float, support: str):  # noqa: ANN202
    sign = 1.0 if support == "R" else -1.0  # the swing foot is on the left of a right support
    swing = "L" if support == "R" else "R"
    return (support, np.zeros(3), 0.0), (swing, np.array([dx, sign * dy, dz]), sign * dyaw)


def double_support_pose(
    robot: Robot,
    dx: float,
    dy: float,
    dyaw: float = 0.0,
    dz: float = 0.0,
    *,
    phase: float = 0.5,
    support: str = "R",
    rise_fraction: float = COM_RISE_FRACTION,
    walking: tuple[float, np.ndarray, np.ndarray] | None = None,
) -> tuple[dict[str, float], np.ndarray]:
    """The static double support of :func:`landing_reachable` at one CoM ``phase``: the joint
    angles (the standing pose's, legs re-solved) and the pelvis pose (4x4) in the support
    foot's sole-centre frame; raises :class:`~zmpbench.robots.base.UnreachableError`.

    ``walking`` is ``robot.walking_com_height()`` (passed in to save its computation).
    """
    h, offset, tilt = robot.walking_com_height() if walking is None else walking
    feet = _feet(robot, dx, dy, dyaw, dz, support)
    ahead = np.array([robot.sole.centre_ahead, 0.0, 0.0])
    heading = 0.5 * feet[1][2]
    r_pelvis = _rz(heading) @ tilt
    e = np.array([math.cos(heading), math.sin(heading), 0.0])
    n = np.array([-e[1], e[0], 0.0])
    d = feet[1][1]
    com = phase * float(d @ e) * e + 0.5 * float(d @ n) * n
    com[2] = min(0.0, dz) + rise_fraction * abs(dz) + h
    pelvis = np.eye(4)
    pelvis[:3, :3] = r_pelvis
    pelvis[:3, 3] = com - r_pelvis @ offset
    q = robot.standing_pose()
    for side, pos, yaw in feet:
        rot = _rz(yaw)
        target = np.eye(4)
        target[:3, :3] = r_pelvis.T @ rot
        target[:3, 3] = r_pelvis.T @ (pos - rot @ ahead - pelvis[:3, 3])
        q.update(zip(robot.leg_joint_names(side), robot.leg_ik(side, target), strict=True))
    return q, pelvis


def landing_reachable(
    robot: Robot,
    dx: float,
    dy: float,
    dyaw: float = 0.0,
    dz: float = 0.0,
    *,
    support: str = "R",
    phases: Sequence[float] = DSP_PHASES,
    rise_fraction: float = COM_RISE_FRACTION,
    walking: tuple[float, np.ndarray, np.ndarray] | None = None,
) -> str | None:
    """Whether both legs reach a double support with the landing at ``(dx, dy, dyaw, dz)`` from
    the ``support`` foot (module docstring) at every CoM phase of ``phases``; None if so, else
    the first limit met (the :class:`~zmpbench.robots.base.UnreachableError` limit, the phase
    and the leg)."""
    walking = robot.walking_com_height() if walking is None else walking
    for ph in phases:
        try:
            double_support_pose(
                robot,
                dx,
                dy,
                dyaw,
                dz,
                phase=ph,
                support=support,
                rise_fraction=rise_fraction,
                walking=walking,
            )
        except UnreachableError as exc:
            return f"{exc.limit} at CoM phase {ph:g} ({exc.side} leg)"
    return None


def _reachable_both(robot: Robot, p: Sequence[float], walking) -> bool:  # noqa: ANN001
    return all(landing_reachable(robot, *p, support=s, walking=walking) is None for s in ("R", "L"))


def _farthest(robot: Robot, nominal: np.ndarray, axis: int, sign: float, walking) -> float:  # noqa: ANN001
    """Distance from ``nominal`` along ``sign * axis`` to the boundary of the reachable set."""
    step = SEARCH_STEPS[axis]
    unit = np.zeros(4)
    unit[axis] = sign
    if axis == 1 and sign < 0:
        limit = float(nominal[1])  # the feet side by side at most
    elif axis == 2:
        limit = math.pi / 2
    else:
        limit = 2.0 * robot.reach
    lo, hi = 0.0, step
    while hi < limit and _reachable_both(robot, nominal + hi * unit, walking):
        lo, hi = hi, hi + step
    hi = min(hi, limit)
    while hi - lo > SEARCH_TOL[axis]:
        mid = 0.5 * (lo + hi)
        if _reachable_both(robot, nominal + mid * unit, walking):
            lo = mid
        else:
            hi = mid
    return lo


def _inner_y(robot: Robot, yaw_extent: float) -> float:
    w, length = robot.sole.width, robot.sole.length
    return w / 2 + (w / 2) * math.cos(yaw_extent) + (length / 2) * math.sin(yaw_extent) + SOLE_GAP


def _grid(box: np.ndarray) -> list[tuple[float, ...]]:
    return list(itertools.product(*[(lo, 0.5 * (lo + hi), hi) for lo, hi in box]))


def derive_footstep_region(robot: Robot, margin: float = REGION_MARGIN) -> FootstepRegion:
    """The footstep region of ``robot`` (module docstring); deterministic, a few seconds."""
    if not 0.0 <= margin < 1.0:
        raise ValueError(f"margin must be in [0, 1), got {margin!r}")
    walking = robot.walking_com_height()
    nominal = np.array([0.0, robot.hip_spacing, 0.0, 0.0])
    if not _reachable_both(robot, nominal, walking):
        why = landing_reachable(robot, *nominal, walking=walking)
        raise UnreachableError("R", np.eye(4), "nominal landing", f"{robot.name}: {why}")
    # (axis, [minus, plus]) distances from the nominal landing
    ext = (1.0 - margin) * np.array(
        [[_farthest(robot, nominal, a, s, walking) for s in (-1.0, 1.0)] for a in range(4)]
    )

    def box(f: float) -> np.ndarray | None:
        e = ext.copy()
        e[2:] *= f
        b = np.stack([nominal - e[:, 0], nominal + e[:, 1]], axis=1)
        b[1, 0] = max(b[1, 0], _inner_y(robot, float(np.abs(b[2]).max())))
        return b if b[1, 0] < nominal[1] else None

    def ok(b: np.ndarray | None) -> bool:
        return b is not None and all(_reachable_both(robot, p, walking) for p in _grid(b))

    while not ok(box(0.0)):
        ext[:2] *= 0.9
    lo, hi = 0.0, 1.0
    if ok(box(hi)):
        lo = hi
    while hi - lo > 1.0 / 64:
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if ok(box(mid)) else (lo, mid)
    b = box(lo)
    assert b is not None
    return FootstepRegion(
        x=(float(b[0, 0]), float(b[0, 1])),
        y=(float(b[1, 0]), float(b[1, 1])),
        yaw=(float(b[2, 0]), float(b[2, 1])),
        z=(float(b[3, 0]), float(b[3, 1])),
    )
