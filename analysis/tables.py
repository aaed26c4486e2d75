"""Rows of results (dicts) as Markdown and CSV, written atomically.

A file is written to a temporary file in its own folder and moved over the target with
:func:`os.replace`, so a reader never sees a half-written result.
"""

from __future__ import annotations

import csv
import io
import math
import os
import tempfile
from collections.abc import Callable, Iterable, Mapping, Sequence
from pathlib import Path
from typing import Any

from zmpbench.errors import ValidationError


def _file_mode(target: Path) -> int:
    """The target's current mode, or what a plain ``open`` would give (0666 minus the umask)."""
    try:
        return target.stat().st_mode & 0o777
    except FileNotFoundError:
        umask = os.umask(0)
        os.umask(umask)
        return 0o666 & ~umask


def atomic_write_bytes(path: str | os.PathLike[str], data: bytes) -> Path:
    """Write ``data`` to ``path`` atomically (temp file in the same folder, then ``os.replace``).

    The folder is created if missing. Returns the path written.
    """
    target = Path(path)
    target.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=target.parent, prefix=f".{target.name}.", suffix=".tmp")
    try:
        with os.fdopen(fd, "wb") as fh:
            fh.write(data)
        os.chmod(tmp, _file_mode(target))  # mkstemp makes 0600 files
        os.replace(tmp, target)
    except BaseException:
        if os.path.exists(tmp):
            os.unlink(tmp)
        raise
    return target


def atomic_write_text(path: str | os.PathLike[str], text: str) -> Path:
    """Write UTF-8 ``text`` to ``path`` atomically (see :func:`atomic_write_bytes`)."""
    return atomic_write_bytes(path, text.encode("utf-8"))


def columns_of(rows: Iterable[Mapping[str, Any]]) -> list[str]:
    """Union of the rows' keys, in order of first appearance."""
    cols: dict[str, None] = {}
    for row in rows:
        for key in row:
            cols.setdefault(key, None)
    return list(cols)


def _check(rows: Sequence[Mapping[str, Any]], columns: Sequence[str] | None) -> list[str]:
    rows = list(rows)
    for i, row in enumerate(rows):
        if not isinstance(row, Mapping):
            raise ValidationError(f"rows[{i}]", type(row).__name__, "a mapping of column -> value")
    cols = list(columns) if columns is not None else columns_of(rows)
    if not cols:
        raise ValidationError("columns", cols, "at least one column")
    twice = sorted({c for c in cols if cols.count(c) > 1})
    if twice:
        raise ValidationError("columns", twice, "each column once")
    return cols


def format_value(value: Any, digits: int = 4) -> str:
    """Human-readable cell: floats with ``digits`` significant figures, None as empty."""
    if value is None:
        return ""
    if isinstance(value, bool):
        return "yes" if value else "no"
    if isinstance(value, float):
        if not math.isfinite(value):
            return str(value)
        return f"{value:.{digits}g}"
    return str(value)


def to_markdown(
    rows: Sequence[Mapping[str, Any]],
    columns: Sequence[str] | None = None,
    digits: int = 4,
    headers: Mapping[str, str] | None = None,
    formats: Mapping[str, Callable[[Any], str]] | None = None,
) -> str:
    """A GitHub-flavoured Markdown table of ``rows``.

    Args:
        rows: one mapping per row; a missing key gives an empty cell.
        columns: which keys, in order (default: every key, in order of first appearance).
        digits: significant figures of float cells.
        headers: optional display names per column (default: the key).
        formats: optional cell formatter per column (default: :func:`format_value` at
            ``digits``), e.g. a registered metric's :meth:`~analysis.metric_defs.Metric.format`.
    """
    cols = _check(rows, columns)
    names = [(headers or {}).get(c, c) for c in cols]
    fmt = [(formats or {}).get(c) or (lambda v: format_value(v, digits)) for c in cols]
    body = [
        [f(row.get(c)).replace("|", "\\|") for c, f in zip(cols, fmt, strict=True)] for row in rows
    ]
    numeric = [
        all(
            isinstance(row.get(c), (int, float)) and not isinstance(row.get(c), bool)
            for row in rows
        )
        and bool(rows)
        for c in cols
    ]
    widths = [max([len(n)] + [len(r[i]) for r in body] + [3]) for i, n in enumerate(names)]

    def line(cells: Sequence[str]) -> str:
        out = []
        for i, cell in enumerate(cells):
            out.append(cell.rjust(widths[i]) if numeric[i] else cell.ljust(widths[i]))
        return "| " + " | ".join(out) + " |"

    rule = (
        "| "
        + " | ".join(("-" * (w - 1) + ":") if numeric[i] else "-" * w for i, w in enumerate(widths))
        + " |"
    )
    return "\n".join([line(names), rule, *(line(r) for r in body)]) + "\n"


def to_csv(rows: Sequence[Mapping[str, Any]], columns: Sequence[str] | None = None) -> str:
    """CSV text of ``rows`` (header line first; floats at full precision via ``repr``)."""
    cols = _check(rows, columns)
    buf = io.StringIO()
    writer = csv.DictWriter(buf, fieldnames=cols, extrasaction="ignore", lineterminator="\n")
    writer.writeheader()
    for row in rows:
        writer.writerow({c: ("" if row.get(c) is None else row.get(c)) for c in cols})
    return buf.getvalue()


def write_csv(
    rows: Sequence[Mapping[str, Any]],
    path: str | os.PathLike[str],
    columns: Sequence[str] | None = None,
) -> Path:
    """Write ``rows`` as CSV to ``path`` atomically; returns the path."""
    return atomic_write_text(path, to_csv(rows, columns))


def write_markdown(
    rows: Sequence[Mapping[str, Any]],
    path: str | os.PathLike[str],
    columns: Sequence[str] | None = None,
    digits: int = 4,
    title: str | None = None,
    preamble: str | None = None,
    headers: Mapping[str, str] | None = None,
) -> Path:
    """Write ``rows`` as a Markdown table to ``path`` atomically, optionally under a title and a
    preamble paragraph; returns the path."""
    parts = []
    if title:
        parts.append(f"# {title}\n")
    if preamble:
        parts.append(preamble.rstrip() + "\n")
    parts.append(to_markdown(rows, columns, digits, headers))
    return atomic_write_text(path, "\n".join(parts))


def read_csv(path: str | os.PathLike[str]) -> list[dict[str, str]]:
    """Rows of a CSV file as dicts of strings (the inverse of :func:`write_csv`, untyped)."""
    with open(path, newline="", encoding="utf-8") as fh:
        return list(csv.DictReader(fh))
