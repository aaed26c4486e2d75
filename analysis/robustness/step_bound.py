"""What one step could add to the ankle's bound, with the plan's step timing
(``docs/robustness.md``, re-planning against open loop).

Re-planning with fixed footholds can use no more support than the open-loop walk, so it can beat
open loop only by stepping: moving the next landing. With the plan's timing the swing lands at
the planned time ``t_land``, ``T = t_land - t`` after a push at ``t``. While the ZMP sits on the
stance foot's edge, the capture point's excess over the ankle's reach grows as ``e^(omega T)``
(``xi' = omega (xi - p)``), so a landing moved by ``r`` captures an excess of ``r e^(-omega T)``
at the push: one step adds ``m omega r e^(-omega T)`` to the ankle bound ``m omega d``
(:func:`one_step_bound`; Koolen et al., "Capturability-based analysis and control of legged
locomotion, Part 1", IJRR 31 (2012), the one-step capture region). ``r`` is how far the landing
can move along the push within the robot's footstep region (:meth:`Robot.footstep_region`,
relative to the stance foot), which HOAP-2's leg reach leaves.

``python -m analysis.robustness.step_bound`` prints the table for the study's flat walk (the
middle swing of the 6-step paper walk, the study's onsets and 8 directions).
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from analysis.robustness.bounds import distance_to_edge, walking_bound
from zmpbench.checks import as_float
from zmpbench.errors import ParameterError


def room_in_box(rel: np.ndarray, u: np.ndarray, box_x: tuple, box_y: tuple) -> float:
    """How far the point ``rel`` (2,) can move along the unit vector ``u`` (2,) inside the box
    ``box_x`` x ``box_y`` [m] (:func:`~analysis.robustness.bounds.distance_to_edge` on the box);
    0 when it is outside already."""
    (x0, x1), (y0, y1) = box_x, box_y
    box = np.array([[x0, y0], [x1, y0], [x1, y1], [x0, y1]])  # counter-clockwise
    angle = math.degrees(math.atan2(u[1], u[0]))
    return max(distance_to_edge(box, np.asarray(rel, dtype=float), angle), 0.0)


def one_step_bound(mass: float, omega: float, d: float, r: float, t_left: float) -> float:
    """``m omega (max(d, 0) + max(r, 0) e^(-omega T))`` [N s] (module docstring): the ankle
    bound plus what a landing moved by ``r`` [m] at ``T = t_left`` [s] after the push adds."""
    m = as_float("mass", mass, ParameterError)
    w = as_float("omega", omega, ParameterError)
    t = as_float("t_left", t_left, ParameterError)
    d, r = as_float("d", d, ParameterError), as_float("r", r, ParameterError)
    if m <= 0.0 or w <= 0.0:
        raise ParameterError("mass, omega", (mass, omega), "> 0 each")
    if t < 0.0:
        raise ParameterError("t_left", t_left, ">= 0 s (the landing after the push)")
    return m * w * (max(d, 0.0) + max(r, 0.0) * math.exp(-w * t))


def landing_room(ctrl: Any, swing: int, direction_deg: float) -> float:
    """How far swing ``swing``'s landing can move along ``direction_deg`` (world) within the
    robot's footstep region from its stance foot [m]."""
    fs = ctrl.plan.footsteps
    stance, land = fs[swing + 1], fs[swing + 2]
    region = ctrl.robot.footstep_region()
    c, s = math.cos(stance.yaw), math.sin(stance.yaw)
    side = 1.0 if land.foot == "left" else -1.0  # y towards the swing foot's side
    dx, dy = land.position[0] - stance.position[0], land.position[1] - stance.position[1]
    rel = np.array([c * dx + s * dy, side * (-s * dx + c * dy)])
    a = math.radians(direction_deg)
    u = np.array([c * math.cos(a) + s * math.sin(a), side * (-s * math.cos(a) + c * math.sin(a))])
    return room_in_box(rel, u, region.x, region.y)


def push_bounds(ctrl: Any, swing: int, onset: float, direction_deg: float) -> dict[str, float]:
    """The ankle bound, the landing's room, the time to the landing and the one-step bound of a
    push at ``onset`` [s] during (or in the double support before) swing ``swing``."""
    ankle, d = walking_bound(ctrl, onset, direction_deg)
    b = ctrl.plan.phase_times()
    t_left = float(b[2 * swing + 3]) - onset
    r = landing_room(ctrl, swing, direction_deg)
    omega = math.sqrt(ctrl.model.gravity / ctrl.com_height)
    one = one_step_bound(float(ctrl.robot.total_mass), omega, d, r, t_left)
    return {"ankle_ns": ankle, "room_m": r, "t_left_s": t_left, "one_step_ns": one}


def main() -> None:
    from analysis.robustness.cells import DIRECTIONS_8
    from zmpbench.sim import paper_plan
    from zmpbench.sim.controller import WalkingController
    from zmpbench.sim.disturbances import PHASES, ImpulsePush

    plan = paper_plan(n_steps=6)
    ctrl = WalkingController(plan, "linear_mpc")
    swing = ctrl.plan.n_swings // 2
    print("| phase | time to landing | " + " | ".join(f"{a:g} deg" for a in DIRECTIONS_8) + " |")
    print("| --- | --- |" + " --- |" * len(DIRECTIONS_8))
    for phase in PHASES:
        onset = ImpulsePush(1.0, 0.0, step=swing, phase=phase).onset(ctrl.plan)
        cells = [push_bounds(ctrl, swing, onset, a) for a in DIRECTIONS_8]
        row = " | ".join(
            f"{c['ankle_ns']:.2f} + {c['one_step_ns'] - c['ankle_ns']:.2f} ({1e3 * c['room_m']:.0f} mm)"
            for c in cells
        )
        print(f"| {phase} | {cells[0]['t_left_s']:.2f} s | {row} |")


if __name__ == "__main__":
    main()
