"""Jerk of measured signals by the stated filters (zmpbench.sim.signals)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from zmpbench import ParameterError, ValidationError
from zmpbench.sim.signals import JerkFilter, com_jerk

DT = 0.001
T = np.arange(0.0, 4.0, DT)
INTERIOR = slice(500, -500)  # away from the filters' edge effects


@pytest.mark.parametrize("jf", [JerkFilter(), JerkFilter("butterworth"), JerkFilter("difference")])
def test_cubic_jerk_recovered(jf):
    """x = 0.3 t^3 - t has the constant jerk 1.8 m/s^3 (1e-4 relative: round-off of dt^-3; 1e-3 Butterworth)."""
    x = 0.3 * T**3 - T
    j = jf.jerk(x, DT)
    inner = slice(1000, -1000) if jf.method == "butterworth" else INTERIOR  # 1 s edge transient
    np.testing.assert_allclose(j[inner], 1.8, rtol=1e-3 if jf.method == "butterworth" else 1e-4)


@pytest.mark.parametrize("jf", [JerkFilter(), JerkFilter("butterworth")])
def test_sinusoid_jerk_recovered(jf):
    """x = A sin(2 pi f t), f = 0.67 Hz (the step rate): jerk -A (2 pi f)^3 cos, within 1 %."""
    a, f = 0.04, 1.0 / 1.5
    w = 2 * math.pi * f
    x = np.column_stack([a * np.sin(w * T), a * np.cos(w * T)])
    j = jf.jerk(x, DT)
    exact = np.column_stack([-a * w**3 * np.cos(w * T), a * w**3 * np.sin(w * T)])
    err = np.abs(j - exact)[INTERIOR].max()
    assert err <= 0.01 * a * w**3


def test_savgol_rejects_high_frequency_noise():
    """Noise of 0.1 mm at 1 kHz: the raw triple difference is > 100x noisier than the default filter."""
    rng = np.random.default_rng(0)
    x = 1e-4 * rng.normal(size=T.size)
    raw = np.std(JerkFilter("difference").jerk(x, DT))
    filt = np.std(com_jerk(x, DT))
    assert raw > 100 * filt


def test_bad_settings_rejected():
    """Unknown methods, too short series and cut-offs above Nyquist raise naming the value."""
    with pytest.raises(ParameterError, match="jerk_filter.method = 'spline'"):
        JerkFilter("spline")
    with pytest.raises(ValidationError, match=r"len\(x\) = 50"):
        JerkFilter().jerk(np.zeros(50), DT)
    with pytest.raises(ParameterError, match="cutoff_hz = 600"):
        JerkFilter("butterworth", cutoff_hz=600).jerk(np.zeros(1000), DT)
    assert JerkFilter().window_samples(DT) == 101
