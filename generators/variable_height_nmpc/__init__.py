"""Variable-height nonlinear MPC: a CoM point mass (x, y, z) with the exact ZMP, solved by CasADi.

Every MPC period ``T`` the CoM jerks of the next ``N`` periods in x, y and z are the variables
of one NLP (:mod:`.nlp`). Each axis is the cart-table triple integrator; the ZMP is the exact
point-mass ZMP per horizontal axis, ``p = c - (c_z - z_s) c'' / (c_z'' + g)`` with ``z_s`` the
support height under the ZMP (:attr:`~zmpbench.reference.ZmpReference.support_heights`),
kept in the support polygon; the CoM height follows ``H`` above a level of the stance feet
(``height_weight``; the walking controller's rule: the lower foot plus ``rise_fraction`` of the
feet's height difference in double support, blended over single support with a
``swing_up_lift`` / ``swing_down_lift`` on swings up / down, :func:`.session.height_levels`)
within ``[H - height_below, H + height_above]`` over the higher / lower stance foot (both legs
must reach; the default band is HOAP-2's, derived from its leg IK by
:func:`zmpbench.robots.height.com_height_band`: 24.1 mm above H where the support knee has opened
to 40 deg, 41.6 mm below where its ankle pitch is 5 deg inside its range); cost: jerk,
exact-ZMP tracking and height tracking. Receding horizon as
``linear_mpc`` (the first jerks applied over one period, the ZMP also constrained at the fine
samples of that period).

On flat ground at constant height (``c_z = H``, ``c_z'' = 0``) the exact ZMP is the cart-table
ZMP, the height terms vanish at the optimum, and the NLP is ``linear_mpc``'s QP: the two agree
to the solvers' tolerances (tested: CoM within 1e-6 m on the shared walk).

**Solver.** ``solver="ipopt"`` (default) or CasADi's ``sqpmethod`` with ``qrqp`` or ``osqp``;
one ``nlpsol`` per walk, built in :meth:`VariableHeightNMPC.session` (CasADi's build is
~0.1 s), called once per period with the tick's numbers as parameters, warm-started from the
previous solution shifted one period. The measured per-solve times and why IPOPT is the default
are in ``docs/generators/variable_height_nmpc.md``. ``jit=True`` compiles the NLP's functions
with CasADi's JIT (a C compiler is needed; without one, a warning and the interpreted functions).

**Tick interface.** ``online`` and ``replans_from_state``: a measured :class:`CoMState` replaces
the x, y state; the height, its rates and the warm start stay the session's own (a robot's
height error is the IK's, and the walking controller does not re-plan the height).
``varies_height``: the states carry ``com_height`` (above the reference frame's origin), which
the walking controller uses instead of its own height schedule.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from zmpbench.checks import as_float
from zmpbench.errors import ParameterError
from zmpbench.lipm import LIPM, CartTable
from zmpbench.reference import ZmpReference
from zmpbench.registry import Capabilities, CoMStates, PatternGenerator, check_set_up

from .nlp import NLP, build_nlp, jit_available
from .params import NAME, SOLVERS, Params
from .session import NMPCSession, stance_heights

#: Largest MPC period in reference samples, m = T / dt (as linear_mpc).
MAX_PERIOD_SAMPLES = 1000


@dataclass(frozen=True)
class NMPCSetup:
    """What :meth:`VariableHeightNMPC.setup` returns (the model and the periods)."""

    dt: float
    m: int
    fine: CartTable
    coarse: CartTable
    com_height: float
    gravity: float


def periods_per_tick(params: Params, dt: float) -> int:
    """m = T / dt, or :class:`ParameterError` when T is not an integer multiple of ``dt``."""
    if params.period is None:
        return 1
    ratio = params.period / dt
    m = int(round(ratio))
    if not 1 <= m <= MAX_PERIOD_SAMPLES or abs(ratio - m) > 1e-9 * max(1.0, ratio):
        raise ParameterError(
            f"{NAME}.period", params.period,
            f"an integer multiple (1 to {MAX_PERIOD_SAMPLES}) of the reference's dt = {dt:g} s, "
            "or None",
        )  # fmt: skip
    return m


class VariableHeightNMPC(PatternGenerator):
    """The variable-height NMPC (module docstring)."""

    name = NAME
    Params = Params
    capabilities = Capabilities(online=True, replans_from_state=True, varies_height=True)

    def setup(self, model: LIPM, dt: float) -> NMPCSetup:
        """The fine and coarse triple integrators of ``model`` (the NLP itself needs the
        reference's polygon size and is built per session)."""
        if not isinstance(model, LIPM):
            raise ParameterError("model", type(model).__name__, "a LIPM")
        dt = as_float("dt", dt, ParameterError)
        if not dt > 0.0:
            raise ParameterError("dt", dt, "a positive period [s]")
        m = periods_per_tick(self.params, dt)
        return NMPCSetup(
            dt=dt,
            m=m,
            fine=model.cart_table(dt),
            coarse=model.cart_table(m * dt),
            com_height=model.com_height,
            gravity=model.gravity,
        )

    def session(self, reference: ZmpReference, model: LIPM, prepared: NMPCSetup) -> NMPCSession:
        """A tick-by-tick session over ``reference``: one NLP per MPC period."""
        s = check_set_up(prepared, NMPCSetup, reference, model)
        rows = max(len(p) for p in reference.polygons)
        nlp = build_nlp(self.params, s.fine, s.coarse, s.m, rows, s.gravity)
        return NMPCSession(self.params, s, nlp, reference)

    def compute(self, reference: ZmpReference, model: LIPM, prepared: NMPCSetup) -> CoMStates:
        """The session stepped over the whole reference with no measured state."""
        session = self.session(reference, model, prepared)
        m = session.period_samples
        return CoMStates.concatenate([session.step(k) for k in range(0, len(reference), m)])


def exact_zmp(com: np.ndarray, acc: np.ndarray, ground: np.ndarray, g: float) -> np.ndarray:
    """The point-mass ZMP (n, 2) [m] of CoM positions ``com`` (n, 3) and accelerations
    ``acc`` (n, 3) over ground heights ``ground`` (n,): ``c - (c_z - z) c'' / (c_z'' + g)``."""
    com, acc = np.asarray(com, float), np.asarray(acc, float)
    lever = (com[:, 2] - np.asarray(ground, float)) / (acc[:, 2] + g)
    return com[:, :2] - lever[:, None] * acc[:, :2]


__all__ = [
    "NLP",
    "NMPCSetup",
    "Params",
    "SOLVERS",
    "VariableHeightNMPC",
    "exact_zmp",
    "jit_available",
    "stance_heights",
]
