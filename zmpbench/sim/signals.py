"""Processing of measured signals: the CoM jerk of a simulated walk.

The measured CoM comes from the links' states every physics step (1 kHz by default). Its third
derivative amplifies the high-frequency content (foot impacts, servo chatter) by ``(2 pi f)^3``,
so a raw triple difference is meaningless; the paper's Fig. 9 is noisy and does not say how it
filtered. The method used here is stated and selectable:

* ``"savgol"`` (default): Savitzky-Golay differentiation (``scipy.signal.savgol_filter`` with
  ``deriv=3``): a least-squares polynomial of degree ``polyorder`` (3) fitted over a centred window
  of ``window_s`` seconds (default 0.101 s = 101 samples at 1 kHz), differentiated three times.
  It is exact for polynomials up to ``polyorder``; a sinusoid of frequency ``f`` keeps its jerk
  to within ~1 % while ``f * window_s`` < 0.1, and its -3 dB point is near
  ``f * window_s`` = 0.5 (about 5 Hz for the default).
* ``"butterworth"``: zero-phase Butterworth low-pass (``scipy.signal.butter`` + ``sosfiltfilt``, order
  ``butter_order`` and cut-off ``cutoff_hz``, default 4th order at 5 Hz; odd extension over three
  cut-off periods at the ends), then three central differences (``numpy.gradient``).
* ``"difference"``: three central differences without a filter (for comparison only).

Both filters are acausal (centred); they are analysis tools, not part of the controller.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.signal import butter, savgol_filter, sosfiltfilt

from zmpbench.checks import integer, positive
from zmpbench.errors import ParameterError, ValidationError

METHODS = ("savgol", "butterworth", "difference")


@dataclass(frozen=True)
class JerkFilter:
    """How the jerk is obtained from sampled positions (module docstring).

    Attributes:
        method: ``"savgol"``, ``"butterworth"`` or ``"difference"``.
        window_s: Savitzky-Golay window length [s]; rounded to an odd number of samples.
        polyorder: Savitzky-Golay polynomial degree, >= 3.
        cutoff_hz: Butterworth cut-off frequency [Hz].
        butter_order: Butterworth order, >= 1.
    """

    method: str = "savgol"
    window_s: float = 0.101
    polyorder: int = 3
    cutoff_hz: float = 5.0
    butter_order: int = 4

    def __post_init__(self) -> None:
        if self.method not in METHODS:
            raise ParameterError("jerk_filter.method", self.method, f"one of {list(METHODS)}")
        positive("jerk_filter.window_s", self.window_s, ParameterError)
        integer("jerk_filter.polyorder", self.polyorder, 3, 10, ParameterError)
        positive("jerk_filter.cutoff_hz", self.cutoff_hz, ParameterError)
        integer("jerk_filter.butter_order", self.butter_order, 1, 10, ParameterError)

    def window_samples(self, dt: float) -> int:
        """Savitzky-Golay window in samples for period ``dt`` [s]: odd, > polyorder."""
        n = int(round(self.window_s / positive("dt", dt)))
        n += 1 - n % 2
        if n <= self.polyorder:
            raise ParameterError(
                "jerk_filter.window_s",
                self.window_s,
                f"a window of more than {self.polyorder} samples of {dt:g} s",
            )
        return n

    def describe(self, dt: float) -> str:
        """One line stating the method and its settings, for figures and JSON."""
        if self.method == "savgol":
            n = self.window_samples(dt)
            return f"Savitzky-Golay deriv=3, polyorder={self.polyorder}, window {n} samples ({n * dt:.3f} s)"
        if self.method == "butterworth":
            return (
                f"zero-phase Butterworth order {self.butter_order}, cut-off {self.cutoff_hz:g} Hz, "
                "then central differences"
            )
        return "central differences, no filter"

    def jerk(self, x: np.ndarray, dt: float) -> np.ndarray:
        """Third time derivative of ``x`` (n,) or (n, k) sampled every ``dt`` [s], along axis 0.

        Units: those of ``x`` per s^3. Raises :class:`ValidationError` if ``x`` is shorter than the
        filter needs or not finite.
        """
        dt = positive("dt", dt)
        a = np.asarray(x, dtype=float)
        if a.ndim not in (1, 2) or not np.all(np.isfinite(a)):
            raise ValidationError(
                "x", f"array of shape {a.shape}", "finite samples, (n,) or (n, k)"
            )
        n = a.shape[0]
        if self.method == "savgol":
            w = self.window_samples(dt)
            if n < w:
                raise ValidationError("len(x)", n, f">= the window of {w} samples")
            return savgol_filter(a, w, self.polyorder, deriv=3, delta=dt, axis=0, mode="interp")
        if n < 4:
            raise ValidationError("len(x)", n, ">= 4 samples")
        if self.method == "butterworth":
            nyq = 0.5 / dt
            if self.cutoff_hz >= nyq:
                raise ParameterError(
                    "jerk_filter.cutoff_hz", self.cutoff_hz, f"a frequency below Nyquist {nyq:g} Hz"
                )
            sos = butter(self.butter_order, self.cutoff_hz, fs=1.0 / dt, output="sos")
            pad = 3 * (2 * len(sos) + 1)
            if n <= pad:
                raise ValidationError("len(x)", n, f"> {pad} samples for the zero-phase filter")
            # odd extension over three cut-off periods, so the start-up transient stays outside
            padlen = min(n - 1, max(pad, int(round(3.0 / (self.cutoff_hz * dt)))))
            a = sosfiltfilt(sos, a, axis=0, padlen=padlen)
        v = np.gradient(a, dt, axis=0)
        acc = np.gradient(v, dt, axis=0)
        return np.gradient(acc, dt, axis=0)


def com_jerk(com: np.ndarray, dt: float, jerk_filter: JerkFilter | None = None) -> np.ndarray:
    """Jerk [m/s^3] of a measured CoM (n, k) [m] sampled every ``dt`` [s], by ``jerk_filter``."""
    return (jerk_filter or JerkFilter()).jerk(com, dt)
