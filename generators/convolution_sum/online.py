"""Eq. 4 tick by tick (:mod:`generators.convolution_sum`): the online filters and the
generator session that feeds them one reference sample per tick."""

from __future__ import annotations

import numpy as np
from scipy.signal import lfilter

from generators.convolution_sum.kernel import ConvolutionKernel, com_states
from zmpbench.checks import integer
from zmpbench.errors import CapabilityError, ParameterError
from zmpbench.lipm import LIPM
from zmpbench.reference import ZmpReference
from zmpbench.registry import CoMState, CoMStates, GeneratorSession

# -- online evaluation -------------------------------------------------------------------------


class OnlineDirectSum:
    """Eq. 4 tick by tick: a sliding window of 2N + 1 reference samples, O(N) work per tick.

    Feed the first N reference samples with :meth:`push`, then at tick ``k`` call
    :meth:`step` with sample ``k + N`` (the standing end value beyond the reference); it returns
    the CoM at tick ``k``. The past before sample 0 is ``start``.
    """

    def __init__(self, kern: ConvolutionKernel, start: np.ndarray) -> None:
        self._h = np.asarray(kern.weights)
        self._w = kern.weights.size
        start = np.asarray(start, dtype=float)
        # Doubled ring buffer: the window is always the contiguous slice buf[s+1 : s+1+W].
        self._buf = np.empty((2 * self._w, *start.shape))
        self._buf[:] = start
        self._slot = self._w - 1

    def push(self, sample: np.ndarray) -> None:
        """Append the newest reference sample."""
        s = (self._slot + 1) % self._w
        self._buf[s] = sample
        self._buf[s + self._w] = sample
        self._slot = s

    def step(self, sample: np.ndarray) -> np.ndarray:
        """Append sample ``k + N`` and return the CoM at tick ``k``."""
        self.push(sample)
        s = self._slot + 1
        return self._h @ self._buf[s : s + self._w]


class OnlineRecursiveSum:
    """Kim's recursion tick by tick, amortised O(1) work per tick, numerically stable.

    Same protocol as :class:`OnlineDirectSum`. The causal part runs forward
    (``u[k] = p[k] + r u[k-1]``, ring buffer for the ``r^(N+1) u[k-N-1]`` correction). The
    anti-causal part is *not* slid forward (that divides by r each tick and blows up round-off by
    ``r^-k``): the reference is cut into blocks of ``L = N + 1`` samples; when block ``b`` is
    complete (at tick ``b L``, its last sample is ``N`` ahead) its suffix sums
    ``S[k] = sum_{j=k}^{(b+1)L-1} r^(j-k) p[j]`` are computed backward in one pass (O(L) once
    per L ticks), and the part of the window in block ``b + 1`` is a prefix sum
    ``Q = sum_j r^(j-(b+1)L) p[j]`` updated as each new sample arrives. Then
    ``sum_{j=0}^{N} r^j p[k+j] = S[k] + r^((b+1)L-k) Q``. Only multiplications by ``r`` occur.
    """

    def __init__(self, kern: ConvolutionKernel, start: np.ndarray) -> None:
        r, n_half = kern.ratio, kern.half_width
        self._r, self._c, self._rn1 = r, kern.scale, r ** (n_half + 1)
        self._len = n_half + 1
        start = np.asarray(start, dtype=float)
        self._den = np.array([1.0, -r])
        self._incoming = np.empty((self._len, *start.shape))  # block b + 1, filling
        self._fill = 0
        self._current = np.empty_like(self._incoming)  # block b, complete
        self._suffix = np.empty_like(self._incoming)
        self._q = np.zeros_like(start)
        self._q_pow = 1.0
        self._window_pow = r ** (self._len - np.arange(self._len, dtype=float))
        self._i = self._len  # position of the current tick in block b (none yet)
        u_rest = start / (1.0 - r)  # u over an infinite standing past
        self._u = u_rest.copy()
        self._u_hist = np.empty((self._len, *start.shape))  # u[k-L..k-1] by k mod L
        self._u_hist[:] = u_rest
        self._k = 0

    def push(self, sample: np.ndarray) -> None:
        """Append the newest reference sample."""
        self._incoming[self._fill] = sample
        self._fill += 1
        self._q = self._q + self._q_pow * np.asarray(sample, dtype=float)
        self._q_pow *= self._r
        if self._fill == self._len:  # block complete: it becomes the current block
            self._current, self._incoming = self._incoming, self._current
            rev = lfilter([1.0], self._den, self._current[::-1], axis=0)
            self._suffix[:] = rev[::-1]
            self._fill = 0
            self._q = np.zeros_like(self._q)
            self._q_pow = 1.0
            self._i = 0

    def step(self, sample: np.ndarray) -> np.ndarray:
        """Append sample ``k + N`` and return the CoM at tick ``k``."""
        self.push(sample)
        i = self._i
        p = self._current[i]
        slot = self._k % self._len
        u = p + self._r * self._u
        causal = u - self._rn1 * self._u_hist[slot]
        self._u_hist[slot] = u
        self._u = u
        anti = self._suffix[i] + self._window_pow[i] * self._q
        self._i = i + 1
        self._k += 1
        return self._c * (causal + anti - p)


# -- the tick interface ------------------------------------------------------------------------


class ConvolutionSession(GeneratorSession):
    """One walk of a convolution sum, one sample per tick, with no measured state (module docs).

    The online filter (:class:`OnlineDirectSum` or :class:`OnlineRecursiveSum`) is fed the first
    N reference samples at creation, then sample ``j + N`` for the CoM of sample ``j``, the
    standing ``reference.end`` beyond the reference. A step at ``k`` runs the filter to sample
    ``k + 2`` and takes the derivatives of sample ``k`` from the CoM of samples ``k - 2 .. k + 2``
    by :func:`~zmpbench.lipm.derivatives_from_positions`: the same arithmetic as over the whole
    walk, whose jerk at ``k`` reads the accelerations at ``k +- 1``, i.e. the CoM at ``k +- 2``.
    """

    period_samples = 1

    def __init__(
        self,
        name: str,
        online: type,
        kern: ConvolutionKernel,
        reference: ZmpReference,
        model: LIPM,
    ) -> None:
        self.name, self.model, self.dt = name, model, reference.dt
        self.n_half, self.n = kern.half_width, len(reference)
        self.zmp = np.asarray(reference.zmp)
        self.end = np.asarray(reference.end, dtype=float)
        self.filt = online(kern, reference.start)
        for j in range(min(self.n_half, self.n)):
            self.filt.push(self.zmp[j])
        for _ in range(self.n, self.n_half):  # reference shorter than the lookahead
            self.filt.push(self.end)
        self.com = np.empty((self.n, self.zmp.shape[1]))
        self.filled = 0  # CoM known on samples 0 .. filled - 1
        self.next_k = 0

    def advance(self, last: int) -> None:
        """Run the filter until the CoM of sample ``min(last, n - 1)`` is known."""
        for k in range(self.filled, min(last, self.n - 1) + 1):
            j = k + self.n_half
            self.com[k] = self.filt.step(self.zmp[j] if j < self.n else self.end)
        self.filled = max(self.filled, min(last, self.n - 1) + 1)

    def step(self, k: int, state: CoMState | None = None) -> CoMStates:
        """The CoM state of sample ``k`` (the next sample); a measured ``state`` is refused."""
        if state is not None:
            raise CapabilityError(
                self.name,
                "replans_from_state",
                "Eq. 4 filters the reference ahead of time; it has no state to re-plan from",
            )
        k = integer(f"{self.name}.session.k", k, 0, self.n - 1, error=ParameterError)
        if k != self.next_k:
            raise ParameterError(f"{self.name}.session.k", k, f"the next sample {self.next_k}")
        self.advance(k + 2)
        lo, hi = max(0, k - 2), min(self.n, k + 3)
        window = com_states(self.com[lo:hi], self.dt, self.model)
        i = k - lo
        self.next_k = k + 1
        return CoMStates(
            com=window.com[i : i + 1].copy(),
            com_velocity=window.com_velocity[i : i + 1],
            com_acceleration=window.com_acceleration[i : i + 1],
            com_jerk=window.com_jerk[i : i + 1],
            zmp=window.zmp[i : i + 1],
        )
