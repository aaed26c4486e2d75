"""Kajita 2003 preview control: published gains, online == offline, rest, model round trip."""

from __future__ import annotations

import numpy as np
import pytest

from generators.preview_control import PreviewControl, preview_gains
from zmpbench import LIPM, FootstepPlan, ParameterError, ZmpReference, zmp_reference

H = 0.23  # HOAP-2 walking CoM height order [m]


@pytest.fixture(scope="module")
def kajita_gains():
    """Kajita's setting: dt = 5 ms, z_c = 0.814 m, g = 9.8, Q_e = 1, R = 1e-6, 1.6 s preview."""
    return PreviewControl().gains(LIPM(0.814, gravity=9.8), 0.005)


def _walk(dt: float, n_steps: int = 3) -> ZmpReference:
    plan = FootstepPlan.straight_walk(n_steps, 0.08, 0.078, 1.0, 0.2, final_rest=2.0)
    return zmp_reference(plan, dt)


def test_gains_match_kajita_2003(kajita_gains):
    """G_i and the preview gains match Kajita et al. 2003 (values quoted in the paper notes,
    reproduced by many public implementations): G_i = 618.556, -G_p = 618.556, 777.45, 952.24,
    1082.22, 1155.16, ..., peak near 1181, about 5.04 at 1.6 s."""
    g = kajita_gains
    assert g.G_i == pytest.approx(618.556, abs=1e-3)
    np.testing.assert_allclose(
        -g.G_p[:5], [618.556, 777.45, 952.24, 1082.22, 1155.16], rtol=0, atol=6e-3
    )
    assert np.max(-g.G_p) == pytest.approx(1181.0, abs=0.5)
    assert g.n_preview == 320  # 1.6 s at 5 ms: G_p[319] is 1.6 s ahead
    assert -g.G_p[-1] == pytest.approx(5.04, abs=5e-3)


def test_sign_convention(kajita_gains):
    """Kajita's Eq. 14 sign convention: G_i > 0 and the first preview gain is -G_i."""
    assert kajita_gains.G_i > 0
    assert kajita_gains.G_p[0] == pytest.approx(-kajita_gains.G_i, rel=1e-12)
    assert kajita_gains.G_x.shape == (1, 3)


def test_closed_loop_is_stable(kajita_gains):
    """The summed law's closed loop has spectral radius < 1."""
    assert np.max(np.abs(np.linalg.eigvals(kajita_gains.closed_loop))) < 1.0


def test_online_equals_offline():
    """The per-tick controller and the vectorised offline computation agree to 1e-9."""
    ref = _walk(0.01)
    gen, model = PreviewControl(), LIPM(H)
    prep = gen.setup(model, ref.dt)
    off = gen.compute(ref, model, prep)
    on = gen.compute_online(ref, model, prep)
    np.testing.assert_allclose(on.com, off.com, rtol=0, atol=1e-9)
    np.testing.assert_allclose(on.com_velocity, off.com_velocity, rtol=0, atol=1e-9)
    np.testing.assert_allclose(on.zmp, off.zmp, rtol=0, atol=1e-9)
    np.testing.assert_allclose(on.com_jerk, off.com_jerk, rtol=1e-9, atol=1e-8)


def test_states_follow_the_cart_table():
    """Round trip: X[k+1] = A X[k] + B u[k] (Kajita 2003, Eq. 7) and zmp = x - (H/g) x''."""
    ref = _walk(0.01)
    model = LIPM(H)
    tr = PreviewControl().generate(ref, model)
    ct = model.cart_table(ref.dt)
    X = np.stack([tr.com, tr.com_velocity, tr.com_acceleration], axis=1)  # (n, 3, 2)
    pred = np.einsum("ij,njd->nid", ct.A, X[:-1]) + ct.B[None, :, :] * tr.com_jerk[:-1, None, :]
    np.testing.assert_allclose(pred, X[1:], rtol=0, atol=1e-12)
    np.testing.assert_allclose(tr.zmp, model.zmp(tr.com, tr.com_acceleration), atol=1e-12)


def test_com_comes_to_rest_over_final_support_point():
    """After the final rest the CoM stands above the final stance midpoint."""
    ref = _walk(0.01)
    tr = PreviewControl().generate(ref, LIPM(H))
    np.testing.assert_allclose(tr.com[-1], ref.plan.support_points()[-1], atol=1e-4)
    assert np.max(np.abs(tr.com_velocity[-1])) < 1e-3


def test_translation_invariant():
    """Shifting the reference shifts the CoM by the same amount (standing is an equilibrium)."""
    ref = _walk(0.02)
    moved = ZmpReference.from_samples(ref.zmp + np.array([1.5, -0.7]), ref.dt)
    base = ZmpReference.from_samples(ref.zmp, ref.dt)
    a = PreviewControl().generate(base, LIPM(H))
    b = PreviewControl().generate(moved, LIPM(H))
    np.testing.assert_allclose(b.com - a.com, np.broadcast_to([1.5, -0.7], a.com.shape), atol=1e-9)


def test_preview_gains_function_equals_method():
    g1 = preview_gains(LIPM(H), 0.01)
    g2 = PreviewControl().gains(LIPM(H), 0.01)
    np.testing.assert_array_equal(g1.G_p, g2.G_p)


@pytest.mark.parametrize(
    ("name", "value", "accepted"),
    [
        ("zmp_weight", 0.0, "> 0"),
        ("input_weight", -1e-6, "> 0"),
        ("state_weight", -1.0, ">= 0"),
        ("preview_time", 0.0, "(0, 60] s"),
        ("preview_time", float("nan"), "finite"),
    ],
)
def test_bad_parameters(name, value, accepted):
    with pytest.raises(ParameterError, match=rf"preview_control\.{name} = .*{value!r}.*") as exc:
        PreviewControl(**{name: value})
    assert accepted in str(exc.value)


def test_preview_shorter_than_one_period():
    with pytest.raises(ParameterError, match="one period"):
        PreviewControl(preview_time=0.001).setup(LIPM(H), 0.01)
