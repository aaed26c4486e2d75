"""The control loop: open loop reads the plan, the online IK reproduces it, the estimator sees
the simulated body, re-planning needs a generator that can."""

import numpy as np
import pytest

from zmpbench import FootstepPlan
from zmpbench.errors import CapabilityError
from zmpbench.robots import get_robot
from zmpbench.sim import simulate_walk
from zmpbench.sim.controller import walking_com_height
from zmpbench.sim.estimation import GroundTruthEstimator, KinematicEstimator
from zmpbench.sim.settings import WalkSettings
from zmpbench.sim.stabilizer import IdentityStabilizer, get_stabilizer, register_stabilizer

H = walking_com_height()[0]


def short_plan(n_steps: int = 2) -> FootstepPlan:
    base = FootstepPlan.straight_walk(n_steps, 0.1, 0.078, 1.5, initial_rest=0.5, final_rest=0.5)
    return base.with_dsp_from_jerk_bound(20, 0.2, H)


@register_stabilizer
class _OnlineIdentity(IdentityStabilizer):
    """The identity, but not flagged as such: the loop solves the IK online."""

    name = "test_online_identity"
    is_identity = False


@pytest.mark.slow
def test_online_ik_reproduces_the_precomputed_joint_targets():
    """With the IK solved during the walk (knots every 5 ms, linear between them) the measured
    walk's CoM stays within 0.5 mm (0.22 mm measured) of the open-loop one that reads the precomputed spline."""
    a = simulate_walk(short_plan(), "convolution_sum")
    b = simulate_walk(
        short_plan(), "convolution_sum",
        settings=WalkSettings().replace({"feedback.stabilizer": "test_online_identity"}),
    )  # fmt: skip
    assert a.completed and b.completed
    np.testing.assert_allclose(b.com_target, a.com_target, atol=1e-12)
    assert np.abs(b.com - a.com).max() < 5e-4


@pytest.mark.slow
def test_the_kinematic_estimate_follows_the_simulated_com():
    """Encoders + stance-foot kinematics + IMU give the CoM within 2 mm of the simulated body's
    over a whole open-loop walk, and the ground-truth estimator is the body's CoM."""
    robot = get_robot()
    errs, truth = [], []

    def watch(t, world):
        m = world.read()
        if kin is not None and int(round(t * 1000)) % 20 == 0:
            e = kin.update(t, m, world)
            g = gt.update(t, m, world)
            errs.append(np.linalg.norm(e.com - m.com))
            truth.append(np.linalg.norm(g.com - m.com))

    from zmpbench.sim.controller import WalkingController

    ctrl = WalkingController(short_plan(), "convolution_sum")
    kin = KinematicEstimator(robot, ctrl, robot.joint_names, 0.02)
    gt = GroundTruthEstimator(0.02)
    res = simulate_walk(short_plan(), "convolution_sum", on_step=watch)
    assert res.completed
    assert max(errs) < 2e-3  # 0.78 mm measured
    assert max(truth) == 0.0


def test_replanning_needs_a_generator_that_replans_from_state():
    with pytest.raises(CapabilityError, match="replans_from_state"):
        simulate_walk(short_plan(1), "convolution_sum", feedback="replan", max_time=0.1)


def test_unknown_stabilizer_is_a_typed_error_listing_the_known():
    with pytest.raises(KeyError, match="identity"):
        get_stabilizer("lqr")


@pytest.mark.slow
def test_the_mpc_replanning_from_the_kinematic_estimate_walks_the_paper_walk():
    """linear_mpc re-planning at every MPC tick from the estimated CoM (the tracking error fed
    back) walks the paper walk to its end, and the command it follows is not the open-loop plan.
    (preview_control re-planning the same way drifts and stops on the IK: docs/simulation.md.)"""
    from zmpbench import get_generator
    from zmpbench.sim import paper_plan

    settings = WalkSettings().replace({"feedback.mode": "replan"})
    res = simulate_walk(paper_plan(), "linear_mpc", settings=settings)
    assert res.completed, res.fall_reason
    ref, model = res.trajectory.reference, res.trajectory.model
    gen = get_generator("linear_mpc")
    period = gen.session(ref, model, gen.setup(model, ref.dt)).period_samples
    assert res.replans == -(-len(ref) // period)  # every MPC tick of the walk
    plan = simulate_walk(paper_plan(), "linear_mpc", settings=WalkSettings().replace(max_time=2.0))
    n = len(plan)
    assert np.abs(res.com_target[:n] - plan.com_target).max() > 1e-5


@pytest.mark.slow
def test_a_turning_walk_from_a_plan_file_ends_where_the_plan_does():
    """The 45 deg turning example of docs/plans.md, walked open loop: no fall, and the feet end
    within 2 cm of the plan's last footsteps."""
    from pathlib import Path

    from zmpbench.plan_file import load_plan

    plan = load_plan(Path(__file__).resolve().parents[2] / "docs/examples/turn_left_45.yaml")
    res = simulate_walk(plan, "preview_control")
    assert res.completed, res.fall_reason
    end = np.array([f.position[:2] for f in plan.footsteps[-2:]]).mean(axis=0)
    assert np.linalg.norm(res.sole_positions[-1].mean(axis=0)[:2] - end) < 0.02


def test_sensor_zmp_after_the_loop_is_the_per_step_formula() -> None:
    """The vectorised ZMP and contacts equal the per-step ``sum f p / sum f`` over loaded pads
    (to round-off), NaN where no pad is loaded; a foot is in contact if one of its pads is."""
    from zmpbench.sim.estimation import CONTACT_THRESHOLD_N
    from zmpbench.sim.loop import sensor_zmp

    rng = np.random.default_rng(3)
    n = 500
    forces = rng.uniform(0.0, 20.0, (n, 8)) * (rng.uniform(size=(n, 8)) < 0.6)
    forces[0] = 0.0  # no contact
    forces[1] = CONTACT_THRESHOLD_N  # at the threshold: not loaded
    forces[2, :4] = 0.0  # only the right foot
    positions = rng.normal(0.0, 0.1, (n, 8, 3))
    zmp, contact = np.full((n, 2), np.nan), np.zeros((n, 2), dtype=bool)
    sensor_zmp(forces, positions, zmp, contact)
    for k in range(n):
        loaded = forces[k] > CONTACT_THRESHOLD_N
        assert contact[k, 0] == loaded[:4].any() and contact[k, 1] == loaded[4:].any()
        if not loaded.any():
            assert np.isnan(zmp[k]).all()
            continue
        f = forces[k][loaded]
        want = f @ positions[k][loaded, :2] / f.sum()
        np.testing.assert_allclose(zmp[k], want, rtol=1e-14, atol=1e-16)
    assert np.isnan(zmp[:2]).all() and not contact[2, 0] and contact[2, 1]


def test_the_online_plan_com_lookup_is_the_spline_at_each_time() -> None:
    """``OnlineTargets.com_at`` reads the plan's CoM spline at the knots and physics steps from
    one evaluation of all of them: each value is the spline's at that one time, bit for bit; a
    time not looked up is evaluated; a snapshot's deep copy shares the table."""
    import copy

    from zmpbench.sim.controller import WalkingController
    from zmpbench.sim.loop import OnlineTargets

    ctrl = WalkingController(short_plan(), "convolution_sum", settings=WalkSettings())
    times = (np.arange(int(ctrl.plan.duration / ctrl.physics_dt) + 300) + 1) * ctrl.physics_dt
    targets = OnlineTargets(ctrl, replan=False, times=times)
    end = float(ctrl.reference.times[-1])
    probes = [*times[::7].tolist(), *ctrl.all_knot_times[::3].tolist(), 0.12345, end + 1.0]
    for t in probes:
        want = ctrl.com_spline(min(max(t, 0.0), end))
        got = targets.com_at(t)
        assert got.tobytes() == want.tobytes(), t
        got[0] += 1.0  # a new array each time: the table is not changed through it
        assert targets.com_at(t).tobytes() == want.tobytes()
    assert copy.deepcopy(targets)._plan_com is targets._plan_com
