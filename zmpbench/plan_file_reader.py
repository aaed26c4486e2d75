"""Checked reading of a parsed plan file's values: :class:`PlanFileError` and the reader that
raises it with the offending entry's key path (``footsteps[3].position``) and what is accepted.
:mod:`zmpbench.plan_file` builds plans with it."""

from __future__ import annotations

import difflib
import math
import numbers
from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np

from zmpbench.errors import PlanError

#: Most footsteps in a plan (the initial stance included).
MAX_FOOTSTEPS = 10_000
_MISSING = object()


class PlanFileError(PlanError):
    """A plan file, or a plan mapping, is not accepted.

    Attributes (besides those of :class:`~zmpbench.errors.ValidationError`):
        source: where the plan came from: the file path, or ``"<dict>"``.
        name: the key path of the offending entry (``"footsteps[3].position"``), or ``""`` when
            the file as a whole is refused (missing, a directory, too large, not parseable).
    """

    def __init__(
        self, source: str, name: str, value: Any, accepted: str, why: str | None = None
    ) -> None:
        super().__init__(name, value, accepted, why)
        self.source = source
        where = f"plan file {source!r}" if source != "<dict>" else "plan"
        if not name:
            msg = f"{where} is not accepted: expected {accepted}"
        elif value is _MISSING:
            self.value = None
            msg = f"{where}: {name} is missing: expected {accepted}"
        else:
            msg = f"{where}: {name} = {_short(value)} is not accepted: expected {accepted}"
        if why:
            msg += f" ({why})"
        self.args = (" ".join(msg.split()),)  # one line, whatever the parser's text held


def _short(value: Any, limit: int = 80) -> str:
    text = repr(value)
    return text if len(text) <= limit else text[: limit - 3] + "..."


# -- reading values with key paths -----------------------------------------------------------------
class _Reader:
    """Checks values of a parsed plan, raising :class:`PlanFileError` with the key path."""

    def __init__(self, source: str) -> None:
        self.source = source

    def fail(self, name: str, value: Any, accepted: str, why: str | None = None) -> PlanFileError:
        return PlanFileError(self.source, name, value, accepted, why)

    def mapping(
        self, key: str, value: Any, required: Sequence[str], optional: Sequence[str]
    ) -> Mapping[str, Any]:
        what = "a mapping (a table in TOML, an object in JSON)"
        if not isinstance(value, Mapping):
            raise self.fail(key, value, what)
        known = list(required) + list(optional)
        for k in value:
            path = f"{key}.{k}" if key else str(k)
            if not isinstance(k, str):
                raise self.fail(path, k, f"a text key, one of {', '.join(known)}")
            if k not in known:
                close = difflib.get_close_matches(k, known, n=1)
                why = "unknown key"
                if k in ("yaw", "roll", "pitch"):
                    why += f"; angles are in degrees: write {k}_deg"
                elif close:
                    why += f"; did you mean {close[0]!r}?"
                raise self.fail(path, value[k], f"one of the keys {', '.join(known)}", why)
        for k in required:
            if k not in value:
                raise self.fail(f"{key}.{k}" if key else k, _MISSING, self._describe(k))
        return value

    @staticmethod
    def _describe(key: str) -> str:
        return {
            "footsteps": f"a list of 2 to {MAX_FOOTSTEPS} footsteps",
            "foot": "'left' or 'right'",
            "position": "a list of 3 finite numbers (x, y, z) [m]",
            "length": "a positive finite number [m]",
            "width": "a positive finite number [m]",
            "step_duration": "a positive finite duration [s]",
            "dsp_duration": "a finite duration >= 0 [s]",
            "ssp_durations": "a list of positive finite durations [s], one per swing",
            "dsp_durations": "a list of finite durations >= 0 [s], one per swing and a final one",
        }.get(key, "a value")

    def number(self, key: str, value: Any, low: float | None = None, strict: bool = False) -> float:
        """A finite real (bools and text refused); ``low``: the least value (``strict``: excluded)."""
        if low is None:
            accepted = "a finite number"
        elif strict:
            accepted = f"a finite number > {low:g}"
        else:
            accepted = f"a finite number >= {low:g}"
        if isinstance(value, bool) or not isinstance(value, numbers.Real):
            why = None
            if isinstance(value, bool):
                why = "true/false is not a number"
            elif isinstance(value, str):
                try:
                    float(value)
                except ValueError:
                    pass
                else:
                    why = "text, not a number: drop the quotes"
                    if "e" in value.lower() and "." not in value:
                        why = f"YAML reads {value} as text: write {value.lower().replace('e', '.0e', 1)}"
            raise self.fail(key, value, accepted, why)
        try:
            v = float(value)
        except OverflowError:
            raise self.fail(key, value, accepted, "too large for a float") from None
        if not math.isfinite(v):
            raise self.fail(key, value, accepted)
        if low is not None and (v <= low if strict else v < low):
            raise self.fail(key, value, accepted)
        return v

    def sequence(self, key: str, value: Any, accepted: str) -> list[Any]:
        if isinstance(value, np.ndarray) and value.ndim == 1:
            return value.tolist()
        if isinstance(value, (str, bytes, Mapping)) or not isinstance(value, Sequence):
            raise self.fail(key, value, accepted)
        return list(value)

    def numbers(
        self, key: str, value: Any, size: int | None, accepted: str, low=None, strict=False
    ) -> tuple[float, ...]:
        items = self.sequence(key, value, accepted)
        if size is not None and len(items) != size:
            raise self.fail(key, value, accepted, f"{len(items)} given")
        return tuple(self.number(f"{key}[{i}]", v, low, strict) for i, v in enumerate(items))
