"""The one JSON encoder of zmpbench: every JSON file and line it writes goes through :func:`dumps`.

NaN policy: a float that is NaN, +inf or -inf is written as ``null``. Every file is therefore
valid JSON (RFC 8259), readable by any parser, ``json.loads`` with its strictest settings
included; a reader sees ``None`` where a number could not be computed (a walk without single
support, a jerk from too few samples). Summaries and rows apply the same rule in memory
(:func:`plain`), so a value is ``None`` in a row, empty in a CSV cell, null in Parquet and JSON.

Other values: numpy scalars become the Python ``bool``, ``int`` or ``float``; numpy arrays, tuples
and lists become lists (element by element, the same rules); mapping keys become text; a
:class:`pathlib.PurePath` becomes its text. Anything else is a ``TypeError``: nothing is written
as its ``str()`` by accident. Floats keep every digit (``repr``).
"""

from __future__ import annotations

import json
import math
import os
from collections.abc import Mapping
from pathlib import Path, PurePath
from typing import Any

import numpy as np

__all__ = ["cell", "dumps", "json_line", "loads", "plain", "to_jsonable", "write_json"]


def plain(value: Any) -> Any:
    """A scalar as plain Python: numpy scalars unwrapped, NaN and +-inf as None; other values
    unchanged."""
    if isinstance(value, np.generic):
        value = value.item()
    if isinstance(value, float) and not math.isfinite(value):
        return None
    return value


def to_jsonable(obj: Any) -> Any:
    """``obj`` as plain JSON data under the module's policy (see the module docstring).

    Raises:
        TypeError: a value of a type JSON has no form for (the message names the type).
    """
    obj = plain(obj)
    if obj is None or isinstance(obj, (bool, int, float, str)):
        return obj
    if isinstance(obj, Mapping):
        return {str(k): to_jsonable(v) for k, v in obj.items()}
    if isinstance(obj, np.ndarray):
        return [to_jsonable(v) for v in obj.tolist()] if obj.ndim else to_jsonable(obj.item())
    if isinstance(obj, (list, tuple)):
        return [to_jsonable(v) for v in obj]
    if isinstance(obj, PurePath):
        return str(obj)
    raise TypeError(f"no JSON form for a value of type {type(obj).__name__}: {obj!r}")


def dumps(obj: Any, indent: int | None = None, sort_keys: bool = False) -> str:
    """JSON text of ``obj`` (:func:`to_jsonable`, then ``json.dumps`` with ``allow_nan=False``)."""
    return json.dumps(to_jsonable(obj), indent=indent, sort_keys=sort_keys, allow_nan=False)


def json_line(obj: Any) -> bytes:
    """``obj`` as one UTF-8 line of JSON with its newline (a journal line)."""
    return (dumps(obj) + "\n").encode("utf-8")


def loads(text: str | bytes) -> Any:
    """Parse JSON text; ``NaN``/``Infinity`` literals (not JSON, written by old files) are read
    as None, the policy's value."""
    return json.loads(text, parse_constant=lambda _name: None)


def write_json(path: str | os.PathLike[str], obj: Any, indent: int | None = 1) -> Path:
    """Write ``obj`` as JSON (one space indent by default, a final newline) atomically."""
    from analysis.tables import atomic_write_text

    return atomic_write_text(path, dumps(obj, indent=indent) + "\n")


def cell(value: Any) -> Any:
    """A value for one flat table cell (a ``param.*`` column): a scalar as :func:`plain`, any
    other value as its JSON text (``(1, 2)`` -> ``"[1, 2]"``), or ``str()`` when JSON has no
    form for it."""
    value = plain(value)
    if value is None or isinstance(value, (bool, int, float, str)):
        return value
    try:
        return dumps(value)
    except TypeError:
        return str(value)
