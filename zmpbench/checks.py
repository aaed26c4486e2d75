"""Small validators shared by the core: each raises a typed error naming the value and the range.

A *number* here is a real scalar: a Python ``int`` or ``float``, a NumPy integer or floating
scalar, or a 0-d array of one; ``bool`` (and NumPy's), strings, bytes, ``None``, sequences and
arrays of more than one dimension are refused, as are NaN and infinities. So ``"0.3"`` and ``True``
are not taken for 0.3 and 1.0: the command line and parameter files convert their text to the
annotated type first (``analysis.runs.coerce``).

The size caps of the core are defined here, so that every module states the same numbers
(``docs/bad-input.md``).
"""

from __future__ import annotations

import math
import numbers
from collections.abc import Callable, Mapping
from typing import Any

import numpy as np

from zmpbench.errors import ValidationError

#: Largest |coordinate| of a footstep, a ZMP sample, a terrain block or a ground height [m]
#: (1,000 km; the benchmark's 1,000-step walk is 100 m long).
MAX_COORDINATE_M = 1e6
#: Most swings in one footstep plan (the benchmark's longest walk has 1,001).
MAX_SWINGS = 10_000
#: Longest footstep plan [s] (sum of the rests, double and single supports).
MAX_PLAN_DURATION_S = 1e6
#: Most samples of one ZMP reference (and so of one trajectory): 1e7 samples take about 1 GB
#: while a reference is sampled (the 1,000-step benchmark walk has 300,741 at 5 ms).
MAX_SAMPLES = 10_000_000
#: Shortest and longest sampling period of a ZMP reference [s].
MIN_DT_S = 1e-6
MAX_DT_S = 60.0


def _refuse_non_number(value: Any) -> bool:
    """Whether ``value`` is a kind of object that is never taken for a number."""
    if isinstance(value, (bool, np.bool_, str, bytes, bytearray, Mapping)) or value is None:
        return True
    if isinstance(value, np.ndarray):
        return value.ndim != 0 or value.dtype.kind not in "iuf"
    return not isinstance(value, numbers.Real)


def as_float(name: str, value: Any, error: type[ValidationError] = ValidationError) -> float:
    """``value`` as a finite float, or ``error`` naming it."""
    if type(value) is float and math.isfinite(value):  # the common case, without the checks
        return value
    if _refuse_non_number(value):
        raise error(name, value, "a finite number")
    try:
        v = float(value)
    except (TypeError, ValueError, OverflowError):
        raise error(name, value, "a finite number") from None
    if not math.isfinite(v):
        raise error(name, value, "a finite number")
    return v


def positive(name: str, value: Any, error: type[ValidationError] = ValidationError) -> float:
    """``value`` as a float in (0, inf), or ``error`` naming it."""
    v = as_float(name, value, error)
    if v <= 0.0:
        raise error(name, value, "a positive finite number")
    return v


def non_negative(name: str, value: Any, error: type[ValidationError] = ValidationError) -> float:
    """``value`` as a float in [0, inf), or ``error`` naming it."""
    v = as_float(name, value, error)
    if v < 0.0:
        raise error(name, value, "a finite number >= 0")
    return v


def in_range(
    name: str,
    value: Any,
    low: float,
    high: float,
    *,
    low_open: bool = False,
    high_open: bool = False,
    error: type[ValidationError] = ValidationError,
) -> float:
    """``value`` as a float inside the stated interval, or ``error`` naming value and interval."""
    interval = f"{'(' if low_open else '['}{low:g}, {high:g}{')' if high_open else ']'}"
    if _refuse_non_number(value):
        raise error(name, value, f"a number in {interval}")
    v = as_float(name, value, error)
    lo_ok = v > low if low_open else v >= low
    hi_ok = v < high if high_open else v <= high
    if not (lo_ok and hi_ok):
        raise error(name, value, f"a number in {interval}")
    return v


def integer(name: str, value: Any, low: int, high: int | None = None, error=ValidationError) -> int:
    """``value`` as an int in [low, high] (high None: no upper limit), or ``error``."""
    rng = f"[{low}, {high}]" if high is not None else f">= {low}"
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)):
        raise error(name, value, f"an integer {rng}")
    v = int(value)
    if v < low or (high is not None and v > high):
        raise error(name, value, f"an integer {rng}")
    return v


def boolean(name: str, value: Any, error=ValidationError) -> bool:
    """``value`` if it is ``True`` or ``False`` (NumPy's too), else ``error``."""
    if not isinstance(value, (bool, np.bool_)):
        raise error(name, value, "True or False")
    return bool(value)


def choice(name: str, value: Any, choices: Any, error=ValidationError) -> str:
    """``value`` if it is one of the strings ``choices``, else ``error`` listing them."""
    if not isinstance(value, str) or value not in choices:
        raise error(name, value, f"one of {list(choices)}")
    return value


def numbers_array(name: str, value: Any, accepted: str, error=ValidationError) -> np.ndarray:
    """``value`` as a float array of finite real numbers (any shape), or ``error`` with
    ``accepted``: strings, booleans, ``None`` and other objects inside are refused."""
    if isinstance(value, (str, bytes, bytearray, Mapping)) or value is None:
        raise error(name, value, accepted)
    try:
        arr = np.asarray(value)
    except (TypeError, ValueError):  # ragged nesting
        raise error(name, value, accepted) from None
    if arr.dtype.kind not in "iuf":
        if arr.dtype.kind != "O" or not all(not _refuse_non_number(v) for v in arr.flat):
            raise error(name, value, accepted)
    try:
        out = arr.astype(float)
    except (TypeError, ValueError, OverflowError):
        raise error(name, value, accepted) from None
    if not np.all(np.isfinite(out)):
        raise error(name, value, accepted)
    return out


def finite_vector(
    name: str, value: Any, size: int, error=ValidationError, bound: float | None = None
) -> tuple[float, ...]:
    """``value`` as a tuple of ``size`` finite floats (each within +-``bound`` if given), or
    ``error``."""
    if (
        type(value) is tuple
        and len(value) == size
        and all(type(v) is float and math.isfinite(v) for v in value)
        and (bound is None or all(abs(v) <= bound for v in value))
    ):  # already what it returns (a plan's footsteps, copied by dataclasses.replace)
        return value
    accepted = f"{size} finite numbers" + (f" within +-{bound:g}" if bound is not None else "")
    arr = numbers_array(name, value, accepted, error)
    if arr.ndim != 1 or arr.size != size:
        raise error(name, value, accepted)
    if bound is not None and np.any(np.abs(arr) > bound):
        raise error(name, value, accepted)
    return tuple(float(a) for a in arr)


def sequence(name: str, value: Any, accepted: str, max_len: int, error=ValidationError) -> list:
    """``value`` as a list (a sequence or iterable of at most ``max_len`` items, not a string or
    mapping), or ``error``. The length is checked before the items are copied when it is known."""
    if isinstance(value, (str, bytes, bytearray, Mapping)) or value is None:
        raise error(name, value, accepted)
    if hasattr(value, "__len__"):
        try:
            n = len(value)
        except TypeError:
            raise error(name, value, accepted) from None
        if n > max_len:
            raise error(f"len({name})", n, f"at most {max_len:,} items ({accepted})")
    try:
        items = []
        for item in value:
            items.append(item)
            if len(items) > max_len:
                raise error(f"len({name})", f"> {max_len:,}", f"at most {max_len:,} items")
    except TypeError:
        raise error(name, value, accepted) from None
    return items


def set_checked_number(
    obj: Any,
    prefix: str,
    name: str,
    ok: Callable[[float], bool],
    accepted: str,
    error: type[ValidationError] = ValidationError,
) -> None:
    """Replace the field ``name`` of the frozen dataclass ``obj`` by its value as a finite float,
    or raise ``error`` named ``"<prefix>.<name>"`` when it is no number or ``ok`` refuses it
    (``accepted`` says what is accepted)."""
    value = getattr(obj, name)
    v = as_float(f"{prefix}.{name}", value, error)
    if not ok(v):
        raise error(f"{prefix}.{name}", value, accepted)
    object.__setattr__(obj, name, v)
