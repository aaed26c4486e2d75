"""The error family crosses process boundaries: every zmpbench error pickles back to itself (class,
message, attributes), so an error raised in a sweep's or the terrain runs' worker reaches the
caller as the typed error, not as a broken process pool."""

from __future__ import annotations

import pickle
from concurrent.futures import ProcessPoolExecutor

import numpy as np
import pytest

import analysis.cli_errors
import analysis.metric_record
import zmpbench.plan_file_reader
import zmpbench.robots.base
import zmpbench.sim.stabilizer
import zmpbench.terrain.base
from zmpbench.errors import (
    CapabilityError,
    ParameterError,
    SolverError,
    UnknownNameError,
    ValidationError,
    ZmpBenchError,
)


def _family(cls: type) -> list[type]:
    out = [cls]
    for sub in cls.__subclasses__():
        out += _family(sub)
    return out


def _example(cls: type) -> ZmpBenchError:
    """An instance of ``cls`` made through its own constructor."""
    if issubclass(cls, zmpbench.plan_file_reader.PlanFileError):
        return cls("plan.toml", "footsteps[3].position", [0.1, 1e9], "a position within 1 km")
    if issubclass(cls, ValidationError):
        return cls("horizon", -3, "an integer in [1, 2000]", "a test")
    if issubclass(cls, UnknownNameError):
        return cls("nope", ["a", "b"])
    if issubclass(cls, CapabilityError):
        return cls("convolution_sum", "replans_from_state", "it is acausal")
    if issubclass(cls, SolverError):
        return cls(1.25, "infeasible", "daqp")
    if issubclass(cls, zmpbench.robots.base.UnreachableError):
        return cls("L", np.eye(4), "reach", "0.25 m of 0.2 m")
    return cls("a message")


FAMILY = _family(ZmpBenchError)


def test_the_family_is_the_one_this_file_knows():
    """Every error class the package defines is found (a new one is covered by the round trip)."""
    names = {c.__name__ for c in FAMILY}
    assert {"PlanFileError", "TerrainError", "UnreachableError", "UsageError",
            "UnknownMetricError", "UnknownStabilizerError"} <= names  # fmt: skip
    assert analysis.cli_errors and analysis.metric_record and zmpbench.sim.stabilizer
    assert zmpbench.terrain.base


@pytest.mark.parametrize("cls", FAMILY, ids=lambda c: c.__name__)
def test_every_error_pickles_back_to_itself(cls):
    err = _example(cls)
    back = pickle.loads(pickle.dumps(err))
    assert type(back) is cls
    assert str(back) == str(err)
    assert back.args == err.args
    for key, value in vars(err).items():
        if isinstance(value, np.ndarray):
            np.testing.assert_array_equal(getattr(back, key), value)
        else:
            assert getattr(back, key) == value, key


def _raise_in_worker() -> None:
    raise ParameterError("contact.cfm", -1.0, "a number >= 0")


def test_an_error_in_a_worker_process_reaches_the_caller_typed():
    with ProcessPoolExecutor(max_workers=1) as pool:
        fut = pool.submit(_raise_in_worker)
        with pytest.raises(ParameterError, match="contact.cfm = -1.0 is not accepted") as exc:
            fut.result()
    assert exc.value.name == "contact.cfm" and exc.value.value == -1.0
