"""The same walks on every engine (``zmpbench.sim.engines``): what holds on PyBullet must hold on
MuJoCo (a result on one engine only is an artefact worth knowing about)."""

from __future__ import annotations

import numpy as np
import pytest

from analysis.terrain_walks import terrain_summary, terrain_walk
from analysis.walk_metrics import walk_summary
from zmpbench import FootstepPlan
from zmpbench.robots import get_robot
from zmpbench.sim import paper_plan, simulate_walk
from zmpbench.sim.controller import walking_com_height
from zmpbench.sim.engines import ENGINES, make_world
from zmpbench.sim.settings import ENGINES as SETTING_ENGINES
from zmpbench.sim.settings import WalkSettings
from zmpbench.terrain import get_terrain

H = walking_com_height()[0]


def short_plan(n_steps: int = 2) -> FootstepPlan:
    base = FootstepPlan.straight_walk(n_steps, 0.1, 0.078, 1.5, initial_rest=0.5, final_rest=0.5)
    return base.with_dsp_from_jerk_bound(20, 0.2, H)


def test_every_engine_setting_has_a_world():
    assert set(ENGINES) == set(SETTING_ENGINES)


def test_every_engine_has_the_same_engine_dependent_defaults():
    """One column of ENGINE_DEFAULTS per engine, over the same settings, each of them a field
    left to the engine (so no default is written twice)."""
    import dataclasses

    from zmpbench.sim.engine_defaults import ENGINE_DEFAULTS, is_engine_default

    assert set(ENGINE_DEFAULTS) == set(SETTING_ENGINES)
    paths = {frozenset(v) for v in ENGINE_DEFAULTS.values()}
    assert len(paths) == 1
    for path in next(iter(paths)):
        head, _, name = path.partition(".")
        part = type(getattr(WalkSettings(), head))
        (f,) = [f for f in dataclasses.fields(part) if f.name == name]
        assert is_engine_default(f.default), path


@pytest.mark.parametrize("engine", SETTING_ENGINES)
def test_standing_sensor_zmp_is_the_com_projection(engine):
    """On each engine, the robot standing still for 2 s: the eight-sensor ZMP is the CoM's
    ground projection (0.5 mm) and the sensors carry the weight (0.1 %)."""
    robot = get_robot("hoap2")
    with make_world(WalkSettings(engine=engine), robot) as w:
        w.reset_pose(robot.standing_pose())
        w.step(2000)
        m = w.read()
    f = m.pad_forces
    np.testing.assert_allclose(f @ m.pad_positions[:, :2] / f.sum(), m.com[:2], atol=5e-4)
    assert f.sum() == pytest.approx(robot.total_mass * 9.81, rel=1e-3)


def test_mujoco_walks_are_deterministic():
    """Two MuJoCo walks with the same settings give identical arrays (sensor noise on)."""
    s = WalkSettings(engine="mujoco").replace(
        {"timing.max_time": 0.8, "disturbances.sensor_noise_n": 0.05, "disturbances.seed": 3}
    )
    a = simulate_walk(short_plan(1), "convolution_sum", settings=s)
    b = simulate_walk(short_plan(1), "convolution_sum", settings=s)
    for name in ("zmp", "com", "joint_angles", "joint_torques", "contact", "pad_forces"):
        assert np.array_equal(getattr(a, name), getattr(b, name), equal_nan=True), name
    assert a.versions["mujoco"] != "not installed"


@pytest.mark.slow
@pytest.mark.parametrize("engine", SETTING_ENGINES)
def test_short_flat_walk_keeps_the_zmp_in_the_sole(engine):
    """Two paper steps and a closing step: completed on each engine, 0.2 m walked, the CoM
    tracked within 15 mm, the sensor ZMP inside the support sole whenever the swing foot is
    unloaded, and in > 97 % of the planned single support."""
    res = simulate_walk(short_plan(2), "convolution_sum", settings=WalkSettings(engine=engine))
    assert res.completed and not res.fell, res.fall_reason
    assert res.steps_completed == res.plan.n_swings == 3
    assert res.distance_m == pytest.approx(0.2, abs=0.01)
    assert np.abs(res.com[:, :2] - res.com_target[:, :2]).max() < 0.015
    s = walk_summary(res)
    assert s["meas_zmp_inside_share_ss_contact"] == 1.0
    assert s["meas_zmp_inside_share_ss"] > 0.97


@pytest.mark.slow
def test_paper_walk_keeps_the_papers_claims_on_mujoco():
    """The fig9 walk (11 swings, 18.6 s) on MuJoCo: completed, 1 m, the ZMP in the sole while the
    swing foot is unloaded, and the seed paper's Sec. IV claims as on PyBullet: the measured CoM
    jerk within its 20 m/s^3 bound and the ZMP in the sole in at least 99.5 % of single support
    (MuJoCo's stiff contact impedance, ``mujoco_model.STIFF_SOLIMP``: 13.1 m/s^3 and 99.58 %;
    with the earlier 0.95 -> 0.99, 35.7 m/s^3; docs/simulation.md)."""
    res = simulate_walk(paper_plan(), "convolution_sum", settings=WalkSettings(engine="mujoco"))
    assert res.completed and res.steps_completed == 11, res.fall_reason
    assert res.distance_m == pytest.approx(1.0, abs=0.01)
    s = walk_summary(res)
    assert s["meas_zmp_inside_share_ss_contact"] == 1.0
    assert s["meas_jerk_max_abs_m_s3"] <= 20.0
    assert s["meas_zmp_inside_share_ss"] >= 0.995


#: stairs_up falls on MuJoCo (docs/simulation.md, "Left open"), so it is not here.
TERRAINS = [("slope_transition", {"lengths": (0.15, 0.15, 0.15), "start": 0.15})]


@pytest.mark.slow
@pytest.mark.parametrize(("name", "params"), TERRAINS, ids=[t[0] for t in TERRAINS])
def test_mujoco_terrain_walk_stands_on_the_terrain(name, params):
    """A short terrain walk on MuJoCo completes, and at mid-stance the loaded soles are on the
    terrain's surface: their frame origins at its height there (median 0.2 mm; a sole across
    the slope transition's crease rests on the edge, its origin up to 2.1 mm off the face under
    it, hence 3 mm at most)."""
    t = get_terrain(name, **params)
    res = terrain_walk(t, "convolution_sum", settings=WalkSettings(engine="mujoco"))
    assert res.completed and not res.fell, terrain_summary(res)["fall_reason"]
    b = res.plan.phase_times()
    gaps = []
    for j in range(res.plan.n_swings):
        k = int(round(0.5 * (b[2 * j + 2] + b[2 * j + 3]) / res.physics_dt)) - 1
        for f in range(2):
            p = res.sole_positions[k, f]
            if res.contact[k, f]:
                gaps.append(p[2] - float(t.height(p[0], p[1])))
    assert len(gaps) >= res.plan.n_swings
    assert np.median(np.abs(gaps)) < 2e-4
    assert np.abs(gaps).max() < 3e-3
