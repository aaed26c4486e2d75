"""variable_height_nmpc: flat-ground equivalence with linear_mpc, the exact ZMP in the polygons
on stairs and slopes, the height within its bounds, bad parameters, solver failure, the JIT."""

from __future__ import annotations

import math
import warnings

import numpy as np
import pytest
from hypothesis import given

from generators.linear_mpc import LinearMPC
from generators.variable_height_nmpc import VariableHeightNMPC, exact_zmp, nlp, stance_heights
from generators.variable_height_nmpc.session import height_levels
from tests.badinput import SETTINGS, bad_number
from zmpbench import LIPM, CoMState, FootstepPlan, ParameterError, polygon_margin, zmp_reference
from zmpbench.errors import SolverError
from zmpbench.terrain import get_terrain
from zmpbench.terrain.footsteps import terrain_plan

H = 0.23
G = LIPM(H).gravity


def _flat(dt: float = 0.02):
    plan = FootstepPlan.straight_walk(4, 0.08, 0.078, 1.0, 0.0, final_rest=2.0)
    return zmp_reference(plan.with_dsp_from_jerk_bound(20.0, 0.2, H), dt)


def test_flat_constant_height_equals_linear_mpc():
    """Flat ground at constant height (height bounds of zero width): the exact ZMP is the
    cart-table's and the NLP is linear_mpc's QP. Against linear_mpc solved exactly (DAQP):
    CoM and model ZMP within 2e-8 m (measured 5e-9 and 7e-9, IPOPT at tol 1e-9 against its
    barrier on the zero-width bounds), height H within 1e-10 m."""
    ref = _flat()
    a = VariableHeightNMPC(height_below=0.0, height_above=0.0).generate(ref, LIPM(H))
    b = LinearMPC(solver="daqp").generate(ref, LIPM(H))
    np.testing.assert_allclose(a.com, b.com, rtol=0, atol=2e-8)
    np.testing.assert_allclose(a.zmp, b.zmp, rtol=0, atol=2e-8)
    np.testing.assert_allclose(a.com_height, H, rtol=0, atol=1e-10)


def test_flat_free_height_stays_near_linear_mpc():
    """With the default height band the NMPC uses a little vertical motion where it saves cost
    (the exact ZMP couples it): the height stays within 1 mm of H (measured 0.34 mm) and the
    CoM within 20 um of linear_mpc's (measured 4 um)."""
    ref = _flat()
    a = VariableHeightNMPC().generate(ref, LIPM(H))
    b = LinearMPC(solver="daqp").generate(ref, LIPM(H))
    assert 1e-6 < np.abs(a.com_height - H).max() < 1e-3
    np.testing.assert_allclose(a.com, b.com, rtol=0, atol=2e-5)


def _terrain_reference(name: str, **params):
    plan = terrain_plan(get_terrain(name, **params))
    return zmp_reference(plan, 0.05)


TERRAINS = {
    "stairs_up 30 mm": ("stairs_up", {"n_steps": 3, "start": 0.15}),
    "slope_transition": ("slope_transition", {"lengths": (0.15, 0.15, 0.15), "start": 0.15}),
}


@pytest.fixture(scope="module", params=list(TERRAINS), ids=list(TERRAINS))
def terrain_walk(request):
    name, params = TERRAINS[request.param]
    ref = _terrain_reference(name, **params)
    return ref, VariableHeightNMPC().generate(ref, LIPM(H))


def test_exact_zmp_stays_in_the_polygons_on_stairs_and_slopes(terrain_walk):
    """Its own ZMP (the exact point-mass formula of its CoM) is inside the support polygon on
    every sample (margin > -1e-6 m, IPOPT's tolerance), and that ZMP is the formula applied to
    its CoM: the height's acceleration from central differences (exact for the cubic pieces of
    a period's held jerk, so checked at samples inside a period) gives it back to 1e-9 m."""
    ref, tr = terrain_walk
    margins = [polygon_margin(ref.polygon(k), tr.zmp[k])[0] for k in range(len(ref))]
    assert min(margins) > -1e-6
    z = tr.com_height
    az = np.zeros_like(z)
    az[1:-1] = (z[2:] - 2 * z[1:-1] + z[:-2]) / ref.dt**2
    inside = np.arange(1, len(ref) - 1)
    inside = inside[inside % 2 == 1]  # m = 2 samples per period: odd samples are mid-period
    com = np.column_stack([tr.com, z])[inside]
    acc = np.column_stack([tr.com_acceleration, az])[inside]
    p = exact_zmp(com, acc, ref.support_heights[inside], G)
    np.testing.assert_allclose(p, tr.zmp[inside], rtol=0, atol=1e-9)


def test_height_follows_the_terrain_within_its_bounds(terrain_walk):
    """The CoM height ends H above the final stance (1 mm) after rising with the terrain, and
    stays within the default band (the HOAP-2's, [H - 41.6 mm, H + 24.1 mm]) over the higher /
    lower stance foot at the MPC samples
    (1e-7 m; the bounds are constrained there), and within 2 mm of them between (measured
    1.5 mm on the slope transition, where the lower foot changes mid-period)."""
    ref, tr = terrain_walk
    low, high = stance_heights(ref)
    p = VariableHeightNMPC.Params()
    over = np.maximum(
        tr.com_height - (low + H + p.height_above), (high + H - p.height_below) - tr.com_height
    )
    mpc = np.arange(len(ref)) % 2 == 0  # T = 0.1 s over dt = 0.05 s
    assert over[mpc].max() < 1e-7
    assert over.max() < 2e-3
    assert tr.com_height[-1] == pytest.approx(ref.support_heights[-1] + H, abs=1e-3)
    assert ref.support_heights[-1] > 0.05  # the terrain did rise


def test_default_band_is_the_hoap2_band_from_its_leg_ik():
    """The default height band is HOAP-2's com_height_band (the knee at 40 deg above, the ankle
    pitch 5 deg inside its range below) rounded down to 0.1 mm: within 0.1 mm, never wider."""
    from zmpbench.robots import get_robot
    from zmpbench.robots.height import com_height_band

    band = com_height_band(get_robot("hoap2"))
    p = VariableHeightNMPC.Params()
    assert band.below - 1e-4 < p.height_below <= band.below
    assert band.above - 1e-4 < p.height_above <= band.above


@pytest.mark.parametrize("name", ["stairs_up", "stairs_down", "slope_transition"])
def test_reference_height_is_the_controllers_schedule(name):
    """The reference height's levels (rise fraction in double support, quintic blend and the
    swing-up / swing-down lifts over single support) are the walking controller's
    com_height_schedule for the same numbers, to 1e-12 m."""
    from zmpbench.sim.controller import com_height_schedule

    ref = _terrain_reference(name)
    p = VariableHeightNMPC.Params()
    got = height_levels(ref, p.rise_fraction, p.swing_up_lift, p.swing_down_lift)
    want = com_height_schedule(
        ref.plan, ref.times, p.rise_fraction, 1.0, p.swing_up_lift, p.swing_down_lift
    )
    np.testing.assert_allclose(got, want, rtol=0, atol=1e-12)
    assert np.ptp(got) > 0.05


NUMERIC = ["horizon", "jerk_weight", "zmp_weight", "vertical_jerk_weight", "height_weight",
           "height_below", "height_above", "rise_fraction", "swing_up_lift", "swing_down_lift",
           "tol", "max_iter", "period"]  # fmt: skip


@pytest.mark.parametrize("name", NUMERIC)
@SETTINGS
@given(value=bad_number)
def test_bad_numbers_are_parameter_errors(name, value):
    """A non-finite number or something that is not one, for any numeric parameter, is a
    ParameterError naming it (``period=None`` is valid: the reference's dt)."""
    if name == "period" and value is None:
        return
    with pytest.raises(ParameterError, match=name):
        VariableHeightNMPC(**{name: value})


@pytest.mark.parametrize(
    ("name", "value"),
    [("horizon", 0), ("horizon", 201), ("jerk_weight", 0.0), ("zmp_weight", -1.0),
     ("height_below", 1.0), ("rise_fraction", 1.5), ("swing_up_lift", 0.06),
     ("swing_down_lift", -0.001), ("tol", 0.1), ("max_iter", 0), ("period", 0.0),
     ("solver", "sqp_qrqp"), ("jit", 1)],
)  # fmt: skip
def test_out_of_range_parameters_are_refused(name, value):
    with pytest.raises(ParameterError, match=name):
        VariableHeightNMPC(**{name: value})


def test_period_not_a_multiple_of_dt_is_refused():
    with pytest.raises(ParameterError, match="period"):
        VariableHeightNMPC(period=0.03).generate(_flat(0.02), LIPM(H))


def test_solver_failure_is_a_solver_error_with_its_time():
    """A state no plan can catch (1 m/s sideways mid-walk) is infeasible: a SolverError at the
    tick's time, naming the generator; so is an iteration limit of 1."""
    ref = _flat(0.05)
    gen, model = VariableHeightNMPC(), LIPM(H)
    session = gen.session(ref, model, gen.setup(model, ref.dt))
    k = 40
    for j in range(0, k, session.period_samples):
        session.step(j)
    with pytest.raises(SolverError) as err:
        j = k
        session.step(k, CoMState(ref.zmp[k], [0.0, 1.0]))
        for j in range(k + session.period_samples, len(ref), session.period_samples):
            session.step(j)
    assert err.value.time == pytest.approx(j * ref.dt)  # the tick that failed
    assert err.value.solver == "variable_height_nmpc"
    with pytest.raises(SolverError):
        VariableHeightNMPC(max_iter=1).generate(ref, model)


def test_jit_without_a_compiler_warns_and_interprets(monkeypatch):
    """jit=True with no C compiler on the PATH: a RuntimeWarning and the interpreted NLP,
    whose trajectory is the default's exactly."""
    monkeypatch.setattr(nlp.shutil, "which", lambda name: None)
    ref = _flat(0.05)
    with pytest.warns(RuntimeWarning, match="no C compiler"):
        a = VariableHeightNMPC(jit=True, horizon=8).generate(ref, LIPM(H))
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        b = VariableHeightNMPC(horizon=8).generate(ref, LIPM(H))
    np.testing.assert_array_equal(a.com, b.com)
    assert not math.isnan(a.compute_time)


@pytest.mark.slow
def test_controller_commands_the_planned_height_and_its_zmp_shift_vanishes():
    """On 30 mm stairs (3 treads) the walking controller's CoM target height is the NMPC's own
    (placed in the world), not its height schedule (they differ by > 5 mm somewhere), and the
    "ZMP shift from vertical CoM motion" (exact ZMP with the commanded height minus the model
    ZMP) is below 1e-6 m, where linear_mpc under the schedule carries more than 1 mm."""
    from zmpbench.sim.controller import WalkingController, com_height_schedule

    terrain = get_terrain("stairs_up", n_steps=3, start=0.15)
    plan = terrain_plan(terrain)
    c = WalkingController(plan, "variable_height_nmpc", terrain=terrain, plan_per_step=False)
    np.testing.assert_allclose(c.com_samples[:, 2], c.trajectory.com_height, rtol=0, atol=1e-12)
    schedule = c.com_height + com_height_schedule(c.plan, c.reference.times)
    assert np.abs(c.com_samples[:, 2] - schedule).max() > 5e-3
    t = np.linspace(0.0, float(c.reference.times[-1]), 1500)
    assert np.abs(c.vertical_zmp_error(t)).max() < 1e-6
    lin = WalkingController(plan, "linear_mpc", terrain=terrain, plan_per_step=False)
    assert np.abs(lin.vertical_zmp_error(t)).max() > 1e-3
