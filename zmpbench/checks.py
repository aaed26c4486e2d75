"""Small validators shared by the core: each raises a typed error naming the value and the range."""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from zmpbench.errors import ValidationError


def as_float(name: str, value: Any, error: type[ValidationError] = ValidationError) -> float:
    """``value`` as a finite float, or ``error`` naming it."""
    try:
        v = float(value)
    except (TypeError, ValueError):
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
    v = as_float(name, value, error)
    lo_ok = v > low if low_open else v >= low
    hi_ok = v < high if high_open else v <= high
    if not (lo_ok and hi_ok):
        interval = f"{'(' if low_open else '['}{low:g}, {high:g}{')' if high_open else ']'}"
        raise error(name, value, f"a number in {interval}")
    return v


def integer(name: str, value: Any, low: int, high: int | None = None, error=ValidationError) -> int:
    """``value`` as an int in [low, high] (high None: no upper limit), or ``error``."""
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)):
        raise error(name, value, "an integer")
    v = int(value)
    if v < low or (high is not None and v > high):
        rng = f"[{low}, {high}]" if high is not None else f">= {low}"
        raise error(name, value, f"an integer {rng}")
    return v


def finite_vector(name: str, value: Any, size: int, error=ValidationError) -> tuple[float, ...]:
    """``value`` as a tuple of ``size`` finite floats, or ``error``."""
    try:
        arr = np.asarray(value, dtype=float).reshape(-1)
    except (TypeError, ValueError):
        raise error(name, value, f"{size} finite numbers") from None
    if arr.size != size or not np.all(np.isfinite(arr)):
        raise error(name, value, f"{size} finite numbers")
    return tuple(float(a) for a in arr)
