"""Seed paper Figs. 2-3: the numbers drawn (analysis.paper) and the scripts that draw them."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from analysis.paper import (
    fig2_response,
    fig3_response,
    paper_model,
    ramp_duration_from_jerk_bound,
    ramp_reference,
    step_reference,
)
from paper_repro import fig2, fig3
from zmpbench import JerkBoundError, ValidationError


@pytest.fixture(scope="module")
def responses():
    return fig2_response(), fig3_response()


def test_paper_model_matches_the_captions():
    """Captions of Figs. 2-3: l = 1 m, lambda = sqrt(|g| / l) = 3.1315 1/s."""
    assert paper_model().omega == pytest.approx(3.1315, abs=5e-5)


def test_ramp_cuts_the_jerk_far_below_the_step(responses):
    """Seed paper Sec. II-C: the gradually rising reference 'reduces the jerk significantly'
    (Fig. 3 vs Fig. 2); here by more than a factor of 10."""
    step, ramp = responses
    assert ramp.metrics["max_abs_jerk_m_s3"] * 10 < step.metrics["max_abs_jerk_m_s3"]
    assert ramp.metrics["jerk_reduction_factor"] == pytest.approx(
        step.metrics["max_abs_jerk_m_s3"] / ramp.metrics["max_abs_jerk_m_s3"]
    )


def test_ramp_meets_its_jerk_bound_and_speed_assumption(responses):
    """Eqs. 8-9: with max |CoM speed| below the assumed value, |jerk| stays within the bound."""
    _, ramp = responses
    p, m = ramp.parameters, ramp.metrics
    assert m["peak_com_speed_m_s"] <= p["design_max_com_speed_m_s"]
    assert m["max_abs_jerk_m_s3"] <= p["design_max_jerk_m_s3"]


def test_step_jerk_is_the_acceleration_jump_over_two_samples(responses):
    """LIPM (Eq. 1): across the step the acceleration jumps by lambda^2 * height (from
    +lambda^2 h/2 to -lambda^2 h/2); the central-difference jerk is that jump over 2 T_s."""
    step, _ = responses
    lam2 = paper_model().omega ** 2
    expected = lam2 * 0.1 / (2 * 0.01)
    assert step.metrics["max_abs_jerk_m_s3"] == pytest.approx(expected, rel=0.05)
    assert step.metrics["max_abs_acc_m_s2"] == pytest.approx(lam2 * 0.1 / 2, rel=0.03)


@pytest.mark.parametrize("which", [0, 1])
def test_com_ends_at_the_step_height_and_tracks(responses, which):
    """The CoM settles at the final ZMP (unit DC gain of the kernel, paper notes on Eq. 3); after
    3 s the acausal response e^{-lambda t} h/2 leaves < 1e-4 m; the model ZMP tracks the
    reference within 1e-4 m (the convolution sum inverts its model)."""
    r = responses[which]
    assert r.com[-1] == pytest.approx(0.1, abs=1e-4)
    assert r.metrics["com_final_offset_m"] == pytest.approx(r.com[-1] - 0.1)
    assert r.metrics["zmp_error_max_m"] < 1e-4


def test_step_response_before_the_step_is_the_acausal_exponential(responses):
    """Acausal LIPM solution x(t) = (lambda/2) int e^{-lambda|t-s|} p(s) ds (paper notes, Eq. 3):
    for a step h at t_s, x(t) = (h/2) e^{-lambda (t_s - t)} before it and h - (h/2)
    e^{-lambda (t - t_s)} after. The sampled step takes its new value at t = 2 s, so its
    continuous equivalent switches half a sample earlier, t_s = 2 s - T/2; the discrete kernel
    differs from the continuous one by less than (lambda T)^2 ~ 1e-3."""
    step, _ = responses
    lam, t, ts = paper_model().omega, step.times, 2.0 - 0.005
    before, after = t < 2.0 - 1e-9, t >= 2.0 - 1e-9
    expected = np.where(
        before, 0.05 * np.exp(-lam * (ts - t)), 0.1 - 0.05 * np.exp(-lam * (t - ts))
    )
    np.testing.assert_allclose(step.com[before], expected[before], rtol=5e-4)
    np.testing.assert_allclose(step.com[after], expected[after], rtol=5e-4)


def test_ramp_duration_follows_eq_9_and_11():
    """t = h / ((H/g) j - v): 0.1 / (3/9.8066 - 0.12) = 0.5379 s at l = 1 m."""
    d = ramp_duration_from_jerk_bound(0.1, 3.0, 0.12, paper_model())
    assert d == pytest.approx(0.1 / (3.0 / 9.8066 - 0.12), rel=1e-12)
    with pytest.raises(JerkBoundError, match="max_jerk"):
        ramp_duration_from_jerk_bound(0.1, 1.0, 0.12, paper_model())


def test_references_reject_out_of_window_events():
    """A step or a ramp outside the window is a typed error naming the value."""
    with pytest.raises(ValidationError, match="step_time"):
        step_reference(step_time=6.0)
    with pytest.raises(ValidationError, match="ramp_duration"):
        ramp_reference(ramp_duration=4.5)
    ref = ramp_reference(0.1, 0.5, 2.0)
    assert ref.zmp[0, 0] == 0.0 and ref.zmp[-1, 0] == 0.1
    assert np.max(np.diff(ref.zmp[:, 0])) / ref.dt == pytest.approx(0.1 / 0.5, rel=1e-9)


@pytest.mark.parametrize("module", [fig2, fig3], ids=["fig2", "fig3"])
def test_main_writes_png_svg_json_into_out(module, tmp_path):
    """``main(["--out", DIR])`` writes the three files; the JSON holds the parameters, the
    metrics and the series drawn, consistent with the computing function."""
    paths = module.main(["--out", str(tmp_path)])
    name = module.NAME
    assert sorted(p.name for p in paths) == sorted(f"{name}.{e}" for e in ("png", "svg", "json"))
    assert sorted(p.name for p in tmp_path.iterdir()) == sorted(p.name for p in paths)
    assert (tmp_path / f"{name}.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert b"<svg" in (tmp_path / f"{name}.svg").read_bytes()[:1000]
    data = json.loads((tmp_path / f"{name}.json").read_text())
    assert data["figure"] == name
    for key in ("max_abs_jerk_m_s3", "max_abs_acc_m_s2", "zmp_error_rms_m", "zmp_error_max_m"):
        assert math.isfinite(data["metrics"][key])
    for key in ("dt_s", "com_height_m", "lambda_1_s", "generator", "step_height_m"):
        assert key in data["parameters"]
    s = data["series"]
    n = len(s["time_s"])
    for key in ("zmp_reference_m", "com_m", "com_acceleration_m_s2", "com_jerk_m_s3"):
        assert len(s[key]) == n
    assert max(abs(v) for v in s["com_jerk_m_s3"]) == pytest.approx(
        data["metrics"]["max_abs_jerk_m_s3"]
    )  # 501 samples: not downsampled, the drawn peak is the reported one


def test_json_downsampling_keeps_ends_and_states_stride(responses):
    """Long series are strided to at most max_points (+ the last sample)."""
    data = responses[0].to_json(max_points=100)
    s = data["series"]
    assert s["stride"] == 6 and len(s["time_s"]) <= 101
    assert s["time_s"][0] == 0.0 and s["time_s"][-1] == pytest.approx(5.0)
