"""Herdt et al. 2010: linear MPC with a velocity reference and footsteps it chooses.

Herdt, Diedam, Wieber, Dimitrov, Mombaur, Diehl, "Online walking motion generation with
automatic footstep placement", Advanced Robotics 24 (2010), as in jrl-walkgen's
``ZMPVelocityReferencedQP``. The cart-table model and receding horizon of ``linear_mpc``
(Wieber 2006; T = 0.1 s, N = 16), but instead of a ZMP reference the cost tracks a CoM
*velocity* reference and the positions of the next footsteps are decision variables of the
same QP (:mod:`.session`): the ZMP must stay in the footprints being chosen, each footstep in
a kinematic box relative to the previous one (``step_x``, ``step_y``: the robot's
:meth:`~zmpbench.robots.Robot.footstep_region`, the HOAP-2's by default). As in Herdt 2010 the
step timing and the feet's rotations are fixed beforehand (here: the plan's), which keeps the
problem a QP. Solved through ``qpsolvers`` (default DAQP, dense active set; any backend).

What it takes from the :class:`~zmpbench.reference.ZmpReference`: the plan's timing, feet and
yaws, its first stance (the first two footsteps are where the robot stands) and its foot shape;
the velocity reference is the plan's mean velocity unless ``velocity`` is given. The plan's
other footstep positions are only the first guess of the footsteps beyond the horizon. The
reference ZMP itself is not tracked; the ZMP is drawn to the centre of the chosen footprints
(``zmp_weight``). Flat ground only (``capabilities.flat_ground_only``): a plan with footsteps at
different heights or tilted is a :class:`~zmpbench.errors.ParameterError` (the QP has no
terrain constraints).

``capabilities``: ``online``, ``replans_from_state`` (a measured CoM state replaces the
session's; the footsteps already landed stay, the free ones are chosen again from it) and
``chooses_footsteps``: the CoM states carry the footsteps (:class:`~zmpbench.plan.Footstep`,
the plan's feet and order) and the walking controller places the swing feet there.
"""

from __future__ import annotations

from dataclasses import dataclass

from zmpbench.checks import as_float
from zmpbench.errors import ParameterError
from zmpbench.lipm import LIPM, CartTable
from zmpbench.reference import ZmpReference
from zmpbench.registry import Capabilities, CoMStates, PatternGenerator, check_set_up

from .params import HOAP2_STEP_X, HOAP2_STEP_Y, NAME, Params
from .session import HerdtSession
from .walk import WalkStructure, check_flat

#: Largest MPC period in reference samples, m = T / dt.
MAX_PERIOD_SAMPLES = 1000


@dataclass(frozen=True)
class HerdtSetup:
    """What :meth:`HerdtMPC.setup` returns: the fine and coarse cart-tables of the model."""

    dt: float
    m: int
    fine: CartTable
    coarse: CartTable
    com_height: float
    gravity: float


class HerdtMPC(PatternGenerator):
    """Herdt 2010 MPC with automatic footstep placement (module docstring)."""

    name = NAME
    Params = Params
    capabilities = Capabilities(
        online=True, replans_from_state=True, chooses_footsteps=True, flat_ground_only=True
    )

    def setup(self, model: LIPM, dt: float) -> HerdtSetup:
        """The cart-tables sampled at ``dt`` and at the MPC period."""
        if not isinstance(model, LIPM):
            raise ParameterError("model", type(model).__name__, "a LIPM")
        dt = as_float("dt", dt, ParameterError)
        if not dt > 0.0:
            raise ParameterError("dt", dt, "a positive period [s]")
        m = 1
        if self.params.period is not None:
            ratio = self.params.period / dt
            m = int(round(ratio))
            if not 1 <= m <= MAX_PERIOD_SAMPLES or abs(ratio - m) > 1e-9 * max(1.0, ratio):
                raise ParameterError(
                    f"{NAME}.period", self.params.period,
                    f"an integer multiple (1 to {MAX_PERIOD_SAMPLES}) of the reference's "
                    f"dt = {dt:g} s, or None",
                )  # fmt: skip
        return HerdtSetup(dt, m, model.cart_table(dt), model.cart_table(m * dt),
                          model.com_height, model.gravity)  # fmt: skip

    def session(self, reference: ZmpReference, model: LIPM, prepared: HerdtSetup) -> HerdtSession:
        """A tick-by-tick session over ``reference``: one QP per MPC period."""
        s = check_set_up(prepared, HerdtSetup, reference, model)
        return HerdtSession(self.params, s, reference)

    def compute(self, reference: ZmpReference, model: LIPM, prepared: HerdtSetup) -> CoMStates:
        """The session stepped over the whole reference with no measured state."""
        session = self.session(reference, model, prepared)
        m = session.period_samples
        return CoMStates.concatenate([session.step(k) for k in range(0, len(reference), m)])


__all__ = [
    "HOAP2_STEP_X",
    "HOAP2_STEP_Y",
    "HerdtMPC",
    "HerdtSetup",
    "Params",
    "WalkStructure",
    "check_flat",
]
