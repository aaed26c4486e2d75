"""The kernel of Eq. 4 and its offline evaluation (:mod:`generators.convolution_sum`).

The truncated, renormalised kernel ``h[k] = scale * r^|k|`` (:func:`make_kernel`), the padding of
the reference with its standing values (:func:`pad_reference`), Eq. 4 by FFT convolution
(:func:`convolve_direct`) or by Kim's recursion (:func:`convolve_recursive`), and the CoM
derivatives and model ZMP of the result (:func:`com_states`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np
from scipy.signal import fftconvolve, lfilter

from zmpbench.checks import positive
from zmpbench.errors import ParameterError
from zmpbench.lipm import LIPM, derivatives_from_positions
from zmpbench.registry import CoMStates

#: Kernel kinds accepted by ``kernel=``.
KERNELS: tuple[str, ...] = ("discrete", "continuous")
#: Named truncation rules accepted by ``truncation=`` (besides a positive int).
TRUNCATIONS: tuple[str, ...] = ("tolerance", "paper", "5tau")
#: N of the seed paper's text, Sec. IV ("approximately N = 30 samples", at T = 50 ms).
PAPER_HALF_WIDTH = 30
#: Largest half-width N accepted (a kernel of 2N + 1 = 4e6 taps, 32 MB) [samples].
MAX_HALF_WIDTH = 2_000_000


@dataclass(frozen=True)
class ConvolutionSumParams:
    """Parameters of both convolution-sum generators.

    Attributes:
        kernel: ``"discrete"`` (inverts the central-difference model exactly) or ``"continuous"``
            (sampled continuous acausal solution, ``h0 = tanh(lambda T / 2)``).
        truncation: ``"tolerance"``, ``"paper"`` (N = 30), ``"5tau"`` (N = ceil(5 tau / T)) or
            a positive int N [samples]; the kernel spans ``-N..N``.
        tail_tolerance: for ``truncation="tolerance"``, the largest accepted kernel mass beyond
            ``+-N`` (a fraction of the unit DC gain), in (0, 1). 1e-9 bounds the truncation's
            CoM error by 1e-9 times the ZMP range (1 nm for a 1 m walk), far below any other error
            of the benchmark, so comparisons measure the method, not the truncation.
    """

    kernel: str = "discrete"
    truncation: str | int = "tolerance"
    tail_tolerance: float = 1e-9

    def __post_init__(self) -> None:
        if not isinstance(self.kernel, str) or self.kernel not in KERNELS:
            raise ParameterError("kernel", self.kernel, f"one of {list(KERNELS)}")
        t = self.truncation
        if isinstance(t, str):
            if t not in TRUNCATIONS:
                raise ParameterError(
                    "truncation", t, f"one of {list(TRUNCATIONS)} or an integer N >= 1 [samples]"
                )
        elif isinstance(t, (int, np.integer)) and not isinstance(t, bool):
            if not 1 <= int(t) <= MAX_HALF_WIDTH:
                raise ParameterError(
                    "truncation",
                    t,
                    f"an integer N in [1, {MAX_HALF_WIDTH}] [samples] or one of "
                    f"{list(TRUNCATIONS)}",
                )
            object.__setattr__(self, "truncation", int(t))
        else:
            raise ParameterError(
                "truncation", t, f"one of {list(TRUNCATIONS)} or an integer N >= 1 [samples]"
            )
        tol = self.tail_tolerance
        ok = isinstance(tol, (int, float, np.floating)) and not isinstance(tol, bool)
        if not ok or not (0.0 < float(tol) < 1.0):
            raise ParameterError("tail_tolerance", tol, "a number in (0, 1)")
        object.__setattr__(self, "tail_tolerance", float(tol))


# -- the kernel --------------------------------------------------------------------------------


def kernel_ratio(model: LIPM, dt: float, kernel: str = "discrete") -> float:
    """Ratio ``r`` of the kernel ``h[k] = h0 r^|k|`` (dimensionless, in (0, 1)).

    ``"discrete"``: the root in (0, 1) of ``r + 1/r = 2 + (lambda T)^2``, i.e. of
    ``-x[n+1] + (2 + (lambda T)^2) x[n] - x[n-1] = (lambda T)^2 p[n]`` (the central-difference
    form of Eq. 1). ``"continuous"``: ``exp(-lambda T)`` (Eq. 3 as sampled).
    """
    dt = positive("dt", dt, ParameterError)
    if not isinstance(kernel, str) or kernel not in KERNELS:
        raise ParameterError("kernel", kernel, f"one of {list(KERNELS)}")
    _check_model(model)
    a = model.omega * dt
    if kernel == "continuous":
        r = math.exp(-a)
    else:
        # r = 1 + a^2/2 - a sqrt(1 + a^2/4), written without cancellation: r = 1 / (that + ...).
        r = 1.0 / (1.0 + 0.5 * a * a + a * math.sqrt(1.0 + 0.25 * a * a))
    if not 0.0 < r < 1.0:  # lambda T so small (or large) that r rounds to 1 (or to 0)
        raise ParameterError(
            "dt", dt,
            f"a period whose lambda * dt = {a:.3g} gives a kernel ratio r strictly in (0, 1) "
            f"(it gives {r!r}; lambda = {model.omega:.4g} 1/s)",
        )  # fmt: skip
    return r


def _check_model(model: Any) -> LIPM:
    if not isinstance(model, LIPM):
        raise ParameterError("model", type(model).__name__, "a LIPM")
    return model


def tail_mass(ratio: float, half_width: int) -> float:
    """Mass of the untruncated unit-sum kernel beyond ``+-N``: ``2 r^(N+1) / (1 + r)``."""
    return 2.0 * ratio ** (half_width + 1) / (1.0 + ratio)


def truncation_length(
    model: LIPM,
    dt: float,
    truncation: str | int = "tolerance",
    tail_tolerance: float = 1e-9,
    kernel: str = "discrete",
) -> int:
    """Half-width N of the truncated kernel [samples] for one of the truncation rules.

    ``"tolerance"``: the smallest N >= 1 with :func:`tail_mass` ``<= tail_tolerance``;
    ``"paper"``: 30 (seed paper, Sec. IV); ``"5tau"``: ``ceil(5 tau / T)`` with
    ``tau = 1 / lambda`` (seed paper, Sec. IV: 18 at T = 50 ms, H = 0.313 m); an int: itself.

    Raises:
        ParameterError: a bad rule, or a rule giving more than :data:`MAX_HALF_WIDTH` samples.
    """
    p = ConvolutionSumParams(kernel=kernel, truncation=truncation, tail_tolerance=tail_tolerance)
    dt = positive("dt", dt, ParameterError)
    _check_model(model)
    if isinstance(p.truncation, int):
        return p.truncation
    if p.truncation == "paper":
        return PAPER_HALF_WIDTH
    if p.truncation == "5tau":
        n = math.ceil(5.0 * model.time_constant / dt * (1.0 - 1e-12))
    else:
        r = kernel_ratio(model, dt, p.kernel)
        # 2 r^(N+1) / (1 + r) <= tol  <=>  N + 1 >= log(tol (1 + r) / 2) / log r.
        n = max(1, math.ceil(math.log(p.tail_tolerance * (1.0 + r) / 2.0) / math.log(r) - 1.0))
        if n > MAX_HALF_WIDTH:
            raise ParameterError(
                "tail_tolerance",
                p.tail_tolerance,
                f"a tolerance giving N <= {MAX_HALF_WIDTH} samples at dt = {dt:g} s "
                f"(it gives N = {n})",
            )
        while n > 1 and tail_mass(r, n - 1) <= p.tail_tolerance:  # guard the log rounding
            n -= 1
        while tail_mass(r, n) > p.tail_tolerance:
            n += 1
    n = max(1, int(n))
    if n > MAX_HALF_WIDTH:
        raise ParameterError(
            "truncation", p.truncation, f"a rule giving N <= {MAX_HALF_WIDTH} at dt = {dt:g} s"
        )
    return n


@dataclass(frozen=True)
class ConvolutionKernel:
    """The truncated, renormalised kernel of Eq. 4 (what :meth:`ConvolutionSum.setup` returns).

    Attributes:
        kind: ``"discrete"`` or ``"continuous"``.
        ratio: r of ``h[k] = scale * r^|k|`` (dimensionless).
        half_width: N; the kernel spans ``k = -N..N`` [samples].
        scale: ``h[0]`` after renormalisation, ``(1 - r) / (1 + r - 2 r^(N+1))``.
        weights: h[-N..N], shape (2N + 1,), symmetric, summing to 1 (read-only).
        tail_mass: mass of the untruncated kernel beyond ``+-N`` (:func:`tail_mass`).
        dt: sampling period [s].
    """

    kind: str
    ratio: float
    half_width: int
    scale: float
    weights: np.ndarray
    tail_mass: float
    dt: float

    @property
    def h0(self) -> float:
        """h[0] of the untruncated kernel, ``(1 - r) / (1 + r)`` (= tanh(lambda T/2) if continuous)."""
        return (1.0 - self.ratio) / (1.0 + self.ratio)

    @property
    def lookahead(self) -> float:
        """How far ahead (and behind) Eq. 4 reads the reference, ``N * dt`` [s]."""
        return self.half_width * self.dt


def make_kernel(
    model: LIPM, dt: float, params: ConvolutionSumParams | None = None
) -> ConvolutionKernel:
    """Build the truncated, renormalised kernel of Eq. 4 for ``model`` sampled every ``dt`` [s]."""
    p = params or ConvolutionSumParams()
    dt = positive("dt", dt, ParameterError)
    r = kernel_ratio(model, dt, p.kernel)
    n = truncation_length(model, dt, p.truncation, p.tail_tolerance, p.kernel)
    scale = (1.0 - r) / (1.0 + r - 2.0 * r ** (n + 1))
    weights = scale * r ** np.abs(np.arange(-n, n + 1, dtype=float))
    weights.setflags(write=False)
    return ConvolutionKernel(p.kernel, r, n, scale, weights, tail_mass(r, n), dt)


def kernel(model: LIPM, dt: float, **params: Any) -> np.ndarray:
    """The kernel h[-N..N] (shape (2N + 1,), sum 1) for ``model`` at ``dt`` [s].

    ``params`` are those of :class:`ConvolutionSumParams`; N is ``(len(h) - 1) // 2``.
    """
    return make_kernel(model, dt, ConvolutionSumParams(**params)).weights


# -- offline evaluation ------------------------------------------------------------------------


def pad_reference(
    zmp: np.ndarray, start: np.ndarray, end: np.ndarray, half_width: int
) -> np.ndarray:
    """The reference with N standing samples before (``start``) and after (``end``), (n + 2N, d)."""
    z = np.asarray(zmp, dtype=float)
    before = np.broadcast_to(np.asarray(start, dtype=float), (half_width, *z.shape[1:]))
    after = np.broadcast_to(np.asarray(end, dtype=float), (half_width, *z.shape[1:]))
    return np.concatenate([before, z, after], axis=0)


def convolve_direct(padded: np.ndarray, kern: ConvolutionKernel) -> np.ndarray:
    """Eq. 4 by FFT convolution along axis 0 of a padded reference (n + 2N, d) -> (n, d)."""
    h = kern.weights.reshape((-1,) + (1,) * (padded.ndim - 1))
    return fftconvolve(padded, h, mode="valid", axes=0)


def convolve_recursive(padded: np.ndarray, kern: ConvolutionKernel) -> np.ndarray:
    """Eq. 4 by Kim's recursion: one causal and one anti-causal first-order filter.

    ``u[m] = p[m] + r u[m-1]`` and ``w[m] = p[m] + r w[m+1]`` (``lfilter`` forward and on the
    reversed signal); the truncated sum is
    ``x = scale * (u[m] - r^(N+1) u[m-N-1] + w[m] - r^(N+1) w[m+N+1] - p[m])``,
    i.e. exactly the truncated Eq. 4, with O(1) work per sample. ``padded`` is (n + 2N, d).
    """
    r, n_half, c = kern.ratio, kern.half_width, kern.scale
    n = padded.shape[0] - 2 * n_half
    den = np.array([1.0, -r])
    rn1 = r ** (n_half + 1)
    u = lfilter([1.0], den, padded, axis=0)  # causal, zero initial state
    w_rev = lfilter([1.0], den, padded[::-1], axis=0)  # anti-causal, reversed order
    out = u[n_half : n_half + n] - padded[n_half : n_half + n]
    out[1:] -= rn1 * u[: n - 1]  # u[m - N - 1]; u[-1] = 0
    # w[m] - r^(N+1) w[m + N + 1], computed in reversed order (contiguous, faster), then flipped.
    anti = w_rev[n_half : n_half + n].copy()
    anti[1:] -= rn1 * w_rev[: n - 1]  # w past the end = 0
    out += anti[::-1]
    out *= c
    return out


def com_states(com: np.ndarray, dt: float, model: LIPM) -> CoMStates:
    """CoM derivatives by central differences; the ZMP through the same central second
    difference (``model.zmp(com, acc)`` is :meth:`LIPM.zmp_from_samples` without computing the
    differences twice)."""
    vel, acc, jerk = derivatives_from_positions(com, dt)
    return CoMStates(
        com=com, com_velocity=vel, com_acceleration=acc, com_jerk=jerk, zmp=model.zmp(com, acc)
    )
