"""One walk of the Herdt MPC, tick by tick: one QP per MPC period over jerks and footsteps.

Variables of the QP at sample ``k``: the jerks ``U_x, U_y`` of the N periods and the positions
of the *free* footsteps, those not yet landed whose landing falls in the horizon (a footstep is
decided by the last tick before it lands and fixed from then on; one entering the horizon starts
from the previous footstep plus the plan's offset; those beyond it are reported at the plan's
positions until they enter). Cost at the N MPC samples::

    alpha |v_i - v_ref|^2 + beta |p_i - centre_i(F)|^2 + gamma |u_i|^2 + eps |F - F_guess|^2

(``p`` the cart-table ZMP, ``centre`` linear in the footsteps, :mod:`.walk`; ``eps``
:data:`FOOTSTEP_REGULARIZATION` keeps the QP strictly convex when a footstep lands at the
horizon's very end). Constraints: the ZMP in the rectangle about the centre at the N MPC
samples and the fine samples of the first period; each free footstep in the kinematic box
(``step_x``, ``step_y``) of the previous one, in that one's frame.
"""

from __future__ import annotations

import time

import numpy as np
import qpsolvers

from generators.prediction import fine_prediction, prediction
from zmpbench.checks import integer
from zmpbench.errors import ParameterError, SolverError
from zmpbench.plan import Footstep
from zmpbench.reference import ZmpReference
from zmpbench.registry import CoMState, CoMStates, GeneratorSession, checked_state

from .params import NAME, Params
from .walk import WalkStructure

#: Weight pulling each free footstep to its guess [1/m^2]: 1 cm costs 1e-6, against 1e-2 for
#: a 1 mm ZMP offset at the default ``zmp_weight``.
FOOTSTEP_REGULARIZATION = 1e-2
#: Solver options passed through qpsolvers (the others' defaults are exact enough).
SOLVER_OPTIONS = {
    "osqp": {
        "eps_abs": 1e-10,
        "eps_rel": 1e-10,
        "max_iter": 200_000,
        "polish": True,
        "verbose": False,
    }
}


class HerdtSession(GeneratorSession):
    """The receding horizon over one reference (module docstring).

    Attributes:
        period_samples: m, the MPC period over the reference's dt.
        footsteps_xy: the current footstep positions (n_swings + 2, 2) [m].
        solve_times: wall time of each QP solve [s].
    """

    def __init__(self, params: Params, setup, reference: ZmpReference) -> None:
        self.params = params
        self.walk = WalkStructure(reference, params.velocity)
        self.reference = reference
        N, m = params.horizon, setup.m
        self.period_samples = m
        self.dt, self.n = setup.dt, len(reference)
        self.C = C = setup.fine.C[0]
        Phi, Gam = prediction(setup.coarse, N)
        self.Ap, self.Bs = fine_prediction(setup.fine, m)
        # ZMP and velocity rows at the constrained samples: N MPC samples, then m - 1 fine.
        self.Zx = np.vstack([np.einsum("j,ijk->ik", C, Phi), C @ self.Ap[1:m]])
        fine_u = np.zeros((m - 1, N))
        fine_u[:, 0] = self.Bs[1:m] @ C
        self.Zu = np.vstack([np.einsum("j,ijk->ik", C, Gam), fine_u])
        self.Vx, self.Vu = Phi[:, 1, :], Gam[:, 1, :]
        self.offsets = np.concatenate([np.arange(1, N + 1) * m, np.arange(1, m)])
        self.X = np.zeros((3, 2))
        self.X[0] = reference.start
        self.footsteps_xy = self.walk.plan_xy.copy()
        self._entered = np.zeros(len(self.footsteps_xy), dtype=bool)
        self._entered[:2] = True
        self._fs = list(reference.plan.footsteps)  # Footstep objects, rebuilt when they move
        self._fs_xy = self.footsteps_xy.copy()
        self.u_ws = np.zeros((N, 2))
        self.next_k = 0
        self.solve_times: list[float] = []

    def free_footsteps(self, k: int) -> np.ndarray:
        """Indices of the footsteps the QP at sample ``k`` chooses (module docstring)."""
        t = k * self.dt
        horizon_end = t + self.params.horizon * self.period_samples * self.dt
        tl = self.walk.t_land
        return np.nonzero((tl > t + 1e-9) & (tl <= horizon_end + 1e-9))[0]

    def step(self, k: int, state: CoMState | None = None) -> CoMStates:
        """CoM states of samples ``k .. k + m - 1`` (fewer at the end) from one QP at ``k``;
        ``state`` replaces the CoM state (x, y) as for ``linear_mpc``; the footsteps already
        landed stay, the free ones are chosen again from that state."""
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
            acc = self.X[2] if st.acceleration is None else st.acceleration
            X = np.vstack([st.position, st.velocity, acc])
        u = self._solve(k, X)
        m = self.period_samples
        L = min(m, self.n - k)
        Xs = self.Ap[:L] @ X + self.Bs[:L, :, None] * u[None, None, :]
        self.X = self.Ap[m] @ X + self.Bs[m][:, None] * u[None, :]
        self.next_k = k + m
        return CoMStates(
            com=Xs[:, 0, :].copy(),
            com_velocity=Xs[:, 1, :].copy(),
            com_acceleration=Xs[:, 2, :].copy(),
            com_jerk=np.repeat(u[None, :], L, axis=0),
            zmp=np.einsum("j,njd->nd", self.C, Xs),
            footsteps=self.footsteps(),
        )

    def footsteps(self) -> tuple[Footstep, ...]:
        """The footsteps as chosen so far (the plan's feet, yaws and heights); only those that
        moved since the last tick are rebuilt (a tick's cost does not grow with the walk)."""
        F = self.footsteps_xy
        for i in np.nonzero(np.any(F != self._fs_xy, axis=1))[0]:
            f = self._fs[i]
            self._fs[i] = Footstep(f.foot, (float(F[i, 0]), float(F[i, 1]), f.position[2]),
                                   f.yaw, f.roll, f.pitch)  # fmt: skip
            self._fs_xy[i] = F[i]
        return tuple(self._fs)

    def _solve(self, k: int, X: np.ndarray) -> np.ndarray:
        p, w = self.params, self.walk
        N = p.horizon
        last = self.n - 1
        samples = np.minimum(k + self.offsets, last)
        coarse = samples[:N]
        free = self.free_footsteps(k)
        for i in free[~self._entered[free]]:  # entering the horizon: the plan's offset on
            self.footsteps_xy[i] = self.footsteps_xy[i - 1] + w.plan_xy[i] - w.plan_xy[i - 1]
            self._entered[i] = True
        nf = len(free)
        nz = 2 * N + 2 * nf
        F = self.footsteps_xy
        Cw = w.Cw[samples]  # (S, n_fs)
        fixed = np.ones(F.shape[0], dtype=bool)
        fixed[free] = False
        Cf = Cw[:, free]  # (S, nf)
        S = len(samples)
        # d = p - centre = a + B z, per axis.
        a = self.Zx @ X - Cw[:, fixed] @ F[fixed]  # (S, 2)
        Bx = np.zeros((S, nz))
        By = np.zeros((S, nz))
        Bx[:, :N], By[:, N : 2 * N] = self.Zu, self.Zu
        Bx[:, 2 * N : 2 * N + nf], By[:, 2 * N + nf :] = -Cf, -Cf
        Vb = np.zeros((2, N, nz))
        Vb[0, :, :N], Vb[1, :, N : 2 * N] = self.Vu, self.Vu
        va = self.Vx @ X - w.vref[coarse]  # (N, 2)
        P = 2.0 * p.zmp_weight * (Bx[:N].T @ Bx[:N] + By[:N].T @ By[:N])
        q = 2.0 * p.zmp_weight * (Bx[:N].T @ a[:N, 0] + By[:N].T @ a[:N, 1])
        for ax in range(2):
            P += 2.0 * p.velocity_weight * Vb[ax].T @ Vb[ax]
            q += 2.0 * p.velocity_weight * Vb[ax].T @ va[:, ax]
        P[: 2 * N, : 2 * N] += 2.0 * p.jerk_weight * np.eye(2 * N)
        guess = F[free]
        reg = 2.0 * FOOTSTEP_REGULARIZATION
        P[2 * N :, 2 * N :] += reg * np.eye(2 * nf)
        q[2 * N :] -= reg * guess.T.reshape(-1)
        G, h = self._constraints(samples, a, Bx, By, free, nz)
        z0 = np.concatenate([self.u_ws.T.reshape(-1), guess.T.reshape(-1)])
        t0 = time.perf_counter()
        try:
            z = qpsolvers.solve_qp(
                0.5 * (P + P.T), q, G, h, solver=p.solver, initvals=z0,
                **SOLVER_OPTIONS.get(p.solver, {}),
            )  # fmt: skip
        except (qpsolvers.exceptions.QPError, ValueError) as exc:
            raise SolverError(k * self.dt, f"{type(exc).__name__}: {exc}", p.solver) from exc
        finally:
            self.solve_times.append(time.perf_counter() - t0)
        if z is None or not np.all(np.isfinite(z)):
            raise SolverError(k * self.dt, "no solution (infeasible or failed)", p.solver)
        U = z[: 2 * N].reshape(2, N).T
        self.u_ws = np.vstack([U[1:], U[-1:]])
        F[free] = z[2 * N :].reshape(2, nf).T
        return U[0].copy()

    def _constraints(self, samples, a, Bx, By, free, nz) -> tuple[np.ndarray, np.ndarray]:
        """Rows ``G z <= h``: the ZMP rectangles, then the free footsteps' kinematic boxes."""
        w, p = self.walk, self.params
        c, s = np.cos(w.rect_yaw[samples]), np.sin(w.rect_yaw[samples])
        half = w.rect_half[samples]
        rows, bounds = [], []
        for ex, ey, hh in ((c, s, half[:, 0]), (-s, c, half[:, 1])):
            e_B = ex[:, None] * Bx + ey[:, None] * By
            e_a = ex * a[:, 0] + ey * a[:, 1]
            rows += [e_B, -e_B]
            bounds += [hh - e_a, hh + e_a]
        N, nf = p.horizon, len(free)
        F = self.footsteps_xy
        for col, i in enumerate(free):
            prev = i - 1
            cy, sy = np.cos(w.yaw[prev]), np.sin(w.yaw[prev])
            side = w.footstep_side(i)
            pos = np.zeros((2, nz))  # f_i - f_prev = pos @ z + off
            pos[0, 2 * N + col], pos[1, 2 * N + nf + col] = 1.0, 1.0
            off = np.zeros(2)
            j = np.nonzero(free == prev)[0]
            if j.size:
                pos[0, 2 * N + j[0]], pos[1, 2 * N + nf + j[0]] = -1.0, -1.0
            else:
                off = -F[prev]
            for e, (lo, hi) in (((cy, sy), p.step_x), ((-side * sy, side * cy), p.step_y)):
                r = e[0] * pos[0] + e[1] * pos[1]
                o = e[0] * off[0] + e[1] * off[1]
                rows += [r[None, :], -r[None, :]]
                bounds += [np.array([hi - o]), np.array([o - lo])]
        return np.vstack(rows), np.concatenate(bounds)
