"""Convolution-sum walking pattern generator (Kim 2007; seed paper Sec. II-A, Eqs. 3-4).

The CoM is the ZMP reference filtered by the acausal, symmetric exponential kernel that inverts
the LIPM (seed paper Eqs. 1-2)::

    x_com[n] = sum_{k=-N}^{N} h[k] x_zmp[n - k]                       (Eq. 4)
    h[k] = h0 * r^|k|,  h0 = (1 - r) / (1 + r)  (so that sum_k h[k] = 1 before truncation)

Two ratios ``r`` are offered (``kernel=``; the paper's printed h[0] is garbled, see
``docs/generators/convolution_sum.md``):

* ``"discrete"`` (default): ``r + 1/r = 2 + (lambda T)^2``, the kernel that inverts the discrete
  model exactly: ZMP from the central second difference of the CoM
  (:meth:`zmpbench.lipm.LIPM.zmp_from_samples`).
* ``"continuous"``: ``r = exp(-lambda T)``, the sampled acausal solution
  ``x(t) = (lambda/2) int exp(-lambda |t - s|) p(s) ds``; then ``h0 = tanh(lambda T / 2)``.

The kernel is truncated at ``|k| <= N`` and renormalised to ``sum h = 1``. ``N`` comes from
``truncation``: ``"tolerance"`` (smallest N whose discarded tail mass is at most
``tail_tolerance``), ``"paper"`` (N = 30, seed paper Sec. IV text), ``"5tau"``
(``N = ceil(5 tau / T)``, what the paper's 5 tau rule gives: 18 at 50 ms with H = 0.313 m) or a
positive integer.

Eq. 4 needs the reference N samples ahead (and behind): the reference is padded with its standing
values, ``reference.start`` before the first sample and ``reference.end`` after the last.

:class:`ConvolutionSum` evaluates Eq. 4 directly (FFT convolution, ``scipy.signal.fftconvolve``);
:class:`RecursiveConvolutionSum` uses Kim's recursive form: the kernel splits into a causal and an
anti-causal first-order recursion (``scipy.signal.lfilter`` forward and backward), O(1) work per
sample, with the ``r^(N+1)``-delayed term subtracted so that it reproduces the *truncated* sum.
Both have a tick-by-tick :meth:`~ConvolutionSum.compute_online`.

**Tick interface.** Eq. 4 is computed ahead of time: the CoM at sample ``k`` is the reference
filtered ``N`` samples either side, not the continuation of a CoM state, so *re-planning from the
measured state* has no meaning for it (``capabilities.replans_from_state`` is False; a session
step with a state raises :class:`~zmpbench.errors.CapabilityError`, and the walking controller
walks it open loop, reading the plan). The online forms make a session cheap, so
``capabilities.online`` is True: :meth:`ConvolutionSum.session` returns a
:class:`ConvolutionSession`, one sample per tick, which reads the reference ``N + 2`` samples
ahead (the CoM two samples on gives the central differences of sample ``k``);
:meth:`~ConvolutionSum.compute_online` is the same filter run over the whole reference.

Layout: :mod:`~generators.convolution_sum.kernel` (the kernel and the offline sums),
:mod:`~generators.convolution_sum.online` (the tick-by-tick filters and the session),
:mod:`~generators.convolution_sum.generator` (the two registered generators).
"""

from generators.convolution_sum.generator import ConvolutionSum, RecursiveConvolutionSum
from generators.convolution_sum.kernel import (
    KERNELS,
    MAX_HALF_WIDTH,
    PAPER_HALF_WIDTH,
    TRUNCATIONS,
    ConvolutionKernel,
    ConvolutionSumParams,
    com_states,
    convolve_direct,
    convolve_recursive,
    kernel,
    kernel_ratio,
    make_kernel,
    pad_reference,
    tail_mass,
    truncation_length,
)
from generators.convolution_sum.online import (
    ConvolutionSession,
    OnlineDirectSum,
    OnlineRecursiveSum,
)

__all__ = [
    "KERNELS", "MAX_HALF_WIDTH", "PAPER_HALF_WIDTH", "TRUNCATIONS", "ConvolutionKernel",
    "ConvolutionSession", "ConvolutionSum", "ConvolutionSumParams", "OnlineDirectSum",
    "OnlineRecursiveSum", "RecursiveConvolutionSum", "com_states", "convolve_direct",
    "convolve_recursive", "kernel", "kernel_ratio", "make_kernel", "pad_reference", "tail_mass",
    "truncation_length",
]  # fmt: skip
