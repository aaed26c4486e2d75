"""The walks of the study: one group's searches from one saved state (:func:`run_group`).

Each group (generator, mode, terrain, phase) plans its walk once, runs it unpushed up to two
physics steps before the push's onset and saves the state there
(:class:`~zmpbench.sim.walk_session.WalkSession`). The unpushed walk is then run over the
survival window (a walk that falls without a push makes no cell: ``status = "unpushed_fails"``);
every search walk of every pending direction restores the state, sets its push and runs to
the end of the window (push end + 3 s): survived = no fall, no IK stop, no generator failure;
what ended the smallest walk not survived is recorded apart (``failed_by``: ``fall``, ``ik``,
``generator``). The search is the configuration's (``StudyConfig.search``): guided from
``guess_factor`` x the cell's impulsive bound (default), or plain bisection.
"""

from __future__ import annotations

import math
import time
from typing import Any

from analysis.robustness.bisection import largest_survived
from analysis.robustness.bounds import finite_push_factor, walking_bound
from analysis.robustness.cells import STANDING, WINDOW_S, StudyConfig, cell_key
from zmpbench.sim.settings import Push

#: Standing: the push starts this long after the start [s]; the plan's first step waits for
#: ``STANDING_PUSH_S + 5 s``.
STANDING_PUSH_S = 1.0


def walk_settings(config: StudyConfig, mode: str) -> Any:
    """The WalkSettings of a mode on the study's engine."""
    from zmpbench.sim.settings import WalkSettings

    changes: dict[str, Any] = {"engine": config.engine}
    if mode in ("replan", "replan_clamp"):
        changes["feedback.mode"] = "replan"
    if mode == "replan_clamp":
        changes["feedback.ik_limits"] = "clamp"
    elif mode == "stabilizer":
        changes["feedback.stabilizer"] = config.stabilizer
    return WalkSettings().replace(changes)


def plan_of(config: StudyConfig, terrain: str) -> tuple[Any, Any]:
    """The walk's plan and terrain object (None on flat ground and standing)."""
    from zmpbench.plan import FootstepPlan
    from zmpbench.sim.walk import PAPER_STEP_LENGTH_M, PAPER_STEP_WIDTH_M, paper_plan

    if terrain == STANDING:
        rest = STANDING_PUSH_S + WINDOW_S + 2.0
        plan = FootstepPlan.straight_walk(
            1, PAPER_STEP_LENGTH_M, PAPER_STEP_WIDTH_M, 1.5, initial_rest=rest
        )
        return plan, None
    if terrain == "flat":
        return paper_plan(n_steps=config.n_steps), None
    from zmpbench.terrain import get_terrain
    from zmpbench.terrain.footsteps import terrain_plan

    t = get_terrain(terrain)
    return terrain_plan(t), t


class GroupWalk:
    """One group's walk, saved just before the onset (module docstring)."""

    def __init__(self, config: StudyConfig, group: dict[str, Any]) -> None:
        from zmpbench.sim.disturbances import ImpulsePush
        from zmpbench.sim.walk_session import WalkSession

        self.config, self.group = config, group
        plan, terrain = plan_of(config, group["terrain"])
        self.session = WalkSession(
            plan, group["generator"], config.params_of(group["generator"]) or None,
            settings=walk_settings(config, group["mode"]), terrain=terrain,
        )  # fmt: skip
        dt = self.session.dt
        n_dur = max(1, int(round(config.duration / dt)))
        if group["phase"] == STANDING:
            self.step = None
            first = int(math.ceil(STANDING_PUSH_S / dt - 1e-9))
            self.start = (first - 0.5) * dt
        else:
            self.step = plan.n_swings // 2
            probe = ImpulsePush(1.0, 0.0, self.step, group["phase"], config.duration)
            self.start = probe.to_push(self.session.ctrl.plan, dt).start
        self.duration = n_dur * dt
        ctrl = self.session.ctrl
        omega = math.sqrt(ctrl.model.gravity / ctrl.com_height)
        self.finite_factor = finite_push_factor(omega, self.duration)
        self.window_end = self.start + self.duration + WINDOW_S
        if self.window_end > self.session.end_time:
            raise ValueError(f"{group}: the walk ends before the survival window")
        t0 = time.perf_counter()
        self.session.run_until(max(0.0, self.start - 1.5 * dt))
        self.lead_in_s = time.perf_counter() - t0
        self.snapshot = self.session.snapshot()
        self.walks = 0
        self.sim_s = 0.0

    def push(self, impulse: float, direction_deg: float) -> Push:
        f = impulse / self.duration
        a = math.radians(direction_deg)
        return Push(self.start, self.duration, (f * math.cos(a), f * math.sin(a), 0.0))

    def outcome(self, pushes: tuple) -> Any:
        """Restore the saved state, apply ``pushes`` and run the window."""
        s = self.session
        s.restore(self.snapshot)
        s.set_pushes(pushes)
        out = s.run_until(self.window_end)
        self.walks += 1
        self.sim_s += out.t - self.snapshot.t
        return out

    def survives(self, direction_deg: float):
        def fn(impulse: float) -> tuple[bool, str | None]:
            out = self.outcome((self.push(impulse, direction_deg),))
            return out.kind == "ok", (None if out.kind == "ok" else out.kind)

        return fn

    def bound(self, direction_deg: float) -> tuple[float, float | None]:
        """The ankle-strategy bound [N s] and (walking) the capture point's distance [m]."""
        if self.group["phase"] == STANDING:
            from zmpbench.sim.disturbances import standing_push_bound

            return standing_push_bound(self.session.ctrl.robot, direction_deg), None
        return walking_bound(self.session.ctrl, self.start, direction_deg)

    def close(self) -> None:
        self.session.close()


def run_group(task: tuple[StudyConfig, dict[str, Any], tuple[float, ...]]) -> list[dict]:
    """The rows of one group's pending directions (an executor's task; module docstring)."""
    config, group, directions = task
    t0, c0 = time.perf_counter(), time.process_time()
    walk = GroupWalk(config, group)
    try:
        unpushed = walk.outcome(())
        rows = []
        for d in directions:
            t1, c1 = time.perf_counter(), time.process_time()
            w0, s0 = walk.walks, walk.sim_s
            bound, dist = walk.bound(d)
            finite = bound * walk.finite_factor
            guess = config.guess_factor * bound if config.search == "guided" else None
            row = {"key": cell_key(dict(group, direction_deg=d)), **group, "direction_deg": d,
                   "engine": config.engine, "step": walk.step, "onset_s": round(walk.start, 6),
                   "bracket_low": config.bracket[0], "bracket_high": config.bracket[1],
                   "bound_ns": bound, "bound_finite_ns": finite, "capture_distance_m": dist,
                   "unpushed": unpushed.kind, "search": config.search,
                   "guess_ns": guess}  # fmt: skip
            if unpushed.kind != "ok":
                row.update(impulse_ns=None, upper_ns=None, status="unpushed_fails",
                           failed_by=unpushed.kind, above_bound=None,
                           above_finite_bound=None)  # fmt: skip
            else:
                b = largest_survived(walk.survives(d), *config.bracket, config.rel_tol,
                                     config.abs_tol, guess, config.gallop_ratio)  # fmt: skip
                row.update(impulse_ns=b.value, upper_ns=b.upper, status=b.status,
                           failed_by=b.failed_by, above_bound=bool(b.value > bound + 1e-9),
                           above_finite_bound=bool(b.value > finite + 1e-9),
                           ratio_to_bound=(b.value / bound if bound > 0 else None))  # fmt: skip
            row.update(walks=walk.walks - w0, sim_s=round(walk.sim_s - s0, 3),
                       wall_s=round(time.perf_counter() - t1, 3),
                       cpu_s=round(time.process_time() - c1, 3))  # fmt: skip
            rows.append(row)
        if rows:
            rows[0]["group_lead_in_s"] = round(walk.lead_in_s, 3)
            rows[0]["group_wall_s"] = round(time.perf_counter() - t0, 3)
            rows[0]["group_cpu_s"] = round(time.process_time() - c0, 3)
        return rows
    finally:
        walk.close()
