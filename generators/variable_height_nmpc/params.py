"""Parameters of the variable-height NMPC (:class:`Params`), each checked where it comes in."""

from __future__ import annotations

from dataclasses import dataclass

from zmpbench.checks import integer, set_checked_number
from zmpbench.errors import ParameterError

NAME = "variable_height_nmpc"
#: NLP solvers accepted (``solver``). CasADi's ``sqpmethod`` with ``qrqp`` or ``osqp`` was
#: measured and dropped (``docs/generators/variable_height_nmpc.md``).
SOLVERS = ("ipopt",)
#: Largest IPOPT / SQP iteration limit accepted (``max_iter``).
MAX_ITER = 10_000
#: The HOAP-2's CoM height band (below, above) about H [m]: its
#: :func:`zmpbench.robots.height.com_height_band` (upper bound: the support knee at 40 deg; lower:
#: the ankle pitch 5 deg inside its -60 deg), rounded down to 0.1 mm (tested against it).
HOAP2_HEIGHT_BAND = (0.0416, 0.0241)
#: Largest swing-up / swing-down lift of the reference height accepted [m] (as the controller's).
MAX_LIFT = 0.05
#: Largest horizon accepted: the NLP grows like N^2 (condensed states) and CasADi builds it once.
MAX_HORIZON = 200


@dataclass(frozen=True)
class Params:
    """Parameters of :class:`~generators.variable_height_nmpc.VariableHeightNMPC`.

    Attributes:
        horizon: N, MPC periods in the receding horizon; integer in [1, 200].
        period: T, MPC period [s]; an integer multiple of the reference's ``dt``, or None for
            ``dt``. Default 0.1 s, as ``linear_mpc``.
        jerk_weight: w_u, weight on the squared horizontal jerk [1/(m/s^3)^2]; > 0.
        zmp_weight: w_z, weight on the squared exact-ZMP tracking error [1/m^2]; >= 0.
        vertical_jerk_weight: w_uz, weight on the squared vertical jerk; > 0.
        height_weight: w_h, weight on the squared CoM height error against the reference height
            (``H`` above the level of :func:`~generators.variable_height_nmpc.session.height_levels`)
            [1/m^2]; >= 0.
        height_below, height_above: how far the CoM may go below / above ``H`` over the support
            [m], each in [0, H). The upper bound is taken over the *lower* stance foot and the
            lower bound over the *higher* one (both legs must reach in double support). Default
            the HOAP-2's band (:data:`HOAP2_HEIGHT_BAND`, derived from its leg IK by
            :func:`zmpbench.robots.height.com_height_band`: 41.6 mm below, 24.1 mm above).
        rise_fraction: the reference height in double support is ``H`` above the lower foot plus
            this share of the feet's height difference; in [0, 1]. Default 0.35, the walking
            controller's: H above the support's own blend (the ZMP's) puts the CoM high over
            the rear foot late in the double support, and its leg runs out of reach (0.200005 m
            of 0.2 on the 30 mm stairs up).
        swing_up_lift: how much higher the reference height goes in the single support of a
            swing landing higher than it lifts off (stairs up, upslopes), ``swing_up_lift *
            sin^2(pi u)`` over the single support's phase ``u`` [m]; in [0, 0.05] (the band
            still bounds the height).
            Default 0.015 m, the walking controller's: a CoM higher over the stance foot lets
            the swing leg fold less (without it the swing leg's ankle roll needs 24.13 deg of 24
            on the 30 mm stairs up).
        swing_down_lift: the same for a swing landing lower (stairs down, downslopes) [m]; in
            [0, 0.05]. Default 0.005 m, the walking controller's: the stance hip leans
            less for the same sway (without it the left hip roll needs 15.007 deg of 15 on the
            15 deg downslope).
        solver: ``"ipopt"`` (interior point, exact Hessian, through CasADi's ``nlpsol``).
        tol: the NLP's convergence and constraint tolerance; in (0, 1e-2].
        max_iter: iteration limit; integer in [1, 10000].
        jit: compile the NLP's functions with CasADi's JIT (needs a C compiler; without one a
            warning and the interpreted functions).
    """

    horizon: int = 16
    period: float | None = 0.1
    jerk_weight: float = 1.0
    zmp_weight: float = 1e4
    vertical_jerk_weight: float = 1.0
    height_weight: float = 1e4
    height_below: float = HOAP2_HEIGHT_BAND[0]
    height_above: float = HOAP2_HEIGHT_BAND[1]
    rise_fraction: float = 0.35
    swing_up_lift: float = 0.015
    swing_down_lift: float = 0.005
    solver: str = "ipopt"
    tol: float = 1e-9
    max_iter: int = 200
    jit: bool = False

    def __post_init__(self) -> None:
        def num(name: str, ok, accepted: str) -> None:
            set_checked_number(self, NAME, name, ok, accepted, ParameterError)

        integer(f"{NAME}.horizon", self.horizon, 1, MAX_HORIZON, error=ParameterError)
        integer(f"{NAME}.max_iter", self.max_iter, 1, MAX_ITER, error=ParameterError)
        if self.period is not None:
            num("period", lambda v: v > 0, "a positive duration [s] or None (the reference's dt)")
        num("jerk_weight", lambda v: 0 < v <= 1e12, "a number in (0, 1e12]")
        num("vertical_jerk_weight", lambda v: 0 < v <= 1e12, "a number in (0, 1e12]")
        num("zmp_weight", lambda v: 0 <= v <= 1e12, "a number in [0, 1e12]")
        num("height_weight", lambda v: 0 <= v <= 1e12, "a number in [0, 1e12]")
        num("height_below", lambda v: 0 <= v < 1.0, "a distance in [0, 1) m (below H)")
        num("height_above", lambda v: 0 <= v < 1.0, "a distance in [0, 1) m")
        num("rise_fraction", lambda v: 0 <= v <= 1, "a share in [0, 1]")
        for name in ("swing_up_lift", "swing_down_lift"):
            num(name, lambda v: 0 <= v <= MAX_LIFT, f"a distance in [0, {MAX_LIFT:g}] m")
        num("tol", lambda v: 0 < v <= 1e-2, "a number in (0, 1e-2]")
        if not isinstance(self.solver, str) or self.solver not in SOLVERS:
            raise ParameterError(f"{NAME}.solver", self.solver, f"one of {list(SOLVERS)}")
        if not isinstance(self.jit, bool):
            raise ParameterError(f"{NAME}.jit", self.jit, "True or False")
