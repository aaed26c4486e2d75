"""The text formats of plan files (:mod:`zmpbench.plan_file`): YAML, JSON and TOML written one
footstep a line and read refusing a key given twice. No plan schema here: only text to mappings
and back."""

from __future__ import annotations

import json
import sys
from collections.abc import Mapping
from typing import Any


class TextFormatError(ValueError):
    """The text is not valid in its format; ``args[0]`` says where and why."""


def _toml_value(v: Any) -> str:
    if isinstance(v, str):
        return json.dumps(v)
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, (int, float)):
        return repr(v)  # finite floats: Python's shortest round-trip text is valid TOML
    return "[" + ", ".join(_toml_value(x) for x in v) + "]"


def _toml_dumps(d: Mapping[str, Any]) -> str:
    """TOML for the plan mapping: scalars and lists at the top, then tables, then table arrays."""
    lines = []
    tables = {k: v for k, v in d.items() if isinstance(v, Mapping)}
    arrays = {k: v for k, v in d.items() if isinstance(v, list) and v and isinstance(v[0], Mapping)}
    lines += [
        f"{k} = {_toml_value(v)}" for k, v in d.items() if k not in tables and k not in arrays
    ]
    for k, t in tables.items():
        lines += ["", f"[{k}]"] + [f"{kk} = {_toml_value(vv)}" for kk, vv in t.items()]
    for k, items in arrays.items():
        for t in items:
            lines += ["", f"[[{k}]]"] + [f"{kk} = {_toml_value(vv)}" for kk, vv in t.items()]
    return "\n".join(lines) + "\n"


_HEADER = "zmpbench footstep plan: metres, seconds, angles in degrees (docs/plans.md)"


def _json_dumps(d: Mapping[str, Any]) -> str:
    """JSON for the plan mapping, one footstep a line."""

    def dump(v: Any) -> str:
        return json.dumps(v, allow_nan=False)

    entries = []
    for k, v in d.items():
        if isinstance(v, list) and v and isinstance(v[0], Mapping):
            items = ",\n".join(f"    {dump(x)}" for x in v)
            entries.append(f"  {dump(k)}: [\n{items}\n  ]")
        else:
            entries.append(f"  {dump(k)}: {dump(v)}")
    return "{\n" + ",\n".join(entries) + "\n}\n"


def dumps(data: dict[str, Any], fmt: str) -> str:
    if fmt == "JSON":
        return _json_dumps(data)
    if fmt == "TOML":
        return f"# {_HEADER}\n" + _toml_dumps(data)
    import yaml

    body = yaml.safe_dump(data, sort_keys=False, default_flow_style=None, width=100)
    return f"# {_HEADER}\n" + body


# -- reading ---------------------------------------------------------------------------------------
class _DuplicateKey(Exception):
    pass


def _json_object(pairs: list[tuple[str, Any]]) -> dict[str, Any]:
    out: dict[str, Any] = {}
    for k, v in pairs:
        if k in out:
            raise _DuplicateKey(k)
        out[k] = v
    return out


_YAML_LOADER = None


def _yaml_loader():
    """``yaml.SafeLoader`` that refuses a key given twice in one mapping (PyYAML keeps the last)."""
    global _YAML_LOADER
    if _YAML_LOADER is None:
        import yaml

        class Loader(yaml.SafeLoader):
            pass

        def mapping(loader, node, deep=False):
            seen = set()
            for key_node, _ in node.value:
                if key_node.tag == "tag:yaml.org,2002:merge":
                    continue  # '<<: *base': explicit keys may override merged ones
                key = loader.construct_object(key_node, deep=deep)
                try:
                    duplicate = key in seen
                except TypeError:  # unhashable: SafeLoader reports it
                    continue
                if duplicate:
                    raise yaml.constructor.ConstructorError(
                        None, None, f"duplicate key {key!r}", key_node.start_mark
                    )
                seen.add(key)
            return yaml.SafeLoader.construct_mapping(loader, node, deep)

        Loader.add_constructor(yaml.resolver.BaseResolver.DEFAULT_MAPPING_TAG, mapping)
        _YAML_LOADER = Loader
    return _YAML_LOADER


def parse(text: str, fmt: str) -> Any:
    """The value in ``text`` of format ``fmt`` (``"YAML"``, ``"JSON"`` or ``"TOML"``).

    Raises:
        TextFormatError: the text is not valid in its format (a key twice in one mapping included).
    """

    def fail(why: str) -> TextFormatError:
        return TextFormatError(why)

    try:
        if fmt == "JSON":
            try:
                return json.loads(text, object_pairs_hook=_json_object)
            except _DuplicateKey as exc:
                raise fail(f"duplicate key {exc.args[0]!r}") from None
            except json.JSONDecodeError as exc:
                raise fail(f"line {exc.lineno} column {exc.colno}: {exc.msg}") from None
        if fmt == "TOML":
            if sys.version_info >= (3, 11):
                import tomllib
            else:  # the same parser, as a package (a dependency on Python 3.10 only)
                import tomli as tomllib
            try:
                return tomllib.loads(text)
            except tomllib.TOMLDecodeError as exc:
                raise fail(str(exc)) from None
        import yaml

        try:
            return yaml.load(text, Loader=_yaml_loader())  # a SafeLoader refusing duplicate keys
        except yaml.YAMLError as exc:
            mark = getattr(exc, "problem_mark", None)
            where = f"line {mark.line + 1} column {mark.column + 1}: " if mark else ""
            problem = getattr(exc, "problem", None) or type(exc).__name__
            raise fail(f"{where}{problem}") from None
    except RecursionError:
        raise fail("nested too deeply") from None
