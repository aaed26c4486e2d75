"""The condensed QP in dense form, for DAQP and every qpsolvers backend.

Same QP as :mod:`.condensed` (the 2N jerks the only variables, cost ``1/2 U' diag(H, H) U + g'U``,
polygon rows ``d . (Zu[s] U_x, Zu[s] U_y) <= b - d . (Zx[s] X_k)``), held as dense arrays: at
N = 16 it has 32 variables and (N + m - 1) R rows, so a dense active-set or interior-point solver
works on a small matrix instead of the sparse form's 8N variables and 6N equality rows (where
quadprog fails, its P being only semi-definite, and proxqp and daqp were 10-100 times slower).

* ``solver="daqp"``: DAQP's own interface (:class:`DaqpQP`), set up once per walk (it factorises
  ``H`` once) and then only given the new gradient and bounds. Each solve starts from the previous
  solve's active set moved one period on (:func:`~.qp.shift_polygon_duals` on the multipliers):
  the constraints that held the ZMP on an edge one period ago usually still do, so a warm solve
  takes a few active-set iterations.
* any other qpsolvers name: ``qpsolvers.solve_qp`` with the previous solution shifted one period
  as ``initvals`` and the backend's own tolerance keys set from ``eps_abs`` / ``eps_rel``
  (:data:`~.solve.TOLERANCES`), the matrices dense or CSC as the backend wants them
  (:data:`~.solve.SPARSE`).
"""

from __future__ import annotations

from typing import Any

import daqp
import numpy as np
import scipy.sparse as sp

from zmpbench.errors import SolverError
from zmpbench.reference import ZmpReference

from .problem import MPCSetup, Params
from .qp import PolygonQP, padded_zmp, shift_period
from .solve import SPARSE, backend_options, solve_qpsolvers

#: DAQP's exit flags (``daqp`` docs, "exitflag").
DAQP_STATUS = {
    -1: "infeasible",
    -2: "cycling detected",
    -3: "unbounded",
    -4: "iteration limit reached",
    -5: "non-convex problem",
    -6: "initial point infeasible",
}
#: DAQP's "no bound" [same units as the bounds].
DAQP_INF = 1e30


class DaqpQP:
    """One DAQP workspace of a walk: set up at the first solve, then updated (module docstring)."""

    def __init__(self, params: Params, P: np.ndarray, n_rows: int) -> None:
        self.params, self.P = params, P
        self.lower = np.full(n_rows, -DAQP_INF)
        self.model: Any = None
        self.G: np.ndarray | None = None  # the rows of this walk's QP
        self._held: dict[str, Any] = {"rows": None}  # the rows the (shared) workspace holds

    def __deepcopy__(self, memo: dict) -> DaqpQP:
        """A copy for a saved walk (``zmpbench.sim.walk_loop``) shares DAQP's workspace (it
        cannot be copied): every solve gives DAQP its start active set (``sense``, the
        caller's), and a copy whose rows differ from those the workspace holds gives its own,
        so a restored walk solves what the uninterrupted one solved."""
        out = DaqpQP.__new__(DaqpQP)
        out.params, out.P, out.lower, out.model = self.params, self.P, self.lower, self.model
        out.G = None if self.G is None else self.G.copy()
        out._held = self._held
        memo[id(self)] = out
        return out

    def solve(
        self, time: float, q: np.ndarray, G: np.ndarray | None, ub: np.ndarray, sense: np.ndarray
    ) -> tuple[np.ndarray, np.ndarray]:
        """Primal and dual solution; ``G`` None keeps the rows, ``sense`` the starting active
        set (1 active, 0 not). Failure: :class:`SolverError` at ``time`` [s]."""
        if G is not None:
            self.G = G
        held = self._held["rows"]
        # ``held is self.G``: this walk's own rows (the usual case, no comparison needed)
        if (
            G is None
            and held is not None
            and held is not self.G
            and not np.array_equal(held, self.G)
        ):
            G = self.G  # a restored copy: its rows, not the workspace's
        if self.model is None:
            self.model = daqp.Model()
            self.model.settings = {
                "primal_tol": self.params.eps_abs / 100,
                "iter_limit": self.params.max_iter,
            }
            flag, _ = self.model.setup(self.P, q, self.G, ub, self.lower, sense)
        else:
            flag = self.model.update(f=q, A=G, bupper=ub, sense=sense)
        self._held["rows"] = self.G
        if flag >= 0:
            x, _, flag, info = self.model.solve()
        if flag < 1:
            raise SolverError(time, DAQP_STATUS.get(flag, f"exit flag {flag}"), "daqp")
        return x, info["lam"]


class _DenseQP(PolygonQP):
    """The constrained QP of one walk, condensed and dense (module docstring)."""

    def __init__(self, params: Params, s: MPCSetup, reference: ZmpReference) -> None:
        super().__init__(params, s, reference)
        N, R = params.horizon, self.R
        self.N, self.n_rows = N, len(self.offsets) * R
        self.P = np.kron(np.eye(2), s.H)
        # g = Gx X + Gr r + Gu u_prev' + Gt r_N' (:func:`~.problem.gradient`), r_N = r[-1]
        # folded into the last column of Gr: two products per solve.
        self.Grt = s.Gr.copy()
        self.Grt[:, -1] += s.Gt
        self.Gu = s.Gu[:, None] if np.any(s.Gu) else None
        self.ub = np.empty(self.n_rows)
        if self.fixed:
            self._fixed_tables(reference)
        self.G: np.ndarray | None = None
        self.last_idx: np.ndarray | None = None
        self.x_ws: np.ndarray | None = None
        self.sense = np.zeros(self.n_rows, dtype=np.int32)
        self.daqp = DaqpQP(params, self.P, self.n_rows) if params.solver == "daqp" else None
        self.options = backend_options(params)
        self.sparse = params.solver in SPARSE
        self.P_arg: Any = sp.csc_matrix(self.P) if self.sparse else self.P
        self.G_arg: Any = None

    def _fixed_tables(self, reference: ZmpReference) -> None:
        """Fixed-direction rows: what a solve needs besides the state, per tick, and one matrix
        for the state's part of the bounds and of the gradient.

        A solve at ``k`` has ``ub = Bs[k + offsets] - Zx X . d`` and ``q = Gx X + Grt r``: the
        first terms depend on ``k`` only and are tabled here for the ticks ``k = j m``
        (:attr:`Bt`, :attr:`Qt`, one row per tick); the second are one product ``M @ X.ravel()``
        (:attr:`M`, the (S R + 2N, 6) stack of both), so a tick costs one product and two sums.
        """
        s, N, R, m = self.s, self.N, self.R, self.s.m
        S = len(self.offsets)
        Mb = np.einsum("sc,ed->secd", s.Zx, self.dirs).reshape(S * R, 6)  # d . Zx[s] X
        Mq = np.zeros((2 * N, 6))  # Gx X in (U_x, U_y) order, X raveled (x, y per row)
        Mq[:N, 0::2] = Mq[N:, 1::2] = s.Gx
        self.M, self.SR = np.vstack([Mb, Mq]), S * R
        k = np.arange(0, len(reference), m)  # the ticks
        # bounds of each tick's constrained samples' polygons, (ticks, S R)
        self.Bt = self.polyb[self.support[k[:, None] + self.offsets]].reshape(len(k), S * R)
        r = padded_zmp(reference, N * m)[k[:, None] + np.arange(1, N + 1) * m]  # (ticks, N, 2)
        # Grt r of each tick in (U_x, U_y) order: tensordot's axes (tick, axis, row)
        self.Qt = np.tensordot(r, self.Grt, axes=([1], [1])).reshape(len(k), 2 * N)

    def solve(self, k: int, X: np.ndarray, u_prev: np.ndarray, r: np.ndarray) -> np.ndarray:
        """First jerk (x, y) at sample ``k`` from state X (3, 2), last jerk, reference r (N, 2)."""
        N, R, m = self.N, self.R, self.s.m
        if self.fixed:
            idx = None
            new_rows = self.G is None
            if new_rows:
                self.G = self.condensed_rows(None)
        else:
            idx = self.support[k + self.offsets]
            new_rows = self.G is None or not np.array_equal(idx, self.last_idx)
            if new_rows:
                self.G = self.condensed_rows(idx)
            self.last_idx = idx
        if self.fixed and k % m == 0:  # a tick: the sample-only terms tabled
            SR, j = self.SR, k // m
            v = self.M @ X.ravel()
            np.subtract(self.Bt[j], v[:SR], out=self.ub)
            q = self.Qt[j] + v[SR:]
        else:  # per-edge rows, or a restart between ticks
            self.condensed_bounds(self.polygons(k) if idx is None else idx, X, self.ub)
            q = (self.s.Gx @ X + self.Grt @ r).ravel(order="F")  # (U_x, U_y)
        if new_rows and self.daqp is None:
            self.G_arg = sp.csc_matrix(self.G) if self.sparse else self.G
        if self.Gu is not None:
            q += (self.Gu * u_prev).ravel(order="F")
        time = k * self.s.dt
        if self.daqp is not None:
            x, lam = self.daqp.solve(time, q, self.G if new_rows else None, self.ub, self.sense)
            # next start: this active set one period on (:func:`shift_polygon_duals`: the last
            # period repeated, the first period's fine samples inactive)
            NR, sense = N * R, self.sense
            np.not_equal(lam[R:NR], 0.0, out=sense[: NR - R])
            if N > 1:  # the last period repeated: lam[NR - R : NR] != 0, already computed
                sense[NR - R : NR] = sense[NR - 2 * R : NR - R]
            else:
                np.not_equal(lam[:R], 0.0, out=sense[:R])
            return x[::N]  # (x[0], x[N]): a view of DAQP's solution, a new array each solve
        x = solve_qpsolvers(
            self.params.solver, time, self.P_arg, q, self.G_arg, self.ub, None, None,
            self.x_ws, **self.options,
        )  # fmt: skip
        if self.x_ws is None:
            self.x_ws = np.empty(2 * N)
        shift_period(x.reshape(2, N).T, self.x_ws.reshape(2, N).T)
        return np.array([x[0], x[N]])
