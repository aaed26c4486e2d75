"""The generator registry: lookup by name, errors, run-time registration, parameter checks."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pytest

import zmpbench
from zmpbench import (
    LIPM,
    CoMStates,
    FootstepPlan,
    ParameterError,
    PatternGenerator,
    UnknownGeneratorError,
    zmp_reference,
)
from zmpbench.registry import _registry


@dataclass(frozen=True)
class _EchoParams:
    gain: float = 1.0  # [-]

    def __post_init__(self) -> None:
        if not 0 < self.gain <= 10:
            raise ParameterError("echo.gain", self.gain, "a number in (0, 10]")


class _Echo(PatternGenerator):
    """A test-only generator: CoM = gain * reference ZMP (not a real walk)."""

    name = "_test_echo"
    Params = _EchoParams

    def setup(self, model, dt):
        return None

    def compute(self, reference, model, prepared):
        com = self.params.gain * reference.zmp
        z = np.zeros_like(com)
        return CoMStates(com, z, z, z, com)


@pytest.fixture
def echo():
    zmpbench.register(_Echo)
    yield _Echo
    _registry.pop(_Echo.name, None)


def test_builtin_generators_are_registered_through_entry_points():
    names = zmpbench.list_generators()
    for expected in (
        "convolution_sum",
        "convolution_sum_recursive",
        "preview_control",
        "linear_mpc",
    ):
        assert expected in names


def test_unknown_name_lists_known_generators():
    with pytest.raises(UnknownGeneratorError, match=r"'nope'.*convolution_sum") as exc:
        zmpbench.get_generator("nope")
    assert "preview_control" in exc.value.known
    assert isinstance(exc.value, KeyError)


def test_runtime_registration_and_generate(echo):
    assert "_test_echo" in zmpbench.list_generators()
    gen = zmpbench.get_generator("_test_echo", gain=2.0)
    ref = zmp_reference(FootstepPlan.straight_walk(2, 0.1, 0.078, 1.0, 0.2), 0.05)
    traj = gen.generate(ref, LIPM(0.25))
    np.testing.assert_allclose(traj.com, 2.0 * ref.zmp)
    assert traj.generator == "_test_echo"
    assert traj.params == {"gain": 2.0}
    assert traj.compute_time >= 0 and traj.setup_time >= 0


def test_unknown_and_out_of_range_parameters(echo):
    with pytest.raises(ParameterError, match=r"_test_echo\.gian = 3.*among \['gain'\]"):
        zmpbench.get_generator("_test_echo", gian=3)
    with pytest.raises(ParameterError, match=r"echo\.gain = 11.*\(0, 10\]"):
        zmpbench.get_generator("_test_echo", gain=11)


def test_parameters_lists_defaults(echo):
    assert echo.parameters() == {"gain": 1.0}


def test_register_rejects_non_generators():
    with pytest.raises(TypeError):
        zmpbench.register(int)  # type: ignore[arg-type]
