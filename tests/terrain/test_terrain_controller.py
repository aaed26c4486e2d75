"""The walking controller on terrain: T frames, ankles at landing, CoM height, swing clearance."""

from __future__ import annotations

from functools import cache

import numpy as np
import pytest

import zmpbench
from zmpbench import LIPM, zmp_reference
from zmpbench.frames import Frame, foot_frame
from zmpbench.robots.hoap2 import kinematics as kin
from zmpbench.robots.hoap2.params import SOLE_CENTRE_AHEAD_M
from zmpbench.sim import swing
from zmpbench.sim.controller import (
    DEFAULT_COM_RISE_FRACTION,
    WalkingController,
    com_height_schedule,
    reference_in_frame,
    trajectory_to_world,
)
from zmpbench.terrain import get_terrain
from zmpbench.terrain.footsteps import terrain_plan

#: Shortened versions of the named terrains (fewer steps, same features), to keep this fast.
SLOPES = [("slope_up", {"angle_deg": a, "length": 0.4}) for a in (5.0, 10.0, 15.0)] + [
    ("slope_down", {"angle_deg": a, "length": 0.4}) for a in (5.0, 10.0, 15.0)
] + [("slope_transition", {"lengths": (0.2, 0.2, 0.2)})]  # fmt: skip
TERRAINS = SLOPES + [
    ("stairs_up", {"n_steps": 3}),
    ("stairs_down", {"n_steps": 3}),
    ("rough", {"max_height": 0.02, "n_tiles": 4}),
]
IDS = [f"{n}{p}" for n, p in TERRAINS]


@cache
def _controller(name: str, key: tuple) -> WalkingController:
    t = get_terrain(name, **dict(key))
    return WalkingController(terrain_plan(t), "convolution_sum", terrain=t)


def _ctrl(name, params) -> WalkingController:
    return _controller(name, tuple(sorted(params.items())))


@pytest.mark.parametrize(("name", "params"), SLOPES, ids=[f"{n}{p}" for n, p in SLOPES])
def test_T_frames_are_vertical_at_the_support_foot_on_slopes(name, params):
    """Every step's T frame has z = world z on every slope (while the foot's F tilts), its origin
    the support sole centre, its x the foot's heading."""
    c = _ctrl(name, params)
    tilted = 0
    for j, (_, _, frame) in enumerate(c.segment_frames()[:-1]):
        support = c.plan.footsteps[j + 1]
        assert frame.is_gravity_aligned
        np.testing.assert_allclose(frame.rotation[:, 2], (0, 0, 1), atol=1e-15)
        np.testing.assert_allclose(frame.origin, support.position, atol=1e-15)
        assert frame.yaw == pytest.approx(support.yaw)
        f = foot_frame(support)
        tilted += abs(f.rotation[2, 2] - 1.0) > 1e-6
    assert tilted >= 3


@pytest.mark.parametrize(("name", "params"), TERRAINS, ids=IDS)
def test_ankles_at_landing_match_the_surface_normal(name, params):
    """At each landing the commanded sole (from the IK's joint angles through FK) lies flat on
    the terrain: its z axis is the surface normal at the landing site (1e-6) and its centre is
    at the footstep."""
    c = _ctrl(name, params)
    t = c.terrain
    b = c.phase_times
    for j in range(c.plan.n_swings):
        k = int(round(float(b[2 * j + 3]) / c.ik_dt))
        if k >= len(c.knot_q):
            break
        dst = c.plan.footsteps[j + 2]
        q = c.knot_q[k, :6] if dst.foot == "right" else c.knot_q[k, 6:]
        base = np.eye(4)
        base[:3, :3], base[:3, 3] = c.knot_pelvis_rot[k], c.knot_pelvis[k]
        sole = base @ kin.leg_fk("R" if dst.foot == "right" else "L", q)
        centre = sole[:3, :3] @ np.array([SOLE_CENTRE_AHEAD_M, 0, 0]) + sole[:3, 3]
        np.testing.assert_allclose(sole[:3, 2], t.normal(*dst.position[:2]), atol=1e-6)
        np.testing.assert_allclose(centre, dst.position, atol=1e-6)


def _lift_off_pose(c, j):
    """Swing ``j``'s commanded sole-centre pose (world) at the IK knot of its lift-off (the one
    :meth:`WalkingController.initial_state_fk` reads)."""
    k = int(round(float(c.phase_times[2 * j + 2]) / c.ik_dt))
    pos, rot = c.feet_poses(c.knot_times[k : k + 1])[c.plan.footsteps[j + 2].foot]
    return pos[0], rot[0]


@pytest.mark.parametrize(("name", "params"), TERRAINS, ids=IDS)
def test_fig6_chart_initial_swing_foot_from_fk(name, params):
    """Fig. 6 chart: the swing foot's pose at lift-off by FK in the support foot's F, rotated into
    T, is the commanded lift-off pose in T (1e-6 m, 1e-6 rad): the planned footstep, or for a
    swing up that footstep pitched heel-up about its front pads; its CoM from FK is within 15 mm
    of the target (the fixed-offset pelvis of the paper's chart ignores the legs' motion)."""
    c = _ctrl(name, params)
    frames = c.segment_frames()
    checked = 0
    for j in range(c.plan.n_swings):
        if int(round(float(c.phase_times[2 * j + 2]) / c.ik_dt)) >= len(c.knot_q):
            break
        pos, rot, com = c.initial_state_fk(j)
        frame = frames[j][2]
        src = c.plan.footsteps[j]
        t_lift = float(c.phase_times[2 * j + 2])
        p_lift, r_lift = _lift_off_pose(c, j)
        if not c.is_swing_up(j):
            np.testing.assert_allclose(p_lift, src.position, atol=1e-6)
            np.testing.assert_allclose(r_lift, foot_frame(src).rotation, atol=1e-6)
        np.testing.assert_allclose(pos, frame.from_world(p_lift), atol=1e-6)
        np.testing.assert_allclose(rot, frame.rotation_from_world(r_lift), atol=1e-6)
        target = frame.from_world(c.com_spline(t_lift))
        assert np.linalg.norm(com - target) < 0.015
        checked += 1
    assert checked >= 3


@pytest.mark.parametrize("gen", zmpbench.list_generators())
def test_planning_in_T_equals_planning_in_world_on_terrain(gen):
    """On the slope transition (tilted, raised support feet), each step's horizontal CoM planned
    in its gravity-aligned T and placed through T equals the plan made in the world frame: the
    generator sees only the ZMP reference in T's horizontal plane. A generator for flat ground
    only (``capabilities.flat_ground_only``) refuses the terrain with a ParameterError."""
    t = get_terrain("slope_transition", lengths=(0.2, 0.2, 0.2))
    plan = terrain_plan(t)
    ref = zmp_reference(plan, 0.05)
    model = LIPM(0.236)
    g = zmpbench.get_generator(gen)
    if g.capabilities.flat_ground_only:
        with pytest.raises(zmpbench.ParameterError, match="flat ground"):
            g.generate(ref, model)
        return
    world = g.generate(ref, model)
    for j in (2, 5, 8):
        st = plan.footsteps[j]
        frame = Frame(np.eye(3), np.asarray(st.position), "T")
        local = g.generate(reference_in_frame(ref, frame), model)
        placed = trajectory_to_world(local, frame, ref)
        np.testing.assert_allclose(placed.com, world.com, atol=1e-6)
        np.testing.assert_allclose(placed.zmp, world.zmp, atol=1e-6)


def test_com_height_schedule_rule():
    """In each double support the CoM level is the lower foot plus com_rise_fraction of the
    height difference; single support passes between levels with zero vertical speed at both
    ends; on flat ground the level is the ground."""
    t_ = get_terrain("stairs_up")
    plan = terrain_plan(t_)
    b = plan.phase_times()
    z = [f.position[2] for f in plan.footsteps]
    beta = DEFAULT_COM_RISE_FRACTION
    for j in range(plan.n_swings + 1):
        tm = np.linspace(b[2 * j + 1], b[2 * j + 2], 7)  # DSP j
        lvl = min(z[j], z[j + 1]) + beta * abs(z[j + 1] - z[j])
        np.testing.assert_allclose(com_height_schedule(plan, tm), lvl, atol=1e-12)
    tt = np.linspace(0.0, plan.duration, 20001)
    zz = com_height_schedule(plan, tt)
    v = np.gradient(zz, tt)
    ends = np.searchsorted(tt, b[2:-2])
    assert np.max(np.abs(v[ends])) < 1e-3
    flat = terrain_plan(get_terrain("flat"), n_steps=4)
    assert np.all(com_height_schedule(flat, tt) == 0.0)


def test_com_lift_of_swings_up_is_a_sin2_bump_over_their_single_support():
    """``up_lift`` adds ``lift sin^2`` over the single support of each swing up (its peak at
    mid-SSP, zero with zero slope at lift-off and landing) and nothing anywhere else;
    ``down_lift`` does the same for swings down only."""
    t_ = get_terrain("stairs_up", n_steps=3)
    plan = terrain_plan(t_)
    b = plan.phase_times()
    z = [f.position[2] for f in plan.footsteps]
    tt = np.linspace(0.0, plan.duration, 40001)
    extra = com_height_schedule(plan, tt, up_lift=0.015) - com_height_schedule(plan, tt)
    expected = np.zeros_like(tt)
    ups = 0
    for j in range(plan.n_swings):
        if z[j + 2] > z[j] + 1e-9:
            ups += 1
            t0, t1 = b[2 * j + 2], b[2 * j + 3]
            m = (tt >= t0) & (tt <= t1)
            expected[m] = 0.015 * np.sin(np.pi * (tt[m] - t0) / (t1 - t0)) ** 2
            mid = com_height_schedule(plan, np.array([0.5 * (t0 + t1)]), up_lift=0.015)
            plain = com_height_schedule(plan, np.array([0.5 * (t0 + t1)]))
            assert mid[0] - plain[0] == pytest.approx(0.015, abs=1e-12)
    assert ups >= 3
    np.testing.assert_allclose(extra, expected, atol=1e-12)
    down = terrain_plan(get_terrain("stairs_down", n_steps=3))
    tt = np.linspace(0.0, down.duration, 40001)
    assert np.all(com_height_schedule(down, tt, up_lift=0.015) == com_height_schedule(down, tt))
    lifted = com_height_schedule(down, tt, down_lift=0.005) - com_height_schedule(down, tt)
    assert lifted.max() == pytest.approx(0.005, abs=1e-6) and lifted.min() == 0.0
    with pytest.raises(zmpbench.ParameterError, match=r"swing_up_com_lift = 0\.1 "):
        com_height_schedule(plan, tt, up_lift=0.1)


def test_vertical_zmp_error_vanishes_on_flat_ground():
    """With no vertical CoM motion the full ZMP formula is the LIPM's: the reported shift is 0."""
    c = WalkingController(terrain_plan(get_terrain("flat"), n_steps=3), "convolution_sum",
                          terrain=get_terrain("flat"))  # fmt: skip
    tt = np.linspace(0.0, c.end_time, 500)
    assert np.max(np.abs(c.vertical_zmp_error(tt))) < 1e-12


def test_vertical_zmp_error_is_the_full_formula():
    """On stairs the shift equals x'' (H/g - (z - z_T)/(z'' + g)) computed here from the CoM
    spline by finite differences (5e-5 m), and it is not zero."""
    c = _ctrl("stairs_down", {"n_steps": 3})
    tt = np.linspace(2.0, 9.0, 2801)
    dt = tt[1] - tt[0]
    com = c.com_spline(tt)
    acc = np.gradient(np.gradient(com, dt, axis=0), dt, axis=0)
    segs = c.segment_frames()
    z_t = np.zeros(tt.size)
    for a, e, fr in segs:
        z_t[(tt >= a - 1e-9) & (tt < e - 1e-9)] = fr.origin[2]
    g = c.model.gravity
    expect = acc[:, :2] * (c.com_height / g - (com[:, 2] - z_t) / (acc[:, 2] + g))[:, None]
    got = c.vertical_zmp_error(tt)
    inner = slice(5, -5)
    np.testing.assert_allclose(got[inner], expect[inner], atol=5e-5)
    assert np.max(np.abs(got)) > 1e-4


@pytest.mark.parametrize(("name", "params"), TERRAINS, ids=IDS)
def test_swing_sole_clears_the_terrain(name, params):
    """Over phases 0.1-0.9 of every planned swing the lowest sole point stays above the terrain,
    by at least half the nominal clearance bump (the rule the controller raises the bump by)."""
    c = _ctrl(name, params)
    for j, (h, window) in enumerate(c.swing_shapes):
        if window is None:
            continue
        u, margin = c.swing_clearance(j)
        need = 0.5 * c.swing_height * swing.clearance(u)[0]
        assert np.all(margin >= need - 1e-9), (j, h, float(margin.min()))


def test_stairs_swings_use_the_travel_windows():
    """Going up the foot rises before travelling (window after lift-off), going down it comes
    down vertically (window before landing); level swings on flat ground keep the plain shape."""
    up = _ctrl("stairs_up", {"n_steps": 3}).swing_shapes
    down = _ctrl("stairs_down", {"n_steps": 3}).swing_shapes
    assert any(w is not None and w[0] > 0 and w[1] == 0 for _, w in up)
    assert any(w is not None and w[1] > 0 and w[0] == 0 for _, w in down)
    flat = WalkingController(terrain_plan(get_terrain("flat"), n_steps=3), "convolution_sum",
                             terrain=get_terrain("flat"))  # fmt: skip
    assert all(w is None for _, w in flat.swing_shapes)


def test_terrain_swing_without_windows_is_the_raised_cosine():
    """terrain_swing_positions with no windows is swing_positions (same formula)."""
    u = np.linspace(0, 1, 101)
    p0, p1 = np.array([0.0, 0.0, 0.0]), np.array([0.25, 0.0, 0.06])
    np.testing.assert_allclose(
        swing.terrain_swing_positions(p0, p1, 0.03, u), swing.swing_positions(p0, p1, 0.03, u),
        atol=1e-15,
    )  # fmt: skip
    w = swing.terrain_swing_positions(p0, p1, 0.03, u, (0.2, 0.1))
    assert np.all(w[u <= 0.2, 0] == 0.0) and np.all(w[u >= 0.9, 0] == 0.25)


def test_flat_terrain_walk_plan_equals_the_plane_plan():
    """A controller given the flat terrain serves the same joint targets as one without."""
    plan = terrain_plan(get_terrain("flat"), n_steps=3)
    a = WalkingController(plan, "convolution_sum")
    b = WalkingController(plan, "convolution_sum", terrain=get_terrain("flat"))
    np.testing.assert_array_equal(a.knot_q, b.knot_q)


# -- swings up: heel-off before lift-off, toe-down pitch, early rise --------------------------------
def _pitch_from(rot_ref: np.ndarray, rot: np.ndarray) -> float:
    """Toe-down angle [rad] of ``rot`` relative to ``rot_ref`` about the sole's y axis."""
    x = rot_ref.T @ rot[:, 0]
    return float(np.arctan2(-x[2], x[0]))


@pytest.mark.parametrize(
    ("name", "params"),
    [("stairs_up", {"n_steps": 3}), ("slope_up", {"angle_deg": 15.0, "length": 0.4})],
)
def test_heel_off_pivots_about_the_front_pads_before_lift_off(name, params):
    """Before each swing up the rear foot lifts its heel: from ``heel_off_share`` of the swing's
    duration before lift-off its front pads' line stays on the footstep (1e-12 m) while the sole
    pitches toe-down, monotonically, from 0; before that the foot is exactly at its footstep.
    Swings that are not up have no heel-off."""
    from zmpbench.robots.hoap2.params import SENSOR_OFFSETS_M

    c = _ctrl(name, params)
    b = c.phase_times
    pads = np.array([SENSOR_OFFSETS_M[0][0], 0.0, 0.0])
    ups = 0
    for j in range(c.plan.n_swings):
        src = c.plan.footsteps[j]
        t_lift, t_land = float(b[2 * j + 2]), float(b[2 * j + 3])
        t0 = t_lift - c.heel_off_share * (t_land - t_lift)
        t = np.linspace(t0 - 0.05, t_lift, 201)
        pos, rot = c.feet_poses(t)[src.foot]
        r_src = foot_frame(src).rotation
        pitch = np.array([_pitch_from(r_src, r) for r in rot])
        before = t <= t0
        np.testing.assert_allclose(pos[before], np.broadcast_to(src.position, pos[before].shape),
                                   atol=1e-12)  # fmt: skip
        assert np.all(np.abs(pitch[before]) < 1e-12)
        if not c.is_swing_up(j):
            assert np.all(np.abs(pitch) < 1e-12)
            continue
        ups += 1
        pivot = pos + np.einsum("nij,j->ni", rot, pads)
        np.testing.assert_allclose(pivot, np.broadcast_to(src.position + r_src @ pads, pos.shape),
                                   atol=1e-12)  # fmt: skip
        assert np.all(np.diff(pitch[~before]) >= -1e-12) and pitch[-1] > np.radians(1.0)
    assert ups >= 2


@pytest.mark.parametrize(
    ("name", "params"),
    [("stairs_up", {"n_steps": 3}), ("slope_up", {"angle_deg": 15.0, "length": 0.4})],
)
def test_swing_up_sole_pitch_from_the_horizontal_peaks_at_the_stated_angle(name, params):
    """At ``swing_toe_peak`` of a swing up the sole is ``swing_toe_pitch_deg`` toe-down from the
    horizontal (whatever the slope); from ``swing_toe_end`` on it has the plain swing's
    orientation (the landing footstep's at landing); the swing reaches its landing height by
    ``swing_rise_end`` (plus the clearance bump)."""
    c = _ctrl(name, params)
    b = c.phase_times
    for j in range(c.plan.n_swings):
        if not c.is_swing_up(j):
            continue
        dst = c.plan.footsteps[j + 2]
        t_lift, t_land = float(b[2 * j + 2]), float(b[2 * j + 3])

        def at(u, t_lift=t_lift, t_land=t_land, foot=dst.foot):
            return c.feet_poses(np.array([t_lift + u * (t_land - t_lift)]))[foot]

        _, rot = at(c.swing_toe_peak)
        x = rot[0][:, 0]
        assert np.degrees(np.arctan2(-x[2], np.hypot(x[0], x[1]))) == pytest.approx(28.0, abs=1e-9)
        pos, rot = at(1.0 - 1e-9)
        np.testing.assert_allclose(rot[0], foot_frame(dst).rotation, atol=1e-6)
        np.testing.assert_allclose(pos[0], dst.position, atol=1e-6)
        h, _ = c.swing_shapes[j]
        for u in (c.swing_rise_end, 0.6, 0.8):
            pos, rot = at(u)
            if u >= c.swing_toe_end:
                pivot_free = pos[0]
            else:  # undo the pitch about the pads to get the path point
                th = c.toe_off_profile(j, np.array([u]))
                pivot_free, _ = swing.pitch_about(pos, rot, -th, 0.04)
                pivot_free = pivot_free[0]
            bump = h * swing.clearance(u)[0][0]
            assert pivot_free[2] - bump == pytest.approx(dst.position[2], abs=1e-9)


@pytest.mark.parametrize(
    ("name", "params"),
    [
        ("stairs_up", {}),
        ("stairs_down", {}),
        ("slope_up", {"angle_deg": 15.0}),
        ("slope_down", {"angle_deg": 15.0}),
        ("slope_transition", {}),
    ],
)
@pytest.mark.parametrize("gen", zmpbench.list_generators())
def test_the_legs_reach_every_target_of_the_paper_terrains(name, params, gen):
    """Over the whole walk of each of the paper's terrains (defaults: 6 treads, 0.8 m slopes) the
    leg IK finds every target within the joint limits, with every generator: the plan does not
    stop (it did on the stairs up, the 15 deg upslope and the transition before the heel-off and
    early rise, and with the MPC on the 15 deg downslope before the CoM lift of swings down).
    A generator for flat ground only refuses the terrain (ParameterError) when the controller is
    built. A generator that plans the height is planned once (``plan_per_step=False``: its plan
    does not depend on the T frame, test above); the NMPC's reference height carries the
    controller's rise fraction and swing-up CoM lift (without them the stairs up failed: the
    rear leg's reach by 5 um in double support, the swing leg's ankle roll by 0.13 deg)."""
    t = get_terrain(name, **params)
    caps = zmpbench.generator_class(gen).capabilities
    if caps.flat_ground_only:
        with pytest.raises(zmpbench.ParameterError, match="flat ground"):
            WalkingController(terrain_plan(t), gen, terrain=t)
        return
    kw = {"plan_per_step": False} if caps.varies_height else {}
    c = WalkingController(terrain_plan(t), gen, terrain=t, **kw)
    assert c.ik_error is None, c.ik_error
    assert c.end_time == pytest.approx(float(c.phase_times[-1]), abs=c.ik_dt)


def test_a_heel_off_longer_than_the_double_support_is_refused():
    """heel_off_share must fit each swing up's heel-off in the double support before it."""
    t = get_terrain("stairs_up", n_steps=2)
    with pytest.raises(zmpbench.ParameterError, match=r"heel_off_share = 0\.5 .*double support"):
        WalkingController(terrain_plan(t), "convolution_sum", terrain=t, heel_off_share=0.5)


@pytest.mark.parametrize(
    ("name", "value"),
    [
        ("swing_toe_pitch_deg", 50.0), ("swing_toe_pitch_deg", -1.0), ("swing_toe_end", 0.2),
        ("swing_toe_end", 1.5), ("heel_off_share", -0.1), ("swing_rise_end", 0.0),
        ("swing_up_com_lift", 0.06), ("swing_down_com_lift", -0.001),
    ],
)  # fmt: skip
def test_bad_swing_up_settings_raise_naming_the_keyword(name, value):
    """Each climbing setting out of its range is a ParameterError naming it and its value."""
    t = get_terrain("stairs_up", n_steps=2)
    with pytest.raises(zmpbench.ParameterError, match=rf"{name} = {value}"):
        WalkingController(terrain_plan(t), "convolution_sum", terrain=t, **{name: value})
