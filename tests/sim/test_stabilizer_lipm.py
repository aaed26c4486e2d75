"""Kajita et al. 2010's ZMP feedback with foot damping control (``lipm_tracking``) on HOAP-2:
gains re-derived from hrpsys-base's published defaults, the law's round trip and signs, bad
input."""

from __future__ import annotations

import math

import numpy as np
import pytest

from zmpbench.errors import ParameterError
from zmpbench.robots import get_robot
from zmpbench.sim.estimation import StateEstimate
from zmpbench.sim.settings import WalkSettings
from zmpbench.sim.stabilizer import get_stabilizer, list_stabilizers
from zmpbench.sim.stabilizer_lipm import (
    DAMPING_FACTOR,
    HRPSYS_K1,
    HRPSYS_K2,
    LipmTrackingStabilizer,
    hrpsys_omega,
    scaled_gains,
)

H, G = 0.236, 9.81
KNOT = 0.005
PADS = np.array([[0.04, 0.025], [0.04, -0.025], [-0.04, 0.025], [-0.04, -0.025]])  # FL FR RL RR
LEFT, RIGHT = np.array([0.0, 0.039]), np.array([0.0, -0.039])


def _pads(left_w, right_w):
    """Pad forces (left FL FR RL RR, right ...) and positions (8, 3) of feet at LEFT/RIGHT."""
    pos = np.vstack([np.c_[PADS + LEFT, np.zeros(4)], np.c_[PADS + RIGHT, np.zeros(4)]])
    return np.r_[left_w, right_w].astype(float), pos


def _stabilizer(model_com=lambda t: np.array([0.0, 0.039, H])):
    s = get_stabilizer("lipm_tracking")
    s.bind(H, G)
    s.attach(get_robot(), model_com)
    return s


def _run(s, com_est, forces, positions, knots=40):
    """Knots of a standing command at (0, 0.039) (the left foot: no LIPM acceleration), the
    estimate's CoM ``com_est`` and the given pad readings; returns the last corrected command."""
    cmd = np.array([0.0, 0.039, H])
    f = np.asarray(forces)
    cop = f @ positions[:, :2] / f.sum()
    out = None
    for i in range(knots):
        est = StateEstimate(i * KNOT, np.asarray(com_est), np.zeros(3), cop, (True, True), "x",
                            f, positions)  # fmt: skip
        out = s.correct(i * KNOT, cmd, est)
    return out


def test_registered_and_accepted_by_the_settings():
    assert "lipm_tracking" in list_stabilizers()
    assert isinstance(get_stabilizer("lipm_tracking"), LipmTrackingStabilizer)
    assert WalkSettings().replace({"feedback.stabilizer": "lipm_tracking"})


def test_hrpsys_defaults_are_dcm_feedback_at_omega_3_5():
    """hrpsys' k2 = k1 / omega for a CoM 0.8 m high (the reference robot), to 1e-6 s: the first
    two terms are DCM feedback; the law is kept in units of omega."""
    assert HRPSYS_K2 == pytest.approx(HRPSYS_K1 / hrpsys_omega(), abs=1e-6)


def test_gains_as_derived_for_hoap2():
    robot = get_robot()
    g = scaled_gains(robot.total_mass, H, G)
    omega = math.sqrt(G / H)
    assert g["omega"] == pytest.approx(omega)
    assert g["k1"] == pytest.approx(-1.41429 * 0.9)
    assert g["k3"] == pytest.approx(-0.18 * 0.9)
    assert g["k2"] == pytest.approx(g["k1"] / omega)  # -0.197 s
    # Froude scaling of D = 100 N m s/rad, T = 1.5 s from HRP-2 (58 kg, 0.8 m)
    ref = 58.0 * 9.8 * 0.8 / math.sqrt(9.8 / 0.8)
    scaled = 100.0 * robot.total_mass * G * H / omega / ref
    assert scaled == pytest.approx(1.97, abs=0.01)
    assert g["damping"] == pytest.approx(DAMPING_FACTOR * scaled)
    assert g["time_constant"] == pytest.approx(1.5 * math.sqrt(9.8 / 0.8) / omega)
    # closed loop with the ZMP at p_d: e'' = omega^2 (e + (k1 e + k2 e') / (1 + k3)); its poles
    # are -omega and -omega (|k1| / (1 + k3) - 1)
    k1, k2, k3 = g["k1"], g["k2"], g["k3"]
    poles = np.sort(np.roots([1.0, -(omega**2) * k2 / (1 + k3), -(omega**2) * (1 + k1 / (1 + k3))]))
    assert poles == pytest.approx(sorted([-omega, -omega * (-k1 / (1 + k3) - 1.0)]))
    assert np.all(poles < 0)


def test_zero_error_gives_zero_correction():
    """Estimate = model CoM, sensor ZMP = reference, each foot's pressure at its centre: the
    command passes unchanged and the ankles do not move."""
    s = _stabilizer()
    f, pos = _pads([17.5] * 4, [0.0] * 4)  # the left foot alone, centred
    out = _run(s, [0.0, 0.039, H], f, pos)
    assert out == pytest.approx([0.0, 0.039, H])
    assert s.leg_offsets() == pytest.approx(np.zeros(12), abs=1e-15)


def test_a_com_ahead_turns_the_stance_toe_down_and_a_com_left_rolls_it_left_edge_down():
    """CoM 5 mm ahead of the model on the left foot alone: p_d moves forward by |k1| 5 mm, the
    left ankle pitches (toe down, +); 5 mm to +y: p_d moves to +y and the left ankle rolls -
    (its -y edge up). The unloaded right foot stays at 0. The CoM command is unchanged."""
    ahead = _stabilizer()
    f, pos = _pads([17.5] * 4, [0.0] * 4)
    _run(ahead, [0.005, 0.039, H], f, pos)
    assert ahead.delta[0] == pytest.approx(-HRPSYS_K1 * 0.005, rel=1e-6)
    off = ahead.leg_offsets()
    assert off[6 + 4] > 0.0 and off[6 + 5] == pytest.approx(0.0, abs=1e-12)
    assert np.all(off[:6] == 0.0)
    side = _stabilizer()
    _run(side, [0.0, 0.044, H], f, pos)
    off = side.leg_offsets()
    assert off[6 + 5] < 0.0 and off[6 + 4] == pytest.approx(0.0, abs=1e-12)


def test_a_heel_landing_turns_the_foot_toe_down_at_the_damping_rate():
    """The right foot loaded on its rear pads only (a heel strike) while both feet are loaded:
    its desired pressure centre is its centre (no CoM error), so its ankle pitches toe down at
    F 0.04 / D (first knot), and the evenly loaded left foot does not move."""
    s = _stabilizer()
    f, pos = _pads([10.0] * 4, [0.0, 0.0, 5.0, 5.0])
    cmd = np.array([0.0, 0.039, H])
    zmp = np.array([0.0, 0.039])  # the reference, so that only the foot's own error acts
    for i in range(3):
        est = StateEstimate(i * KNOT, cmd.copy(), np.zeros(3), zmp, (True, True), "x", f, pos)
        s.correct(i * KNOT, cmd, est)
    g = s.gains
    rate = 10.0 * 0.04 / g["damping"]
    # only the third knot steps the law (it needs three knots of the command)
    assert s.theta[0, 0] == pytest.approx(KNOT * rate, rel=0.05)
    assert s.theta[1] == pytest.approx([0.0, 0.0], abs=1e-12)


def test_an_unloaded_foot_relaxes_with_the_time_constant():
    s = _stabilizer()
    s.theta[0] = [0.05, -0.02]
    f, pos = _pads([17.5] * 4, [0.0] * 4)
    _run(s, [0.0, 0.039, H], f, pos, knots=3)
    assert s.theta[0] == pytest.approx(
        np.array([0.05, -0.02]) * (1.0 - KNOT / s.gains["time_constant"])
    )


@pytest.mark.parametrize("mass", [0.0, -1.0, math.nan, math.inf, "7"])
def test_bad_mass_is_refused(mass):
    with pytest.raises(ParameterError, match="mass"):
        scaled_gains(mass, H, G)


@pytest.mark.parametrize("height", [0.0, -0.2, math.nan])
def test_bad_height_is_refused(height):
    with pytest.raises(ParameterError, match="com_height"):
        scaled_gains(7.0, height, G)
    with pytest.raises(ParameterError):
        get_stabilizer("lipm_tracking").bind(height, G)


def test_use_before_attach_is_refused():
    s = get_stabilizer("lipm_tracking")
    with pytest.raises(ParameterError, match="attach"):
        s.correct(0.0, np.zeros(3), None)
    with pytest.raises(ParameterError, match="bind"):
        s.attach(get_robot(), lambda t: np.zeros(3))


class _TooFar(LipmTrackingStabilizer):
    """Turns the right ankle's roll 30 degrees, past its +-24 degree range."""

    name = "test_too_far_ankle"

    def leg_offsets(self) -> np.ndarray:
        out = np.zeros(12)
        out[5] = math.radians(30.0)
        return out


@pytest.mark.slow
def test_an_ankle_offset_past_the_joint_range_is_an_ik_stop():
    """The loop checks the stabilizer's leg offsets against the joints' ranges: the walk ends
    as a result (``ik: ...`` naming the joint), not with an exception or a silent clip."""
    from zmpbench.sim import simulate_walk
    from zmpbench.sim.stabilizer import register_stabilizer
    from zmpbench.sim.walk import paper_plan

    register_stabilizer(_TooFar)
    s = WalkSettings().replace({"feedback.stabilizer": _TooFar.name, "timing.max_time": 0.2})
    res = simulate_walk(paper_plan(n_steps=1), "convolution_sum", settings=s)
    assert not res.completed and not res.fell
    assert res.fall_reason.startswith("ik:")
    assert "rleg_ankle_roll" in res.fall_reason and "stabilizer" in res.fall_reason


def test_pad_filter_is_its_numpy_form_bit_for_bit():
    """The per-step pad filter on floats (``_filter_pads``) and its numpy form give the same
    wrenches and foot frames, bit for bit, over random feet, turns and loads."""
    rng = np.random.default_rng(3)
    fast, ref = _stabilizer(), _stabilizer()
    for k in range(3000):
        yaw = rng.uniform(-math.pi, math.pi, 2)
        pos = np.zeros((8, 3))
        for foot in range(2):
            c, s = math.cos(yaw[foot]), math.sin(yaw[foot])
            turned = PADS @ np.array([[c, s], [-s, c]])
            pos[4 * foot : 4 * foot + 4, :2] = turned + rng.normal(0.0, 0.1, 2)
            pos[4 * foot : 4 * foot + 4, 2] = rng.normal(0.0, 0.01)
        forces = np.abs(rng.normal(0.0, 10.0, 8)) * (rng.uniform(size=8) > 0.3)
        a = 1.0 if k == 0 else float(rng.uniform(0.0, 1.0))
        fast._filter_pads(forces, pos, a)
        ref._filter_pads_reference(forces, pos, a)
        assert fast._wrench.tobytes() == ref._wrench.tobytes()
        for got, want in zip(fast._frames, ref._frames, strict=True):
            assert all(g.tobytes() == w.tobytes() for g, w in zip(got, want, strict=True))
    assert np.all(fast._wrench[:, 0] > 0.0)  # loaded feet were filtered


def test_damping_step_is_its_numpy_form_bit_for_bit():
    """The ankles' damping step on floats (``_damp``) and its numpy form turn the ankles by the
    same angles, bit for bit: both feet loaded, one, none, goals inside and past the pads."""
    rng = np.random.default_rng(4)
    kinds = set()
    for _ in range(2000):
        fast, ref = _stabilizer(), _stabilizer()
        forces, pos = _pads(rng.uniform(0.0, 9.0, 4) * (rng.uniform() > 0.2),
                            rng.uniform(0.0, 9.0, 4) * (rng.uniform() > 0.2))  # fmt: skip
        pos[:, :2] += rng.normal(0.0, 0.01, (8, 2))
        theta, delta = rng.normal(0.0, 0.05, (2, 2)), rng.normal(0.0, 0.02, 2)
        p_d = rng.normal(0.0, 0.05, 2)
        for s in (fast, ref):
            s._filter_pads_reference(forces, pos, 1.0)
            s._t_obs = 0.0
            s.theta, s.delta = theta.copy(), delta.copy()
        fast._damp(KNOT, p_d, forces, pos)
        ref._damp_reference(KNOT, p_d, forces, pos)
        assert fast.theta.tobytes() == ref.theta.tobytes()
        kinds.add(tuple(bool(w > 1.0) for w in ref._wrench[:, 0]))
    assert kinds == {(True, True), (True, False), (False, True), (False, False)}


def _tilted_leg(side: str) -> np.ndarray:
    """Leg angles (6,) of a bent leg whose sole is yawed, pitched (as on a 10 degree slope) and
    rolled: the foot frame is not the pelvis frame about any axis."""
    yaw = 0.3 if side == "L" else -0.3
    roll = 0.06 if side == "L" else -0.04
    return np.array([yaw, 0.05, -0.6, 1.2, -0.6 + math.radians(10.0), roll])


def _pads_of(robot, side: str, q: np.ndarray) -> np.ndarray:
    """The sole's four pads (4, 3) in the pelvis frame for leg angles ``q`` (leg FK)."""
    sole = robot.leg_fk(side, q)
    off = np.c_[np.asarray(robot.sole.pad_offsets, dtype=float), np.zeros(4), np.ones(4)]
    return (off @ sole.T)[:, :3]


@pytest.mark.parametrize("side", ["L", "R"])
@pytest.mark.parametrize("axis", [0, 1])  # the CoP off its desired point along sole x, y
def test_a_tilted_foot_yields_to_the_pressure_off_its_desired_point(side, axis):
    """Frames and signs of the foot damping on a yawed, pitched and rolled foot, each side: the
    foot alone loaded, its pressure 10 mm off its pads' centre (the desired point) along its
    own x (forward) or y (left) axis. The law's ankle offset, put through the leg's FK, must
    raise the overloaded pads and lower the others along the sole's normal (the foot yields,
    moving the pressure back: a damper), and turn the sole about the axis the pressure is off
    along only (no cross-talk between pitch and roll beyond the tilt's cosines)."""
    robot = get_robot()
    s = _stabilizer()
    q = _tilted_leg(side)
    pads = _pads_of(robot, side, q)
    sole = robot.leg_fk(side, q)
    rel = np.asarray(robot.sole.pad_offsets, dtype=float)[:, axis]
    w = 10.0 * (1.0 + 0.010 / rel)  # |rel| is the same on every pad: CoP 10 mm along the axis
    assert (w @ rel) / w.sum() == pytest.approx(0.010, rel=1e-12)
    loaded = np.r_[w, np.zeros(4)] if side == "L" else np.r_[np.zeros(4), w]
    pos = np.zeros((8, 3))
    pos[(0 if side == "L" else 4) : (4 if side == "L" else 8)] = pads
    pos[(4 if side == "L" else 0) : (8 if side == "L" else 4)] = pads + [0.0, 1.0, 0.0]
    s._filter_pads(loaded, pos, 1.0)
    s._t_obs = 0.0
    centre = pads[:, :2].mean(axis=0)
    s._damp(KNOT, centre, loaded, pos)  # desired centre of pressure: the pads' centre
    row = 1 if side == "L" else 0
    assert abs(s.theta[row, 1 - axis]) < 0.02 * abs(s.theta[row, axis])
    dq = np.zeros(6)
    dq[4:] = s.theta[row]
    moved = _pads_of(robot, side, q + dq * 1e3)  # scaled up: a measurable turn
    rise = (moved - pads) @ sole[:3, 2]  # along the sole's normal
    over = rel > 0.0
    assert np.all(rise[over] > 0.0) and np.all(rise[~over] < 0.0)
