"""Footstep plans in files: YAML (``.yaml``/``.yml``), JSON (``.json``) and TOML (``.toml``).

The format is chosen by the file's suffix. Units: metres, seconds, and **degrees** for angles
(``yaw_deg``, ``roll_deg``, ``pitch_deg``; :class:`~zmpbench.plan.Footstep` holds radians). A plan
file is a mapping::

    version: 1                     # optional; 1 is the only version
    step_duration: 0.8             # DSP + SSP of every swing [s], with dsp_duration ...
    dsp_duration: 0.2              # ... or per swing: ssp_durations (n) and dsp_durations (n + 1)
    initial_rest: 1.0              # optional, default 1.0 [s]
    final_rest: 1.0                # optional, default 1.0 [s]
    foot_shape: {length: 0.098, width: 0.063}   # optional, default the HOAP-2 sole [m]
    zmp_speed_limit: [0.43, 0.43]  # optional (x, y) [m/s]
    footsteps:                     # the initial stance (2 footsteps), then one per swing
      - {foot: right, position: [0.0, -0.039, 0.0], yaw_deg: 0.0}
      - {foot: left, position: [0.0, 0.039, 0.0]}   # yaw_deg, roll_deg, pitch_deg default 0

Every problem, from a missing file to a foot out of order, is a :class:`PlanFileError` (a
:class:`~zmpbench.errors.PlanError`, so a :class:`~zmpbench.errors.ValidationError` and a
``ValueError``) on one line naming the file, the key path (``footsteps[3].position``) and what is
accepted. Round trips through :func:`save_plan` and :func:`load_plan` keep positions and timing
bit for bit; angles pass through degrees and come back within a few ulps (1e-15 relative).
"""

from __future__ import annotations

import math
import os
import stat
from collections.abc import Mapping
from pathlib import Path
from typing import Any

from zmpbench.errors import PlanError
from zmpbench.plan import FEET, FootShape, Footstep, FootstepPlan
from zmpbench.plan_file_reader import _MISSING, MAX_FOOTSTEPS, PlanFileError, _Reader  # noqa: F401
from zmpbench.plan_text import TextFormatError, dumps, parse

#: Largest plan file read [bytes] (1 MB).
MAX_FILE_BYTES = 1_000_000
#: Plan file format versions read (and the one written).
VERSION = 1
#: Suffix -> format name.
FORMATS = {".yaml": "YAML", ".yml": "YAML", ".json": "JSON", ".toml": "TOML"}

_TOP_KEYS = (
    "version",
    "footsteps",
    "step_duration",
    "dsp_duration",
    "ssp_durations",
    "dsp_durations",
    "initial_rest",
    "final_rest",
    "foot_shape",
    "zmp_speed_limit",
)
_STEP_KEYS = ("foot", "position", "yaw_deg", "roll_deg", "pitch_deg")
_SHAPE_KEYS = ("length", "width")


def _footstep(r: _Reader, key: str, value: Any) -> Footstep:
    m = r.mapping(key, value, ("foot", "position"), ("yaw_deg", "roll_deg", "pitch_deg"))
    foot = m["foot"]
    if not isinstance(foot, str) or foot not in FEET:
        raise r.fail(f"{key}.foot", foot, "'left' or 'right'")
    pos = r.numbers(f"{key}.position", m["position"], 3, "a list of 3 finite numbers (x, y, z) [m]")
    angles = {
        name: math.radians(r.number(f"{key}.{name}_deg", m.get(f"{name}_deg", 0.0)))
        for name in ("yaw", "roll", "pitch")
    }
    return Footstep(foot, pos, **angles)


def _timing(r: _Reader, m: Mapping[str, Any], n: int) -> tuple[tuple[float, ...], ...]:
    uniform = [k for k in ("step_duration", "dsp_duration") if k in m]
    lists = [k for k in ("ssp_durations", "dsp_durations") if k in m]
    if uniform and lists:
        raise r.fail(
            lists[0],
            m[lists[0]],
            "either step_duration and dsp_duration, or ssp_durations and dsp_durations",
            f"{uniform[0]} is given too",
        )
    if not uniform and not lists:
        raise r.fail(
            "step_duration",
            _MISSING,
            "step_duration and dsp_duration [s] for every swing, "
            "or the lists ssp_durations and dsp_durations",
        )
    if uniform:
        for k in ("step_duration", "dsp_duration"):
            if k not in m:
                raise r.fail(k, _MISSING, r._describe(k), f"{uniform[0]} is given")
        T = r.number("step_duration", m["step_duration"], 0.0, strict=True)
        d = r.number("dsp_duration", m["dsp_duration"], 0.0)
        if d >= T:
            raise r.fail(
                "dsp_duration",
                m["dsp_duration"],
                f"a duration < step_duration = {T:g} s",
                "SSP > 0",
            )
        return (T - d,) * n, (d,) * (n + 1)
    for k in ("ssp_durations", "dsp_durations"):
        if k not in m:
            raise r.fail(k, _MISSING, r._describe(k), f"{lists[0]} is given")
    ssp = r.numbers(
        "ssp_durations",
        m["ssp_durations"],
        n,
        f"a list of {n} positive finite durations [s] (one per swing: len(footsteps) - 2)",
        0.0,
        strict=True,
    )
    dsp = r.numbers(
        "dsp_durations",
        m["dsp_durations"],
        n + 1,
        f"a list of {n + 1} finite durations >= 0 [s] (one per swing and a final one)",
        0.0,
    )
    return ssp, dsp


def _plan(r: _Reader, data: Any) -> FootstepPlan:
    m = r.mapping("", data, ("footsteps",), [k for k in _TOP_KEYS if k != "footsteps"])
    if "version" in m:
        v = m["version"]
        if isinstance(v, bool) or not isinstance(v, int) or v != VERSION:
            raise r.fail("version", v, f"{VERSION} (the only plan file version)")
    accepted = f"a list of 2 to {MAX_FOOTSTEPS} footsteps"
    steps_in = r.sequence("footsteps", m["footsteps"], accepted)
    if len(steps_in) > MAX_FOOTSTEPS:
        raise r.fail("footsteps", f"<{len(steps_in)} footsteps>", accepted, "too many")
    if len(steps_in) < 2:
        raise r.fail("footsteps", m["footsteps"], accepted, "the initial stance needs 2")
    steps = tuple(_footstep(r, f"footsteps[{i}]", s) for i, s in enumerate(steps_in))
    ssp, dsp = _timing(r, m, len(steps) - 2)
    rests = {k: r.number(k, m.get(k, 1.0), 0.0) for k in ("initial_rest", "final_rest")}
    shape = FootShape()
    if "foot_shape" in m:
        sm = r.mapping("foot_shape", m["foot_shape"], (), _SHAPE_KEYS)
        shape = FootShape(**{k: r.number(f"foot_shape.{k}", sm[k], 0.0, strict=True) for k in sm})
    limit = None
    if m.get("zmp_speed_limit") is not None:
        limit = r.numbers(
            "zmp_speed_limit",
            m["zmp_speed_limit"],
            2,
            "a list of 2 positive finite speeds (x, y) [m/s]",
            0.0,
            strict=True,
        )
    try:
        return FootstepPlan(steps, ssp, dsp, foot_shape=shape, zmp_speed_limit=limit, **rests)
    except PlanError as exc:  # foot order, the total duration: the plan's own checks
        raise r.fail(exc.name, exc.value, exc.accepted, exc.why) from None


def plan_from_dict(data: Mapping[str, Any], *, source: str = "<dict>") -> FootstepPlan:
    """A :class:`FootstepPlan` from a plan mapping (the content of a plan file, parsed).

    ``source`` names the origin in error messages (a file path; ``"<dict>"`` by default).

    Raises:
        PlanFileError: an unknown or missing key, a wrong type, a non-finite or out-of-range
            number, a list of the wrong length, feet not alternating; the message names the key
            path and the accepted range.
    """
    return _plan(_Reader(source), data)


# -- writing ---------------------------------------------------------------------------------------
def _degrees(name: str, rad: float) -> float:
    deg = math.degrees(rad)
    if not math.isfinite(deg):
        raise PlanError(name, rad, "an angle whose degrees are finite (|angle| < 3e306 rad)")
    return deg


def plan_to_dict(plan: FootstepPlan) -> dict[str, Any]:
    """The plan as a mapping of plain numbers, text and lists (the content of a plan file).

    Uniform timing is written as ``step_duration`` and ``dsp_duration`` when that reproduces the
    plan's durations exactly; otherwise as the lists ``ssp_durations`` and ``dsp_durations``.
    """
    if not isinstance(plan, FootstepPlan):
        raise PlanError("plan", type(plan).__name__, "a FootstepPlan")
    out: dict[str, Any] = {"version": VERSION}
    ssp, dsp = plan.ssp_durations, plan.dsp_durations
    s0, d0 = (ssp[0] if ssp else None), dsp[0]
    uniform = (
        ssp
        and all(s == s0 for s in ssp)
        and all(d == d0 for d in dsp)
        and (s0 + d0) - d0 == s0
        and math.isfinite(s0 + d0)
    )
    if uniform:
        out["step_duration"] = s0 + d0
        out["dsp_duration"] = d0
    else:
        out["ssp_durations"] = list(ssp)
        out["dsp_durations"] = list(dsp)
    out["initial_rest"] = plan.initial_rest
    out["final_rest"] = plan.final_rest
    out["foot_shape"] = {"length": plan.foot_shape.length, "width": plan.foot_shape.width}
    if plan.zmp_speed_limit is not None:
        out["zmp_speed_limit"] = list(plan.zmp_speed_limit)
    steps = []
    for i, st in enumerate(plan.footsteps):
        d: dict[str, Any] = {"foot": st.foot, "position": list(st.position)}
        d["yaw_deg"] = _degrees(f"footsteps[{i}].yaw", st.yaw)
        for name in ("roll", "pitch"):
            if getattr(st, name) != 0.0:
                d[f"{name}_deg"] = _degrees(f"footsteps[{i}].{name}", getattr(st, name))
        steps.append(d)
    out["footsteps"] = steps
    return out


def _format(path: Path, source: str) -> str:
    fmt = FORMATS.get(path.suffix.lower())
    if fmt is None:
        why = f"suffix {path.suffix!r}" if path.suffix else "no suffix"
        raise PlanFileError(source, "", None, "a .yaml, .yml, .json or .toml file", why)
    return fmt


def _as_path(path: Any) -> Path:
    if not isinstance(path, (str, os.PathLike)):
        raise PlanFileError(repr(path), "", None, "a path (str or os.PathLike)")
    return Path(path)


def save_plan(plan: FootstepPlan, path: str | os.PathLike) -> Path:
    """Write ``plan`` to ``path`` in the format of its suffix; returns the path.

    Raises:
        PlanFileError: an unknown suffix, or the file cannot be written.
    """
    p = _as_path(path)
    fmt = _format(p, str(p))
    text = dumps(plan_to_dict(plan), fmt)
    try:
        p.write_text(text, encoding="utf-8")
    except OSError as exc:
        raise PlanFileError(str(p), "", None, "a writable file path", exc.strerror) from None
    return p


# -- reading ---------------------------------------------------------------------------------------
def _read_text(p: Path, source: str) -> str:
    def fail(accepted: str, why: str | None = None) -> PlanFileError:
        return PlanFileError(source, "", None, accepted, why)

    try:
        st = os.stat(p)
    except FileNotFoundError:
        raise fail("an existing file", "no such file") from None
    except OSError as exc:
        raise fail("a readable file", exc.strerror) from None
    if stat.S_ISDIR(st.st_mode):
        raise fail("a file", "it is a directory")
    if not stat.S_ISREG(st.st_mode):
        raise fail("a regular file", "a pipe, socket or device")
    limit = f"a file of at most {MAX_FILE_BYTES:,} bytes (1 MB)"
    if st.st_size > MAX_FILE_BYTES:
        raise fail(limit, f"{st.st_size:,} bytes")
    try:
        with open(p, "rb") as fh:
            raw = fh.read(MAX_FILE_BYTES + 1)
    except OSError as exc:
        raise fail("a readable file", exc.strerror) from None
    if len(raw) > MAX_FILE_BYTES:
        raise fail(limit, "it grew while read")
    if b"\x00" in raw:
        raise fail("a UTF-8 text file", "it holds NUL bytes: binary?")
    try:
        text = raw.decode("utf-8-sig")
    except UnicodeDecodeError as exc:
        raise fail("a UTF-8 text file", f"byte {exc.start} is not UTF-8: binary?") from None
    if not text.strip():
        raise fail("a plan", "the file is empty")
    return text


def _parse(text: str, fmt: str, source: str) -> Any:
    try:
        return parse(text, fmt)
    except TextFormatError as exc:
        raise PlanFileError(source, "", None, f"valid {fmt}", exc.args[0]) from None


def load_plan(path: str | os.PathLike) -> FootstepPlan:
    """The :class:`FootstepPlan` in a ``.yaml``/``.yml``, ``.json`` or ``.toml`` plan file.

    Raises:
        PlanFileError: the file is missing, a directory, unreadable, larger than 1 MB, binary,
            empty or not valid in its format; or its content is refused (see
            :func:`plan_from_dict`). One line naming the file, the key path and the accepted range.
    """
    p = _as_path(path)
    source = str(p)
    fmt = _format(p, source)
    data = _parse(_read_text(p, source), fmt, source)
    if data is None:
        raise PlanFileError(source, "", None, "a plan", "the file holds no value")
    return plan_from_dict(data, source=source)
