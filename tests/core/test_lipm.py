"""LIPM and the cart-table model (seed paper Eqs. 1-3; Kajita 2003 Eq. 7)."""

from __future__ import annotations

import numpy as np
import pytest

from zmpbench import LIPM, ValidationError


def test_lambda_matches_paper_values():
    """Seed paper Sec. IV: H = 0.313 m gives lambda = 5.596 1/s, tau = 0.179 s; Figs. 2-3: l = 1 m
    gives 3.1315 (with g = 9.8066).

    The paper's 5.596 is sqrt(9.8 / 0.313); with its own g = 9.8066 the value is 5.5974: the
    paper mixed the two gravities, and this test records which gives which.
    """
    assert LIPM(0.313, 9.8).omega == pytest.approx(5.596, abs=5e-4)
    assert LIPM(0.313, 9.8066).omega == pytest.approx(5.5974, abs=5e-5)
    assert LIPM(0.313, 9.8066).time_constant == pytest.approx(0.179, abs=5e-4)
    assert LIPM(1.0, 9.8066).omega == pytest.approx(3.1315, abs=5e-5)


def test_zmp_of_exponential_com_is_zero():
    """x = cosh(lambda t) is a free LIPM motion over a ZMP fixed at 0 (Eq. 1)."""
    m = LIPM(0.25)
    t = np.linspace(0, 1, 101)
    x = np.cosh(m.omega * t)
    acc = m.omega**2 * x
    np.testing.assert_allclose(m.zmp(x, acc), 0.0, atol=1e-12)


def test_discrete_model_round_trip_on_polynomial():
    """Central second difference is exact on a quadratic: ZMP = x - (H/g) * 2a."""
    m = LIPM(0.3)
    dt = 0.01
    t = np.arange(50) * dt
    x = 0.5 + 0.2 * t + 1.5 * t**2
    zmp = m.zmp_from_samples(x, dt)
    np.testing.assert_allclose(zmp, x - 3.0 / m.omega**2, atol=1e-9)


def test_cart_table_integrates_constant_jerk_exactly():
    """A jerk held constant gives the cubic x = j t^3 / 6 sample by sample."""
    m = LIPM(0.814, 9.8)
    ct = m.cart_table(0.005)
    X = np.zeros((3, 1))
    j = 2.0
    for _ in range(200):
        X = ct.A @ X + ct.B * j
    t = 200 * 0.005
    np.testing.assert_allclose(X[:, 0], [j * t**3 / 6, j * t**2 / 2, j * t], rtol=1e-12)
    assert ct.C[0, 2] == pytest.approx(-0.814 / 9.8)


@pytest.mark.parametrize("h", [0.0, -0.3, float("nan"), float("inf"), "abc"])
def test_bad_com_height_raises(h):
    with pytest.raises(ValidationError, match="com_height"):
        LIPM(h)


def test_bad_dt_raises():
    with pytest.raises(ValidationError, match=r"dt = -0\.01.*positive"):
        LIPM(0.3).cart_table(-0.01)
