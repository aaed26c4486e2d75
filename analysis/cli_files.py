"""The files a ``zmpbench`` command reads and the folder it writes, checked before any work: the
``--params-file`` (TOML or YAML, at most :data:`MAX_PARAMS_FILE_BYTES`, only known tables), and
the output folder (:func:`check_out`: writable, not a file; :func:`made_out`: created for the
command and removed again if it fails before writing). Each bad one is a typed error naming its
option (``docs/bad-input.md``)."""

from __future__ import annotations

import contextlib
import os
import stat
import sys
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from analysis.cli_errors import one_line
from zmpbench.errors import ValidationError

MAX_PARAMS_FILE_BYTES = 1_000_000
#: Longest error line printed [characters]; a longer one keeps its start and its end.


def _read_input_file(path: Path, opt: str, limit: int = MAX_PARAMS_FILE_BYTES) -> str:
    """The UTF-8 text of a file given as ``opt``: a regular, readable text file of at most
    ``limit`` bytes; a :class:`ValidationError` naming ``opt`` and the path otherwise."""
    text = str(path)

    def fail(accepted: str, why: str | None = None) -> ValidationError:
        return ValidationError(opt, text, accepted, why)

    try:
        st = os.stat(path)
    except FileNotFoundError:
        raise fail("an existing file", "no such file") from None
    except (OSError, ValueError) as exc:
        raise fail("a readable file", getattr(exc, "strerror", None) or str(exc)) from None
    if stat.S_ISDIR(st.st_mode):
        raise fail("a file", "it is a directory")
    if not stat.S_ISREG(st.st_mode):
        raise fail("a regular file", "a pipe, socket or device")
    if st.st_size > limit:
        raise fail(f"a file of at most {limit:,} bytes", f"{st.st_size:,} bytes")
    try:
        with open(path, "rb") as fh:
            raw = fh.read(limit + 1)
    except OSError as exc:
        raise fail("a readable file", exc.strerror or str(exc)) from None
    if len(raw) > limit:
        raise fail(f"a file of at most {limit:,} bytes", "it grew while read")
    if b"\x00" in raw:
        raise fail("a UTF-8 text file", "it holds NUL bytes: binary?")
    try:
        return raw.decode("utf-8-sig")
    except UnicodeDecodeError as exc:
        raise fail("a UTF-8 text file", f"byte {exc.start} is not UTF-8: binary?") from None


def _yaml_problem(exc: Exception) -> str:
    """A YAML error on one line: what is wrong and where (line, column)."""
    problem = getattr(exc, "problem", None) or getattr(exc, "context", None)
    mark = getattr(exc, "problem_mark", None) or getattr(exc, "context_mark", None)
    if problem and mark is not None:
        return f"{problem} at line {mark.line + 1}, column {mark.column + 1}"
    return one_line(str(exc)) or type(exc).__name__


def _check_keys(data: Any, path: Path, where: str = "") -> None:
    """Every key of every table is non-empty text (YAML also allows numbers, null, lists)."""
    if isinstance(data, dict):
        for key, value in data.items():
            if not isinstance(key, str) or not key.strip():
                raise ValidationError(
                    "--params-file", str(path), "tables whose keys are names (text)",
                    f"key {key!r}{' in ' + where if where else ''}",
                )  # fmt: skip
            _check_keys(value, path, f"{where}.{key}" if where else key)
    elif isinstance(data, list):
        for i, value in enumerate(data):
            _check_keys(value, path, f"{where}[{i}]")


def load_params_file(path: Path) -> dict[str, Any]:
    """A TOML or YAML file as a dict (its top level must be a table / mapping).

    Every problem is a :class:`ValidationError` naming ``--params-file`` and the path, on one
    line: a missing file, a directory, a pipe or device, an unreadable, binary or non-UTF-8 file,
    one of more than :data:`MAX_PARAMS_FILE_BYTES` bytes, a syntax error (with its line and
    column), a top level that is not a table, a key that is not text."""
    suffix = path.suffix.lower()
    if suffix not in (".toml", ".yaml", ".yml"):
        raise ValidationError("--params-file", str(path), "a .toml, .yaml or .yml file")
    text = _read_input_file(path, "--params-file")
    if suffix == ".toml":
        if sys.version_info >= (3, 11):
            import tomllib
        else:  # the same parser, as a package (a dependency on Python 3.10 only)
            import tomli as tomllib

        try:
            data = tomllib.loads(text)
        except (tomllib.TOMLDecodeError, RecursionError, ValueError) as exc:
            why = one_line(str(exc)) or type(exc).__name__
            raise ValidationError("--params-file", str(path), "valid TOML", why) from None
    else:
        import yaml

        try:
            data = yaml.safe_load(text)
        except (yaml.YAMLError, RecursionError, ValueError) as exc:
            why = _yaml_problem(exc)
            raise ValidationError("--params-file", str(path), "valid YAML", why) from None
        data = {} if data is None else data
    if not isinstance(data, dict):
        raise ValidationError("--params-file", str(path), "a table (mapping) at the top level")
    _check_keys(data, path)
    return data


def check_out(path: Path, opt: str = "--out") -> Path:
    """``path`` if it can be an output folder: an existing folder, or a path whose nearest
    existing parent is a folder this user can write; a :class:`ValidationError` otherwise.
    Creates nothing (:func:`made_out` does, just before the first write)."""
    text = str(path)
    if "\x00" in text:
        raise ValidationError(opt, text, "a folder path", "it holds a NUL character")
    try:
        if path.exists() or path.is_symlink():
            if not path.is_dir():
                raise ValidationError(opt, text, "a folder", "it is a file")
            base = path
        else:
            base = next((a for a in path.absolute().parents if a.exists()), Path("/"))
            if not base.is_dir():
                raise ValidationError(opt, text, "a folder path", f"{base} is a file")
    except ValidationError:
        raise
    except OSError as exc:
        raise ValidationError(opt, text, "a folder path", exc.strerror or str(exc)) from None
    except ValueError as exc:  # e.g. an embedded NUL
        raise ValidationError(opt, text, "a folder path", str(exc)) from None
    if not os.access(base, os.W_OK | os.X_OK):
        raise ValidationError(opt, text, "a folder this user can write", f"{base} is not writable")
    return path


@contextlib.contextmanager
def made_out(path: Path, opt: str = "--out"):
    """Create the output folder ``path`` and prove it writable (a probe file, removed); a
    :class:`ValidationError` naming ``opt`` if it cannot be. If the block raises a bad-input
    error, the folders created here are removed again when still empty: a refused command
    leaves nothing behind."""
    check_out(path, opt)
    missing = []
    for a in [path, *path.parents]:
        if a.exists():
            break
        missing.append(a)
    try:
        path.mkdir(parents=True, exist_ok=True)
        import tempfile

        fd, probe = tempfile.mkstemp(dir=path, prefix=".zmpbench-probe-")
        os.close(fd)
        os.unlink(probe)
    except OSError as exc:
        _remove_empty(missing)
        raise ValidationError(
            opt, str(path), "a folder this user can write", exc.strerror or str(exc)
        ) from None
    try:
        yield path
    except BaseException:
        _remove_empty(missing)
        raise


def _remove_empty(folders: Sequence[Path]) -> None:
    for a in folders:  # deepest first
        try:
            a.rmdir()
        except OSError:
            break
