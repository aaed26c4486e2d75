"""The solver path of the linear MPC's QP: OSQP through its own interface, or any qpsolvers backend.

OSQP (:class:`OsqpQP`) is set up once per walk and then only updated and warm-started: the
condensed form (:mod:`.condensed`) always uses it, the sparse form (:mod:`.sparse`) when
``solver="osqp"``. Any other ``solver`` name goes through ``qpsolvers.solve_qp``
(:func:`solve_qpsolvers`), one dense call per MPC period. Both map a failure to
:class:`~zmpbench.errors.SolverError` with the sample time, the solver's status and its name.
"""

from __future__ import annotations

from typing import Any

import numpy as np
import osqp
import qpsolvers

from zmpbench.errors import SolverError

#: OSQP settings of the sparse QP besides :class:`~.problem.Params`' tolerances and iteration
#: limit: termination checked every 5 iterations (OSQP's 25 made every warm-started solve run 25,
#: where 15 suffice at N = 64); rho and its adaptation left at OSQP's defaults (rho 0.01 or 1,
#: ``adaptive_rho_interval`` 25 or 100 changed no case consistently at N = 48, 64, 96).
SPARSE_OSQP_SETTINGS: dict[str, Any] = {
    "check_termination": 5,
    "warm_starting": True,
    "polishing": False,
    "verbose": False,
}

#: OSQP settings of the condensed QP besides :class:`~.problem.Params`' tolerances and iteration
#: limit. ``check_termination``: OSQP's default 25 makes every solve run >= 25 iterations, where
#: the warm-started QP usually converges in 10-20. ``scaling``: OSQP's Ruiz equilibration (its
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


def qpsolvers_available() -> list[str]:
    """Names of the qpsolvers backends installed."""
    return list(qpsolvers.available_solvers)


def solver_names() -> list[str]:
    """Solver names accepted by ``solver``: ``"osqp"`` and qpsolvers' available solvers."""
    return sorted({"osqp", *qpsolvers_available()})


class OsqpQP:
    """One OSQP problem of a walk: set up at the first solve, then updated and warm-started.

    Args:
        params: the generator's parameters (``eps_abs``, ``eps_rel``, ``max_iter``).
        settings: the form's own settings (:data:`OSQP_SETTINGS`, :data:`SPARSE_OSQP_SETTINGS`).
    """

    def __init__(self, params: Any, settings: dict[str, Any]) -> None:
        self.params, self.settings = params, settings
        self.solver: Any = None

    @property
    def ready(self) -> bool:
        """Whether the problem is set up (after the walk's first solve)."""
        return self.solver is not None

    def setup(self, P: Any, q: np.ndarray, A: Any, lo: np.ndarray, up: np.ndarray) -> None:
        """Set up ``min 1/2 x'Px + q'x  s.t.  lo <= A x <= up`` (``P`` upper triangular, CSC)."""
        p = self.params
        self.solver = osqp.OSQP()
        self.solver.setup(
            P,
            q,
            A,
            lo,
            up,
            eps_abs=p.eps_abs,
            eps_rel=p.eps_rel,
            max_iter=p.max_iter,
            **self.settings,
        )

    def update(self, **vectors: Any) -> None:
        """OSQP's ``update`` (``q``, ``l``, ``u``, and ``Ax`` when the matrix's numbers change)."""
        self.solver.update(**vectors)

    def warm_start(self, **start: np.ndarray) -> None:
        """OSQP's ``warm_start`` (``x``, and ``y`` when dual values are known)."""
        self.solver.warm_start(**start)

    def solve(self, time: float) -> Any:
        """Solve; OSQP's result (``x``, ``y``), or :class:`SolverError` at ``time`` [s]."""
        res = self.solver.solve(raise_error=False)
        if res.info.status_val != osqp.SolverStatus.OSQP_SOLVED:
            raise SolverError(time, str(res.info.status), "osqp")
        return res


def solve_qpsolvers(
    solver: str,
    time: float,
    P: np.ndarray,
    q: np.ndarray,
    G: np.ndarray,
    h: np.ndarray,
    A: np.ndarray,
    b: np.ndarray,
    initvals: np.ndarray | None,
) -> np.ndarray:
    """``min 1/2 x'Px + q'x  s.t.  G x <= h, A x = b`` through ``qpsolvers.solve_qp(solver=...)``.

    A backend's exception, no solution or a non-finite one is a :class:`SolverError` at ``time``.
    """
    try:
        x = qpsolvers.solve_qp(P, q, G, h, A, b, solver=solver, initvals=initvals)
    except (qpsolvers.exceptions.QPError, ValueError) as exc:
        # e.g. quadprog needs a positive definite P; the sparse MPC's predicted states carry no
        # cost of their own, so P is only semi-definite there.
        raise SolverError(time, f"{type(exc).__name__}: {exc}", solver) from exc
    if x is None or not np.all(np.isfinite(x)):
        raise SolverError(time, "no solution (infeasible or failed)", solver)
    return np.asarray(x, dtype=float)
