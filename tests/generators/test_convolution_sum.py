"""The convolution-sum generators (Kim 2007; seed paper Sec. II-A, Eqs. 3-4, Sec. IV)."""

from __future__ import annotations

import math

import numpy as np
import pytest

import zmpbench
from generators.convolution_sum import (
    ConvolutionSumParams,
    convolve_direct,
    convolve_recursive,
    kernel,
    kernel_ratio,
    make_kernel,
    pad_reference,
    tail_mass,
    truncation_length,
)
from zmpbench import (
    LIPM,
    Footstep,
    FootstepPlan,
    ParameterError,
    ZmpReference,
    zmp_reference,
)
from zmpbench.lipm import derivatives_from_positions

NAMES = ("convolution_sum", "convolution_sum_recursive")
KINDS = ("discrete", "continuous")
TRUNCATIONS = ("tolerance", "paper", "5tau", 1, 7)
H_PAPER = 0.313  # HOAP-2 CoM height of the seed paper, Sec. II-C [m]


def _random_plan(rng: np.random.Generator) -> FootstepPlan:
    """A straight walk with random steps, or a hand-built plan with random footsteps and timing."""
    if rng.random() < 0.5:
        T = rng.uniform(0.6, 1.6)
        return FootstepPlan.straight_walk(
            int(rng.integers(3, 9)),
            rng.uniform(-0.05, 0.12),
            rng.uniform(0.06, 0.12),
            T,
            rng.uniform(0.1, 0.3) * T,
            first_swing=str(rng.choice(["left", "right"])),
            initial_rest=rng.uniform(0.2, 1.0),
            final_rest=rng.uniform(0.5, 1.5),
        )
    n = int(rng.integers(3, 8))
    feet = ["left", "right"] if rng.random() < 0.5 else ["right", "left"]
    side = {"left": 1.0, "right": -1.0}
    steps, x = [], 0.0
    for i in range(n + 2):
        f = feet[i % 2]
        if i >= 2:
            x += rng.uniform(0.0, 0.12)
        y = side[f] * rng.uniform(0.03, 0.06)
        steps.append(Footstep(f, (x, y, 0.0), yaw=rng.uniform(-0.2, 0.2)))
    return FootstepPlan(
        footsteps=tuple(steps),
        ssp_durations=tuple(rng.uniform(0.4, 1.2, n)),
        dsp_durations=tuple(rng.uniform(0.05, 0.3, n + 1)),
        initial_rest=rng.uniform(0.0, 0.8),
        final_rest=rng.uniform(0.0, 1.2),
    )


def _random_case(seed: int) -> tuple[ZmpReference, LIPM]:
    rng = np.random.default_rng(seed)
    dt = float(rng.choice([0.005, 0.01, 0.02, 0.05]))
    shape = str(rng.choice(["switch", "linear", "cosine", "quintic"]))
    ref = zmp_reference(_random_plan(rng), dt, shape)
    return ref, LIPM(float(rng.uniform(0.2, 0.35)))


def _discrete_model_residual(h: np.ndarray, model: LIPM, dt: float) -> np.ndarray:
    """g = M h - delta, M the central-difference ZMP model of Eq. 1 (zero-extended kernel)."""
    padded = np.concatenate([[0.0, 0.0], h, [0.0, 0.0]])
    a = (model.omega * dt) ** 2
    mh = padded[1:-1] - (padded[2:] - 2.0 * padded[1:-1] + padded[:-2]) / a
    mh[mh.size // 2] -= 1.0
    return mh


# -- the kernel --------------------------------------------------------------------------------


@pytest.mark.parametrize("dt", [0.005, 0.05])
@pytest.mark.parametrize("truncation", TRUNCATIONS)
@pytest.mark.parametrize("kind", KINDS)
def test_kernel_unit_sum_symmetric_and_h0(kind, truncation, dt):
    """Sum h = 1 after truncation (notes: unit DC gain), h symmetric, h[k+1]/h[k] = r, and r, h0
    match the notes' formulas: discrete r + 1/r = 2 + (lambda T)^2, h0 = (1 - r)/(1 + r);
    continuous r = exp(-lambda T), h0 = tanh(lambda T / 2)."""
    model = LIPM(H_PAPER)
    k = make_kernel(model, dt, ConvolutionSumParams(kernel=kind, truncation=truncation))
    h, n = k.weights, k.half_width
    assert h.shape == (2 * n + 1,)
    assert abs(h.sum() - 1.0) < 1e-12
    np.testing.assert_array_equal(h, h[::-1])
    np.testing.assert_allclose(h[n + 1 :] / h[n:-1], k.ratio, rtol=1e-12)
    lt = model.omega * dt
    if kind == "discrete":
        assert k.ratio + 1.0 / k.ratio == pytest.approx(2.0 + lt**2, rel=1e-14)
        assert k.h0 == pytest.approx((1.0 - k.ratio) / (1.0 + k.ratio), rel=1e-14)
    else:
        assert k.ratio == pytest.approx(math.exp(-lt), rel=1e-14)
        assert k.h0 == pytest.approx(math.tanh(lt / 2.0), rel=1e-12)
    # Renormalisation: the centre tap is h0 divided by the kept mass.
    assert h[n] == pytest.approx(k.h0 / (1.0 - k.tail_mass), rel=1e-12)


@pytest.mark.parametrize("kind", KINDS)
@pytest.mark.parametrize("tol", [1e-3, 1e-9, 1e-14])
@pytest.mark.parametrize("dt", [0.005, 0.02, 0.05])
def test_tolerance_truncation_is_the_smallest_N(kind, tol, dt):
    """N is the smallest half-width whose discarded tail is <= tail_tolerance; the tail-mass
    formula 2 r^(N+1)/(1+r) equals the summed taps |k| > N of the untruncated kernel."""
    model = LIPM(H_PAPER)
    n = truncation_length(model, dt, "tolerance", tol, kind)
    r = kernel_ratio(model, dt, kind)
    assert tail_mass(r, n) <= tol < tail_mass(r, n - 1)
    h0 = (1.0 - r) / (1.0 + r)
    j = np.arange(n + 1, n + 1 + int(80.0 / -math.log(r)))  # until r^j < e^-80
    assert tail_mass(r, n) == pytest.approx(2.0 * h0 * np.sum(r**j), rel=1e-9)


def test_paper_truncations_sec_iv():
    """Seed paper Sec. IV: lambda = 5.596, tau = 0.179 s, T = 50 ms, truncated at 5 tau, "which
    corresponds to approximately N = 30 samples". 5 tau / T is 17.9, so the 5 tau rule gives 18;
    "paper" keeps the printed 30."""
    for g in (9.8066, 9.8):  # the paper mixes the two (see tests/core/test_lipm.py)
        model = LIPM(H_PAPER, g)
        assert truncation_length(model, 0.05, "5tau") == 18
        assert truncation_length(model, 0.05, "paper") == 30
        gen = zmpbench.get_generator("convolution_sum", truncation="5tau")
        assert gen.truncation_length(model, 0.05) == 18
        assert gen.kernel(model, 0.05).size == 2 * 18 + 1


def test_kernel_function_matches_generator():
    """kernel(model, dt, **params) is the array the generator convolves with."""
    model = LIPM(0.25)
    h = kernel(model, 0.01, kernel="continuous", truncation=40)
    gen = zmpbench.get_generator("convolution_sum_recursive", kernel="continuous", truncation=40)
    np.testing.assert_array_equal(h, gen.kernel(model, 0.01))
    assert gen.truncation_length(model, 0.01) == 40 == (h.size - 1) // 2


# -- inversion of the model --------------------------------------------------------------------


@pytest.mark.parametrize("truncation", ["tolerance", "5tau"])
@pytest.mark.parametrize("seed", range(6))
def test_discrete_kernel_round_trip(seed, truncation):
    """CoM -> ZMP through the central-difference model (LIPM.zmp_from_samples) gives back the
    reference. Truncating the exact inverse leaves g = M h - delta with sum 0 and
    ||g||_1 = 4 h[0] r^N / (lambda T)^2, so |error| <= ||g||_1 / 2 * range(zmp)."""
    ref, model = _random_case(seed)
    gen = zmpbench.get_generator("convolution_sum", truncation=truncation)
    traj = gen.generate(ref, model)
    k = gen.setup(model, ref.dt)
    a = (model.omega * ref.dt) ** 2
    half_g1 = 2.0 * k.scale * k.ratio**k.half_width / a
    rounding = 1e-15 * k.weights.size / a  # second differences of 2N + 3 taps
    assert 0.5 * np.abs(_discrete_model_residual(k.weights, model, ref.dt)).sum() == pytest.approx(
        half_g1, rel=1e-9, abs=rounding
    )
    span = np.ptp(ref.zmp, axis=0)
    err = np.abs(model.zmp_from_samples(traj.com, ref.dt) - ref.zmp)[1:-1]
    assert np.all(err <= half_g1 * span + 1e-12)
    if truncation == "tolerance":  # the default is exact for any practical purpose
        assert np.max(err) < 1e-7


@pytest.mark.parametrize("seed", range(3))
def test_continuous_kernel_round_trip_is_second_order(seed):
    """The sampled continuous solution (h0 = tanh(lambda T/2)) misses the central-difference
    model by beta (1 - h0) times the range, beta = (2 cosh(lambda T) - 2)/(lambda T)^2 - 1
    ~ (lambda T)^2 / 12 (half the l1 norm of M h - delta for the untruncated kernel; truncation
    adds boundary taps of order 2 h[0] r^N / (lambda T)^2)."""
    ref, model = _random_case(100 + seed)
    traj = zmpbench.get_generator("convolution_sum", kernel="continuous").generate(ref, model)
    k = make_kernel(model, ref.dt, ConvolutionSumParams(kernel="continuous"))
    lt = model.omega * ref.dt
    beta = (2.0 * math.cosh(lt) - 2.0) / lt**2 - 1.0
    half_g1 = 0.5 * np.abs(_discrete_model_residual(k.weights, model, ref.dt)).sum()
    truncation = 4.0 * k.scale * k.ratio**k.half_width / lt**2 + 1e-15 * k.weights.size / lt**2
    assert half_g1 == pytest.approx(beta * (1.0 - k.h0), rel=1e-9, abs=truncation)
    err = np.abs(traj.zmp - ref.zmp)[1:-1]
    assert np.all(err <= half_g1 * np.ptp(ref.zmp, axis=0) + 1e-12)


@pytest.mark.parametrize("name", NAMES)
@pytest.mark.parametrize("kind", KINDS)
@pytest.mark.parametrize("online", [False, True])
def test_constant_zmp_gives_constant_com(name, kind, online):
    """Unit DC gain (notes, Eq. 3): a ZMP standing still keeps the CoM above it, at rest."""
    ref = ZmpReference.from_samples(np.tile([0.031, -0.042], (200, 1)), 0.01)
    traj = zmpbench.get_generator(name, kernel=kind).generate(ref, LIPM(0.3), online=online)
    np.testing.assert_allclose(traj.com, ref.zmp, atol=1e-13)
    np.testing.assert_allclose(traj.com_velocity, 0.0, atol=1e-10)


def test_states_are_the_central_difference_model():
    """Velocity/acceleration/jerk are derivatives_from_positions of the CoM and the model ZMP is
    LIPM.zmp_from_samples: the model the discrete kernel inverts."""
    ref, model = _random_case(7)
    traj = zmpbench.get_generator("convolution_sum_recursive").generate(ref, model)
    for got, want in zip(
        (traj.com_velocity, traj.com_acceleration, traj.com_jerk),
        derivatives_from_positions(traj.com, ref.dt),
        strict=True,
    ):
        np.testing.assert_array_equal(got, want)
    np.testing.assert_array_equal(traj.zmp, model.zmp_from_samples(traj.com, ref.dt))


# -- direct vs recursive, truncation, online ---------------------------------------------------


@pytest.mark.parametrize("kind", KINDS)
@pytest.mark.parametrize("truncation", ["tolerance", "paper", "5tau", 3])
def test_recursive_impulse_response_is_the_truncated_kernel(kind, truncation):
    """Kim's recursion with the r^(N+1)-delayed terms subtracted has exactly the truncated
    kernel as impulse response (not the infinite exponential)."""
    k = make_kernel(LIPM(0.28), 0.01, ConvolutionSumParams(kernel=kind, truncation=truncation))
    n = k.half_width
    impulse = np.zeros((4 * n + 1, 1))
    impulse[2 * n] = 1.0
    padded = pad_reference(impulse, [0.0], [0.0], n)
    resp = convolve_recursive(padded, k)[:, 0]
    np.testing.assert_allclose(resp[n : 3 * n + 1], k.weights, rtol=1e-9, atol=1e-15)
    np.testing.assert_allclose(resp[:n], 0.0, atol=1e-15)
    np.testing.assert_allclose(resp[3 * n + 1 :], 0.0, atol=1e-15)


@pytest.mark.parametrize("kind", KINDS)
@pytest.mark.parametrize("truncation", ["tolerance", "paper", "5tau"])
@pytest.mark.parametrize("seed", range(4))
def test_direct_and_recursive_agree(seed, truncation, kind):
    """Both forms compute the same truncated Eq. 4. The requirement is agreement within the
    truncation error (tail mass x ZMP range); since the recursion subtracts the r^(N+1)-delayed
    terms they agree to round-off, so the stricter bound 1e-12 m is asserted."""
    ref, model = _random_case(200 + seed)
    params = {"kernel": kind, "truncation": truncation}
    a = zmpbench.get_generator("convolution_sum", **params).generate(ref, model)
    b = zmpbench.get_generator("convolution_sum_recursive", **params).generate(ref, model)
    np.testing.assert_allclose(a.com, b.com, rtol=0, atol=1e-12)


@pytest.mark.parametrize("kind", KINDS)
@pytest.mark.parametrize("seed", range(3))
def test_truncation_error_bounded_by_tail_mass(seed, kind):
    """Truncating at +-N and renormalising changes the kernel by 2 eps in l1 (eps the tail mass)
    with zero sum, so the CoM moves by at most eps x range(zmp) from the untruncated sum."""
    ref, model = _random_case(300 + seed)
    span = np.ptp(ref.zmp, axis=0)
    full = make_kernel(model, ref.dt, ConvolutionSumParams(kernel=kind, tail_tolerance=1e-15))
    x_full = convolve_recursive(pad_reference(ref.zmp, ref.start, ref.end, full.half_width), full)
    for truncation in ("paper", "5tau", 5):
        k = make_kernel(model, ref.dt, ConvolutionSumParams(kernel=kind, truncation=truncation))
        x = convolve_direct(pad_reference(ref.zmp, ref.start, ref.end, k.half_width), k)
        assert np.all(np.abs(x - x_full) <= (k.tail_mass + full.tail_mass) * span + 1e-12)


@pytest.mark.parametrize("name", NAMES)
@pytest.mark.parametrize("kind", KINDS)
def test_online_equals_offline_on_long_walk(name, kind):
    """Tick by tick (reference N samples ahead) equals the offline sum to 1e-9 m over 100 steps
    (15,000 ticks). A forward-slid anti-causal recursion divides by r each tick and would be
    off by r^-15000 here; the block scheme only multiplies by r."""
    plan = FootstepPlan.straight_walk(100, 0.1, 0.08, 1.5, 0.2)
    ref = zmp_reference(plan, 0.01)
    gen = zmpbench.get_generator(name, kernel=kind)
    off = gen.generate(ref, LIPM(H_PAPER))
    on = gen.generate(ref, LIPM(H_PAPER), online=True)
    assert on.online and len(ref) > 15_000
    np.testing.assert_allclose(on.com, off.com, rtol=0, atol=1e-9)


@pytest.mark.parametrize("name", NAMES)
@pytest.mark.parametrize("truncation", [1, 2, "5tau", 500])
def test_online_equals_offline_edge_cases(name, truncation):
    """Short kernels (N = 1, 2) and a lookahead longer than the whole reference (N = 500 >
    n = 120) give the offline result too."""
    rng = np.random.default_rng(5)
    ref = ZmpReference.from_samples(np.cumsum(rng.normal(0, 0.01, (120, 2)), axis=0), 0.02)
    gen = zmpbench.get_generator(name, truncation=truncation)
    off = gen.generate(ref, LIPM(0.25))
    on = gen.generate(ref, LIPM(0.25), online=True)
    np.testing.assert_allclose(on.com, off.com, rtol=0, atol=1e-12)


@pytest.mark.parametrize("name", NAMES)
@pytest.mark.parametrize(("truncation", "n"), [(1, 120), (2, 120), (500, 120), (1, 3), (3, 4)])
def test_session_ticks_equal_compute_online_at_the_edges(name, truncation, n):
    """One tick at a time, every row (CoM, central-difference derivatives, model ZMP) is
    compute_online's bit for bit: at the walk's first and last two samples (one-sided
    differences), with short kernels, a lookahead longer than the reference (N = 500 > n) and
    references of 3 and 4 samples; a step with a state is a CapabilityError, ticks run in
    order."""
    rng = np.random.default_rng(7)
    ref = ZmpReference.from_samples(np.cumsum(rng.normal(0, 0.01, (n, 2)), axis=0), 0.02)
    gen, model = zmpbench.get_generator(name, truncation=truncation), LIPM(0.25)
    prep = gen.setup(model, ref.dt)
    session = gen.session(ref, model, prep)
    ticks = zmpbench.CoMStates.concatenate([session.step(k) for k in range(n)])
    on = gen.compute_online(ref, model, prep)
    for f in ("com", "com_velocity", "com_acceleration", "com_jerk", "zmp"):
        np.testing.assert_array_equal(getattr(ticks, f), getattr(on, f), err_msg=f)
    state = zmpbench.CoMState(ref.start, [0.0, 0.0])
    with pytest.raises(zmpbench.CapabilityError, match="replans_from_state"):
        gen.session(ref, model, prep).step(0, state)
    with pytest.raises(ParameterError):
        gen.session(ref, model, prep).step(1)


# -- bad input ---------------------------------------------------------------------------------


@pytest.mark.parametrize("name", NAMES)
@pytest.mark.parametrize(
    ("key", "value"),
    [
        ("kernel", "exact"),
        ("kernel", 3),
        ("truncation", 0),
        ("truncation", -3),
        ("truncation", "foo"),
        ("truncation", 2.5),
        ("truncation", True),
        ("tail_tolerance", 0.0),
        ("tail_tolerance", 1.0),
        ("tail_tolerance", -1e-3),
        ("tail_tolerance", 1.5),
        ("tail_tolerance", float("nan")),
        ("tail_tolerance", "1e-9"),
    ],
)
def test_bad_parameters_raise(name, key, value):
    """Out-of-range parameters raise ParameterError naming the parameter and the bad value."""
    with pytest.raises(ParameterError) as info:
        zmpbench.get_generator(name, **{key: value})
    assert info.value.name == key
    assert repr(value) in str(info.value)


def test_tolerance_too_fine_for_the_period_raises():
    """A tolerance giving an absurd kernel is refused with the value, not silently clipped."""
    gen = zmpbench.get_generator("convolution_sum", tail_tolerance=1e-300)
    with pytest.raises(ParameterError, match=r"1e-300"):
        gen.setup(LIPM(0.3), 1e-5)
