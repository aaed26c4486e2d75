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

import math

import numpy as np

from zmpbench.checks import integer
from zmpbench.errors import ParameterError, SolverError
from zmpbench.reference import ZmpReference
from zmpbench.registry import CoMState, CoMStates, GeneratorSession, checked_state

from .problem import MPCSetup, Params, gradient
from .qp import PolygonQP, padded_zmp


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
        # Y = W X + Bw u: per l = 0..m the rows (x, x', x'', ZMP) of X_{k+l} = A^l X +
        # (sum_{i<l} A^i B) u and its ZMP C X_{k+l}, one (4 (m+1), 3) product per tick.
        A, C, Apow, Bsum = s.fine.A, s.fine.C[0], np.eye(3), np.zeros(3)
        W, Bw = np.empty((m + 1, 4, 3)), np.empty((m + 1, 4))
        for ell in range(m + 1):
            W[ell, :3], W[ell, 3], Bw[ell, :3], Bw[ell, 3] = Apow, C @ Apow, Bsum, C @ Bsum
            Apow, Bsum = A @ Apow, A @ Bsum + s.fine.B[:, 0]
        self.W, self.Bw = W.reshape(-1, 3), Bw.reshape(-1, 1)
        self.ones = np.ones((m, 1))
        # the reference padded with its final value: r = zpad[k + m : k + (N + 1) m : m]
        N = params.horizon
        self.zpad = padded_zmp(reference, N * m)
        self.r_stop = (N + 1) * m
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
        Xs, u = self.tick(k, state)
        return CoMStates(
            com=Xs[:, 0],
            com_velocity=Xs[:, 1],
            com_acceleration=Xs[:, 2],
            com_jerk=self.ones[: len(Xs)] * u,
            zmp=Xs[:, 3],
        )

    def tick(self, k: int, state: CoMState | None = None) -> tuple[np.ndarray, np.ndarray]:
        """What :meth:`step` returns as raw arrays: the rows (x, x', x'', ZMP) of the samples
        ``k .. k + m - 1``, shape (L, 4, 2), and the jerk (2,) held over them."""
        if state is None and type(k) is int and k == self.next_k and k < self.n:
            X = self.X  # the next tick (checked without the general path's cost)
        else:
            k, X = self._start(k, state)
        s, m = self.s, self.period_samples
        r = self.zpad[k + m : k + self.r_stop : m]  # (N, 2), the final value beyond the end
        if self.qp is None:
            u = s.K0 @ gradient(s, X, self.u_prev, r)  # closed-form minimiser's first jerk, (2,)
        else:
            u = self.qp.solve(k, X, self.u_prev, r)
        if not (math.isfinite(u[0]) and math.isfinite(u[1])):
            raise SolverError(
                k * s.dt,
                "non-finite jerk (the state or the reference overflow the cost)",
                "closed form" if self.qp is None else "linear_mpc",
            )
        L = min(m, self.n - k)  # the period's samples
        Y = (self.W @ X + self.Bw * u).reshape(m + 1, 4, 2)  # x, x', x'', ZMP at k + l
        self.X = Y[m, :3]
        self.u_prev = u
        self.next_k = k + m
        return Y[:L], u

    def run(self) -> CoMStates:
        """The whole reference from ``k = 0`` with no measured state: the ticks' rows stacked once
        (the numbers of :meth:`step` tick by tick, without a CoMStates per tick)."""
        m = self.period_samples
        ticks = [self.tick(k) for k in range(self.next_k, self.n, m)]
        Y = np.concatenate([t[0] for t in ticks])
        jerk = np.repeat(np.array([t[1] for t in ticks]), m, axis=0)[: len(Y)]
        return CoMStates(
            com=Y[:, 0].copy(),
            com_velocity=Y[:, 1].copy(),
            com_acceleration=Y[:, 2].copy(),
            com_jerk=jerk,
            zmp=Y[:, 3].copy(),
        )

    def _start(self, k: int, state: CoMState | None) -> tuple[int, np.ndarray]:
        """The checked ``k`` and the state X_k (3, 2) a step at ``k`` starts from: the measured
        state or the session's prediction (:meth:`step`)."""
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
        return k, X
