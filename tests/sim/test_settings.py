"""WalkSettings: one validated object, addressed by dotted paths, round-tripped through dicts."""

import dataclasses

import pytest

from zmpbench.errors import ParameterError
from zmpbench.sim.engine_defaults import PYBULLET_SEQUENTIAL_IMPULSE
from zmpbench.sim.settings import FLAT_NAMES, Push, WalkSettings


def test_every_path_is_addressable_and_flat_names_map_to_one_path():
    s = WalkSettings()
    paths = WalkSettings.paths()
    assert len(paths) == len(set(paths))
    for path in paths:
        assert s.get(path) == s[path]
    for flat, path in FLAT_NAMES.items():
        assert path in paths, flat
        assert s.get(flat) == s.get(path)


def test_dict_round_trip_and_flat_equals_dotted():
    s = WalkSettings().replace(
        {"swing.height": 0.03, "feedback.mode": "replan", "timing.control_dt": 0.005}
    )
    s = s.replace(pushes=[{"start": 1.0, "duration": 0.1, "force": (5.0, 0.0, 0.0)}])
    assert WalkSettings.from_dict(s.to_dict()) == s
    assert s.disturbances.pushes == (Push(1.0, 0.1, (5.0, 0.0, 0.0)),)
    assert WalkSettings().replace(swing_height=0.03) == WalkSettings().replace(
        {"swing.height": 0.03}
    )
    assert s.timing.control_every == 2


@pytest.mark.parametrize(
    ("path", "value"),
    [
        ("timing.physics_dt", 0.0), ("timing.physics_dt", float("nan")),
        ("timing.ik_dt", 0.0015), ("timing.control_dt", 0.0015), ("timing.generator_dt", 1e-4),
        ("timing.settle_time", 1e300), ("timing.max_time", -1.0), ("swing.height", 0.5),
        ("swing.window", (0.6, 0.5)), ("swing.window", "ab"), ("swing.toe_end", 0.1),
        ("com_height.height", 0.0), ("com_height.pelvis_mode", "free"),
        ("servo.bandwidth", 0.0), ("contact.solver_iterations", 0),
        ("contact.solver_iterations", 2.5), ("contact.lateral_friction", float("nan")),
        ("contact.friction_anchor", "yes"), ("contact.friction_anchor", 1), ("contact.cfm", 0.1),
        ("contact.solver", "lemke"),
        ("feedback.mode", "closed"), ("feedback.estimator", "oracle"),
        ("feedback.ik_limits", "clip"), ("feedback.ik_limits", None),
        ("disturbances.sensor_noise_n", -1.0), ("disturbances.seed", -1),
        ("disturbances.seed", "x"), ("disturbances.pushes", "push"),
        ("fall.max_tilt_deg", 0.0), ("reference_shape", "cubic"), ("plan_per_step", "yes"),
        ("engine", "webots"), ("contact.sole", "spheres"), ("servo.model", "soft"),
        ("contact.stiffness", 2e4), ("contact.stiffness", -1.0), ("contact.stiffness", "hard"),
        ("disturbances.impulses", "push"), ("disturbances.sensor_bias_n", 101.0),
        ("disturbances.sensor_bias_n", "x"), ("disturbances.sensor_bias_n", (0.1,)),
        ("disturbances.sensor_bias_per_pad_n", "x"), ("disturbances.sensor_bias_per_pad_n", (200.0,)),
        ("disturbances.servo_latency_ticks", -1), ("disturbances.servo_latency_ticks", 1.5),
        ("disturbances.servo_latency_ticks", 1001), ("servo.lock_upper_body", "yes"),
        ("disturbances.terrain_step_m", 0.11), ("disturbances.terrain_step_m", "x"),
        ("disturbances.terrain_slope_deg", -15.5), ("disturbances.terrain_slope_deg", float("inf")),
        ("disturbances.terrain_error_x_m", float("nan")), ("disturbances.terrain_error_x_m", 101.0),
        ("disturbances.payload_kg", -0.1), ("disturbances.payload_kg", 10.5),
        ("disturbances.payload_offset_m", (0.6, 0.0, 0.0)), ("disturbances.payload_offset_m", (0.0, 0.0)),
        ("disturbances.payload_offset_m", "x"), ("disturbances.payload_link", ""),
        ("disturbances.payload_link", 3), ("contact.noslip_iterations", 0),
        ("contact.noslip_iterations", 2.5), ("contact.solver", "lemke"), ("contact.solver", 1),
        ("contact.cfm", -1e-6), ("contact.cfm", 0.02), ("contact.cfm", "x"),
    ],
)  # fmt: skip
def test_a_bad_value_names_its_setting_and_value(path, value):
    with pytest.raises(ParameterError) as err:
        WalkSettings().replace({path: value})
    assert err.value.name == path


def test_unknown_settings_are_refused_naming_them():
    with pytest.raises(ParameterError, match="swing.heigth"):
        WalkSettings().replace({"swing.heigth": 0.1})
    with pytest.raises(ParameterError, match="swing.heigth"):
        WalkSettings.from_dict({"swing": {"heigth": 0.1}})
    with pytest.raises(ParameterError, match="a mapping"):
        WalkSettings.from_dict([("swing.height", 0.1)])


def test_a_flat_name_out_of_range_is_named_as_given():
    with pytest.raises(ParameterError, match=r"swing_height = 0\.5 .*swing\.height"):
        WalkSettings().replace(swing_height=0.5)


def test_settings_are_frozen():
    with pytest.raises(dataclasses.FrozenInstanceError):
        WalkSettings().swing.height = 0.1  # type: ignore[misc]


def test_webots_contact_is_odes_soft_constraint_as_spring_and_damper():
    """ERP = h k / (h k + c) and CFM = 1 / (h k + c) (ODE's manual) hold for the stated k, c
    at Webots' step: the figures of ``docs/simulation.md`` (20 kN/m, 500 N s/m)."""
    from zmpbench.sim import settings as s

    h, k, c = s.WEBOTS_STEP_S, s.WEBOTS_CONTACT_STIFFNESS, s.WEBOTS_CONTACT_DAMPING
    assert h * k / (h * k + c) == pytest.approx(s.WEBOTS_SOFT_ERP)
    assert 1.0 / (h * k + c) == pytest.approx(s.WEBOTS_SOFT_CFM)
    assert (k, c) == pytest.approx((20_000.0, 500.0))
    both = WalkSettings().replace(
        {"contact.stiffness": k, "contact.damping": c, **PYBULLET_SEQUENTIAL_IMPULSE}
    )
    assert (both.contact.stiffness, both.contact.damping) == (k, c)
    with pytest.raises(ParameterError) as err:  # the direct solver has no contact spring
        WalkSettings().replace({"contact.stiffness": k, "contact.damping": c})
    assert err.value.name == "contact.stiffness" and "contact.solver = 'si'" in str(err.value)


@pytest.mark.parametrize("value", [-1, 1001, 2.5, "ten", None])
def test_bad_noslip_iterations_on_mujoco_name_the_setting(value):
    with pytest.raises(ParameterError) as err:
        WalkSettings().replace({"engine": "mujoco", "contact.noslip_iterations": value})
    assert err.value.name == "contact.noslip_iterations"


def test_noslip_iterations_reach_mujocos_model():
    from zmpbench.robots import get_robot
    from zmpbench.sim.engines import make_world

    for n in (0, 3):
        s = WalkSettings().replace({"engine": "mujoco", "contact.noslip_iterations": n})
        with make_world(s, get_robot()) as w:
            assert w.model.opt.noslip_iterations == n
