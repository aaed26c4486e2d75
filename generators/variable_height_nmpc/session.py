"""One walk of the variable-height NMPC, tick by tick: one NLP per MPC period, then the plant.

A tick at sample ``k`` takes the state ``X_k`` (x, y, z; the session's own prediction, or a
measured :class:`~zmpbench.registry.CoMState` for x and y, the height staying the session's),
solves the NLP (:mod:`.nlp`) warm-started from the previous solution shifted one period (primal
and constraint multipliers) and runs the three triple integrators at the reference's ``dt`` with
the first jerks held: rows ``k .. k + m - 1``, their exact ZMP and their height.
"""

from __future__ import annotations

import time

import numpy as np

from generators.linear_mpc import padded_halfspaces
from generators.prediction import fine_prediction
from zmpbench.checks import integer
from zmpbench.errors import ParameterError, SolverError
from zmpbench.reference import ZmpReference, polygon_halfspaces
from zmpbench.registry import CoMState, CoMStates, GeneratorSession, checked_state

from .nlp import MIN_VERTICAL_ACCELERATION_G, NLP, parameter_vector
from .params import NAME, Params


def stance_heights(reference: ZmpReference) -> tuple[np.ndarray, np.ndarray]:
    """Per sample, the lower and the higher stance foot's height [m] (one foot in single
    support, both in double support; zeros for a reference made from samples)."""
    n = len(reference)
    plan = reference.plan
    if plan is None:
        return np.zeros(n), np.zeros(n)
    z = np.array([f.position[2] for f in plan.footsteps])
    idx = np.asarray(reference.support_index)
    n_dsp = plan.n_swings + 1
    dsp = idx < n_dsp
    a = np.where(dsp, idx, idx - n_dsp + 1)  # DSP j: feet j, j+1; SSP j: foot j+1
    b = np.where(dsp, idx + 1, a)
    return np.minimum(z[a], z[b]), np.maximum(z[a], z[b])


def height_levels(
    reference: ZmpReference, rise_fraction: float, up_lift: float, down_lift: float
) -> np.ndarray:
    """Per sample, the level [m] the reference CoM height is ``H`` above (:attr:`Params.
    rise_fraction`, :attr:`Params.swing_up_lift`, :attr:`Params.swing_down_lift`): in double
    support ``j`` the lower foot's height plus ``rise_fraction`` of the two feet's height
    difference; over single support ``j`` the quintic ``10u^3 - 15u^4 + 6u^5`` from level ``j``
    to level ``j + 1``, plus ``up_lift * sin^2(pi u)`` if the swing lands higher than it lifts
    off (``down_lift`` the same if it lands lower). The walking
    controller's own rule for the constant-height generators (``com_height_schedule``); zeros
    for a reference made from samples."""
    n = len(reference)
    plan = reference.plan
    if plan is None:
        return np.zeros(n)
    z = np.array([f.position[2] for f in plan.footsteps])
    levels = np.minimum(z[:-1], z[1:]) + rise_fraction * np.abs(z[1:] - z[:-1])
    b = plan.phase_times()
    t = np.asarray(reference.times, dtype=float)
    out = np.full(n, levels[0])
    for j in range(plan.n_swings):
        t0, t1 = float(b[2 * j + 2]), float(b[2 * j + 3])
        u = np.clip((t - t0) / (t1 - t0), 0.0, 1.0)
        after = t >= t0
        q = u**3 * (10.0 - 15.0 * u + 6.0 * u**2)
        out[after] = levels[j] + (levels[j + 1] - levels[j]) * q[after]
        extra = up_lift if z[j + 2] > z[j] + 1e-9 else down_lift if z[j + 2] < z[j] - 1e-9 else 0.0
        if extra > 0.0:
            during = after & (t <= t1)
            out[during] += extra * np.sin(np.pi * u[during]) ** 2
    return out


class NMPCSession(GeneratorSession):
    """The receding horizon over one reference (module docstring).

    Attributes:
        period_samples: m, the MPC period over the reference's dt.
        solve_times: wall time of each NLP solve of the session [s].
        iterations: the solver's iteration count of each solve.
    """

    def __init__(self, params: Params, setup, nlp: NLP, reference: ZmpReference) -> None:
        self.params, self.nlp = params, nlp
        m, N = setup.m, params.horizon
        self.period_samples = m
        self.dt, self.g, self.H = setup.dt, setup.gravity, setup.com_height
        self.n = n = len(reference)
        self.Ap, self.Bs = fine_prediction(setup.fine, m)
        self.zref = np.asarray(reference.zmp, dtype=float)
        self.ground = np.asarray(reference.support_heights, dtype=float)
        self.height_ref = self.H + height_levels(
            reference, params.rise_fraction, params.swing_up_lift, params.swing_down_lift
        )
        low, high = stance_heights(reference)
        self.z_lo = high + self.H - params.height_below
        self.z_hi = low + self.H + params.height_above
        self.offsets = np.concatenate([np.arange(1, N + 1) * m, np.arange(1, m)])
        hs = [polygon_halfspaces(poly) for poly in reference.polygons]
        self.polyA, self.polyb = padded_halfspaces(hs, nlp.R)
        self.support = np.asarray(reference.support_index, dtype=np.intp)
        self.X = np.zeros((3, 3))  # rows c, c', c''; columns x, y, z
        self.X[0, :2] = reference.start
        self.X[0, 2] = self.ground[0] + self.H
        self.x_ws: np.ndarray | None = None
        self.lam_ws: np.ndarray | None = None
        self.next_k = 0
        self.solve_times: list[float] = []
        self.iterations: list[int] = []
        self.lbg = np.empty(nlp.n_g)
        self.ubg = np.empty(nlp.n_g)
        self.lbg[: nlp.S * nlp.R] = -np.inf
        self.ubg[: nlp.S * nlp.R] = 0.0
        self.lbg[nlp.S * nlp.R + N :] = -MIN_VERTICAL_ACCELERATION_G * self.g
        self.ubg[nlp.S * nlp.R + N :] = np.inf
        del n

    def _parameters(self, k: int, X: np.ndarray) -> np.ndarray:
        N, m = self.params.horizon, self.period_samples
        last = self.n - 1
        coarse = np.minimum(k + self.offsets[:N], last)
        samples = np.minimum(k + self.offsets, last)
        idx = self.support[samples]
        S, R = self.nlp.S, self.nlp.R
        self.lbg[S * R : S * R + N] = self.z_lo[coarse]
        self.ubg[S * R : S * R + N] = self.z_hi[coarse]
        del m
        return parameter_vector(
            X,
            self.zref[coarse],
            self.height_ref[coarse],
            self.ground[samples],
            self.polyA[idx],
            self.polyb[idx],
        )

    def step(self, k: int, state: CoMState | None = None) -> CoMStates:
        """CoM states of samples ``k .. k + m - 1`` (fewer at the end) from one NLP at ``k``;
        ``state`` as :meth:`generators.linear_mpc.session.MPCSession.step` (x and y only: the
        height and its rates stay the session's own)."""
        k = integer(f"{NAME}.session.k", k, 0, self.n - 1, error=ParameterError)
        if state is None:
            if k != self.next_k:
                raise ParameterError(
                    f"{NAME}.session.k", k,
                    f"the next tick's first sample {self.next_k}, or a measured state to "
                    "re-plan from",
                )  # fmt: skip
            X = self.X
        else:
            st = checked_state(state)
            X = self.X.copy()
            X[0, :2], X[1, :2] = st.position, st.velocity
            if st.acceleration is not None:
                X[2, :2] = st.acceleration
        u = self._solve(k, X)
        m = self.period_samples
        L = min(m, self.n - k)
        Xs = self.Ap[:L] @ X + self.Bs[:L, :, None] * u[None, None, :]
        self.X = self.Ap[m] @ X + self.Bs[m][:, None] * u[None, :]
        self.next_k = k + m
        c, a = Xs[:, 0, :], Xs[:, 2, :]
        lever = (c[:, 2] - self.ground[k : k + L]) / (a[:, 2] + self.g)
        return CoMStates(
            com=c[:, :2].copy(),
            com_velocity=Xs[:, 1, :2].copy(),
            com_acceleration=a[:, :2].copy(),
            com_jerk=np.repeat(u[None, :2], L, axis=0),
            zmp=c[:, :2] - lever[:, None] * a[:, :2],
            com_height=c[:, 2].copy(),
        )

    def _solve(self, k: int, X: np.ndarray) -> np.ndarray:
        N, nlp = self.params.horizon, self.nlp
        p = self._parameters(k, X)
        args = {"p": p, "lbg": self.lbg, "ubg": self.ubg}
        if self.x_ws is not None:
            args["x0"] = self.x_ws
            args["lam_g0"] = self.lam_ws
        else:
            args["x0"] = np.zeros(3 * N)
        t0 = time.perf_counter()
        sol = nlp.solver(**args)
        self.solve_times.append(time.perf_counter() - t0)
        stats = nlp.solver.stats()
        self.iterations.append(int(stats.get("iter_count", 0)))
        x = np.asarray(sol["x"], dtype=float).reshape(-1)
        if not stats.get("success", False) or not np.all(np.isfinite(x)):
            raise SolverError(k * self.dt, str(stats.get("return_status", "failed")), NAME)
        lam = np.asarray(sol["lam_g"], dtype=float).reshape(-1)
        self._shift(x, lam)
        return x[[0, N, 2 * N]]

    def _shift(self, x: np.ndarray, lam: np.ndarray) -> None:
        """Warm start of the next solve: the plan one period on (last period repeated); the
        multipliers of the MPC samples' rows shifted the same way, the fine samples' zero."""
        N, S, R = self.params.horizon, self.nlp.S, self.nlp.R
        xs = x.reshape(3, N)
        ws = np.concatenate([xs[:, 1:], xs[:, -1:]], axis=1).reshape(-1)
        lam_ws = np.zeros_like(lam)
        poly = lam[: N * R].reshape(N, R)
        lam_ws[: (N - 1) * R] = poly[1:].reshape(-1)
        lam_ws[(N - 1) * R : N * R] = poly[-1]
        for start in (S * R, S * R + N):
            seg = lam[start : start + N]
            lam_ws[start : start + N - 1] = seg[1:]
            lam_ws[start + N - 1] = seg[-1]
        self.x_ws, self.lam_ws = ws, lam_ws
