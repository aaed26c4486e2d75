"""The one JSON encoder: NaN and infinities as null, numpy values as plain JSON, strict output."""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest

from analysis.jsonio import cell, dumps, json_line, loads, plain, to_jsonable, write_json


def _strict(text: str):
    """json.loads refusing the NaN / Infinity literals that are not JSON."""

    def refuse(name):
        raise ValueError(f"non-JSON constant {name}")

    return json.loads(text, parse_constant=refuse)


def test_nan_and_infinities_are_null_and_the_text_is_strict_json():
    data = {
        "nan": math.nan,
        "inf": math.inf,
        "minus_inf": -math.inf,
        "np_nan": np.float64("nan"),
        "np_inf": np.float32("inf"),
        "finite": 0.1,
        "nested": {"list": [1.0, math.nan, (2, -math.inf)]},
    }
    back = _strict(dumps(data))
    assert back == {
        "nan": None,
        "inf": None,
        "minus_inf": None,
        "np_nan": None,
        "np_inf": None,
        "finite": 0.1,
        "nested": {"list": [1.0, None, [2, None]]},
    }


def test_numpy_scalars_and_arrays_become_plain_json():
    data = {
        "i": np.int64(3),
        "b": np.bool_(True),
        "f": np.float64(1.0 / 3.0),
        "a": np.array([[1.5, np.nan], [np.inf, 2.0]]),
        "ints": np.arange(3, dtype=np.int32),
        "zero_d": np.array(4.25),
    }
    back = _strict(dumps(data, indent=1))
    assert back == {
        "i": 3,
        "b": True,
        "f": 1.0 / 3.0,  # every digit kept
        "a": [[1.5, None], [None, 2.0]],
        "ints": [0, 1, 2],
        "zero_d": 4.25,
    }
    assert type(to_jsonable(np.int64(3))) is int and type(to_jsonable(np.bool_(0))) is bool


def test_unknown_types_are_refused_not_stringified():
    with pytest.raises(TypeError, match="object"):
        dumps({"x": object()})


def test_journal_lines_and_files_round_trip(tmp_path):
    line = json_line({"key": "a", "x": np.float64("nan"), "y": 1.5})
    assert line.endswith(b"\n") and line.count(b"\n") == 1
    assert _strict(line.decode()) == {"key": "a", "x": None, "y": 1.5}
    path = write_json(tmp_path / "d.json", {"p": Path("a/b"), "v": [np.nan]})
    assert _strict(path.read_text()) == {"p": "a/b", "v": [None]}
    # an old file with NaN literals reads with the same policy
    assert loads('{"a": NaN, "b": -Infinity, "c": 1}') == {"a": None, "b": None, "c": 1}


def test_plain_and_cell():
    assert plain(np.float64("nan")) is None and plain(np.int8(2)) == 2 and plain("x") == "x"
    assert cell((1, 2)) == "[1, 2]" and cell(math.inf) is None and cell(0.5) == 0.5
    assert cell({1, 2}).startswith("{")  # no JSON form: its text
