"""The foot damping near the sole's edges (``edge_damping``): gains from the robot's figures,
the dead band, the signs on tilted feet of both sides, relaxation, bad input."""

from __future__ import annotations

import math

import numpy as np
import pytest

from zmpbench.errors import ParameterError
from zmpbench.robots import get_robot
from zmpbench.sim.settings import WalkSettings
from zmpbench.sim.stabilizer import get_stabilizer, list_stabilizers
from zmpbench.sim.stabilizer_edge import (
    DAMPING_INERTIAS,
    EdgeDampingStabilizer,
    ankle_inertia,
    edge_gains,
)

H, G = 0.2363, 9.81
KNOT = 0.005


def _stabilizer() -> EdgeDampingStabilizer:
    s = get_stabilizer("edge_damping")
    s.bind(H, G)
    s.attach(get_robot(), lambda t: np.zeros(3))
    return s


def _tilted_leg(side: str) -> np.ndarray:
    """A bent leg whose sole is yawed, pitched (a 10 degree slope) and rolled."""
    yaw, roll = (0.3, 0.06) if side == "L" else (-0.3, -0.04)
    return np.array([yaw, 0.05, -0.6, 1.2, -0.6 + math.radians(10.0), roll])


def _pads_of(robot, side: str, q: np.ndarray) -> np.ndarray:
    sole = robot.leg_fk(side, q)
    off = np.c_[np.asarray(robot.sole.pad_offsets, dtype=float), np.zeros(4), np.ones(4)]
    return (off @ sole.T)[:, :3]


def _readings(side: str, pads: np.ndarray, w: np.ndarray):
    """Pad forces (8,) and positions (8, 3): ``w`` on the ``side`` foot's ``pads``, the other
    foot unloaded 1 m away."""
    f, pos = np.zeros(8), np.zeros((8, 3))
    lo, other = (0, 4) if side == "L" else (4, 0)
    f[lo : lo + 4], pos[lo : lo + 4] = w, pads
    pos[other : other + 4] = pads + [0.0, 1.0, 0.0]
    return f, pos


def _drive(s, forces, positions, knots: int) -> None:
    """``knots`` IK knots with the same readings observed at every 1 ms step between them."""
    cmd = np.array([0.0, 0.0, H])
    for k in range(knots):
        for j in range(5):
            s.observe(k * KNOT + (j + 1) * 1e-3, forces, positions)
        assert np.array_equal(s.correct((k + 1) * KNOT, cmd, None), cmd)  # command unchanged


def test_registered_and_accepted_by_the_settings():
    assert "edge_damping" in list_stabilizers()
    s = WalkSettings().replace({"feedback.stabilizer": "edge_damping"})
    assert s.feedback.stabilizer == "edge_damping"
    assert not get_stabilizer("edge_damping").needs_estimate


def test_gains_from_the_robot_and_the_fast_loops_stability_bound():
    """I_a is the body's inertia about the stance ankle's roll axis: more than m h^2 (the arms'
    and the other leg's lateral offsets), less than m times the pelvis height squared; D meets
    the flat foot's fast-loop bound D tau_f >= I_a; the margin is a third of the 25 mm half
    width; T is lipm_tracking's."""
    robot = get_robot()
    s = _stabilizer()
    g = s.gains
    h = H - robot.sole.ankle_to_sole
    assert robot.total_mass * h**2 < g["inertia"] < robot.total_mass * 0.3**2
    assert g["inertia"] == pytest.approx(ankle_inertia(robot, "R"), rel=0.02)  # symmetric
    assert g["damping"] * s.WRENCH_FILTER_S / g["inertia"] == pytest.approx(DAMPING_INERTIAS)
    assert DAMPING_INERTIAS >= 1.0
    assert g["margin"] == pytest.approx(0.025 / 3.0)
    lipm = get_stabilizer("lipm_tracking")
    lipm.bind(H, G)
    lipm.attach(robot, lambda t: np.zeros(3))
    assert g["time_constant"] == lipm.gains["time_constant"]
    # lipm_tracking's own D and 30 ms filter are under the bound (its growing rocking on flat)
    assert lipm.gains["damping"] * lipm.WRENCH_FILTER_S < g["inertia"]


@pytest.mark.parametrize("side", ["L", "R"])
@pytest.mark.parametrize("cop", [(0.0, 0.0), (0.03, 0.0), (-0.031, 0.016), (0.0, -0.016)])
def test_no_ankle_motion_while_the_cop_is_inside_the_dead_band(side, cop):
    """A foot whose CoP is inside the pads' rectangle shrunk by the margin (31.7 x 16.7 mm
    half sizes) is left alone: its ankle offsets stay exactly zero, on a tilted foot."""
    robot = get_robot()
    s = _stabilizer()
    pads = _pads_of(robot, side, _tilted_leg(side))
    off = np.asarray(robot.sole.pad_offsets, dtype=float)
    # bilinear weights putting the CoP at ``cop`` in the sole's own axes
    u = 0.5 + np.asarray(cop) / (2.0 * np.abs(off).max(axis=0))
    wx = np.where(off[:, 0] > 0, u[0], 1.0 - u[0])
    wy = np.where(off[:, 1] > 0, u[1], 1.0 - u[1])
    f, pos = _readings(side, pads, 60.0 * wx * wy)
    _drive(s, f, pos, 20)
    assert np.all(s.theta == 0.0)


@pytest.mark.parametrize("side", ["L", "R"])
@pytest.mark.parametrize("edge", ["left", "right", "toe", "heel"])
def test_a_foot_on_one_edge_yields_so_that_its_other_pads_come_down(side, edge):
    """A tilted foot (either side) loaded on two pads of one edge only: the law's ankle offset,
    put through the leg's FK, raises those pads and lowers the unloaded ones along the sole's
    normal (the foot turns about the loaded edge onto its other pads), at the rate
    F (|q| - inner) / D on that axis and not at all on the other."""
    robot = get_robot()
    s = _stabilizer()
    q = _tilted_leg(side)
    pads = _pads_of(robot, side, q)
    sole = robot.leg_fk(side, q)
    off = np.asarray(robot.sole.pad_offsets, dtype=float)
    axis, sign = {"left": (1, 1), "right": (1, -1), "toe": (0, 1), "heel": (0, -1)}[edge]
    on = np.sign(off[:, axis]) == sign
    f, pos = _readings(side, pads, np.where(on, 30.0, 0.0))
    _drive(s, f, pos, 3)
    row = 1 if side == "L" else 0
    half, inner = abs(off[0, axis]), s._inner[axis]
    # the first knot starts the clock, the next two step the law (the relaxation: < 1 %)
    rate = 60.0 * (half - inner) / s.gains["damping"]
    turned = abs(s.theta[row, axis])
    assert turned == pytest.approx(2 * KNOT * rate, rel=0.02)
    assert s.theta[row, 1 - axis] == 0.0 and np.all(s.theta[1 - row] == 0.0)
    dq = np.zeros(6)
    dq[4:] = s.theta[row]
    rise = (_pads_of(robot, side, q + dq * 1e3) - pads) @ sole[:3, 2]
    assert np.all(rise[on] > 0.0) and np.all(rise[~on] < 0.0)


def test_an_unloaded_foot_relaxes_with_the_time_constant():
    s = _stabilizer()
    s.theta[0] = [0.004, -0.002]
    f, pos = _readings("L", _pads_of(get_robot(), "L", np.zeros(6)), np.full(4, 15.0))
    _drive(s, f, pos, 3)  # the right foot is unloaded: two Euler steps of the relaxation
    assert s.theta[0] == pytest.approx(
        np.array([0.004, -0.002]) * (1.0 - KNOT / s.gains["time_constant"]) ** 2, rel=1e-12
    )


def test_bad_input_is_refused():
    robot = get_robot()
    for bad in (0.0, -0.01, math.nan, "0.01"):
        with pytest.raises(ParameterError, match="filter_s"):
            edge_gains(robot, H, G, bad)
    with pytest.raises(ParameterError, match="com_height"):
        edge_gains(robot, -0.2, G, 0.01)
    s = get_stabilizer("edge_damping")
    with pytest.raises(ParameterError, match="attach"):
        s.correct(0.0, np.zeros(3), None)
    with pytest.raises(ParameterError, match="bind"):
        s.attach(robot, lambda t: np.zeros(3))
