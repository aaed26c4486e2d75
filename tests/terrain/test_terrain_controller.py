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


@pytest.mark.parametrize(("name", "params"), TERRAINS, ids=IDS)
def test_fig6_chart_initial_swing_foot_from_fk(name, params):
    """Fig. 6 chart: the swing foot's pose at lift-off by FK in the support foot's F, rotated into
    T, is the planned lift-off footstep in T (1e-6 m, 1e-6 rad); its CoM from FK is within 15 mm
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
        np.testing.assert_allclose(pos, frame.from_world(np.asarray(src.position)), atol=1e-6)
        np.testing.assert_allclose(
            rot, frame.rotation_from_world(foot_frame(src).rotation), atol=1e-6
        )
        t_lift = float(c.phase_times[2 * j + 2])
        target = frame.from_world(c.com_spline(t_lift))
        assert np.linalg.norm(com - target) < 0.015
        checked += 1
    assert checked >= 3


@pytest.mark.parametrize("gen", zmpbench.list_generators())
def test_planning_in_T_equals_planning_in_world_on_terrain(gen):
    """On the slope transition (tilted, raised support feet), each step's horizontal CoM planned
    in its gravity-aligned T and placed through T equals the plan made in the world frame: the
    generator sees only the ZMP reference in T's horizontal plane."""
    t = get_terrain("slope_transition", lengths=(0.2, 0.2, 0.2))
    plan = terrain_plan(t)
    ref = zmp_reference(plan, 0.05)
    model = LIPM(0.236)
    g = zmpbench.get_generator(gen)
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
