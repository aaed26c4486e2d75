"""A simulated walk that can be stopped, saved and resumed (:class:`WalkSession`).

It builds the walk exactly as :func:`~zmpbench.sim.simulate_walk` does (the controller, the world
reset on the first footsteps, the settling, the estimator and the stabilizer) and drives its
:class:`~zmpbench.sim.walk_loop.WalkLoop` step by step: :meth:`WalkSession.run_until` a time,
:meth:`WalkSession.snapshot` there, then any number of :meth:`WalkSession.restore` +
:meth:`WalkSession.set_pushes` + :meth:`WalkSession.run_until`, each giving the numbers the
uninterrupted walk with those pushes gives (``tests/sim/test_snapshot.py``). The robustness study
runs each bisection walk this way from a state saved just before the push. No video, no GUI.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from zmpbench.checks import as_float
from zmpbench.errors import ParameterError
from zmpbench.sim.controller import WalkingController
from zmpbench.sim.engines import make_world
from zmpbench.sim.estimation import make_estimator
from zmpbench.sim.settings import Push, WalkSettings
from zmpbench.sim.stabilizer import get_stabilizer
from zmpbench.sim.walk_loop import LoopSnapshot, WalkLoop


@dataclass(frozen=True)
class Outcome:
    """How a walk stands at :meth:`WalkSession.outcome`.

    Attributes:
        t: the time reached [s]. ended: the walk ended early. fell: it fell (not an IK stop).
        reason: why it ended (``"ik: ..."``, ``"generator: ..."``, a fall), or None.
        time_of_fall: when it ended [s], or None.
    """

    t: float
    ended: bool
    fell: bool
    reason: str | None
    time_of_fall: float | None

    @property
    def kind(self) -> str:
        """``"ok"``, ``"fall"``, ``"ik"`` (the legs could not reach) or ``"generator"``."""
        if self.reason is None:
            return "ok"
        if self.fell:
            return "fall"
        return "ik" if self.reason.startswith("ik") else "generator"


class WalkSession:
    """One walk of ``plan`` with ``generator_name`` (arguments as :func:`simulate_walk`'s);
    a context manager that closes its world. The settings' pushes and impulses apply until
    :meth:`set_pushes` replaces them."""

    def __init__(
        self,
        plan: Any,
        generator_name: str,
        generator_params: Mapping[str, Any] | None = None,
        settings: WalkSettings | None = None,
        *,
        terrain: Any = None,
        robot: Any = None,
    ) -> None:
        settings = WalkSettings() if settings is None else settings
        if not isinstance(settings, WalkSettings):
            raise ParameterError("settings", settings, "a WalkSettings")
        self.settings = settings
        stabilizer = get_stabilizer(settings.feedback.stabilizer)
        rng = np.random.default_rng(settings.disturbances.seed)
        self.ctrl = ctrl = WalkingController(
            plan, generator_name, generator_params, settings, robot=robot, terrain=terrain
        )
        stabilizer.bind(ctrl.com_height, ctrl.model.gravity)
        tm = settings.timing
        self.dt = dt = tm.physics_dt
        end = ctrl.end_time if tm.max_time is None else min(ctrl.end_time, tm.max_time)
        n = int(math.floor(end / dt + 1e-9))
        self.world = make_world(settings, ctrl.robot, terrain, False, pose=ctrl.initial_pose)
        try:
            z0 = float(np.mean([f.position[2] for f in ctrl.plan.footsteps[:2]]))
            self.world.reset_pose(
                ctrl.initial_joint_angles(), base_pose=ctrl.initial_base(), ground_height=z0
            )
            if tm.settle_time > 0:
                self.world.step(int(round(tm.settle_time / dt)))
            estimator = make_estimator(
                settings.feedback.estimator, ctrl.robot, ctrl, self.world.joint_names,
                settings.feedback.velocity_filter,
            )  # fmt: skip
            self.loop = WalkLoop(
                ctrl, self.world, settings, n, estimator, stabilizer, rng, terrain=terrain,
                ground_height=z0, pushes=settings.disturbances.pushes + self.to_pushes(
                    settings.disturbances.impulses),
            )  # fmt: skip
        except BaseException:
            self.world.close()
            raise

    @property
    def end_time(self) -> float:
        """The walk's last physics step's time [s]."""
        return self.loop.n * self.dt

    @property
    def t(self) -> float:
        """The time reached [s]."""
        return self.loop.k * self.dt

    def to_pushes(self, impulses: Sequence[Any]) -> tuple[Push, ...]:
        """:class:`~zmpbench.sim.disturbances.ImpulsePush` es as the loop's pushes on this plan."""
        return tuple(i.to_push(self.ctrl.plan, self.dt) for i in impulses)

    def set_pushes(self, pushes: Sequence[Push]) -> None:
        """The pushes from now on (those that already acted are history)."""
        if isinstance(pushes, (str, bytes)) or not all(isinstance(p, Push) for p in pushes):
            raise ParameterError("pushes", pushes, "a sequence of Push")
        self.loop.pushes = tuple(pushes)

    def run_until(self, t: float | None = None) -> Outcome:
        """Step up to time ``t`` [s] (the physics steps starting before it; default the end)."""
        if t is None:
            until = self.loop.n
        else:
            t = as_float("t", t, ParameterError)
            if t < 0.0:
                raise ParameterError("t", t, "a time >= 0 s")
            until = int(math.ceil(t / self.dt - 1e-9))
        if until < self.loop.k:
            raise ParameterError("t", t, f"a time at or after the session's, {self.t:g} s")
        self.loop.advance(until)
        return self.outcome()

    def outcome(self) -> Outcome:
        """Where the walk stands; an IK failure the plan found (open loop) counts once reached."""
        lp = self.loop
        ik = self.ctrl.ik_error
        if lp.reason is None and ik is not None and ik.time <= self.t + 1e-9:
            return Outcome(self.t, True, False, f"ik: {ik.message}", float(ik.time))
        return Outcome(self.t, lp.reason is not None, lp.fell, lp.reason, lp.t_fall)

    def snapshot(self) -> LoopSnapshot:
        return self.loop.snapshot()

    def restore(self, snap: LoopSnapshot) -> None:
        self.loop.restore(snap)

    def record(self) -> Any:
        return self.loop.record()

    def close(self) -> None:
        self.world.close()

    def __enter__(self) -> WalkSession:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()
