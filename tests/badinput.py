"""What the bad-input suites share: Hypothesis strategies of bad values by class, and
:func:`refused`, which runs a call under a wall-clock alarm and checks the typed error.

Classes of bad value (issue 10): non-finite numbers, wrong types where a number (or a name) is
expected, numbers out of range, sizes past a cap. Every suite asserts, for each entry point,

* the project's typed error (a subclass of :class:`zmpbench.errors.ZmpBenchError`, usually a
  :class:`~zmpbench.errors.ValidationError`), never a raw Python, NumPy, SciPy or solver error;
* the parameter's name in the message;
* an answer within :data:`TIME_LIMIT_S` (a hang fails the test instead of stalling it).
"""

from __future__ import annotations

import contextlib
import math
import signal
import time
import tracemalloc
from collections.abc import Callable, Iterator
from typing import Any

import numpy as np
from hypothesis import HealthCheck, settings
from hypothesis import strategies as st

from zmpbench.errors import ValidationError, ZmpBenchError

#: Longest a refused call may take [s] (the machine is shared; a refusal takes microseconds).
TIME_LIMIT_S = 10.0

#: Hypothesis settings of the suites: reproducible, no example database, no deadline (the
#: alarm of :func:`refused` bounds the time instead).
SETTINGS = settings(
    max_examples=30,
    deadline=None,
    derandomize=True,
    database=None,
    suppress_health_check=[HealthCheck.too_slow, HealthCheck.function_scoped_fixture],
)
FEW = settings(SETTINGS, max_examples=8)

# -- bad values by class -------------------------------------------------------------------------
non_finite = st.sampled_from([math.nan, math.inf, -math.inf, np.float64(np.nan), -np.inf])
#: Not a number: text, None, booleans, containers, arbitrary objects.
not_a_number = st.one_of(
    st.text(max_size=6),
    st.just("0.3"),
    st.none(),
    st.booleans(),
    st.just(np.bool_(True)),
    st.lists(st.floats(allow_nan=False, allow_infinity=False), min_size=1, max_size=3),
    st.dictionaries(st.text(max_size=3), st.integers(), max_size=2),
    st.just(object()),
    st.just(np.array([0.1, 0.2])),
    st.just(b"1"),
)
bad_number = st.one_of(non_finite, not_a_number)
#: Not a name: containers (unhashable ones too), numbers, None, booleans.
not_a_name = st.one_of(
    st.lists(st.text(max_size=4), max_size=2),
    st.integers(),
    st.floats(),
    st.none(),
    st.booleans(),
    st.just({"a": 1}),
    st.just(np.array(["left"])),
)
#: Not a sequence of numbers: scalars, text, None, mappings, sequences holding junk.
not_a_number_sequence = st.one_of(
    st.floats(),
    st.integers(),
    st.text(max_size=4),
    st.none(),
    st.just({"x": 1.0}),
    st.lists(
        st.one_of(st.text(min_size=1, max_size=3), st.none(), st.booleans()), min_size=1, max_size=3
    ),  # fmt: skip
    st.lists(non_finite, min_size=1, max_size=3),
)
huge = st.one_of(
    st.floats(min_value=1e100, max_value=1e308),
    st.floats(min_value=-1e308, max_value=-1e100),
)
not_a_bool = st.one_of(st.integers(0, 1), st.text(max_size=4), st.none(), st.just(1.0))


class Hang(AssertionError):
    """The call did not answer within the time limit."""


@contextlib.contextmanager
def time_limit(seconds: float = TIME_LIMIT_S) -> Iterator[None]:
    """Fail with :class:`Hang` if the block runs longer than ``seconds`` of wall time."""

    def alarm(signum: int, frame: Any) -> None:
        raise Hang(f"no answer within {seconds:g} s: the call hangs")

    old = signal.signal(signal.SIGALRM, alarm)
    signal.setitimer(signal.ITIMER_REAL, seconds)
    try:
        yield
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0.0)
        signal.signal(signal.SIGALRM, old)


def refused(
    call: Callable[[], Any],
    name: str,
    error: type[BaseException] = ValidationError,
    *,
    seconds: float = TIME_LIMIT_S,
    max_alloc_mb: float | None = None,
) -> BaseException:
    """Run ``call``: it must raise ``error`` (a typed zmpbench error) naming ``name`` within
    ``seconds``; with ``max_alloc_mb``, allocating at most that much Python/NumPy memory on the
    way (a cap is checked before the big arrays are made). Returns the exception."""
    if max_alloc_mb is not None:
        tracemalloc.start()
    t0 = time.perf_counter()
    try:
        with time_limit(seconds):
            call()
    except ZmpBenchError as exc:
        if not isinstance(exc, error):
            raise AssertionError(
                f"{type(exc).__name__} instead of {error.__name__}: {exc}"
            ) from exc
        assert name in str(exc), f"{name!r} not named in: {exc}"
        assert "\n" not in str(exc), f"a message on several lines: {exc}"
        if max_alloc_mb is not None:
            peak = tracemalloc.get_traced_memory()[1] / 1e6
            assert peak <= max_alloc_mb, f"{peak:.1f} MB allocated before the refusal"
        return exc
    except Hang:
        raise
    except Exception as exc:  # a raw error: the bug class of issue 10
        raise AssertionError(
            f"raw {type(exc).__name__} instead of {error.__name__}: {exc}"
        ) from exc
    else:
        raise AssertionError(
            f"accepted: nothing raised for {name} ({time.perf_counter() - t0:.2f} s)"
        )
    finally:
        if max_alloc_mb is not None:
            tracemalloc.stop()


def typed_or_finite(call: Callable[[], Any], *, seconds: float = 60.0) -> Any:
    """Run ``call``: it returns (the caller checks the result is finite) or raises a typed
    zmpbench error; a raw error or a hang fails. Returns the result or the exception."""
    try:
        with time_limit(seconds):
            return call()
    except ZmpBenchError as exc:
        assert "\n" not in str(exc), f"a message on several lines: {exc}"
        return exc
    except Hang:
        raise
    except Exception as exc:
        raise AssertionError(f"raw {type(exc).__name__}: {exc}") from exc
