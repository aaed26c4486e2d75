"""The linear MPC's QP backends: every one gives the walk of the former default (OSQP, condensed)
within 1e-6 m on the paper walk, inside the polygons within its stated tolerance; DAQP's warm
start and the vectorised set-up change nothing."""

from __future__ import annotations

import numpy as np
import pytest
import qpsolvers

from generators.linear_mpc import SPARSE_BEYOND, LinearMPC
from zmpbench import LIPM, polygon_halfspaces, polygon_margin, zmp_reference

BACKENDS = ["daqp", "quadprog", "proxqp", "clarabel", "highs", "piqp"]
#: How far outside a polygon a backend's model ZMP may end [m]: eps_abs (1e-6 m) for all.
OUTSIDE_TOL = 1e-6


@pytest.fixture(scope="module")
def paper():
    """The paper walk (Sec. IV) at the generator period, on the robot's walking CoM height, and
    the former default's walk (OSQP, condensed) at the default weights and with zmp_weight = 100
    (the polygon constraints active)."""
    from zmpbench.sim.controller import walking_com_height
    from zmpbench.sim.walk import PAPER_GENERATOR_DT_S, paper_plan

    ref = zmp_reference(paper_plan(), PAPER_GENERATOR_DT_S)
    model = LIPM(walking_com_height()[0])
    base = {w: LinearMPC(zmp_weight=w, solver="osqp").generate(ref, model) for w in (1e4, 100.0)}
    return ref, model, base


def _margins(tr) -> np.ndarray:
    ref = tr.reference
    return np.array([polygon_margin(ref.polygon(k), tr.zmp[k])[0] for k in range(len(ref))])


@pytest.mark.parametrize("solver", BACKENDS)
@pytest.mark.parametrize("zmp_weight", [1e4, 100.0], ids=["default", "constrained"])
def test_every_backend_gives_the_former_walk(paper, solver, zmp_weight):
    """Same QP, its form chosen for the backend: the CoM within 1e-6 m of OSQP's (the former
    default) on every sample, and the model ZMP inside every polygon within OUTSIDE_TOL; with
    zmp_weight = 100 the constraints are active (margin < 1 um), so the test can fail."""
    if solver not in qpsolvers.available_solvers:
        pytest.skip(f"{solver} is not installed")
    ref, model, base = paper
    tr = LinearMPC(zmp_weight=zmp_weight, solver=solver).generate(ref, model)
    assert np.max(np.abs(tr.com - base[zmp_weight].com)) <= 1e-6
    margins = _margins(tr)
    assert margins.min() >= -OUTSIDE_TOL
    if zmp_weight == 100.0:
        assert margins.min() < 1e-6


@pytest.mark.skipif("clarabel" not in qpsolvers.available_solvers, reason="no clarabel")
def test_clarabel_beyond_its_condensed_horizon_gives_the_same_walk(paper):
    """Beyond SPARSE_BEYOND["clarabel"] Clarabel gets the sparse form: the same walk (1e-6 m)."""
    ref, model, _ = paper
    N = SPARSE_BEYOND["clarabel"] + 4
    a = LinearMPC(zmp_weight=100.0, horizon=N, solver="daqp").generate(ref, model)
    b = LinearMPC(zmp_weight=100.0, horizon=N, solver="clarabel").generate(ref, model)
    assert np.max(np.abs(a.com - b.com)) <= 1e-6


def test_daqp_warm_start_gives_the_cold_start_walk(paper, monkeypatch):
    """Each DAQP solve starts from the previous active set one period on; starting every solve
    from the empty active set gives the same walk (1e-9 m), constraints active: an active-set
    solver's warm start changes the path to the optimum, not the optimum."""
    import generators.linear_mpc.dense as dense

    ref, model, _ = paper
    warm = LinearMPC(zmp_weight=100.0).generate(ref, model)
    orig = dense.DaqpQP.solve

    def cold(self, time, q, G, ub, sense):
        return orig(self, time, q, G, ub, np.zeros_like(sense))

    monkeypatch.setattr(dense.DaqpQP, "solve", cold)
    cold_walk = LinearMPC(zmp_weight=100.0).generate(ref, model)
    np.testing.assert_allclose(warm.com, cold_walk.com, rtol=0, atol=1e-9)
    assert _margins(warm).min() < 1e-6


def test_vectorised_halfspaces_equal_the_reference_ones(paper):
    """The QP's set-up and the margin metric compute every polygon's half-planes at once: bit
    for bit those of :func:`zmpbench.polygon_halfspaces` (a walk with 4-vertex single and
    6-vertex double supports)."""
    from zmpbench.reference import polygons_halfspaces

    ref = paper[0]
    assert len({len(v) for v in ref.polygons}) > 1
    for (a, b), v in zip(polygons_halfspaces(ref.polygons), ref.polygons, strict=True):
        a0, b0 = polygon_halfspaces(v)
        np.testing.assert_array_equal(a, a0)
        np.testing.assert_array_equal(b, b0)


@pytest.mark.parametrize("zmp_weight", [1e4, 100.0], ids=["default", "constrained"])
def test_tabled_ticks_give_the_per_solve_bounds_and_gradient(paper, monkeypatch, zmp_weight):
    """The dense QP tables the sample-only parts of each tick's bounds and gradient: what DAQP
    is given at every tick equals the per-solve formulas (``condensed_bounds`` and
    :func:`~generators.linear_mpc.problem.gradient`) from the tick's own state, to 1e-12 of the
    numbers' scale; so does a restart between ticks, which uses no table."""
    import generators.linear_mpc.dense as dense
    from generators.linear_mpc.problem import gradient
    from zmpbench import CoMState

    seen = []
    orig = dense.DaqpQP.solve

    def spy(self, time, q, G, ub, sense):
        seen.append((q.copy(), ub.copy()))
        return orig(self, time, q, G, ub, sense)

    monkeypatch.setattr(dense.DaqpQP, "solve", spy)
    ref, model, _ = paper
    gen = LinearMPC(zmp_weight=zmp_weight)
    s = gen.session(ref, model, gen.setup(model, ref.dt))
    qp, m, n = s.qp, s.period_samples, len(ref)
    assert qp.fixed and m > 1

    def check(k: int, X: np.ndarray, u_prev: np.ndarray) -> None:
        r = s.zpad[k + m : k + s.r_stop : m]
        ub = np.empty(qp.n_rows)
        qp.condensed_bounds(qp.polygons(k), X, ub)
        q = gradient(qp.s, X, u_prev, r).T.reshape(-1)
        for got, want in zip(seen[-1], (q, ub), strict=True):
            np.testing.assert_allclose(got, want, rtol=0, atol=1e-12 * np.abs(want).max())

    for k in range(0, n, m):
        X, u_prev = s.X.copy(), s.u_prev.copy()
        s.tick(k)
        check(k, X, u_prev)
    k = m * (n // (2 * m)) + 1  # between two ticks
    X, u_prev = np.array([ref.zmp[k], [0.01, 0.0], [0.0, 0.0]]), s.u_prev.copy()
    s.tick(k, CoMState(X[0], X[1], X[2]))
    check(k, X, u_prev)
