"""Linear model predictive control of the ZMP (Wieber 2006) on the cart-table model.

Wieber, "Trajectory free linear model predictive control for stable walking in the presence of
strong perturbations", Humanoids 2006. Every MPC period ``T`` the CoM jerks of the next
``N = horizon`` periods, for x and y, are the decision variables ``U = (U_x, U_y)`` of one QP::

    min  sum_{i=1..N} w_z |p_{k+i} - p_ref_{k+i}|^2 + w_u |u_{k+i-1}|^2 + w_du |u_{k+i-1} - u_{k+i-2}|^2
    s.t. A_{k+i} p_{k+i} <= b_{k+i}     (the reference's support polygon at that time)

with ``p = C X`` the cart-table ZMP (Kajita 2003 Eq. 7 sampled at ``T``; Wieber 2006 Eqs. 5-8
give the prediction matrices ``p = P_ps X_k + P_pu U``), ``u_{k-1}`` the jerk applied last.
The first jerk is applied over one period, then the problem is solved again (receding horizon).
The polygon constraints couple x and y.

Defaults: ``T = 0.1 s``, ``N = 16`` as Wieber 2006 (Sec. V; also Herdt et al. 2010); cost mostly
jerk with a small ZMP term (see :class:`Params`). The ZMP is constrained at the ``N`` MPC samples
and, in the first period (the one executed), at every sample of the reference, so the executed
ZMP stays inside the polygon on every sample of the output. Beyond the reference's end the horizon
sees the final standing ZMP and polygon.

With ``constraints=False`` the QP has the closed-form minimiser ``U = -H^-1 g`` (Wieber 2006,
Sec. III); with ``jerk_weight = 0``, ``jerk_rate_weight = R``, ``zmp_weight = Q_e``,
``period = dt``, ``horizon = N_L`` and ``terminal_cost=True`` (the DARE's cost-to-go on
Katayama's augmented state at the horizon's end) it is exactly Kajita's preview control.

OSQP (its own interface) solves the QP condensed, the jerks the only variables, up to
``CONDENSED_MAX_HORIZON`` (:class:`_CondensedQP`): with every polygon bounded in one fixed set of
directions the constraint matrix never changes, only vectors do, and each solve is warm-started
from the previous primal and dual solutions shifted by one period. Longer horizons, and any other
solver name (through ``qpsolvers.solve_qp``), use the sparse form with the states as variables
and the dynamics as equality rows (:class:`_SparseQP`), warm-started the same way.

The package follows qpmpc's split: :mod:`.problem` (parameters, prediction matrices, cost),
:mod:`.qp` (what both QP forms share: polygon rows, warm-start shift), :mod:`.condensed` and
:mod:`.sparse` (the two QP forms), :mod:`.solve` (OSQP or a qpsolvers backend, failures as
:class:`~zmpbench.errors.SolverError`).
"""

from __future__ import annotations

import numpy as np

from zmpbench.lipm import LIPM
from zmpbench.reference import ZmpReference
from zmpbench.registry import CoMStates, PatternGenerator

from .condensed import _CondensedQP
from .problem import NAME, MPCSetup, Params, build_setup, check_prepared, gradient
from .problem import _prediction as _prediction
from .qp import distinct_directions, support_bounds
from .qp import padded_halfspaces as padded_halfspaces
from .solve import OSQP_SETTINGS as OSQP_SETTINGS
from .solve import SPARSE_OSQP_SETTINGS as SPARSE_OSQP_SETTINGS
from .solve import solver_names
from .sparse import _SparseQP

#: Largest horizon solved by OSQP in the condensed form (:class:`_CondensedQP`); longer horizons
#: use the sparse form (:class:`_SparseQP`), whose cost grows like N instead of N^2. At N = 64
#: a condensed iteration costs ~80 us against ~30 us sparse (``docs/generators/linear_mpc.md``).
CONDENSED_MAX_HORIZON = 32


def _polygon_qp(params: Params, s: MPCSetup, reference: ZmpReference) -> _CondensedQP | _SparseQP:
    """The constrained QP of one walk: condensed for OSQP up to CONDENSED_MAX_HORIZON."""
    if params.solver == "osqp" and params.horizon <= CONDENSED_MAX_HORIZON:
        return _CondensedQP(params, s, reference)
    return _SparseQP(params, s, reference)


class LinearMPC(PatternGenerator):
    """Wieber 2006 linear MPC of the ZMP with support-polygon constraints; see the module docs."""

    name = NAME
    Params = Params

    def setup(self, model: LIPM, dt: float) -> MPCSetup:
        """Prediction matrices, cost and its closed-form gain for ``model`` and period ``dt``."""
        return build_setup(self.params, model, dt)

    def compute(self, reference: ZmpReference, model: LIPM, prepared: MPCSetup) -> CoMStates:
        """Run the receding horizon over the whole reference (tick by tick in either mode)."""
        s = check_prepared(prepared, reference, model)
        n, m, N = len(reference), s.m, self.params.horizon
        zref = np.asarray(reference.zmp, dtype=float)
        qp = _polygon_qp(self.params, s, reference) if self.params.constraints else None
        Apow = np.empty((m + 1, 3, 3))
        Bsum = np.empty((m + 1, 3))
        Apow[0], Bsum[0] = np.eye(3), 0.0
        for ell in range(1, m + 1):
            Apow[ell] = s.fine.A @ Apow[ell - 1]
            Bsum[ell] = s.fine.A @ Bsum[ell - 1] + s.fine.B[:, 0]
        X = np.zeros((3, 2))
        X[0] = reference.start
        u_prev = np.zeros(2)
        Xs = np.empty((n, 3, 2))
        us = np.empty((n, 2))
        steps = np.arange(1, N + 1) * m
        for k in range(0, n, m):
            r_idx = np.minimum(k + steps, n - 1)  # the final standing value beyond the end
            r = zref[r_idx]  # (N, 2)
            if qp is None:
                u = s.K0 @ gradient(s, X, u_prev, r)  # closed-form minimiser's first jerk, (2,)
            else:
                u = qp.solve(k, X, u_prev, r)
            L = min(m, n - k)  # the period's samples: X_{k+l} = A^l X + (sum A^i B) u
            Xs[k : k + L] = Apow[:L] @ X + Bsum[:L, :, None] * u[None, None, :]
            us[k : k + L] = u
            X = Apow[m] @ X + Bsum[m][:, None] * u[None, :]
            u_prev = u
        C = s.fine.C[0]
        return CoMStates(
            com=Xs[:, 0, :].copy(),
            com_velocity=Xs[:, 1, :].copy(),
            com_acceleration=Xs[:, 2, :].copy(),
            com_jerk=us,
            zmp=np.einsum("j,njd->nd", C, Xs),
        )


__all__ = [
    "CONDENSED_MAX_HORIZON",
    "LinearMPC",
    "MPCSetup",
    "Params",
    "distinct_directions",
    "solver_names",
    "support_bounds",
]
# Also importable from here, as from the former single module (the ``as`` imports above):
# padded_halfspaces, OSQP_SETTINGS, SPARSE_OSQP_SETTINGS, _prediction, _CondensedQP, _SparseQP.
