"""Preview control tick by tick: Katayama's incremental law one sample per tick, re-planning from a
measured state (the law and why it keeps its memory: :mod:`generators.preview_control`)."""

from __future__ import annotations

from typing import Any

import numpy as np

from zmpbench.checks import integer
from zmpbench.errors import ParameterError
from zmpbench.lipm import LIPM
from zmpbench.reference import ZmpReference
from zmpbench.registry import CoMState, CoMStates, GeneratorSession, check_set_up, checked_state

from .gains import NAME, PreviewGains


def _check_prepared(prepared: Any, reference: ZmpReference, model: LIPM) -> PreviewGains:
    return check_set_up(prepared, PreviewGains, reference, model)


def _padded(reference: ZmpReference, n_prev: int) -> np.ndarray:
    """Reference relative to its start, padded after its end with the final value: (n + N_L, 2)."""
    z = np.asarray(reference.zmp, dtype=float) - reference.start
    return np.vstack([z, np.repeat(z[-1:], n_prev, axis=0)])


def _states(g: PreviewGains, X: np.ndarray, u: np.ndarray, p0: np.ndarray) -> CoMStates:
    """CoMStates from relative cart-table states X (n, 3, 2) and jerks u (n, 2)."""
    com = X[:, 0, :] + p0
    zmp = np.einsum("j,njd->nd", g.model.C[0], X) + p0
    return CoMStates(
        com=com,
        com_velocity=X[:, 1, :].copy(),
        com_acceleration=X[:, 2, :].copy(),
        com_jerk=u,
        zmp=zmp,
    )


class PreviewSession(GeneratorSession):
    """Katayama's incremental law over one reference, one sample per tick (module docstring).

    The state is kept relative to ``reference.start`` (as :meth:`PreviewControl.compute_online`
    always did): a measured position is shifted by it, so the first row's CoM is the measured
    position up to a rounding (exactly when it is the position the session predicted).
    """

    period_samples = 1

    def __init__(self, gains: PreviewGains, reference: ZmpReference) -> None:
        self.g = gains
        self.n = len(reference)
        self.pr = _padded(reference, gains.n_preview)
        self.dpr = np.diff(
            self.pr, axis=0, prepend=self.pr[:1]
        )  # dp_ref[k] = p_ref[k] - p_ref[k-1]
        self.p0 = reference.start
        self.X = np.zeros((3, 2))  # state at sample next_k, relative to the start
        self.X_prev = self.X.copy()  # the state the law used at the previous tick
        self.u = np.zeros(2)  # the summed jerk u[k-1] (it carries the integral term)
        self.next_k = 0

    def step(self, k: int, state: CoMState | None = None) -> CoMStates:
        """The CoM state of sample ``k`` and the jerk of Katayama's law there.

        ``state`` given: ``X[k]`` is the measured state (re-plan; ``k`` may be any sample);
        else the session's prediction, and ``k`` must be the next sample.
        """
        X, u = self.tick(k, state)
        return _states(self.g, X[None], u[None], self.p0)

    def tick(self, k: int, state: CoMState | None = None) -> tuple[np.ndarray, np.ndarray]:
        """:meth:`step`'s state ``X[k]`` (3, 2), relative to the start, and jerk ``u[k]`` (2,)."""
        k = integer(f"{NAME}.session.k", k, 0, self.n - 1, error=ParameterError)
        if state is None:
            if k != self.next_k:
                raise ParameterError(
                    f"{NAME}.session.k",
                    k,
                    f"the next sample {self.next_k}, or a measured state to re-plan from",
                )
            X = self.X
        else:
            st = checked_state(state)
            acc = self.X[2] if st.acceleration is None else st.acceleration
            # position - start, written so that a re-plan from the position this session
            # predicted (X[0] + start) gives its own X[0] back exactly.
            x = self.X[0] + (st.position - (self.X[0] + self.p0))
            X = np.vstack([x, st.velocity, acc])
        g, N = self.g, self.g.n_preview
        A, B, C = g.model.A, g.model.B, g.model.C
        e = C[0] @ X - self.pr[k]
        du = -g.G_i * e - g.G_x[0] @ (X - self.X_prev) - g.G_p @ self.dpr[k + 1 : k + 1 + N]
        u = self.u + du
        self.X_prev, self.u = X, u
        self.X = A @ X + B @ u[None, :]
        self.next_k = k + 1
        return X, u
