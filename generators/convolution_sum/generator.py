"""The two convolution-sum generators of the registry (:mod:`generators.convolution_sum`)."""

from __future__ import annotations

import math

import numpy as np

from generators.convolution_sum.kernel import (
    ConvolutionKernel,
    ConvolutionSumParams,
    com_states,
    convolve_direct,
    convolve_recursive,
    make_kernel,
    pad_reference,
)
from generators.convolution_sum.online import (
    ConvolutionSession,
    OnlineDirectSum,
    OnlineRecursiveSum,
)
from zmpbench.errors import ValidationError
from zmpbench.lipm import LIPM
from zmpbench.reference import ZmpReference
from zmpbench.registry import Capabilities, CoMStates, PatternGenerator

# -- the generators ----------------------------------------------------------------------------


class ConvolutionSum(PatternGenerator):
    """CoM from the ZMP reference by the direct convolution sum (seed paper Eq. 4; Kim 2007).

    Offline: ``scipy.signal.fftconvolve`` of the padded reference with the kernel, O(n log n).
    Online: one 2N + 1 dot product per tick (:class:`OnlineDirectSum`). CoM derivatives are
    central differences of the CoM samples (:func:`zmpbench.lipm.derivatives_from_positions`);
    the model ZMP is :meth:`zmpbench.lipm.LIPM.zmp_from_samples`, which the ``"discrete"``
    kernel inverts exactly up to truncation.
    """

    name = "convolution_sum"
    cache_setup = True  # setup(): a frozen value with read-only arrays
    Params = ConvolutionSumParams
    capabilities = Capabilities(online=True, replans_from_state=False)

    def setup(self, model: LIPM, dt: float) -> ConvolutionKernel:
        """The truncated, renormalised kernel for ``model`` at period ``dt`` [s]."""
        return make_kernel(model, dt, self.params)

    def kernel(self, model: LIPM, dt: float) -> np.ndarray:
        """The kernel h[-N..N] this generator uses for ``model`` at ``dt`` [s]."""
        return self.setup(model, dt).weights

    def truncation_length(self, model: LIPM, dt: float) -> int:
        """The half-width N [samples] this generator uses for ``model`` at ``dt`` [s]."""
        return self.setup(model, dt).half_width

    _convolve = staticmethod(convolve_direct)
    _online = OnlineDirectSum

    def compute(
        self, reference: ZmpReference, model: LIPM, prepared: ConvolutionKernel
    ) -> CoMStates:
        """CoM on every sample of ``reference`` (Eq. 4 over the padded reference)."""
        _check_prepared(reference, prepared)
        padded = pad_reference(reference.zmp, reference.start, reference.end, prepared.half_width)
        return com_states(self._convolve(padded, prepared), reference.dt, model)

    def session(
        self, reference: ZmpReference, model: LIPM, prepared: ConvolutionKernel
    ) -> ConvolutionSession:
        """One sample per tick with the online filter (:class:`ConvolutionSession`); open loop:
        a step with a measured state raises :class:`~zmpbench.errors.CapabilityError`."""
        _check_prepared(reference, prepared)
        return ConvolutionSession(self.name, self._online, prepared, reference, model)

    def compute_online(
        self, reference: ZmpReference, model: LIPM, prepared: ConvolutionKernel
    ) -> CoMStates:
        """Tick by tick: at tick k the controller receives reference sample k + N (N ahead).

        The first N samples are fed before tick 0; samples past the end are the standing
        ``reference.end``. Derivatives are central differences of the CoM samples afterwards.
        It is the filter of :meth:`session` run over the whole reference.
        """
        session = self.session(reference, model, prepared)
        session.advance(len(reference) - 1)
        return com_states(session.com, reference.dt, model)


class RecursiveConvolutionSum(ConvolutionSum):
    """Kim's recursive form of Eq. 4: a causal and an anti-causal first-order recursion.

    Offline: two ``scipy.signal.lfilter`` passes (forward, backward), O(1) work per sample,
    reproducing the truncated sum exactly (the ``r^(N+1)``-delayed terms are subtracted). Online:
    :class:`OnlineRecursiveSum`, amortised O(1) per tick and numerically stable.
    """

    name = "convolution_sum_recursive"
    Params = ConvolutionSumParams

    _convolve = staticmethod(convolve_recursive)
    _online = OnlineRecursiveSum


def _check_prepared(reference: ZmpReference, prepared: ConvolutionKernel) -> None:
    if not isinstance(prepared, ConvolutionKernel):
        raise ValidationError(
            "prepared", type(prepared).__name__, "the ConvolutionKernel of setup()"
        )
    if not math.isclose(prepared.dt, reference.dt, rel_tol=1e-12):
        raise ValidationError(
            "reference.dt", reference.dt, f"the period the kernel was built for, {prepared.dt:g} s"
        )
