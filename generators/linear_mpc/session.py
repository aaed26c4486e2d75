"""One walk of the linear MPC, tick by tick: one QP per MPC period, then the plant over it.

A tick at sample ``k`` takes the state ``X_k`` (the session's own prediction, or a measured
:class:`~zmpbench.registry.CoMState`), the reference at the N MPC samples ahead and the jerk
applied last, solves one QP (:mod:`.condensed` or :mod:`.sparse`, warm-started from the previous
solution; or the closed form ``K0 g`` without constraints) and runs the cart-table at the
reference's ``dt`` over the period with the first jerk held: the rows ``k .. k + m - 1``.
:meth:`~generators.linear_mpc.LinearMPC.compute` is this session stepped from ``k = 0`` with no
measured state, so the two agree by construction.
"""

from __future__ import annotations

import numpy as np

from zmpbench.checks import integer
from zmpbench.errors import ParameterError, SolverError
from zmpbench.reference import ZmpReference
from zmpbench.registry import CoMState, CoMStates, GeneratorSession, checked_state

from .problem import MPCSetup, Params, gradient
from .qp import PolygonQP


class MPCSession(GeneratorSession):
    """The receding horizon over one reference (module docstring).

    Args:
        params: the generator's parameters.
        s: the set-up (:class:`~.problem.MPCSetup`), checked against the reference by the caller.
        reference: the ZMP reference of the walk.
        qp: the walk's polygon QP, or None for the unconstrained closed form.

    Attributes:
        period_samples: m, the MPC period over the reference's dt.
    """

    def __init__(
        self, params: Params, s: MPCSetup, reference: ZmpReference, qp: PolygonQP | None
    ) -> None:
        self.s, self.qp = s, qp
        m = s.m
        self.period_samples = m
        self.n = len(reference)
        self.zref = np.asarray(reference.zmp, dtype=float)
        self.Apow = np.empty((m + 1, 3, 3))
        self.Bsum = np.empty((m + 1, 3))
        self.Apow[0], self.Bsum[0] = np.eye(3), 0.0
        for ell in range(1, m + 1):
            self.Apow[ell] = s.fine.A @ self.Apow[ell - 1]
            self.Bsum[ell] = s.fine.A @ self.Bsum[ell - 1] + s.fine.B[:, 0]
        self.steps = np.arange(1, params.horizon + 1) * m
        self.X = np.zeros((3, 2))  # the state at sample next_k: rows x, x', x''; columns x, y
        self.X[0] = reference.start
        self.u_prev = np.zeros(2)
        self.next_k = 0

    def step(self, k: int, state: CoMState | None = None) -> CoMStates:
        """CoM states of samples ``k .. k + m - 1`` (fewer at the end) from one QP at ``k``.

        ``state`` given: ``X_k`` is (position, velocity, acceleration, or the session's own
        acceleration when None) and ``k`` may be any sample (a re-plan or a restart); the jerk
        applied last and the QP's warm start stay the session's own. ``state`` None: ``X_k`` is
        the session's prediction and ``k`` must be the next tick's first sample.
        """
        k = integer("linear_mpc.session.k", k, 0, self.n - 1, error=ParameterError)
        if state is None:
            if k != self.next_k:
                raise ParameterError(
                    "linear_mpc.session.k",
                    k,
                    f"the next tick's first sample {self.next_k}, "
                    "or a measured state to re-plan from",
                )
            X = self.X
        else:
            st = checked_state(state)
            acc = self.X[2] if st.acceleration is None else st.acceleration
            X = np.vstack([st.position, st.velocity, acc])
        s, m = self.s, self.period_samples
        r = self.zref[np.minimum(k + self.steps, self.n - 1)]  # the final value beyond the end
        if self.qp is None:
            u = s.K0 @ gradient(s, X, self.u_prev, r)  # closed-form minimiser's first jerk, (2,)
        else:
            u = self.qp.solve(k, X, self.u_prev, r)
        if not np.all(np.isfinite(u)):
            raise SolverError(
                k * s.dt,
                "non-finite jerk (the state or the reference overflow the cost)",
                "closed form" if self.qp is None else "linear_mpc",
            )
        L = min(m, self.n - k)  # the period's samples: X_{k+l} = A^l X + (sum A^i B) u
        Xs = self.Apow[:L] @ X + self.Bsum[:L, :, None] * u[None, None, :]
        self.X = self.Apow[m] @ X + self.Bsum[m][:, None] * u[None, :]
        self.u_prev = u
        self.next_k = k + m
        return CoMStates(
            com=Xs[:, 0, :].copy(),
            com_velocity=Xs[:, 1, :].copy(),
            com_acceleration=Xs[:, 2, :].copy(),
            com_jerk=np.repeat(u[None, :], L, axis=0),
            zmp=np.einsum("j,njd->nd", s.fine.C[0], Xs),
        )
