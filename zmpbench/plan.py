"""Footstep plans (seed paper, Sec. II-C); the jerk-bounded double-support duration they use
(Eqs. 9-12) is in :mod:`zmpbench.jerk_bound`.

A :class:`FootstepPlan` is a sequence of footsteps with per-step timing. Its first two footsteps are
the initial stance (both feet on the ground); each later footstep is one swing of that foot.

Timeline of a plan with ``n`` swings (``n = len(footsteps) - 2``)::

    initial_rest | DSP 0 | SSP 0 | DSP 1 | SSP 1 | ... | DSP n-1 | SSP n-1 | DSP n | final_rest

* during DSP ``j`` (``j < n``) both feet ``footsteps[j]`` and ``footsteps[j+1]`` are on the ground
  and the ZMP passes from the previous support point to the centre of ``footsteps[j+1]``
  (for ``j = 0`` from the midpoint of the initial stance);
* during SSP ``j`` the foot of ``footsteps[j+2]`` swings to it; ``footsteps[j+1]`` supports;
* DSP ``n`` brings the ZMP to the midpoint of the final stance, where it rests.

The *step duration* of swing ``j`` is ``dsp_durations[j] + ssp_durations[j]``.

Caps (``docs/bad-input.md``): at most :data:`~zmpbench.checks.MAX_SWINGS` swings, coordinates
within +-:data:`~zmpbench.checks.MAX_COORDINATE_M`, a total duration of at most
:data:`~zmpbench.checks.MAX_PLAN_DURATION_S`, soles of at most :data:`MAX_SOLE_M`.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field, replace

import numpy as np

from zmpbench.checks import (
    MAX_COORDINATE_M,
    MAX_PLAN_DURATION_S,
    MAX_SWINGS,
    as_float,
    boolean,
    finite_vector,
    in_range,
    integer,
    non_negative,
    numbers_array,
    positive,
    sequence,
)
from zmpbench.errors import JerkBoundError, PlanError
from zmpbench.jerk_bound import _peak_factor, max_zmp_speed
from zmpbench.lipm import GRAVITY

FEET = ("left", "right")
#: Longest sole side accepted [m].
MAX_SOLE_M = 1e3


def _foot(name: str, value: object) -> str:
    if not isinstance(value, str) or value not in FEET:
        raise PlanError(name, value, "'left' or 'right'")
    return value


@dataclass(frozen=True)
class FootShape:
    """Rectangular sole. Defaults: HOAP-2 sole, 0.098 m x 0.063 m (V6 body description).

    Attributes:
        length: sole length along the foot's x axis [m].
        width: sole width along the foot's y axis [m].
    """

    length: float = 0.098
    width: float = 0.063

    def __post_init__(self) -> None:
        for name in ("length", "width"):
            v = in_range(f"foot.{name}", getattr(self, name), 0.0, MAX_SOLE_M, low_open=True,
                         error=PlanError)  # fmt: skip
            object.__setattr__(self, name, v)

    def corners(self, center: Sequence[float], yaw: float) -> np.ndarray:
        """The sole's four corners in the xy plane, counter-clockwise, shape (4, 2) [m]."""
        hl, hw = self.length / 2.0, self.width / 2.0
        local = np.array([[hl, -hw], [hl, hw], [-hl, hw], [-hl, -hw]])
        c, s = math.cos(yaw), math.sin(yaw)
        rot = np.array([[c, -s], [s, c]])
        return local @ rot.T + np.asarray(center[:2], dtype=float)


@dataclass(frozen=True)
class Footstep:
    """One foot placement.

    Attributes:
        foot: ``"left"`` or ``"right"``.
        position: sole centre in the world frame (x, y, z) [m]; the ZMP reference aims here.
        yaw: heading of the foot about the vertical [rad].
        roll: tilt of the sole about its x axis [rad] (terrain; 0 on flat ground).
        pitch: tilt of the sole about its y axis [rad] (terrain; 0 on flat ground).
    """

    foot: str
    position: tuple[float, float, float]
    yaw: float = 0.0
    roll: float = 0.0
    pitch: float = 0.0

    def __post_init__(self) -> None:
        _foot("foot", self.foot)
        object.__setattr__(
            self,
            "position",
            finite_vector("position", self.position, 3, PlanError, bound=MAX_COORDINATE_M),
        )
        for name in ("yaw", "roll", "pitch"):
            object.__setattr__(self, name, as_float(name, getattr(self, name), PlanError))

    @property
    def xy(self) -> np.ndarray:
        """Sole centre in the horizontal plane, shape (2,) [m]."""
        return np.array(self.position[:2])


def _tuple_of(name: str, values: Sequence[float], check) -> tuple[float, ...]:
    items = sequence(name, values, "a sequence of durations [s]", MAX_SWINGS + 1, PlanError)
    return tuple(check(f"{name}[{i}]", v, PlanError) for i, v in enumerate(items))


@dataclass(frozen=True)
class FootstepPlan:
    """Footsteps and per-step timing. See the module docstring for the timeline.

    Attributes:
        footsteps: the initial stance (two footsteps of different feet), then one per swing.
        ssp_durations: single-support duration of each swing [s], each > 0; ``n`` values.
        dsp_durations: double-support duration before each swing and the final one [s], each >= 0;
            ``n + 1`` values.
        initial_rest: standing time before the first DSP [s], >= 0.
        final_rest: standing time after the last DSP [s], >= 0.
        foot_shape: the sole, for support polygons.
        zmp_speed_limit: the ZMP speed bound (x, y) [m/s] the DSPs were designed for, if any
            (set by :meth:`with_dsp_from_jerk_bound`); ``zmp_reference`` keeps it for every shape.
    """

    footsteps: tuple[Footstep, ...]
    ssp_durations: tuple[float, ...]
    dsp_durations: tuple[float, ...]
    initial_rest: float = 1.0
    final_rest: float = 1.0
    foot_shape: FootShape = field(default_factory=FootShape)
    zmp_speed_limit: tuple[float, float] | None = None

    def __post_init__(self) -> None:
        steps = tuple(
            sequence("footsteps", self.footsteps, "a sequence of Footsteps", MAX_SWINGS + 2,
                     PlanError)
        )  # fmt: skip
        for i, st in enumerate(steps):
            if not isinstance(st, Footstep):
                raise PlanError(f"footsteps[{i}]", st, "a Footstep")
        if len(steps) < 2:
            raise PlanError("footsteps", len(steps), "at least 2 footsteps (the initial stance)")
        for i in range(1, len(steps)):
            if steps[i].foot == steps[i - 1].foot:
                raise PlanError(
                    f"footsteps[{i}].foot",
                    steps[i].foot,
                    f"the other foot than footsteps[{i - 1}] ({steps[i - 1].foot})",
                    "feet must alternate",
                )
        object.__setattr__(self, "footsteps", steps)
        n = len(steps) - 2
        ssp = _tuple_of("ssp_durations", self.ssp_durations, positive)
        dsp = _tuple_of("dsp_durations", self.dsp_durations, non_negative)
        if len(ssp) != n:
            raise PlanError("len(ssp_durations)", len(ssp), f"{n} (one per swing)")
        if len(dsp) != n + 1:
            raise PlanError("len(dsp_durations)", len(dsp), f"{n + 1} (one per swing, one final)")
        object.__setattr__(self, "ssp_durations", ssp)
        object.__setattr__(self, "dsp_durations", dsp)
        object.__setattr__(
            self, "initial_rest", non_negative("initial_rest", self.initial_rest, PlanError)
        )
        object.__setattr__(
            self, "final_rest", non_negative("final_rest", self.final_rest, PlanError)
        )
        if not isinstance(self.foot_shape, FootShape):
            raise PlanError("foot_shape", self.foot_shape, "a FootShape")
        if self.zmp_speed_limit is not None:
            lim = finite_vector("zmp_speed_limit", self.zmp_speed_limit, 2, PlanError)
            for axis, v in zip("xy", lim, strict=True):
                positive(f"zmp_speed_limit.{axis}", v, PlanError)
            object.__setattr__(self, "zmp_speed_limit", lim)
        times = self.phase_times()
        if not np.all(np.isfinite(times)):
            raise PlanError("phase times", times[-1], "finite times")
        if times[-1] > MAX_PLAN_DURATION_S:
            raise PlanError(
                "duration",
                float(times[-1]),
                f"a plan of at most {MAX_PLAN_DURATION_S:g} s (MAX_PLAN_DURATION_S)",
                "the sum of the rests, double and single supports",
            )

    # -- derived ---------------------------------------------------------------------------------
    @property
    def n_swings(self) -> int:
        """Number of swings (footsteps after the initial stance)."""
        return len(self.footsteps) - 2

    @property
    def duration(self) -> float:
        """Total duration of the plan [s]."""
        return float(self.phase_times()[-1])

    def phase_times(self) -> np.ndarray:
        """Phase boundaries [s]: 0, end of initial rest, end of DSP 0, end of SSP 0, ..., end."""
        d = [self.initial_rest]
        for j in range(self.n_swings):
            d += [self.dsp_durations[j], self.ssp_durations[j]]
        d += [self.dsp_durations[-1], self.final_rest]
        return np.concatenate([[0.0], np.cumsum(d)])

    def support_points(self) -> np.ndarray:
        """The ZMP's resting points in order, shape (n + 2, 2) [m].

        The midpoint of the initial stance, the support foot of each swing, the midpoint of the
        final stance. DSP ``j`` moves the ZMP from point ``j`` to point ``j + 1``.
        """
        fs = self.footsteps
        pts = [(fs[0].xy + fs[1].xy) / 2.0]
        pts += [fs[j + 1].xy for j in range(self.n_swings)]
        pts.append((fs[-1].xy + fs[-2].xy) / 2.0)
        return np.array(pts)

    def step_durations(self) -> np.ndarray:
        """DSP + SSP of each swing [s]."""
        return np.array(self.dsp_durations[:-1]) + np.array(self.ssp_durations)

    # -- constructors and transforms -------------------------------------------------------------
    @classmethod
    def straight_walk(
        cls,
        n_steps: int,
        step_length: float,
        step_width: float,
        step_duration: float,
        dsp_duration: float = 0.2,
        *,
        first_swing: str = "right",
        initial_rest: float = 1.0,
        final_rest: float = 1.0,
        foot_shape: FootShape | None = None,
    ) -> FootstepPlan:
        """A straight walk along +x: ``n_steps`` forward steps, then one step closing the feet.

        The feet start side by side at x = 0, ``step_width`` apart. Forward step ``k``
        (k = 1..n_steps) puts its foot at x = k * step_length; the closing step brings the other
        foot beside it. Each swing lasts ``step_duration`` = DSP + SSP [s].
        """
        n = integer("n_steps", n_steps, 1, error=PlanError)
        if n > MAX_SWINGS - 1:
            raise PlanError(
                "n_steps", n_steps,
                f"an integer <= {MAX_SWINGS - 1} (MAX_SWINGS = {MAX_SWINGS} swings, the closing "
                "step included)",
            )  # fmt: skip
        length = as_float("step_length", step_length, PlanError)
        if abs(length) * n > MAX_COORDINATE_M:
            raise PlanError(
                "step_length", step_length,
                f"|step_length| * n_steps <= {MAX_COORDINATE_M:g} m (MAX_COORDINATE_M)",
            )  # fmt: skip
        width = in_range("step_width", step_width, 0.0, MAX_COORDINATE_M, low_open=True,
                         error=PlanError)  # fmt: skip
        T = positive("step_duration", step_duration, PlanError)
        if T * (n + 1) > MAX_PLAN_DURATION_S:
            raise PlanError(
                "step_duration", step_duration,
                f"step_duration * (n_steps + 1) <= {MAX_PLAN_DURATION_S:g} s "
                "(MAX_PLAN_DURATION_S)",
            )  # fmt: skip
        dsp = non_negative("dsp_duration", dsp_duration, PlanError)
        if dsp >= T:
            raise PlanError(
                "dsp_duration", dsp_duration, f"a duration < step_duration = {T:g} s", "SSP > 0"
            )
        _foot("first_swing", first_swing)
        if foot_shape is None:
            foot_shape = FootShape()
        elif not isinstance(foot_shape, FootShape):
            raise PlanError("foot_shape", foot_shape, "a FootShape or None (the HOAP-2 sole)")
        other = "left" if first_swing == "right" else "right"
        side = {"left": width / 2.0, "right": -width / 2.0}
        feet = [first_swing, other]
        steps = [Footstep(f, (0.0, side[f], 0.0)) for f in feet]
        for k in range(1, n + 2):
            f = feet[(k - 1) % 2]
            x = min(k, n) * length
            steps.append(Footstep(f, (x, side[f], 0.0)))
        return cls(
            footsteps=tuple(steps),
            ssp_durations=(T - dsp,) * (n + 1),
            dsp_durations=(dsp,) * (n + 2),
            initial_rest=initial_rest,
            final_rest=final_rest,
            foot_shape=foot_shape,
        )

    def with_dsp_durations(
        self, dsp: Sequence[float], keep_step_duration: bool = True
    ) -> FootstepPlan:
        """A copy with new DSP durations; by default each SSP shrinks so the step duration holds.

        Raises :class:`PlanError` naming the swing whose SSP would vanish.
        """
        dsp = _tuple_of("dsp_durations", dsp, non_negative)
        boolean("keep_step_duration", keep_step_duration, PlanError)
        if len(dsp) != len(self.dsp_durations):
            raise PlanError("len(dsp_durations)", len(dsp), f"{len(self.dsp_durations)}")
        ssp = list(self.ssp_durations)
        if keep_step_duration:
            for j in range(self.n_swings):
                ssp[j] = self.ssp_durations[j] + self.dsp_durations[j] - dsp[j]
                if ssp[j] <= 0.0:
                    raise PlanError(
                        f"dsp_durations[{j}]",
                        dsp[j],
                        f"a duration < the step duration {self.step_durations()[j]:g} s",
                        "the single support would vanish; lengthen the step or loosen the bound",
                    )
        return replace(self, dsp_durations=dsp, ssp_durations=tuple(ssp))

    def required_dsp(
        self, zmp_speed_limit: Sequence[float], peak_factor: float = 1.0
    ) -> np.ndarray:
        """Shortest DSP of each transfer for a ZMP speed bound (Eqs. 11-12) [s].

        ``t_DSP = peak_factor * max(|dx| / vx_max, |dy| / vy_max)`` for the transfer between
        consecutive support points; ``peak_factor`` is the transfer shape's peak-to-mean speed
        ratio (1 for constant speed).
        """
        vx, vy = finite_vector("zmp_speed_limit", zmp_speed_limit, 2, PlanError)
        positive("zmp_speed_limit.x", vx, PlanError)
        positive("zmp_speed_limit.y", vy, PlanError)
        peak_factor = _peak_factor(peak_factor)
        delta = np.abs(np.diff(self.support_points(), axis=0))
        return peak_factor * np.maximum(delta[:, 0] / vx, delta[:, 1] / vy)

    def with_dsp_from_jerk_bound(
        self,
        max_jerk: float,
        max_com_speed: float | Sequence[float],
        com_height: float,
        gravity: float = GRAVITY,
        peak_factor: float = 1.0,
    ) -> FootstepPlan:
        """A copy whose DSPs are the shortest that keep the CoM jerk within ``max_jerk``.

        Seed paper, Eqs. 9-12: the ZMP speed bound per axis from :func:`max_zmp_speed`, then each
        DSP from the support displacement. The step durations are kept (SSPs shrink).
        ``max_com_speed`` is one value for both axes or (x, y) [m/s].
        """
        accepted = "a speed [m/s] >= 0, or two (x, y)"
        arr = numbers_array("max_com_speed", max_com_speed, accepted, JerkBoundError)
        if arr.size not in (1, 2) or arr.ndim > 1:
            raise JerkBoundError("max_com_speed", max_com_speed, accepted)
        speeds = np.broadcast_to(arr.reshape(-1), (2,))
        _peak_factor(peak_factor)
        limit = tuple(max_zmp_speed(com_height, max_jerk, float(v), gravity) for v in speeds)
        plan = self.with_dsp_durations(self.required_dsp(limit, peak_factor))
        return replace(plan, zmp_speed_limit=limit)
