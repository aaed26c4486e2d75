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
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import control
import numpy as np
import osqp
import qpsolvers
import scipy.linalg
import scipy.sparse as sp

from zmpbench.checks import as_float, integer
from zmpbench.errors import ParameterError, SolverError, ValidationError
from zmpbench.lipm import LIPM, CartTable
from zmpbench.reference import ZmpReference, polygon_halfspaces
from zmpbench.registry import CoMStates, PatternGenerator

NAME = "linear_mpc"


def _qpsolvers_available() -> list[str]:
    return list(qpsolvers.available_solvers)


@dataclass(frozen=True)
class Params:
    """Parameters of :class:`LinearMPC`.

    Attributes:
        horizon: N, number of MPC periods in the receding horizon; integer in [1, 2000].
        period: T, MPC sampling period [s]; an integer multiple of the reference's ``dt``, or
            None for ``dt`` itself. Default 0.1 s (Wieber 2006).
        jerk_weight: w_u, weight on the squared jerk [1/(m/s^3)^2]; >= 0.
        zmp_weight: w_z, weight on the squared ZMP tracking error [1/m^2]; >= 0. The default
            ratio w_z / w_u = 100 makes the cost mostly jerk: a 1 cm ZMP error costs as much as a
            jerk of 0.1 m/s^3, so the ZMP leaves the reference where that saves jerk, and the
            polygon constraints keep it safe.
        jerk_rate_weight: w_du, weight on the squared jerk increment between periods
            [1/(m/s^3)^2]; >= 0. Kajita's preview control is ``w_u = 0, w_du = R``.
        terminal_cost: add the DARE cost-to-go of Katayama's augmented state at the horizon's end
            (needs ``jerk_weight = 0`` and ``jerk_rate_weight > 0``, the preview-control cost).
        constraints: keep the ZMP in the support polygons; False gives the closed-form minimiser.
        solver: ``"osqp"`` (OSQP's own interface, set up once, warm-started) or any name in
            ``qpsolvers.available_solvers`` (through ``qpsolvers.solve_qp``).
        eps_abs: absolute tolerance of OSQP [m on the ZMP constraints]; in (0, 1).
        eps_rel: relative tolerance of OSQP; in [0, 1).
        max_iter: OSQP iteration limit; integer >= 1.
    """

    horizon: int = 16
    period: float | None = 0.1
    jerk_weight: float = 1.0
    zmp_weight: float = 1e4
    jerk_rate_weight: float = 0.0
    terminal_cost: bool = False
    constraints: bool = True
    solver: str = "osqp"
    eps_abs: float = 1e-6
    eps_rel: float = 1e-6
    max_iter: int = 10000

    def __post_init__(self) -> None:
        def num(name: str, ok, accepted: str) -> None:
            value = getattr(self, name)
            v = as_float(f"{NAME}.{name}", value, ParameterError)
            if not ok(v):
                raise ParameterError(f"{NAME}.{name}", value, accepted)
            object.__setattr__(self, name, v)

        integer(f"{NAME}.horizon", self.horizon, 1, 2000, error=ParameterError)
        integer(f"{NAME}.max_iter", self.max_iter, 1, error=ParameterError)
        if self.period is not None:
            num("period", lambda v: v > 0, "a positive duration [s] or None (the reference's dt)")
        num("jerk_weight", lambda v: v >= 0, "a finite number >= 0")
        num("zmp_weight", lambda v: v >= 0, "a finite number >= 0")
        num("jerk_rate_weight", lambda v: v >= 0, "a finite number >= 0")
        num("eps_abs", lambda v: 0 < v < 1, "a number in (0, 1)")
        num("eps_rel", lambda v: 0 <= v < 1, "a number in [0, 1)")
        for name in ("terminal_cost", "constraints"):
            if not isinstance(getattr(self, name), bool):
                raise ParameterError(f"{NAME}.{name}", getattr(self, name), "True or False")
        if self.jerk_weight + self.jerk_rate_weight <= 0:
            raise ParameterError(
                f"{NAME}.jerk_weight",
                self.jerk_weight,
                "a positive jerk_weight or jerk_rate_weight (the QP needs a jerk cost)",
            )
        if self.terminal_cost and (self.jerk_weight != 0 or self.jerk_rate_weight <= 0):
            raise ParameterError(
                f"{NAME}.terminal_cost",
                self.terminal_cost,
                "False unless jerk_weight = 0 and jerk_rate_weight > 0 (the preview-control cost "
                "the DARE's cost-to-go belongs to)",
            )
        if not isinstance(self.solver, str):
            raise ParameterError(f"{NAME}.solver", self.solver, "a solver name (str)")
        if self.solver != "osqp":
            known = _qpsolvers_available()
            if self.solver not in known:
                raise ParameterError(
                    f"{NAME}.solver", self.solver, f"'osqp' or one of qpsolvers {sorted(known)}"
                )


@dataclass(frozen=True)
class MPCSetup:
    """What :meth:`LinearMPC.setup` returns: everything that does not depend on the reference.

    Attributes:
        dt: reference sampling period [s]; period: MPC period T [s]; m = T / dt.
        fine: cart-table sampled at ``dt`` (to run the plant between MPC solves).
        coarse: cart-table sampled at ``T`` (the prediction model).
        Zx, Zu: predicted ZMP rows ``p = Zx X + Zu U`` (one axis), shapes (S, 3), (S, N):
            rows 0..N-1 the MPC samples ``k + i m`` (i = 1..N), then the fine samples
            ``k + l`` (l = 1..m-1) of the first period.
        H: cost Hessian for one axis (N, N) (same for x and y).
        Gx, Gr, Gu, Gt: the gradient is ``g = Gx X + Gr r + Gu u_prev + Gt r_N`` with ``r`` the
            reference at the N MPC samples.
        K0: first row of ``-H^-1`` (the unconstrained first jerk is ``K0 g``).
        terminal: the DARE solution (4, 4) of Katayama's augmented system at period T when
            ``terminal_cost`` is set, else None.
        com_height, gravity: the model (checked at compute time).
    """

    dt: float
    period: float
    m: int
    fine: CartTable
    coarse: CartTable
    Zx: np.ndarray
    Zu: np.ndarray
    H: np.ndarray
    Gx: np.ndarray
    Gr: np.ndarray
    Gu: np.ndarray
    Gt: np.ndarray
    K0: np.ndarray
    terminal: np.ndarray | None
    com_height: float
    gravity: float


def _prediction(ct: CartTable, N: int) -> tuple[np.ndarray, np.ndarray, list[np.ndarray]]:
    """States ``X_i = Phi_i X + Gamma_i U`` for i = 0..N (Wieber 2006, Eqs. 5-8)."""
    A, B = ct.A, ct.B
    Phi = [np.eye(3)]
    Gam = [np.zeros((3, N))]
    for i in range(1, N + 1):
        Phi.append(A @ Phi[-1])
        g = A @ Gam[-1]
        g[:, i - 1] += B[:, 0]
        Gam.append(g)
    return np.array(Phi), np.array(Gam), Gam


class LinearMPC(PatternGenerator):
    """Wieber 2006 linear MPC of the ZMP with support-polygon constraints; see the module docs."""

    name = NAME
    Params = Params

    def setup(self, model: LIPM, dt: float) -> MPCSetup:
        """Prediction matrices, cost and its closed-form gain for ``model`` and period ``dt``."""
        p = self.params
        if p.period is None:
            m = 1
        else:
            ratio = p.period / dt
            m = int(round(ratio))
            if m < 1 or abs(ratio - m) > 1e-9 * max(1.0, ratio):
                near = sorted({max(1, math.floor(ratio)) * dt, max(1, math.ceil(ratio)) * dt})
                raise ParameterError(
                    f"{NAME}.period",
                    p.period,
                    f"an integer multiple of the reference's dt = {dt:g} s "
                    f"(e.g. {' or '.join(f'{v:g}' for v in near)}) or None",
                )
        N = p.horizon
        fine = model.cart_table(dt)
        coarse = model.cart_table(m * dt)
        C = coarse.C[0]
        Phi, Gam, _ = _prediction(coarse, N)
        Zx_c = np.einsum("j,ijk->ik", C, Phi[1:])  # (N, 3)
        Zu_c = np.einsum("j,ijk->ik", C, Gam[1:])  # (N, N)
        # Fine samples of the first period: X_{k+l} = A_dt^l X + (sum_{i<l} A_dt^i B_dt) u_0.
        Zx_f = np.zeros((m - 1, 3))
        Zu_f = np.zeros((m - 1, N))
        Al, Bl = np.eye(3), np.zeros(3)
        for ell in range(1, m):
            Bl = fine.A @ Bl + fine.B[:, 0]
            Al = fine.A @ Al
            Zx_f[ell - 1] = C @ Al
            Zu_f[ell - 1, 0] = C @ Bl
        # Cost 1/2 U'HU + g'U per axis.
        wz = np.full(N, p.zmp_weight)
        D = np.eye(N) - np.eye(N, k=-1)  # jerk increments; u_{-1} enters through Gu
        H = p.jerk_weight * np.eye(N) + p.jerk_rate_weight * D.T @ D
        Gu = np.zeros(N)
        Gu[0] = -p.jerk_rate_weight
        Gt_x = np.zeros((N, 3))
        Gt = np.zeros(N)
        P = None
        if p.terminal_cost:
            wz[-1] = 0.0  # the terminal cost-to-go contains the last stage's ZMP term
            Aa = np.block([[np.eye(1), coarse.C @ coarse.A], [np.zeros((3, 1)), coarse.A]])
            Ba = np.vstack([coarse.C @ coarse.B, coarse.B])
            Qa = np.diag([p.zmp_weight, 0.0, 0.0, 0.0])
            P, _, _ = control.dare(Aa, Ba, Qa, np.array([[p.jerk_rate_weight]]))
            P = np.asarray(P)
            # Terminal augmented state (e_N, X_N - X_{N-1}) = Sx X + Su U + Sr r_N.
            Sx = np.vstack([C @ Phi[N], Phi[N] - Phi[N - 1]])
            Su = np.vstack([C @ Gam[N], Gam[N] - Gam[N - 1]])
            Sr = np.array([-1.0, 0.0, 0.0, 0.0])
            H = H + Su.T @ P @ Su
            Gt_x = Su.T @ P @ Sx
            Gt = Su.T @ P @ Sr
        H = H + Zu_c.T @ (wz[:, None] * Zu_c)
        H = 0.5 * (H + H.T)
        Gx = Zu_c.T @ (wz[:, None] * Zx_c) + Gt_x
        Gr = -(Zu_c.T * wz[None, :])
        K0 = -scipy.linalg.cho_solve(scipy.linalg.cho_factor(H), np.eye(N)[:, 0])
        arrays = [np.vstack([Zx_c, Zx_f]), np.vstack([Zu_c, Zu_f]), H, Gx, Gr, Gu, Gt, K0]
        for arr in arrays:
            arr.setflags(write=False)
        Zx, Zu, H, Gx, Gr, Gu, Gt, K0 = arrays
        return MPCSetup(
            dt=float(dt),
            period=m * float(dt),
            m=m,
            fine=fine,
            coarse=coarse,
            Zx=Zx,
            Zu=Zu,
            H=H,
            Gx=Gx,
            Gr=Gr,
            Gu=Gu,
            Gt=Gt,
            K0=K0,
            terminal=P,
            com_height=model.com_height,
            gravity=model.gravity,
        )

    def compute(self, reference: ZmpReference, model: LIPM, prepared: MPCSetup) -> CoMStates:
        """Run the receding horizon over the whole reference (tick by tick in either mode)."""
        s = prepared
        if not isinstance(s, MPCSetup):
            raise ValidationError("prepared", type(s).__name__, "MPCSetup from setup()")
        if not math.isclose(s.dt, reference.dt, rel_tol=1e-12):
            raise ValidationError("reference.dt", reference.dt, f"the set-up period {s.dt:g} s")
        if (s.com_height, s.gravity) != (model.com_height, model.gravity):
            raise ValidationError(
                "model", model, f"the set-up model (H = {s.com_height}, g = {s.gravity})"
            )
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
                g = s.Gx @ X + s.Gr @ r + np.outer(s.Gu, u_prev) + np.outer(s.Gt, r[-1])
                u = s.K0 @ g  # closed-form minimiser's first jerk, (2,)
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


def padded_halfspaces(
    halfspaces: list[tuple[np.ndarray, np.ndarray]], rows: int
) -> tuple[np.ndarray, np.ndarray]:
    """Every polygon's own edges ``A p <= b`` padded to ``rows`` rows by repeating its last edge,
    so all samples have the same row count (and the QP matrix the same sparsity).

    Returns ``(A, b)`` of shapes (n_polygons, rows, 2) and (n_polygons, rows).
    """
    A = np.empty((len(halfspaces), rows, 2))
    b = np.empty((len(halfspaces), rows))
    for i, (a_i, b_i) in enumerate(halfspaces):
        pad = rows - a_i.shape[0]
        A[i] = np.vstack([a_i, np.repeat(a_i[-1:], pad, axis=0)])
        b[i] = np.concatenate([b_i, np.repeat(b_i[-1:], pad)])
    return A, b


#: Largest horizon solved by OSQP in the condensed form (:class:`_CondensedQP`); longer horizons
#: use the sparse form (:class:`_SparseQP`), whose cost grows like N instead of N^2. At N = 64
#: a condensed iteration costs ~80 us against ~30 us sparse (``docs/generators/linear_mpc.md``).
CONDENSED_MAX_HORIZON = 32

#: OSQP settings of the sparse QP besides :class:`Params`' tolerances and iteration limit:
#: termination checked every 5 iterations (OSQP's 25 made every warm-started solve run 25,
#: where 15 suffice at N = 64); rho and its adaptation left at OSQP's defaults (rho 0.01 or 1,
#: ``adaptive_rho_interval`` 25 or 100 changed no case consistently at N = 48, 64, 96).
SPARSE_OSQP_SETTINGS: dict[str, Any] = {
    "check_termination": 5,
    "warm_starting": True,
    "polishing": False,
    "verbose": False,
}

#: OSQP settings of the condensed QP besides :class:`Params`' tolerances and iteration limit.
#: ``check_termination``: OSQP's default 25 makes every solve run >= 25 iterations, where the
#: warm-started QP usually converges in 10-20. ``scaling``: OSQP's Ruiz equilibration (its
#: default, 10 passes) stays on: the condensed rows' coefficients grow like (i T)^3 along the
#: horizon and the equilibration brings them to one scale (without it the weak-ZMP-weight walks
#: of the tests need up to 4700 iterations instead of 700).
OSQP_SETTINGS: dict[str, Any] = {
    "check_termination": 5,
    "scaling": 10,
    "warm_starting": True,
    "polishing": False,
    "verbose": False,
}


def _polygon_qp(params: Params, s: MPCSetup, reference: ZmpReference) -> _CondensedQP | _SparseQP:
    """The constrained QP of one walk: condensed for OSQP up to CONDENSED_MAX_HORIZON."""
    if params.solver == "osqp" and params.horizon <= CONDENSED_MAX_HORIZON:
        return _CondensedQP(params, s, reference)
    return _SparseQP(params, s, reference)


def distinct_directions(normals: np.ndarray, tol: float = 1e-9) -> np.ndarray:
    """The distinct rows of ``normals`` ((k, 2) unit vectors, equal within ``tol``), in order."""
    out: list[np.ndarray] = []
    for n in np.asarray(normals, dtype=float):
        if not any(np.abs(n - d).max() <= tol for d in out):
            out.append(n)
    return np.array(out)


def support_bounds(vertices: np.ndarray, directions: np.ndarray) -> np.ndarray:
    """Support function ``b_j = max_v d_j . v`` of a polygon in each direction [m].

    For a convex polygon whose own edge normals are among ``directions``, ``{p : D p <= b}`` is
    the polygon exactly: its own edges' rows are its half-planes, and every other row is a
    supporting line through a vertex, which cuts nothing off.
    """
    return np.max(np.asarray(vertices, dtype=float) @ np.asarray(directions).T, axis=0)


class _CondensedQP:
    """The constrained QP of one walk for OSQP, condensed: only the jerks are variables.

    Variables ``U = (U_x, U_y)`` (2N jerks [m/s^3]); cost ``1/2 U' diag(H, H) U + g' U`` with
    ``H, g`` of :class:`MPCSetup` (the closed-form problem); polygon rows
    ``d . (Zu[s] U_x, Zu[s] U_y) <= b - d . (Zx[s] X_k)`` at every constrained sample ``s`` (the
    N MPC samples, then the fine samples of the first period). Eliminating the states removes
    the dynamics equality rows, which ADMM satisfies only slowly along the horizon's chain:
    with ``zmp_weight = 100`` the sparse form needs up to 5000-8700 iterations, this one 700.

    The rows of a sample's polygon are chosen once per walk:

    * fixed directions (when the reference's polygons have at most ``2 E`` distinct edge
      normals, ``E`` the largest edge count; a straight walk has 8 for E = 6): every sample has
      one row per normal ``d`` of the whole reference, bounded by its polygon's support
      function (:func:`support_bounds`), so the feasible set is each polygon exactly. The
      matrix is constant, a new polygon moves only bounds, and OSQP never refactorises;
    * otherwise (e.g. a turning walk, every yaw adds normals) each polygon's own edges, padded
      to ``E`` rows by repeating the last: the numbers change, and OSQP refactorises, when the
      polygons in the horizon change.

    Each solve is warm-started from the previous primal and dual solutions shifted one period.
    """

    def __init__(self, params: Params, s: MPCSetup, reference: ZmpReference) -> None:
        self.params, self.s = params, s
        N, m = params.horizon, s.m
        hs = [polygon_halfspaces(poly) for poly in reference.polygons]
        E = max(a.shape[0] for a, _ in hs)
        dirs = distinct_directions(np.vstack([a for a, _ in hs]))
        self.fixed = len(dirs) <= 2 * E
        if self.fixed:
            self.dirs = dirs
            self.polyb = np.array([support_bounds(v, dirs) for v in reference.polygons])
        else:
            self.polyA, self.polyb = padded_halfspaces(hs, E)
        self.R = R = self.polyb.shape[1]  # rows per constrained sample
        # Polygon of each constrained sample k + offsets[j]; the final one beyond the end.
        self.offsets = np.concatenate([np.arange(1, N + 1) * m, np.arange(1, m)])
        sidx = np.asarray(reference.support_index, dtype=np.intp)
        self.support = np.concatenate([sidx, np.full(N * m + 1, sidx[-1])])
        S = len(self.offsets)
        # Sparsity of the rows: Zu's own (lower triangle; u_0 only at the fine samples) times
        # the axes a row's normal can have (both for per-edge rows, whose normals change).
        axes = (dirs != 0.0) if self.fixed else np.ones((R, 2), dtype=bool)
        mask = axes[None, :, :, None] & (s.Zu != 0.0)[:, None, None, :]  # (S, R, 2, N)
        rows, cols = np.nonzero(mask.reshape(S * R, 2 * N))
        order = np.lexsort((rows, cols))  # column-major: OSQP's CSC order
        self.rows, self.cols = rows[order], cols[order]
        self.indptr = np.searchsorted(self.cols, np.arange(2 * N + 1))
        self.shape = (S * R, 2 * N)
        self.P = sp.triu(sp.block_diag([s.H, s.H]), format="csc")
        self.lo = np.full(S * R, -np.inf)
        self.up = np.empty(S * R)
        self.solver: Any = None
        self.last_idx: np.ndarray | None = None
        self.x_ws = np.zeros(2 * N)
        self.y_ws = np.zeros(S * R)

    def _row_values(self, idx: np.ndarray) -> np.ndarray:
        """Non-zeros of the polygon rows (CSC order) for the polygons ``idx`` of the samples."""
        a = self.dirs[None] if self.fixed else self.polyA[idx]  # (S or 1, R, 2)
        Zu = self.s.Zu
        dense = (a[:, :, :, None] * Zu[:, None, None, :]).reshape(self.shape)
        return dense[self.rows, self.cols]

    def solve(self, k: int, X: np.ndarray, u_prev: np.ndarray, r: np.ndarray) -> np.ndarray:
        """First jerk (x, y) at sample ``k`` from state X (3, 2), last jerk, reference r (N, 2)."""
        p, s, N = self.params, self.s, self.params.horizon
        idx = self.support[k + self.offsets]  # (S,) polygon of each constrained sample
        z = s.Zx @ X  # (S, 2) free ZMP response (zero jerk)
        ub = self.up.reshape(-1, self.R)
        if self.fixed:
            np.subtract(self.polyb[idx], z @ self.dirs.T, out=ub)
        else:
            np.subtract(self.polyb[idx], np.einsum("sed,sd->se", self.polyA[idx], z), out=ub)
        g = s.Gx @ X + s.Gr @ r + np.outer(s.Gu, u_prev) + np.outer(s.Gt, r[-1])  # (N, 2)
        q = g.T.reshape(-1)
        if self.solver is None:
            self.solver = osqp.OSQP()
            A = sp.csc_matrix((self._row_values(idx), self.rows, self.indptr), shape=self.shape)
            self.solver.setup(
                self.P,
                q,
                A,
                self.lo,
                self.up,
                eps_abs=p.eps_abs,
                eps_rel=p.eps_rel,
                max_iter=p.max_iter,
                **OSQP_SETTINGS,
            )
            # Cold start from the unconstrained minimiser -H^-1 g (Wieber 2006, Sec. III).
            U0 = -scipy.linalg.cho_solve(scipy.linalg.cho_factor(s.H), g)
            self.solver.warm_start(x=U0.T.reshape(-1))
        else:
            if self.fixed or np.array_equal(idx, self.last_idx):
                self.solver.update(q=q, u=self.up)
            else:
                self.solver.update(q=q, u=self.up, Ax=self._row_values(idx))
            self.solver.warm_start(x=self.x_ws, y=self.y_ws)
        self.last_idx = idx
        res = self.solver.solve(raise_error=False)
        if res.info.status_val != osqp.SolverStatus.OSQP_SOLVED:
            raise SolverError(k * s.dt, str(res.info.status), "osqp")
        self._shift(res.x, res.y)
        return np.array([res.x[0], res.x[N]])

    def _shift(self, x: np.ndarray, y: np.ndarray) -> None:
        """Warm start of the next solve: the plan one period on, its last period repeated; the
        fine samples' multipliers (new samples) zero."""
        N, R = self.params.horizon, self.R
        u, w = x.reshape(2, N), self.x_ws.reshape(2, N)
        w[:, :-1], w[:, -1] = u[:, 1:], u[:, -1]
        pol, w = y[: N * R].reshape(N, R), self.y_ws.reshape(-1, R)
        w[: N - 1], w[N - 1], w[N:] = pol[1:], pol[-1], 0.0


class _SparseQP:
    """The constrained QP of one walk, in sparse (non-condensed) form: used for the qpsolvers
    backends, and for OSQP beyond :data:`CONDENSED_MAX_HORIZON`.

    Variables per axis ``d``: the jerks ``u_0..u_{N-1}`` then the states ``X_1..X_N``; the
    dynamics ``X_{i+1} = A X_i + B u_i`` are equality rows (constant numbers, right-hand side
    ``A X_k`` in the first block), so the KKT matrix is banded and its refactorisation is cheap
    when the polygon rows change. Polygon rows: ``a . (C X_i^x, C X_i^y) <= b`` at the MPC samples
    and ``a . (z_l^x, z_l^y) <= b`` at the fine samples of the first period, with
    ``z_l = Zx_f[l] X_k + Zu_f[l] u_0``. The rows ``a`` of a sample's polygon are chosen as in
    :class:`_CondensedQP`: the reference's fixed directions bounded by each polygon's support
    function when there are at most ``2 E`` of them (the matrix never changes, OSQP never
    refactorises: at N = 64 a refactorisation cost as much as 10 iterations), else each
    polygon's own edges padded to ``E`` rows (the numbers change, and OSQP refactorises, when
    the polygons in the horizon change). Built once at the walk's first sample.

    The first solve starts from the unconstrained minimiser; each later one from the previous
    primal and dual solutions shifted one period (:meth:`_shift`, :meth:`_shift_dual`).
    """

    def __init__(self, params: Params, s: MPCSetup, reference: ZmpReference) -> None:
        self.params, self.s, self.ref = params, s, reference
        N, m = params.horizon, s.m
        self.n = len(reference)
        hs = [polygon_halfspaces(poly) for poly in reference.polygons]
        E = max(a.shape[0] for a, _ in hs)  # pad every polygon to E rows (repeat the last edge)
        dirs = distinct_directions(np.vstack([a for a, _ in hs]))
        self.fixed = len(dirs) <= 2 * E
        if self.fixed:
            self.polyb = np.array([support_bounds(v, dirs) for v in reference.polygons])
            self.polyA = np.broadcast_to(dirs, (len(hs), *dirs.shape))
            axes = dirs != 0.0
            E = len(dirs)
        else:
            self.polyA, self.polyb = padded_halfspaces(hs, E)
            axes = np.ones((E, 2), dtype=bool)
        self.E = E
        self.offsets = np.concatenate([np.arange(1, N + 1) * m, np.arange(1, m)])
        nv = 4 * N  # variables per axis
        self.nv = nv

        def uvar(d: int, i: int) -> int:
            return d * nv + i

        def xvar(d: int, i: int, c: int) -> int:  # state X_i, i = 1..N, component c
            return d * nv + N + 3 * (i - 1) + c

        A, B = s.coarse.A, s.coarse.B[:, 0]
        C = s.coarse.C[0]
        rows: list[int] = []
        cols: list[int] = []
        vals: list[float] = []
        r = 0
        for d in range(2):  # dynamics: X_i - A X_{i-1} - B u_{i-1} = (A X_k if i = 1 else 0)
            for i in range(1, N + 1):
                for c in range(3):
                    rows.append(r), cols.append(xvar(d, i, c)), vals.append(1.0)
                    if i > 1:
                        for j in range(3):
                            rows.append(r), cols.append(xvar(d, i - 1, j)), vals.append(-A[c, j])
                    rows.append(r), cols.append(uvar(d, i - 1)), vals.append(-B[c])
                    r += 1
        self.n_eq = r
        n_fixed = len(vals)
        cz = [j for j in range(3) if C[j] != 0.0]  # structural non-zeros of C (x and x'')
        # Polygon rows at the MPC samples: a_d * C_j on X_i^d_j (values updated per solve).
        slot_edge, slot_axis, slot_coef = [], [], []
        for i in range(1, N + 1):
            for e in range(E):
                for d in np.flatnonzero(axes[e]):
                    for j in cz:
                        rows.append(r), cols.append(xvar(d, i, j)), vals.append(0.0)
                        slot_edge.append((i - 1) * E + e), slot_axis.append(d)
                        slot_coef.append(C[j])
                r += 1
        for ell in range(1, m):  # fine samples of the first period: a_d * Zu_f[l] on u_0^d
            for e in range(E):
                for d in np.flatnonzero(axes[e]):
                    rows.append(r), cols.append(uvar(d, 0)), vals.append(0.0)
                    slot_edge.append((N + ell - 1) * E + e), slot_axis.append(d)
                    slot_coef.append(s.Zu[N + ell - 1, 0])
                r += 1
        self.n_rows = r
        self.slot_edge = np.array(slot_edge, dtype=np.intp)
        self.slot_axis = np.array(slot_axis, dtype=np.intp)
        self.slot_coef = np.array(slot_coef)
        self.vals = np.array(vals)
        self.n_fixed = n_fixed
        coo = sp.coo_matrix(
            (np.arange(1, len(vals) + 1, dtype=float), (rows, cols)), shape=(r, 2 * nv)
        )
        csc = coo.tocsc()
        self.perm = csc.data.astype(np.intp) - 1  # CSC slot -> entry
        self.indices, self.indptr = csc.indices.copy(), csc.indptr.copy()
        # Cost: u block w_u I + w_du D'D; X_i block w_z C'C; terminal on (X_{N-1}, X_N).
        p = params
        Pm = sp.lil_matrix((2 * nv, 2 * nv))
        D = np.eye(N) - np.eye(N, k=-1)
        Hu = p.jerk_weight * np.eye(N) + p.jerk_rate_weight * D.T @ D
        self.wz = np.full(N, p.zmp_weight)
        if s.terminal is not None:
            self.wz[-1] = 0.0
            Sm = np.zeros((4, 6))  # (e_N, X_N - X_{N-1}) = Sm (X_{N-1}, X_N) + (-r_N, 0, 0, 0)
            Sm[0, 3:] = C
            Sm[1:, :3] = -np.eye(3)
            Sm[1:, 3:] = np.eye(3)
            self.term_H = Sm.T @ s.terminal @ Sm
            self.term_q = -(Sm.T @ s.terminal[:, 0])  # times r_N
        for d in range(2):
            o = d * nv
            Pm[o : o + N, o : o + N] = Hu
            for i in range(1, N + 1):
                k0 = xvar(d, i, 0)
                Pm[k0 : k0 + 3, k0 : k0 + 3] = self.wz[i - 1] * np.outer(C, C)
            if s.terminal is not None:
                k0 = xvar(d, N - 1, 0) if N > 1 else None
                if k0 is None:  # N = 1: X_0 is not a variable; only the X_N block remains
                    k1 = xvar(d, N, 0)
                    Pm[k1 : k1 + 3, k1 : k1 + 3] += self.term_H[3:, 3:]
                else:
                    Pm[k0 : k0 + 6, k0 : k0 + 6] += self.term_H
        self.P = sp.triu(Pm.tocsc(), format="csc")
        self.P_full = Pm.toarray()
        self.Cvec = C
        self.l = np.concatenate([np.zeros(self.n_eq), np.full(r - self.n_eq, -np.inf)])
        self.u = np.concatenate([np.zeros(self.n_eq), np.zeros(r - self.n_eq)])
        # Gradient q = Qr @ (r_x, r_y) + Qu @ u_prev (dense, small), r the (N, 2) reference.
        self.Qr = np.zeros((2 * nv, 2 * N))
        self.Qu = np.zeros((2 * nv, 2))
        for d in range(2):
            o = d * nv
            self.Qu[o, d] = -p.jerk_rate_weight
            for i in range(1, N + 1):
                self.Qr[xvar(d, i, 0) : xvar(d, i, 0) + 3, d * N + i - 1] = -self.wz[i - 1] * C
            if s.terminal is not None:
                if N > 1:
                    k0 = xvar(d, N - 1, 0)
                    self.Qr[k0 : k0 + 6, d * N + N - 1] += self.term_q
                else:
                    self.Qr[xvar(d, N, 0) : xvar(d, N, 0) + 3, d * N] += self.term_q[3:]
        self.first = np.array([d * 3 * N + c for d in range(2) for c in range(3)])  # rows of A X_k
        self.last_support: np.ndarray | None = None
        self.solver: Any = None
        self.x_prev: np.ndarray | None = None
        self.y_prev: np.ndarray | None = None

    def solve(self, k: int, X: np.ndarray, u_prev: np.ndarray, r: np.ndarray) -> np.ndarray:
        """First jerk (x, y) at sample ``k`` from state X (3, 2), last jerk, reference r (N, 2)."""
        p, s, N, nv = self.params, self.s, self.params.horizon, self.nv
        idx = self.ref.support_index[np.minimum(k + self.offsets, self.n - 1)]
        a, b = self.polyA[idx], self.polyb[idx]  # (S, E, 2), (S, E)
        # Right-hand sides: dynamics A X_k in the first block; fine rows minus the free response.
        AX = (s.coarse.A @ X).T.reshape(-1)  # (x-axis components, y-axis components)
        lo, up = self.l.copy(), self.u.copy()
        lo[self.first] = AX
        up[self.first] = AX
        bb = b.copy()
        if s.m > 1:
            zf = s.Zx[N:] @ X  # (m-1, 2) free ZMP response at the fine samples
            bb[N:] -= a[N:, :, 0] * zf[:, 0, None] + a[N:, :, 1] * zf[:, 1, None]
        up[self.n_eq :] = bb.reshape(-1)
        q = self.Qr @ r.T.reshape(-1) + self.Qu @ u_prev
        changed = self.last_support is None or (
            not self.fixed and not np.array_equal(idx, self.last_support)
        )
        time_k = k * s.dt
        if changed:
            ax = a.reshape(-1, 2)  # (S E, 2)
            self.vals[self.n_fixed :] = ax[self.slot_edge, self.slot_axis] * self.slot_coef
        if p.solver == "osqp":
            if self.solver is None:
                Aqp = sp.csc_matrix(
                    (self.vals[self.perm], self.indices, self.indptr), shape=(self.n_rows, 2 * nv)
                )
                self.solver = osqp.OSQP()
                self.solver.setup(
                    self.P,
                    q,
                    Aqp,
                    lo,
                    up,
                    eps_abs=p.eps_abs,
                    eps_rel=p.eps_rel,
                    max_iter=p.max_iter,
                    **SPARSE_OSQP_SETTINGS,
                )
            elif changed:
                self.solver.update(q=q, l=lo, u=up, Ax=self.vals[self.perm])
            else:
                self.solver.update(q=q, l=lo, u=up)
            if self.x_prev is not None:
                self.solver.warm_start(x=self.x_prev, y=self.y_prev)
            else:  # cold start from the unconstrained minimiser
                self.solver.warm_start(x=self._unconstrained(X, u_prev, r))
            res = self.solver.solve(raise_error=False)
            if res.info.status_val != osqp.SolverStatus.OSQP_SOLVED:
                raise SolverError(time_k, str(res.info.status), "osqp")
            x = np.array(res.x)
            self.y_prev = self._shift_dual(res.y)
        else:
            Aqp = sp.csc_matrix(
                (self.vals[self.perm], self.indices, self.indptr), shape=(self.n_rows, 2 * nv)
            ).toarray()
            try:
                x = qpsolvers.solve_qp(
                    self.P_full,
                    q,
                    Aqp[self.n_eq :],
                    up[self.n_eq :],
                    Aqp[: self.n_eq],
                    up[: self.n_eq],
                    solver=p.solver,
                    initvals=self.x_prev,
                )
            except (qpsolvers.exceptions.QPError, ValueError) as exc:
                # e.g. quadprog needs a positive definite P; the predicted states carry no
                # cost of their own, so P is only semi-definite here.
                raise SolverError(time_k, f"{type(exc).__name__}: {exc}", p.solver) from exc
            if x is None or not np.all(np.isfinite(x)):
                raise SolverError(time_k, "no solution (infeasible or failed)", p.solver)
            x = np.asarray(x, dtype=float)
        self.last_support = idx
        self.x_prev = self._shift(x, X)
        return np.array([x[0], x[nv]])

    def _unconstrained(self, X: np.ndarray, u_prev: np.ndarray, r: np.ndarray) -> np.ndarray:
        """The unconstrained minimiser ``U = -H^-1 g`` (Wieber 2006, Sec. III) and its predicted
        states, in this QP's variables: the first solve's start."""
        s, N = self.s, self.params.horizon
        g = s.Gx @ X + s.Gr @ r + np.outer(s.Gu, u_prev) + np.outer(s.Gt, r[-1])  # (N, 2)
        U = -scipy.linalg.cho_solve(scipy.linalg.cho_factor(s.H), g)
        out = np.empty((2, 4 * N))
        out[:, :N] = U.T
        A, B = s.coarse.A, s.coarse.B[:, 0]
        Xi = X
        for i in range(N):
            Xi = A @ Xi + np.outer(B, U[i])  # (3, 2)
            out[:, N + 3 * i : N + 3 * i + 3] = Xi.T
        return out.reshape(-1)

    def _shift_dual(self, y: np.ndarray) -> np.ndarray:
        """Dual warm start of the next solve, in the row layout of ``__init__``: the dynamics'
        multipliers (per axis, period, state component) and the MPC samples' polygon
        multipliers (per sample, edge) moved one period on, the last period repeated; the fine
        samples' multipliers (new samples) zero."""
        N, E = self.params.horizon, self.E
        out = np.empty_like(y)
        eq, w = y[: self.n_eq].reshape(2, N, 3), out[: self.n_eq].reshape(2, N, 3)
        w[:, :-1], w[:, -1] = eq[:, 1:], eq[:, -1]
        pol, w = y[self.n_eq : self.n_eq + N * E].reshape(N, E), out[self.n_eq :].reshape(-1, E)
        w[: N - 1], w[N - 1], w[N:] = pol[1:], pol[-1], 0.0
        return out

    def _shift(self, x: np.ndarray, X: np.ndarray) -> np.ndarray:
        """Warm start of the next solve: the plan moved one period on, the last period repeated."""
        N = self.params.horizon
        A, B = self.s.coarse.A, self.s.coarse.B[:, 0]
        v = x.reshape(2, 4 * N)
        out = np.empty_like(v)
        out[:, : N - 1] = v[:, 1:N]
        out[:, N - 1] = v[:, N - 1]
        out[:, N:-3] = v[:, N + 3 :]
        out[:, -3:] = v[:, -3:] @ A.T + np.outer(v[:, N - 1], B)
        return out.reshape(-1)


def solver_names() -> list[str]:
    """Solver names accepted by ``solver``: ``"osqp"`` and qpsolvers' available solvers."""
    return sorted({"osqp", *_qpsolvers_available()})


__all__ = [
    "CONDENSED_MAX_HORIZON",
    "LinearMPC",
    "MPCSetup",
    "Params",
    "distinct_directions",
    "solver_names",
    "support_bounds",
]
