"""The float fast paths of ``as_float`` and ``finite_vector`` (a plan's footsteps and durations
are re-validated at every ``dataclasses.replace``): the same values as the general path, and
what the general path refuses still refused."""

from __future__ import annotations

import math

import numpy as np
import pytest

from zmpbench.checks import as_float, finite_vector
from zmpbench.errors import ValidationError


@pytest.mark.parametrize("v", [0.0, -0.0, 1.5, -3e300, 5e-324])
def test_as_float_fast_path_is_the_general_path(v: float) -> None:
    fast = as_float("x", v)
    general = as_float("x", np.float64(v))  # not a Python float: the general path
    assert type(fast) is float and math.copysign(1.0, fast) == math.copysign(1.0, general)
    assert fast == general


@pytest.mark.parametrize("v", [math.nan, math.inf, -math.inf])
def test_as_float_still_refuses_non_finite_floats(v: float) -> None:
    with pytest.raises(ValidationError, match="x"):
        as_float("x", v)


def test_finite_vector_fast_path_is_the_general_path() -> None:
    t = (0.1, -0.2, 3.0)
    assert finite_vector("p", t, 3, bound=10.0) == finite_vector("p", list(t), 3, bound=10.0)
    assert finite_vector("p", t, 3) == tuple(float(x) for x in np.array(t))


@pytest.mark.parametrize(
    "value",
    [(0.0, math.nan, 0.0), (0.0, math.inf, 0.0), (0.0, 11.0, 0.0), (0.0, 0.0), (0.0, 1, 0.0)],
)
def test_finite_vector_still_refuses_what_it_refused(value) -> None:
    if all(type(v) is float for v in value) or len(value) != 3:
        with pytest.raises(ValidationError, match="p"):
            finite_vector("p", value, 3, bound=10.0)
    else:  # an int among floats takes the general path and is accepted as a number
        assert finite_vector("p", value, 3, bound=10.0) == (0.0, 1.0, 0.0)
