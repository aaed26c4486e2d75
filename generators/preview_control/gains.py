"""Preview control's parameters and gains: Katayama's augmented cart-table, its Riccati equation
(``control.dare``) and the preview gains (the law: :mod:`generators.preview_control`)."""

from __future__ import annotations

import math
from dataclasses import dataclass

import control
import numpy as np

from zmpbench.checks import as_float
from zmpbench.errors import ParameterError
from zmpbench.lipm import LIPM, CartTable

NAME = "preview_control"
#: Most preview samples N_L = preview_time / dt (Kajita's 1.6 s at 5 ms is 320; the gains are
#: computed by N_L small products, once per set-up).
MAX_PREVIEW_SAMPLES = 100_000


@dataclass(frozen=True)
class Params:
    """Parameters of :class:`PreviewControl` (Kajita 2003 defaults).

    Attributes:
        zmp_weight: Q_e, weight on the squared ZMP error [1/m^2]; > 0.
        state_weight: Q_x, weight on the squared state increments, ``Q_x = state_weight * I_3``
            (same number on position, velocity and acceleration increments, in SI units); >= 0.
        input_weight: R, weight on the squared jerk increment [1/(m/s^3)^2]; > 0.
        preview_time: length of the preview window [s]; at least one period (the number of
            preview samples is ``round(preview_time / dt)``).
    """

    zmp_weight: float = 1.0
    state_weight: float = 0.0
    input_weight: float = 1e-6
    preview_time: float = 1.6

    def __post_init__(self) -> None:
        checks = {
            "zmp_weight": (lambda v: v > 0, "a finite number > 0"),
            "state_weight": (lambda v: v >= 0, "a finite number >= 0"),
            "input_weight": (lambda v: v > 0, "a finite number > 0"),
            "preview_time": (lambda v: 0 < v <= 60.0, "a duration in (0, 60] s"),
        }
        for name, (ok, accepted) in checks.items():
            value = getattr(self, name)
            v = as_float(f"{NAME}.{name}", value, ParameterError)
            if not ok(v):
                raise ParameterError(f"{NAME}.{name}", value, accepted)
            object.__setattr__(self, name, v)


@dataclass(frozen=True)
class PreviewGains:
    """Preview-control gains for one model and period, what :meth:`PreviewControl.setup` returns.

    Sign convention of Kajita 2003, Eq. 14 (see the module docstring): with the law
    ``du = -G_i e - G_x dx - sum_j G_p[j-1] dp_ref[k+j]``, ``G_i > 0`` and ``G_p[0] = -G_i``.

    Attributes:
        G_i: integral gain on the ZMP error [(m/s^3)/m].
        G_x: state gain, shape (1, 3), on (position [m], velocity [m/s], acceleration [m/s^2]).
        G_p: preview gains, shape (N_L,): ``G_p[j-1]`` weighs the reference ``j`` samples ahead,
            ``j = 1..N_L`` (time ``j * dt`` ahead) [(m/s^3)/m].
        P: the DARE solution of the augmented system, shape (4, 4).
        model: the cart-table model the gains were computed for.
        com_height: H [m]; gravity: |g| [m/s^2] (to check the model at compute time).
        closed_loop: M, the closed-loop matrix of the summed law on ``xi = (X - X0, s[k-1])``
            with ``s`` the running sum of ZMP errors, shape (4, 4); spectral radius < 1.
        band: one period (8, 4) of the LAPACK band storage of ``xi[k+1] - M xi[k]``.
    """

    G_i: float
    G_x: np.ndarray
    G_p: np.ndarray
    P: np.ndarray
    model: CartTable
    com_height: float
    gravity: float
    closed_loop: np.ndarray
    band: np.ndarray

    @property
    def dt(self) -> float:
        """Sampling period [s]."""
        return self.model.dt

    def banded(self, n: int) -> np.ndarray:
        """LAPACK lower band storage (8, 4n), Fortran order, of the closed loop over n samples."""
        return np.tile(self.band.T, (n, 1)).T

    @property
    def n_preview(self) -> int:
        """Number of preview samples N_L."""
        return int(self.G_p.size)


def preview_gains(model: LIPM, dt: float, params: Params | None = None) -> PreviewGains:
    """Gains of Kajita's preview controller for ``model`` sampled every ``dt`` seconds.

    The Riccati equation of the augmented system is solved by ``control.dare``; then
    ``[G_i, G_x] = (R + Ba' P Ba)^-1 Ba' P Aa`` and the preview gains are
    ``G_p[0] = -G_i``, ``G_p[j] = (R + Ba' P Ba)^-1 Ba' X_j`` with ``X_1 = -Ac' P I_1``,
    ``X_{j+1} = Ac' X_j``, ``Ac = Aa - Ba [G_i, G_x]`` (Kajita 2003, Eqs. 11-13).
    """
    p = params or Params()
    if not isinstance(p, Params):
        raise ParameterError(f"{NAME}.params", type(p).__name__, "a preview_control Params")
    if not isinstance(model, LIPM):
        raise ParameterError("model", type(model).__name__, "a LIPM")
    ct = model.cart_table(dt)
    A, B, C = ct.A, ct.B, ct.C
    n_prev = int(round(p.preview_time / ct.dt))
    if n_prev < 1:
        raise ParameterError(
            f"{NAME}.preview_time", p.preview_time, f"a duration >= one period dt = {ct.dt:g} s"
        )
    if n_prev > MAX_PREVIEW_SAMPLES:
        raise ParameterError(
            f"{NAME}.preview_time", p.preview_time,
            f"a window of at most {MAX_PREVIEW_SAMPLES:,} samples (MAX_PREVIEW_SAMPLES) at dt = "
            f"{ct.dt:g} s, i.e. <= {MAX_PREVIEW_SAMPLES * ct.dt:g} s",
        )  # fmt: skip
    Aa = np.block([[np.eye(1), C @ A], [np.zeros((3, 1)), A]])
    Ba = np.vstack([C @ B, B])
    Qa = np.diag([p.zmp_weight, p.state_weight, p.state_weight, p.state_weight])
    R = np.array([[p.input_weight]])
    weights = (
        f"{NAME}.zmp_weight, state_weight, input_weight",
        (p.zmp_weight, p.state_weight, p.input_weight),
    )
    try:
        P, _, K = control.dare(Aa, Ba, Qa, R)
    except (np.linalg.LinAlgError, ValueError, ArithmeticError) as exc:
        raise ParameterError(
            *weights, "weights whose Riccati equation (control.dare) has a finite solution",
            f"{type(exc).__name__}: {exc}; the weights' ratio is too extreme",
        ) from None  # fmt: skip
    P = np.asarray(P)
    K = np.asarray(K)
    if not (np.all(np.isfinite(P)) and np.all(np.isfinite(K))):
        raise ParameterError(
            *weights, "weights giving finite gains", "control.dare returned non-finite numbers"
        )
    S = float(R[0, 0] + (Ba.T @ P @ Ba)[0, 0])
    if not (math.isfinite(S) and S > 0.0):
        raise ParameterError(*weights, "weights giving finite gains", f"R + Ba' P Ba = {S!r}")
    Ac = Aa - Ba @ K
    G_p = np.empty(n_prev)
    G_p[0] = -K[0, 0]
    X = -Ac.T @ P[:, :1]
    for j in range(1, n_prev):  # N_L small matrix-vector products, once per set-up
        G_p[j] = float(Ba[:, 0] @ X[:, 0]) / S
        X = Ac.T @ X
    if not np.all(np.isfinite(G_p)):
        raise ParameterError(*weights, "weights giving finite preview gains", "G_p overflowed")
    G_i = float(K[0, 0])
    G_x = K[:, 1:].copy()
    closed = np.block([[A - B @ (G_i * C + G_x), -B * G_i], [C, np.eye(1)]])
    band = _band(closed)
    for arr in (G_x, G_p, P, closed, band):
        arr.setflags(write=False)
    return PreviewGains(
        G_i=G_i,
        G_x=G_x,
        G_p=G_p,
        P=P,
        model=ct,
        com_height=model.com_height,
        gravity=model.gravity,
        closed_loop=closed,
        band=band,
    )


def _band(M: np.ndarray) -> np.ndarray:
    """One 4-column period of the LAPACK lower band storage (8, 4) of ``xi[k+1] - M xi[k]``.

    Unknown ``4k + j`` is ``xi[k+1]_j``; row ``4k + i`` holds ``-M[i, j]`` at band offset
    ``4 + i - j`` of column ``4(k-1) + j``; the unit diagonal is row 0.
    """
    band = np.zeros((8, 4))
    band[0] = 1.0
    for i in range(4):
        for j in range(4):
            band[4 + i - j, j] = -M[i, j]
    return band
