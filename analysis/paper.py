"""The numbers behind the seed paper's Figs. 2 and 3 (Sec. II-B/C): a step ZMP reference and a
gradually rising one through the convolution sum, with the CoM, acceleration and jerk they yield.

Captions of both figures: ``T_s = 10 ms``, ``l = 1 m``, ``lambda = sqrt(|g| / l) = 3.1315 1/s``
(g = 9.8066 m/s^2). The paper gives neither the step's height nor its time; the choice made here
is a 0.1 m step at t = 2 s in a 5 s window (:data:`STEP_HEIGHT`, :data:`STEP_TIME`,
:data:`WINDOW`).

Fig. 3's reference rises at constant speed over a ramp whose duration comes from the jerk-bound
design of Sec. II-C (Eqs. 9-12): with a stated jerk bound and maximum CoM speed,
``v_zmp = max_zmp_speed(l, max_jerk, max_com_speed)`` (Eq. 9) and the ramp lasts
``PEAK_FACTORS["linear"] * height / v_zmp`` (Eq. 11; the peak factor of a constant-speed transfer
is 1). The ramp is centred on the step time, so both references pass their midpoint together.

The figure modules (``paper_repro.fig2``, ``paper_repro.fig3``) only draw what
:func:`fig2_response` and :func:`fig3_response` return.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from analysis.jsonio import plain
from analysis.metrics import max_abs, peak_speed, tracking_error
from zmpbench.checks import in_range, positive
from zmpbench.errors import ValidationError
from zmpbench.jerk_bound import max_zmp_speed
from zmpbench.lipm import GRAVITY, LIPM
from zmpbench.reference import PEAK_FACTORS, ZmpReference
from zmpbench.registry import get_generator

#: Sampling period of Figs. 2-3, T_s (captions) [s].
PAPER_DT = 0.01
#: Pendulum length of Figs. 2-3, l (captions) [m]; lambda = sqrt(9.8066 / 1) = 3.1315 1/s.
PAPER_LENGTH = 1.0
#: Step height of the ZMP reference (our choice; the paper does not give it) [m].
STEP_HEIGHT = 0.1
#: Time of the step, and centre of Fig. 3's ramp (our choice) [s].
STEP_TIME = 2.0
#: Length of the window drawn (our choice) [s].
WINDOW = 5.0
#: Jerk bound of Fig. 3's design (our choice, at l = 1 m) [m/s^3].
FIG3_MAX_JERK = 3.0
#: Maximum CoM speed assumed in Fig. 3's design, Eq. 9 (our choice; checked afterwards) [m/s].
FIG3_MAX_COM_SPEED = 0.12
#: The generator drawn (registered name).
GENERATOR = "convolution_sum"


def paper_model() -> LIPM:
    """The LIPM of the captions of Figs. 2-3: H = l = 1 m, |g| = 9.8066 m/s^2."""
    return LIPM(com_height=PAPER_LENGTH, gravity=GRAVITY)


@dataclass(frozen=True)
class ZmpResponse:
    """A ZMP reference (x axis) and the CoM a generator yields for it, with headline metrics.

    Attributes:
        name: the figure (``"fig2"``, ``"fig3"``).
        times: sample times, shape (n,) [s].
        zmp_reference: reference ZMP, shape (n,) [m].
        zmp_model: the model ZMP of the generated CoM (generator's discrete model), (n,) [m].
        com: CoM position, (n,) [m].
        com_velocity: (n,) [m/s].
        com_acceleration: (n,) [m/s^2].
        com_jerk: (n,) [m/s^3].
        parameters: everything that defines the run (units in the keys).
        metrics: headline numbers (units in the keys), see :func:`response_metrics`.
    """

    name: str
    times: np.ndarray
    zmp_reference: np.ndarray
    zmp_model: np.ndarray
    com: np.ndarray
    com_velocity: np.ndarray
    com_acceleration: np.ndarray
    com_jerk: np.ndarray
    parameters: Mapping[str, Any] = field(default_factory=dict)
    metrics: Mapping[str, float] = field(default_factory=dict)

    def to_json(self, max_points: int = 1000) -> dict[str, Any]:
        """A JSON-friendly dict: parameters, metrics and the series drawn.

        Series longer than ``max_points`` are downsampled by a constant stride (first and last
        samples kept); ``series.stride`` says by how much. The metrics are always computed on the
        full-rate series.
        """
        n = self.times.size
        stride = max(1, -(-n // max(int(max_points), 2)))
        idx = np.unique(np.r_[np.arange(0, n, stride), n - 1])
        series = {
            "stride": int(stride),
            "time_s": self.times[idx].tolist(),
            "zmp_reference_m": self.zmp_reference[idx].tolist(),
            "zmp_model_m": self.zmp_model[idx].tolist(),
            "com_m": self.com[idx].tolist(),
            "com_velocity_m_s": self.com_velocity[idx].tolist(),
            "com_acceleration_m_s2": self.com_acceleration[idx].tolist(),
            "com_jerk_m_s3": self.com_jerk[idx].tolist(),
        }
        return {
            "figure": self.name,
            "parameters": dict(self.parameters),
            "metrics": dict(self.metrics),
            "series": series,
        }


def step_reference(
    height: float = STEP_HEIGHT,
    step_time: float = STEP_TIME,
    window: float = WINDOW,
    dt: float = PAPER_DT,
) -> ZmpReference:
    """Fig. 2's reference: x_zmp = 0 before ``step_time``, ``height`` from it on [m]."""
    t = _times(window, dt)
    if not 0.0 < step_time < t[-1]:
        raise ValidationError(
            "step_time", step_time, f"a time in (0, {t[-1]:g}) s (inside the window)"
        )
    return ZmpReference.from_samples(np.where(t >= step_time - 1e-9 * dt, height, 0.0), dt)


def ramp_reference(
    height: float = STEP_HEIGHT,
    ramp_duration: float = 0.5,
    centre: float = STEP_TIME,
    window: float = WINDOW,
    dt: float = PAPER_DT,
) -> ZmpReference:
    """Fig. 3's reference: a linear rise from 0 to ``height`` [m] over ``ramp_duration`` [s]
    centred at ``centre`` [s]."""
    t = _times(window, dt)
    d = positive("ramp_duration", ramp_duration)
    lo, hi = centre - d / 2.0, centre + d / 2.0
    if not (0.0 < lo and hi < t[-1]):
        raise ValidationError(
            "ramp_duration",
            ramp_duration,
            f"a ramp inside the window (0, {t[-1]:g}) s around {centre:g} s",
        )
    return ZmpReference.from_samples(height * np.clip((t - lo) / d, 0.0, 1.0), dt)


def ramp_duration_from_jerk_bound(
    height: float, max_jerk: float, max_com_speed: float, model: LIPM
) -> float:
    """Shortest constant-speed rise of ``height`` [m] that keeps |jerk| <= ``max_jerk`` [s].

    Seed paper Eqs. 9 and 11: ``PEAK_FACTORS["linear"] * |height| / max_zmp_speed(H, j, v)``.
    """
    v = max_zmp_speed(model.com_height, max_jerk, max_com_speed, model.gravity)
    return PEAK_FACTORS["linear"] * abs(height) / v


def _times(window: float, dt: float) -> np.ndarray:
    window = positive("window", window)
    dt = in_range("dt", dt, 0.0, window / 3.0, low_open=True)
    return np.arange(int(round(window / dt)) + 1) * dt


def response(
    name: str,
    reference: ZmpReference,
    model: LIPM,
    generator: str = GENERATOR,
    params: Mapping[str, Any] | None = None,
    parameters: Mapping[str, Any] | None = None,
) -> ZmpResponse:
    """Run a registered generator on ``reference`` and keep the x axis with its metrics."""
    gen = get_generator(generator, **dict(params or {}))
    traj = gen.generate(reference, model)
    x = slice(None), 0
    out = ZmpResponse(
        name=name,
        times=np.asarray(traj.times, dtype=float),
        zmp_reference=np.asarray(reference.zmp[x]),
        zmp_model=np.asarray(traj.zmp[x]),
        com=np.asarray(traj.com[x]),
        com_velocity=np.asarray(traj.com_velocity[x]),
        com_acceleration=np.asarray(traj.com_acceleration[x]),
        com_jerk=np.asarray(traj.com_jerk[x]),
    )
    params_out = {
        "generator": generator,
        "generator_params": {k: plain(v) for k, v in traj.params.items()},
        "dt_s": reference.dt,
        "com_height_m": model.com_height,
        "gravity_m_s2": model.gravity,
        "lambda_1_s": model.omega,
        "window_s": float(out.times[-1]),
        **dict(parameters or {}),
    }
    return ZmpResponse(
        **{**out.__dict__, "parameters": params_out, "metrics": response_metrics(out)}
    )


def response_metrics(r: ZmpResponse) -> dict[str, float]:
    """Headline numbers of a response (units in the keys).

    ``max_abs_jerk_m_s3``, ``max_abs_acc_m_s2``, ``peak_com_speed_m_s``, the model ZMP's
    ``zmp_error_rms_m`` and ``zmp_error_max_m`` against the reference, ``com_final_m`` and
    ``com_final_offset_m`` (last CoM sample minus last reference sample).
    """
    err = tracking_error(r.zmp_model, r.zmp_reference)
    return {
        "max_abs_jerk_m_s3": float(max_abs(r.com_jerk)[0]),
        "max_abs_acc_m_s2": float(max_abs(r.com_acceleration)[0]),
        "peak_com_speed_m_s": peak_speed(r.com_velocity),
        "zmp_error_rms_m": float(err.rms[0]),
        "zmp_error_max_m": float(err.max[0]),
        "com_final_m": float(r.com[-1]),
        "com_final_offset_m": float(r.com[-1] - r.zmp_reference[-1]),
    }


def fig2_response(
    height: float = STEP_HEIGHT,
    step_time: float = STEP_TIME,
    window: float = WINDOW,
    dt: float = PAPER_DT,
    model: LIPM | None = None,
    generator: str = GENERATOR,
    params: Mapping[str, Any] | None = None,
) -> ZmpResponse:
    """Fig. 2: the step ZMP reference through the convolution sum (defaults: the captions' model,
    a 0.1 m step at 2 s, 5 s window, T_s = 10 ms)."""
    model = model or paper_model()
    ref = step_reference(height, step_time, window, dt)
    extra = {"reference": "step", "step_height_m": height, "step_time_s": step_time}
    return response("fig2", ref, model, generator, params, extra)


def fig3_response(
    height: float = STEP_HEIGHT,
    centre: float = STEP_TIME,
    window: float = WINDOW,
    dt: float = PAPER_DT,
    max_jerk: float = FIG3_MAX_JERK,
    max_com_speed: float = FIG3_MAX_COM_SPEED,
    ramp_duration: float | None = None,
    model: LIPM | None = None,
    generator: str = GENERATOR,
    params: Mapping[str, Any] | None = None,
    compare_with_step: bool = True,
) -> ZmpResponse:
    """Fig. 3: the gradually rising reference, a linear ramp whose duration comes from the jerk
    bound (Eqs. 9, 11) unless ``ramp_duration`` [s] is given.

    With ``compare_with_step`` the metrics also hold ``step_max_abs_jerk_m_s3`` (Fig. 2's step of
    the same height at the ramp's centre) and ``jerk_reduction_factor`` (step / ramp max |jerk|).
    """
    model = model or paper_model()
    extra: dict[str, Any] = {
        "reference": "linear ramp",
        "step_height_m": height,
        "ramp_centre_s": centre,
    }
    if ramp_duration is None:
        ramp_duration = ramp_duration_from_jerk_bound(height, max_jerk, max_com_speed, model)
        v = max_zmp_speed(model.com_height, max_jerk, max_com_speed, model.gravity)
        extra |= {
            "design_max_jerk_m_s3": max_jerk,
            "design_max_com_speed_m_s": max_com_speed,
            "design_max_zmp_speed_m_s": v,
            "peak_factor": PEAK_FACTORS["linear"],
        }
    extra["ramp_duration_s"] = ramp_duration
    ref = ramp_reference(height, ramp_duration, centre, window, dt)
    out = response("fig3", ref, model, generator, params, extra)
    if not compare_with_step:
        return out
    step = fig2_response(height, centre, window, dt, model, generator, params)
    metrics = dict(out.metrics)
    metrics["step_max_abs_jerk_m_s3"] = step.metrics["max_abs_jerk_m_s3"]
    metrics["jerk_reduction_factor"] = (
        step.metrics["max_abs_jerk_m_s3"] / metrics["max_abs_jerk_m_s3"]
    )
    return ZmpResponse(**{**out.__dict__, "metrics": metrics})
