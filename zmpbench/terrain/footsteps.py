"""Simple, deterministic footstep placement for walking straight across a terrain (+x).

:func:`plan_footsteps` rules, in order:

1. The initial stance: both sole centres at x = 0, y = +-``step_width``/2, on the surface.
2. **Treads** (stairs, stepping tiles: ``Terrain.treads``): one footstep per tread, centred on it
   (so the foot lies fully on the tread, which is at least as long as the foot). The next tread is
   taken when its centre is within ``max_step_length`` of the previous footstep.
3. **Continuous ground** (flat, slopes): the next footstep is ``step_length`` ahead (horizontal
   spacing), moved back in 1 mm steps until the whole sole lies on one planar face of the terrain
   (its four corners and edge midpoints on the same face, ``edge_margin`` from that face's
   boundary), and, before a tread, until the toe stays as far short of the tread as it is from
   the tread's ends on the treads (half the treads' spare length); if no place down to
   20 mm ahead fits, forward in 1 mm steps up to ``max_step_length`` (past a crease).
4. Each footstep's height is the surface height at its centre and its roll and pitch those of the
   surface normal there (:meth:`Terrain.gradient_angles`): the foot lies flat on the face.
5. The walk ends with a closing step bringing the other foot beside the last one, once a footstep
   reaches ``terrain.walk_end`` (or after ``n_steps`` forward footsteps). The closing step is
   level: if the last two footsteps are on different levels (the last tread of a stair and its
   landing, a slope and its plateau), one more ``step_length`` step (shortened until its sole
   lies on the last footstep's face) comes first. A closing step that climbs is half a stride:
   the rear foot then rises behind a hip that hardly moves forward, and its ankle passes -60 deg
   on 30 mm stairs.
6. **Reach**: every consecutive pair is checked with :func:`pair_reachable` (the HOAP-2 legs' IK in
   double support, at CoM phases 0.2 to 0.8 between the feet; the CoM height rule of the
   controller); an unreachable pair raises :class:`TerrainError` naming it and the limit hit.

The planner is replaceable: :func:`terrain_plan` takes an explicit list of footsteps instead.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

import numpy as np

from zmpbench.checks import as_float, boolean, choice, in_range, integer, positive, sequence
from zmpbench.frames import foot_frame, rpy_matrix
from zmpbench.plan import FootShape, Footstep, FootstepPlan
from zmpbench.terrain.base import Terrain, TerrainError

#: Horizontal footstep spacing on continuous ground [m] (seed paper, Sec. IV: 0.1 m).
STEP_LENGTH_M = 0.1
#: Longest footstep spacing the planner accepts between treads [m]: the HOAP-2 model reaches
#: 0.13 m on flat ground in double support (:func:`pair_reachable` with the walking crouch).
MAX_STEP_LENGTH_M = 0.13
#: Lateral distance between the sole centres [m]: the hip spacing (2 x 0.039 m).
STEP_WIDTH_M = 0.078
#: CoM phases (share of the way from the rear to the front foot) checked in double support: the
#: convolution-sum CoM of the paper walk is at 0.19 at landing and 0.80 at lift-off.
DSP_PHASES = (0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8)
#: Longest footstep spacing and step width the planner takes [m] (it searches in 1 mm steps).
MAX_SPACING_M = 1.0
#: Most forward footsteps of one planned walk (``n_steps``, or until ``walk_end``).
MAX_TERRAIN_STEPS = 1000


def _terrain(value: Any) -> Terrain:
    if not isinstance(value, Terrain):
        raise TerrainError("terrain", type(value).__name__, "a zmpbench.terrain.Terrain")
    return value


def _footstep(name: str, value: Any) -> Footstep:
    if not isinstance(value, Footstep):
        raise TerrainError(name, type(value).__name__, "a Footstep")
    return value


def _shape(value: Any) -> FootShape:
    if value is None:
        return FootShape()
    if not isinstance(value, FootShape):
        raise TerrainError("foot_shape", value, "a FootShape or None (the HOAP-2 sole)")
    return value


def foot_on_surface(terrain: Terrain, step: Footstep, shape: FootShape | None = None) -> np.ndarray:
    """Signed heights [m] of the sole's four corners above the surface (0: on it), shape (4,)."""
    _terrain(terrain)
    _footstep("step", step)
    shape = _shape(shape)
    f = foot_frame(step)
    hl, hw = shape.length / 2.0, shape.width / 2.0
    local = np.array([[hl, hw, 0.0], [hl, -hw, 0.0], [-hl, hw, 0.0], [-hl, -hw, 0.0]])
    pts = f.to_world(local)
    return pts[:, 2] - terrain.height(pts[:, 0], pts[:, 1])


def _sole_points(x: float, y: float, yaw: float, pitch_cos: float, shape: FootShape) -> np.ndarray:
    hl, hw = shape.length / 2.0 * pitch_cos, shape.width / 2.0
    local = np.array([[sx * hl, sy * hw] for sx in (-1.0, 0.0, 1.0) for sy in (-1.0, 0.0, 1.0)])
    c, s = math.cos(yaw), math.sin(yaw)
    return local @ np.array([[c, s], [-s, c]]) + (x, y)


def _on_one_face(terrain: Terrain, x: float, y: float, shape: FootShape, margin: float) -> bool:
    _, n, idx0 = terrain.surface(x, y)
    if int(idx0) == -2:
        return False
    pts = _sole_points(x, y, 0.0, float(n[2]) / math.hypot(n[0], n[2]) if n[2] else 1.0, shape)
    _, _, idx = terrain.surface(pts[:, 0], pts[:, 1])
    if not np.all(idx == idx0):
        return False
    if margin > 0.0:
        return bool(np.all(terrain.edge_distance(pts[:, 0], pts[:, 1]) >= margin))
    return True


def footstep_on(terrain: Terrain, foot: str, x: float, y: float, yaw: float = 0.0) -> Footstep:
    """A footstep of ``foot`` with its sole centre at (x, y) on the surface, flat on it."""
    _terrain(terrain)
    choice("foot", foot, ("left", "right"), TerrainError)
    x, y = as_float("x", x, TerrainError), as_float("y", y, TerrainError)
    yaw = as_float("yaw", yaw, TerrainError)
    z = float(terrain.height(x, y))
    if not math.isfinite(z):
        raise TerrainError("footstep (x, y)", (x, y), "a point over the terrain's surface")
    roll, pitch = terrain.gradient_angles(x, y, yaw)
    return Footstep(foot, (x, y, z), yaw=yaw, roll=roll, pitch=pitch)


def pair_reachable(
    rear: Footstep,
    front: Footstep,
    com_height: float | None = None,
    rise_fraction: float | None = None,
    phases: Sequence[float] = DSP_PHASES,
    pose: dict[str, float] | None = None,
    robot: Any = None,
) -> str | None:
    """Whether the robot's legs (default HOAP-2) reach both feet of a double support from its
    standing pose ``pose`` (default the robot's); None if so, else the limit.

    The CoM is put at each phase of ``phases`` of the way from the rear to the front sole centre
    along the walking direction (midway between them across it: the lateral sway is left out),
    at the controller's double-support height (``H`` above the lower foot plus
    ``rise_fraction`` of the height difference, :func:`zmpbench.sim.com_height.com_height_schedule`),
    the pelvis at the standing pose's CoM offset and tilt (``robot.walking_com_height``), and both
    legs are solved by the closed-form IK. Returns the first
    :class:`~zmpbench.robots.UnreachableError` limit met (e.g. ``"reach"``,
    ``"rleg_ankle_pitch"``) with the phase, or None.
    """
    from zmpbench.robots import Robot, UnreachableError, get_robot
    from zmpbench.sim.settings import ComHeightSettings

    _footstep("rear", rear)
    _footstep("front", front)
    robot = get_robot() if robot is None else robot
    if not isinstance(robot, Robot):
        raise TerrainError("robot", type(robot).__name__, "a zmpbench.robots.Robot or None")
    phases = [
        in_range(f"phases[{i}]", v, 0.0, 1.0, error=TerrainError)
        for i, v in enumerate(
            sequence("phases", phases, "CoM phases in [0, 1]", 1000, TerrainError)
        )
    ]
    h0, offset, tilt = robot.walking_com_height(pose)
    H = h0 if com_height is None else positive("com_height", com_height, TerrainError)
    beta = (
        ComHeightSettings().rise_fraction
        if rise_fraction is None
        else in_range("rise_fraction", rise_fraction, 0.0, 1.0, error=TerrainError)
    )
    pa, pb = np.asarray(rear.position), np.asarray(front.position)
    z_low, dz = min(pa[2], pb[2]), abs(pb[2] - pa[2])
    heading = math.atan2(
        math.sin(rear.yaw) + math.sin(front.yaw), math.cos(rear.yaw) + math.cos(front.yaw)
    )
    c, s = math.cos(heading), math.sin(heading)
    r_pelvis = np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]]) @ tilt
    sides = {"left": "L", "right": "R"}
    e = np.array([c, s, 0.0])
    n_side = np.array([-s, c, 0.0])
    d = pb - pa
    for ph in phases:
        com = pa + ph * float(d @ e) * e + 0.5 * float(d @ n_side) * n_side
        com[2] = z_low + beta * dz + H
        pelvis = com - r_pelvis @ offset
        for st in (rear, front):
            rot = rpy_matrix(st.roll, st.pitch, st.yaw)
            ee = np.asarray(st.position) - rot @ np.array([robot.sole.centre_ahead, 0.0, 0.0])
            target = np.eye(4)
            target[:3, :3] = r_pelvis.T @ rot
            target[:3, 3] = r_pelvis.T @ (ee - pelvis)
            try:
                robot.leg_ik(sides[st.foot], target)
            except UnreachableError as exc:
                return f"{exc.limit} at CoM phase {ph:g} ({st.foot} foot)"
    return None


def plan_footsteps(
    terrain: Terrain,
    n_steps: int | None = None,
    *,
    step_length: float = STEP_LENGTH_M,
    max_step_length: float = MAX_STEP_LENGTH_M,
    step_width: float = STEP_WIDTH_M,
    first_swing: str = "right",
    foot_shape: FootShape | None = None,
    edge_margin: float = 0.0,
    check_reach: bool = True,
) -> tuple[Footstep, ...]:
    """Footsteps straight across ``terrain`` along +x (module docstring for the rules).

    Args:
        terrain: the terrain.
        n_steps: number of forward footsteps (plus the level step of rule 5 if needed); default:
            until a footstep reaches ``terrain.walk_end``.
        step_length: spacing on continuous ground [m].
        max_step_length: longest spacing accepted onto a tread [m].
        step_width: lateral distance between the sole centres [m].
        first_swing: the foot that moves first.
        foot_shape: the sole (default HOAP-2, 0.098 x 0.063 m).
        edge_margin: distance kept between the sole and a face's boundary on continuous ground [m].
        check_reach: check every double support with :func:`pair_reachable`.

    Returns:
        the initial stance (two footsteps), the forward footsteps and the closing step.
    """
    _terrain(terrain)
    shape = _shape(foot_shape)
    L, L_max, w = (
        in_range(name, v, 0.0, MAX_SPACING_M, low_open=True, error=TerrainError)
        for name, v in (
            ("step_length", step_length),
            ("max_step_length", max_step_length),
            ("step_width", step_width),
        )
    )
    margin = in_range("edge_margin", edge_margin, 0.0, MAX_SPACING_M, error=TerrainError)
    choice("first_swing", first_swing, ("left", "right"), TerrainError)
    boolean("check_reach", check_reach, TerrainError)
    limit = (
        None if n_steps is None else integer("n_steps", n_steps, 1, MAX_TERRAIN_STEPS, TerrainError)
    )
    other = "left" if first_swing == "right" else "right"
    side = {"left": w / 2.0, "right": -w / 2.0}
    feet = (first_swing, other)
    steps = [footstep_on(terrain, f, 0.0, side[f]) for f in feet]
    for st in steps:
        if not _on_one_face(terrain, 0.0, st.position[1], shape, 0.0):
            raise TerrainError(
                "terrain", terrain.name, "flat ground under the initial stance at x = 0"
            )
    treads = terrain.treads
    short = [b - a for a, b in treads if b - a <= 2.0 * L_max]
    t_ref = float(np.median(short)) if short else shape.length

    def _target(t: tuple[float, float]) -> float:
        """Where a footstep goes on a tread: its centre; on a long tread (a landing), as far in
        as on the other treads."""
        a, b = t
        return (a + b) / 2.0 if b - a <= 2.0 * L_max else a + t_ref / 2.0

    x, k = 0.0, 0
    while (limit is None and x < terrain.walk_end - 1e-9) or (limit is not None and k < limit):
        if k >= MAX_TERRAIN_STEPS:
            raise TerrainError(
                "terrain.walk_end", terrain.walk_end,
                f"an end the walk reaches within {MAX_TERRAIN_STEPS} footsteps "
                f"(MAX_TERRAIN_STEPS; x = {x:.3f} m after them)",
            )  # fmt: skip
        foot = feet[k % 2]
        y = side[foot]
        cur = next((t for t in treads if t[0] - 1e-9 <= x <= t[1] + 1e-9), None)
        ahead = [t for t in treads if t[0] > x + 1e-9]
        nxt = ahead[0] if ahead else None
        on_short = cur is not None and cur[1] - cur[0] <= 2.0 * L_max
        x_new = None
        if nxt is not None and (_target(nxt) - x <= L_max + 1e-9 or on_short):
            x_new = _target(nxt)
            if x_new - x > L_max + 1e-9:
                raise TerrainError(
                    "tread spacing", round(x_new - x, 6),
                    f"<= max_step_length = {L_max} m", f"from x = {x:.4f} m to the next tread",
                )  # fmt: skip
        else:
            hi = x + L
            gap = max(margin, (t_ref - shape.length) / 2.0)  # toe to the next tread, as on treads
            if nxt is not None:
                hi = min(hi, nxt[0] - shape.length / 2.0 - gap)
            cand = hi
            while cand > x + 0.02 - 1e-9:
                if _on_one_face(terrain, cand, y, shape, margin):
                    x_new = cand
                    break
                cand -= 0.001
            cand = x + L + 0.001
            while x_new is None and cand <= x + L_max + 1e-9:
                if _on_one_face(terrain, cand, y, shape, margin) and (
                    nxt is None or cand + shape.length / 2.0 + gap <= nxt[0] + 1e-9
                ):
                    x_new = cand
                cand += 0.001
            if x_new is None:
                raise TerrainError(
                    "footstep", f"after x = {x:.4f} m",
                    f"a place within {L} m where the {shape.length} m sole lies on one face",
                )  # fmt: skip
        x_new = round(x_new, 9)
        steps.append(footstep_on(terrain, foot, x_new, y))
        x, k = x_new, k + 1
    last = steps[-1]
    if len(steps) >= 3 and not _same_level(steps[-2], last):
        # the closing step must be level: one more step on the last footstep's face first
        foot = feet[k % 2]
        cand = last.position[0] + L
        while cand > last.position[0] + 0.02 - 1e-9:
            extra = footstep_on(terrain, foot, round(cand, 9), side[foot])
            if _on_one_face(terrain, cand, side[foot], shape, margin) and _same_level(extra, last):
                steps.append(extra)
                k += 1
                break
            cand -= 0.001
        last = steps[-1]
    closing = feet[k % 2]
    steps.append(footstep_on(terrain, closing, last.position[0], side[closing]))
    if check_reach:
        for i in range(1, len(steps)):
            a, b = steps[i - 1], steps[i]
            rear, front = (a, b) if a.position[0] <= b.position[0] else (b, a)
            why = pair_reachable(rear, front)
            if why is not None:
                raise TerrainError(
                    f"footsteps[{i - 1}:{i + 1}]",
                    f"x {a.position[0]:.4f} -> {b.position[0]:.4f} m, z {a.position[2]:.4f} -> {b.position[2]:.4f} m",
                    "a double support the HOAP-2 legs reach",
                    why,
                )
    return tuple(steps)


def _same_level(a: Footstep, b: Footstep) -> bool:
    """Whether two footsteps lie on one level: the same height, roll and pitch."""
    return (
        abs(a.position[2] - b.position[2]) <= 1e-9
        and abs(a.roll - b.roll) <= 1e-9
        and abs(a.pitch - b.pitch) <= 1e-9
    )


def terrain_plan(
    terrain: Terrain,
    footsteps: Sequence[Footstep] | None = None,
    *,
    n_steps: int | None = None,
    step_duration: float = 1.5,
    max_jerk: float = 20.0,
    max_com_speed: float = 0.2,
    com_height: float | None = None,
    initial_rest: float = 1.0,
    final_rest: float = 1.0,
    **placement,
) -> FootstepPlan:
    """A timed plan across ``terrain``: the paper's timing (1.5 s steps, DSPs from the 20 m/s^3
    jerk bound, Eqs. 9-12) on :func:`plan_footsteps` (or on the explicit ``footsteps``).

    ``com_height`` [m] is the H of the DSP bound (default: the walking crouch's,
    :func:`zmpbench.sim.com_height.walking_com_height`); ``placement`` goes to
    :func:`plan_footsteps`.
    """
    from zmpbench.sim.controller import walking_com_height

    _terrain(terrain)
    known = {"step_length", "max_step_length", "step_width", "first_swing", "foot_shape",
             "edge_margin", "check_reach"}  # fmt: skip
    unknown = sorted(set(placement) - known)
    if unknown:
        raise TerrainError(
            "terrain_plan option",
            unknown[0],
            f"a placement option of plan_footsteps: {sorted(known)}",
        )
    if footsteps is not None:
        steps = tuple(
            _footstep(f"footsteps[{i}]", f)
            for i, f in enumerate(
                sequence("footsteps", footsteps, "a sequence of Footsteps", 10_002, TerrainError)
            )
        )
    else:
        steps = plan_footsteps(terrain, n_steps, **placement)
    n = len(steps) - 2
    if n < 1:
        raise TerrainError("footsteps", len(steps), "at least 3 (the stance and one swing)")
    T = positive("step_duration", step_duration, TerrainError)
    h = (
        walking_com_height()[0]
        if com_height is None
        else positive("com_height", com_height, TerrainError)
    )
    base = FootstepPlan(
        footsteps=steps,
        ssp_durations=(T * 0.8,) * n,
        dsp_durations=(T * 0.2,) * (n + 1),
        initial_rest=initial_rest,
        final_rest=final_rest,
    )
    return base.with_dsp_from_jerk_bound(max_jerk, max_com_speed, h)
