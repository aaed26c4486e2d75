"""The contact part of :class:`~zmpbench.sim.settings.WalkSettings`: :class:`ContactSettings`
(sole model, contact spring, friction, the engines' contact solvers). Import it from
:mod:`zmpbench.sim.settings`; the constants it checks against are in :mod:`.settings_parts`."""

from __future__ import annotations

from dataclasses import dataclass

from zmpbench.checks import boolean, integer
from zmpbench.errors import ParameterError
from zmpbench.sim.engine_defaults import ENGINE_DEFAULT, is_engine_default
from zmpbench.sim.settings_parts import (
    DEFAULT_NOSLIP_ITERATIONS,
    MAX_PYBULLET_CFM,
    PYBULLET_SOLVERS,
    SOLES,
    _choice,
    in_range,
)


@dataclass(frozen=True)
class ContactSettings:
    """Ground contact.

    Attributes:
        sole: ``"pads"`` (four rigid sensor pads per foot, today's model) or ``"box"`` (a
            Webots-like box sole touching the ground; the four sensor readings are the contact
            forces split onto the sensor positions, :mod:`zmpbench.sim.sole_sensors`).
        stiffness, damping: the contact's spring [N/m] and damper [N s/m] per contact point, in
            (0, 1e9] and [0, 1e7] (None: the engine's rigid contact). Webots' HOAP-2 world maps to
            :data:`WEBOTS_CONTACT_STIFFNESS` and :data:`WEBOTS_CONTACT_DAMPING`; set both or
            neither.
        lateral_friction: Coulomb friction of the ground and the pads, in (0, 10].
        solver_iterations: the engine's constraint-solver iterations, in [1, 10000] (with
            PyBullet's direct solver: those of its fallback).
        noslip_iterations: MuJoCo's no-slip solver iterations after the main solve, in
            [0, 1000] (MuJoCo only: PyBullet has none, and another value than the default is an
            error there). The default 10 holds the stance foot on a 15° slope, where the soft
            friction constraint alone lets it creep until the robot falls; 0 saves about 10 us
            per step (``docs/simulation.md``).
        solver: PyBullet's constraint solver, ``"dantzig"`` (Bullet's direct MLCP solver, exact
            at each step; the default) or ``"si"`` (its sequential impulse, iterated
            ``solver_iterations`` times: 100 leave it unconverged, ``docs/simulation.md``).
            Dantzig's problem is singular with the eight rigid pad contacts and needs ``cfm``;
            without ``friction_anchor`` the mixing lets the stance foot rock on a 15° slope
            (0.5° against 0.04° converged). PyBullet only: another value than ``"si"`` is an
            error with MuJoCo (Newton's method).
        cfm: PyBullet's global constraint-force mixing, in [0, 0.01] (PyBullet's default here
            1e-6; 0: none, Bullet's own default). PyBullet only: another value than 0 is an error
            with MuJoCo.
        friction_anchor: PyBullet's friction anchor on the feet (True, PyBullet's default here: a
            resting contact keeps the point where it began, so static friction holds the foot
            where it landed instead of letting it creep). PyBullet only: True is an error with
            MuJoCo.
    """

    sole: str = "pads"
    stiffness: float | None = None
    damping: float | None = None
    lateral_friction: float = 1.0
    solver_iterations: int = 100
    noslip_iterations: int = DEFAULT_NOSLIP_ITERATIONS
    solver: str = ENGINE_DEFAULT  # type: ignore[assignment]
    cfm: float = ENGINE_DEFAULT  # type: ignore[assignment]
    friction_anchor: bool = ENGINE_DEFAULT  # type: ignore[assignment]

    def __post_init__(self) -> None:
        _choice("contact.sole", self.sole, SOLES)
        if not is_engine_default(self.solver):
            _choice("contact.solver", self.solver, PYBULLET_SOLVERS)
        if not is_engine_default(self.cfm):
            cfm = in_range("contact.cfm", self.cfm, 0.0, MAX_PYBULLET_CFM)
            object.__setattr__(self, "cfm", cfm)
        if (self.stiffness is None) != (self.damping is None):
            raise ParameterError(
                "contact.stiffness",
                self.stiffness,
                "set together with contact.damping (or both None)",
            )
        if self.stiffness is not None:
            object.__setattr__(
                self, "stiffness",
                in_range("contact.stiffness", self.stiffness, 0.0, 1e9, low_open=True),
            )  # fmt: skip
            object.__setattr__(self, "damping", in_range("contact.damping", self.damping, 0.0, 1e7))
        object.__setattr__(
            self, "lateral_friction",
            in_range("contact.lateral_friction", self.lateral_friction, 0.0, 10.0, low_open=True),
        )  # fmt: skip
        integer("contact.solver_iterations", self.solver_iterations, 1, 10000, ParameterError)
        if not is_engine_default(self.friction_anchor):
            boolean("contact.friction_anchor", self.friction_anchor, ParameterError)
        integer("contact.noslip_iterations", self.noslip_iterations, 0, 1000, ParameterError)
