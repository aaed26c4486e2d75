"""Committed results against regenerated ones: every number of two JSON documents, timing aside.

:func:`differences` walks two parsed JSON values side by side and returns one line per
difference, named by its key path (``walks.stairs_up.zmp_error_rms_x_m``, ``series.com_m[12]``):
a number that differs by more than the tolerance, any other value that differs (text, booleans,
``null``), a key or list item that only one side has. Keys in :data:`TIMING_KEYS` (wall time and
the machine and the library versions, which differ between two runs of the same code) are skipped wherever they appear, on
either side.

The tolerance: numbers ``a``, ``b`` are equal when ``|a - b| <= tol * max(1, |a|, |b|)``, with
``tol = 1e-9`` (:data:`TOLERANCE`): absolute 1e-9 for values below 1, relative 1e-9 above. Every
number of the figures is a deterministic function of the code, so on one machine regenerated
files are bit-for-bit equal; the margin is for another CPU or library build.
``tol = 0`` compares exactly. Booleans are not numbers here (``true`` is not ``1``).

Used by ``python -m paper_repro.check`` and ``python -m analysis.terrain_runs --check``.
"""

from __future__ import annotations

import math
from collections.abc import Iterable
from typing import Any

from analysis.runs import TIMING_COLUMNS

#: Default tolerance of :func:`differences` (module docstring).
TOLERANCE = 1e-9
#: Keys that measure the machine, not the result: skipped on both sides.
TIMING_KEYS = frozenset(TIMING_COLUMNS) | {"wall_s", "machine", "timings", "versions"}


def numbers_equal(a: float, b: float, tol: float = TOLERANCE) -> bool:
    """``|a - b| <= tol * max(1, |a|, |b|)`` (NaN equals NaN; an infinity only itself)."""
    if math.isnan(a) or math.isnan(b):
        return math.isnan(a) and math.isnan(b)
    if math.isinf(a) or math.isinf(b):
        return a == b
    return abs(a - b) <= tol * max(1.0, abs(a), abs(b))


def _is_number(v: Any) -> bool:
    return isinstance(v, int | float) and not isinstance(v, bool)


def differences(
    expected: Any,
    actual: Any,
    tol: float = TOLERANCE,
    ignore: Iterable[str] = TIMING_KEYS,
    path: str = "",
) -> list[str]:
    """One line per difference between ``expected`` (committed) and ``actual`` (regenerated)
    (module docstring); empty when they agree."""
    skip = frozenset(ignore)
    out: list[str] = []
    _walk(expected, actual, tol, skip, path, out)
    return out


def _walk(e: Any, a: Any, tol: float, skip: frozenset[str], path: str, out: list[str]) -> None:
    where = path or "(top level)"
    if isinstance(e, dict) and isinstance(a, dict):
        for k in e:
            if k in skip:
                continue
            sub = f"{path}.{k}" if path else str(k)
            if k not in a:
                out.append(f"{sub}: committed {_short(e[k])}, missing now")
            else:
                _walk(e[k], a[k], tol, skip, sub, out)
        for k in a:
            if k not in skip and k not in e:
                sub = f"{path}.{k}" if path else str(k)
                out.append(f"{sub}: not committed, now {_short(a[k])}")
    elif isinstance(e, list) and isinstance(a, list):
        if len(e) != len(a):
            out.append(f"{where}: committed {len(e)} items, now {len(a)}")
        for i, (x, y) in enumerate(zip(e, a, strict=False)):
            _walk(x, y, tol, skip, f"{path}[{i}]", out)
    elif _is_number(e) and _is_number(a):
        if not numbers_equal(float(e), float(a), tol):
            out.append(
                f"{where}: committed {e!r}, now {a!r} (difference {float(a) - float(e):.3g})"
            )
    elif type(e) is not type(a) or e != a:
        out.append(f"{where}: committed {_short(e)}, now {_short(a)}")


def _short(v: Any) -> str:
    text = repr(v)
    return text if len(text) <= 80 else text[:77] + "..."


def report(name: str, diffs: list[str], limit: int = 30, note: str = "") -> str:
    """``name: equal`` or ``name: N value(s) differ`` (then ``note``), and the first ``limit``
    differences, one per line."""
    note = f" {note}" if note else ""
    if not diffs:
        return f"{name}: equal{note}"
    lines = [f"{name}: {len(diffs)} value(s) differ{note}"]
    lines += [f"  {d}" for d in diffs[:limit]]
    if len(diffs) > limit:
        lines.append(f"  ... and {len(diffs) - limit} more")
    return "\n".join(lines)
