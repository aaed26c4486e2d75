"""PyBullet's constraint solver (``contact.solver``, ``contact.cfm``, ``contact.friction_anchor``):
the choice reaches the engine, bad values are typed errors, the engine defaults follow the engine,
and the direct solver (the default) gives the rigid pads the force split of equally compliant
pads, which the iterative solver leaves to chance."""

from __future__ import annotations

import numpy as np
import pytest

from zmpbench.errors import ParameterError
from zmpbench.robots import get_robot
from zmpbench.sim.engine_defaults import ENGINE_DEFAULTS
from zmpbench.sim.engines import make_world
from zmpbench.sim.pybullet_world import PyBulletWorld
from zmpbench.sim.settings import WalkSettings

ROBOT = get_robot("hoap2")


@pytest.mark.parametrize(
    ("kwargs", "name"),
    [
        ({"solver": "lemke"}, "solver"),
        ({"solver": None}, "solver"),
        ({"cfm": -1e-6}, "cfm"),
        ({"cfm": 0.1}, "cfm"),
        ({"cfm": float("nan")}, "cfm"),
        ({"solver_iterations": 0}, "solver_iterations"),
        ({"friction_anchor": "yes"}, "friction_anchor"),
    ],
)
def test_bad_solver_options_are_typed_errors(kwargs: dict, name: str) -> None:
    with pytest.raises(ParameterError) as exc:
        PyBulletWorld(ROBOT, **kwargs)
    assert exc.value.name == name


@pytest.mark.parametrize(
    ("path", "value"),
    [("contact.solver", "dantzig"), ("contact.cfm", 1e-5), ("contact.friction_anchor", True)],
)
def test_pybullet_solver_settings_are_refused_with_mujoco(path: str, value: object) -> None:
    """MuJoCo solves its contacts with Newton's method: the PyBullet-only settings are an error
    there, not silently ignored."""
    with pytest.raises(ParameterError) as exc:
        WalkSettings().replace({"engine": "mujoco", path: value})
    assert exc.value.name == path


@pytest.mark.parametrize("engine", sorted(ENGINE_DEFAULTS))
def test_engine_defaults_fill_in_and_follow_the_engine(engine: str) -> None:
    """A default walk of each engine holds that engine's ENGINE_DEFAULTS; switching the engine
    moves the defaults along and keeps what the caller set."""
    other = next(e for e in ENGINE_DEFAULTS if e != engine)
    s = WalkSettings(engine=engine)
    assert {p: s.get(p) for p in ENGINE_DEFAULTS[engine]} == ENGINE_DEFAULTS[engine]
    assert s.changes() == ({} if engine == "pybullet" else {"engine": engine})
    moved = s.replace({"engine": other})
    assert moved == WalkSettings(engine=other)
    kept = s.replace({"engine": other, "timing.physics_dt": 0.002, "timing.ik_dt": 0.004})
    assert kept.timing.physics_dt == 0.002
    assert kept.servo.lock_upper_body == ENGINE_DEFAULTS[other]["servo.lock_upper_body"]
    assert WalkSettings.from_dict(kept.to_dict()) == kept


def _standing_forces(**changes: object) -> tuple[np.ndarray, float]:
    settings = WalkSettings().replace(changes)
    with make_world(settings, ROBOT) as w:
        w.reset_pose(ROBOT.standing_pose())
        w.step(500)
        return w.read().pad_forces.reshape(2, 4), w.total_mass * 9.81


def test_direct_solver_splits_the_weight_as_equally_compliant_pads() -> None:
    """Four rigid pads under a rigid foot are statically indeterminate: the weight and its centre
    of pressure fix three combinations of the four forces, not the fourth, the "twist"
    FL - FR - RL + RR. Equally compliant pads (what a CFM models) carry no twist; Dantzig's
    method with a CFM (PyBullet's default here) finds that split, while 100 sweeps of PyBullet's
    iterative solver leave newtons of it (the sensors read the same CoP, not the same forces)."""
    for cfm in (1e-6, 1e-5):
        forces, weight = _standing_forces(**{"contact.solver": "dantzig", "contact.cfm": cfm})
        assert forces.sum() == pytest.approx(weight, rel=1e-4)
        twist = forces[:, 0] - forces[:, 1] - forces[:, 2] + forces[:, 3]
        assert np.abs(twist).max() < 0.01 * weight / 8
    pgs, _ = _standing_forces(**{"contact.solver": "si", "contact.cfm": 0.0})
    assert np.abs(pgs[:, 0] - pgs[:, 1] - pgs[:, 2] + pgs[:, 3]).max() > 0.1 * weight / 8


def test_switching_the_solver_prints_nothing(capfd: pytest.CaptureFixture[str]) -> None:
    """Bullet prints two lines on every switch to the direct solver; a sweep of thousands of
    walks must not."""
    capfd.readouterr()
    with PyBulletWorld(ROBOT, solver="dantzig", cfm=1e-5):
        pass
    out = capfd.readouterr().out
    assert "solver" not in out.lower() and "dantzig" not in out.lower()
