"""ZMP preview control (Kajita et al. 2003) on the integrator-augmented cart-table (Katayama 1985).

The cart-table model (``zmpbench.lipm``, Kajita 2003 Eqs. 6-8) is augmented with the ZMP error
``e[k] = p[k] - p_ref[k]`` and written in increments (Katayama et al. 1985, as used by Kajita)::

    Xa[k] = (e[k], dx[k]),   dx[k] = X[k] - X[k-1],   du[k] = u[k] - u[k-1]
    Xa[k+1] = Aa Xa[k] + Ba du[k] - (1, 0, 0, 0)^T dp_ref[k+1]
    Aa = [[1, C A], [0, A]],   Ba = [[C B], [B]]

and the cost ``sum_k Q_e e[k]^2 + dx[k]^T Q_x dx[k] + R du[k]^2`` is minimised with the future
reference known ``N_L = preview_time / dt`` samples ahead. The Riccati equation is solved by
``control.dare``. The optimal law is (Kajita 2003, Eqs. 11-14; Katayama's incremental form)::

    du[k] = -G_i e[k] - G_x dx[k] - sum_{j=1}^{N_L} G_p[j-1] dp_ref[k+j]

**Sign convention.** The law is written with minus signs as above (Kajita 2003, Eq. 14), so
``G_i > 0`` and the preview gains are negative: ``G_p[0] = -G_i``. Kajita's Fig. 6 plots ``-G_p``.

Summed from the start, with the system at rest at ``X0 = (p_ref[0], 0, 0)`` and ``u[-1] = 0``,
the law reads (Kajita 2003, Eq. 14, up to a constant)::

    u[k] = -G_i sum_{i<=k} e[i] - G_x (X[k] - X0) - sum_j G_p[j-1] (p_ref[k+j] - p_ref[j-1])

The constant (``X0`` and ``p_ref[j-1]`` terms) makes standing still an exact equilibrium wherever
the robot stands; it equals Kajita's printed law when the initial rest is at least the preview
time. This is the exact optimum of the cost above from the start, and the law that
:mod:`generators.linear_mpc` with ``constraints=False`` reproduces. After the reference's last
sample the preview sees the final (standing) value.

**Tick interface and re-planning.** ``capabilities`` has ``online`` and ``replans_from_state``:
:meth:`PreviewControl.session` returns a :class:`PreviewSession`, Katayama's incremental law one
sample per tick (``period_samples = 1``); :meth:`PreviewControl.compute_online` is that session
stepped from ``k = 0`` with no measured state. *Re-planning from the measured state* means that
the law at ``k`` uses the measured ``X[k] = (x, x', x'')`` (the session's own predicted
acceleration when the measurement has none) in place of the model's, in both the ZMP error
``e[k] = C X[k] - p_ref[k]`` and the increment ``dx[k] = X[k] - X[k-1]``. ``X[k-1]`` is the state
the law used at the previous tick (measured or predicted), and the summed jerk ``u[k-1]``, which
carries the integral of the ZMP error, is kept. Then the incremental law is exactly the summed law
above evaluated on the states the controller actually saw: its integral term accumulates the
measured ZMP errors, which is the servo's integral action (Katayama et al. 1985; the loop Kajita
2003 closes), and a re-plan from the state the model predicted changes nothing. Resetting
``X[k-1]`` to the measured state instead (``dx = 0`` at a re-plan) would leave a permanent
``-G_x (X_measured - X[k-1])`` in ``u`` at every re-plan, an offset the integral must then work
off. A restart at another sample keeps the same memory (``u``, the last state used).
"""

from __future__ import annotations

import numpy as np
import scipy.linalg.lapack
import scipy.signal

from zmpbench.lipm import LIPM
from zmpbench.reference import ZmpReference
from zmpbench.registry import Capabilities, CoMStates, PatternGenerator

from .gains import MAX_PREVIEW_SAMPLES, NAME, Params, PreviewGains, preview_gains
from .session import PreviewSession, _check_prepared, _states

__all__ = [
    "MAX_PREVIEW_SAMPLES",
    "NAME",
    "Params",
    "PreviewControl",
    "PreviewGains",
    "PreviewSession",
    "preview_gains",
]


class PreviewControl(PatternGenerator):
    """Kajita et al. 2003 ZMP preview control; see the module docstring for the law and signs."""

    name = NAME
    cache_setup = True  # setup(): a frozen value with read-only arrays
    Params = Params
    capabilities = Capabilities(online=True, replans_from_state=True)

    def setup(self, model: LIPM, dt: float) -> PreviewGains:
        """Solve the DARE and compute the gains (:class:`PreviewGains`) for ``model`` and ``dt``."""
        return preview_gains(model, dt, self.params)

    def gains(self, model: LIPM, dt: float) -> PreviewGains:
        """The gains for ``model`` sampled every ``dt`` seconds (same as :meth:`setup`)."""
        return self.setup(model, dt)

    def compute(self, reference: ZmpReference, model: LIPM, prepared: PreviewGains) -> CoMStates:
        """The whole walk at once, without a Python loop over samples.

        The feedforward ``f[k] = sum_j G_p[j-1] p_ref[k+j]`` is one correlation of the padded
        reference with ``G_p`` (FFT, ``scipy.signal.fftconvolve``). The closed loop of the summed
        law is the 4-state recursion ``xi[k+1] = M xi[k] + (B w[k], -p_ref[k])`` on
        ``xi = (X - X0, s)`` (``s`` the running sum of ZMP errors, ``xi[0] = 0``): all samples
        together form one unit lower-triangular banded linear system (bandwidth 7), solved by
        LAPACK's banded forward substitution ``dtbtrs``, which performs exactly the recursion's
        arithmetic, at C speed.
        """
        g = _check_prepared(prepared, reference, model)
        n, N = len(reference), g.n_preview
        z = np.asarray(reference.zmp, dtype=float).T - reference.start[:, None]  # (2, n)
        pr = np.empty((2, n + N))  # relative to the start, padded with the final value
        pr[:, :n] = z
        pr[:, n:] = z[:, -1:]
        # f[k] = sum_{j=1..N} G_p[j-1] pr[k+j], k = 0..n-1: a correlation with G_p.
        f = scipy.signal.fftconvolve(pr[:, 1:], g.G_p[None, ::-1], mode="valid", axes=-1)
        c = pr[:, :N] @ g.G_p  # sum_j G_p[j-1] pr[j-1], per axis
        w = g.G_i * z - f + c[:, None]  # u[k] = -G_i s[k-1] - (G_i C + G_x) X[k] + w[k]
        rhs = np.empty((2, n, 4))
        np.multiply(w[:, :, None], g.model.B[None, None, :, 0], out=rhs[:, :, :3])
        np.negative(z, out=rhs[:, :, 3])
        sol, info = scipy.linalg.lapack.dtbtrs(
            g.banded(n), rhs.reshape(2, 4 * n).T, uplo="L", diag="U", overwrite_b=1
        )
        if info != 0:  # cannot happen with a unit diagonal
            raise RuntimeError(f"LAPACK dtbtrs failed with info = {info}")
        xi = np.empty((4, 2, n))  # xi[:, :, k], k = 0..n-1
        xi[:, :, 0] = 0.0
        xi[:, :, 1:] = sol.T.reshape(2, n, 4)[:, :-1].transpose(2, 0, 1)
        x, v, a, s_prev = xi
        Gx, Cz = g.G_x[0], g.model.C[0]
        zmp = x + Cz[2] * a
        u = w - g.G_i * (s_prev + zmp) - (Gx[0] * x + Gx[1] * v + Gx[2] * a)
        p0 = reference.start
        return CoMStates(
            com=(x + p0[:, None]).T,
            com_velocity=v.T,
            com_acceleration=a.T,
            com_jerk=u.T,
            zmp=(zmp + p0[:, None]).T,
        )

    def session(
        self, reference: ZmpReference, model: LIPM, prepared: PreviewGains
    ) -> PreviewSession:
        """Katayama's incremental law tick by tick (:class:`PreviewSession`); a step with a
        measured state re-plans from it (module docstring)."""
        return PreviewSession(_check_prepared(prepared, reference, model), reference)

    def compute_online(
        self, reference: ZmpReference, model: LIPM, prepared: PreviewGains
    ) -> CoMStates:
        """Tick by tick, as a controller runs it: a session's law stepped with no measured state
        (:meth:`PreviewSession.tick`; the CoM states assembled once, not per tick)."""
        session = self.session(reference, model, prepared)
        n = len(reference)
        Xs = np.empty((n, 3, 2))
        us = np.empty((n, 2))
        for k in range(n):
            Xs[k], us[k] = session.tick(k)
        return _states(session.g, Xs, us, reference.start)
