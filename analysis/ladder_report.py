"""The speed ladder's Markdown report (:func:`ladder_markdown`): the fastest walk each generator
sustains per terrain, ladder and feedback mode, then every rung's outcomes with the rungs that do
not discriminate flagged (:func:`analysis.ladder.non_discriminating`)."""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

from analysis.ladder import BASELINE, MODES, fastest, non_discriminating
from analysis.tables import to_markdown

#: One letter per outcome in the rung tables.
MARKS = {"walked": "W", "fell": "F", "ik": "IK", "error": "E", "stopped": "S"}


def _rung_text(row: Mapping[str, Any], axis: str) -> str:
    if axis == "duration":
        return f"{row['ladder.step_duration']:g} s"
    return f"{row['ladder.step_length']:g} m"


def _stop_text(stop: Mapping[str, Any] | None, axis: str) -> str:
    if stop is None:
        return "top reached"
    why = {"fell": "fell", "ik": "IK stop", "error": "error", "stopped": "stopped"}
    text = f"{why[stop['ladder.outcome']]} at {_rung_text(stop, axis)}"
    if stop["ladder.outcome"] == "fell" and stop.get("time_of_fall_s") is not None:
        text += f" ({stop['time_of_fall_s']:.2f} s)"
    return text


def _order(labels: set[str]) -> list[str]:
    return sorted(labels, key=lambda s: (s.startswith(BASELINE), s))


def fastest_table(rows: Sequence[Mapping[str, Any]], terrain: str, axis: str) -> str:
    """Per label (rows) and mode (columns): the hardest rung walked, its speed and what stopped
    the climb; ``<= baseline`` when the baseline (same mode, or open loop) climbed as high."""
    best = fastest(rows)
    mine = {k: v for k, v in best.items() if k[0] == terrain and k[1] == axis}
    labels = _order({k[3] for k in mine})
    modes = [m for m in MODES if any(k[2] == m for k in mine)]
    out = []
    for label in labels:
        line: dict[str, Any] = {"generator": label + (" (baseline)" if label == BASELINE else "")}
        for mode in modes:
            entry = mine.get((terrain, axis, mode, label))
            if entry is None:
                line[mode] = "n/a"
                continue
            b = entry["best"]
            text = "none" if b is None else f"{_rung_text(b, axis)} ({b['ladder.speed']:.3f} m/s)"
            text += f"; {_stop_text(entry['stop'], axis)}"
            base = mine.get((terrain, axis, mode, BASELINE)) or mine.get(
                (terrain, axis, "open_loop", BASELINE)
            )
            if label != BASELINE and base is not None:
                mine_top = -1 if b is None else b["ladder.rung"]
                base_top = -1 if base["best"] is None else base["best"]["ladder.rung"]
                if mine_top <= base_top:
                    text += "; <= baseline"
            line[mode] = text
        out.append(line)
    return to_markdown(out, ["generator", *modes])


def rung_table(rows: Sequence[Mapping[str, Any]], terrain: str, axis: str, mode: str) -> str:
    """One row per rung: its value and speed, each label's outcome (W walked, F fell, IK, E
    error, S stopped; blank: not run, the chain stopped lower) and whether it discriminates."""
    mine = [r for r in rows if r["terrain"] == terrain and r["ladder.axis"] == axis
            and r["ladder.mode"] == mode]  # fmt: skip
    labels = _order({r["ladder.label"] for r in mine})
    flags = non_discriminating(rows)
    by_rung: dict[int, dict[str, Any]] = {}
    for r in mine:
        line = by_rung.setdefault(r["ladder.rung"], {
            "rung": r["ladder.rung"], "step": _rung_text(r, axis),
            "speed [m/s]": f"{r['ladder.speed']:.3f}",
        })  # fmt: skip
        line[r["ladder.label"]] = MARKS[r["ladder.outcome"]]
    out = []
    has_baseline = any(r["ladder.label"] == BASELINE for r in rows)
    for k in sorted(by_rung):
        line = by_rung[k]
        flag = flags.get((terrain, axis, mode, k))
        line["discriminates"] = "yes" if flag is None else f"no ({flag})"
        if not has_baseline:
            line["discriminates"] = "n/a (no baseline)" if flag is None else f"no ({flag})"
        out.append(line)
    return to_markdown(out, ["rung", "step", "speed [m/s]", *labels, "discriminates"])


def ladder_markdown(rows: Sequence[Mapping[str, Any]], *, title: str = "Speed ladder",
                    setup: Sequence[str] = ()) -> str:  # fmt: skip
    """The whole report: ``setup`` lines (engine, DS rule, command ...), then per terrain and
    ladder the fastest-walk table and one rung table per mode."""
    lines = [f"# {title}", ""]
    lines += [f"- {s}" for s in setup]
    lines += [
        "- A chain climbs until the first rung it does not walk; the rungs above are not run. "
        "IK stops (the legs' reach) are counted apart from falls.",
        f"- `{BASELINE}` is the negative control (no dynamics). A rung does not discriminate "
        "when no pattern generator walks it that the baseline does not (`replan`: compared "
        "with the baseline open loop). `<= baseline`: the baseline climbed as high.",
        "",
    ]
    for terrain in sorted({r["terrain"] for r in rows}):
        for axis in ("duration", "length"):
            mine = [r for r in rows if r["terrain"] == terrain and r["ladder.axis"] == axis]
            if not mine:
                continue
            fixed = "0.1 m steps" if axis == "duration" else "1.5 s steps"
            lines += [f"## {terrain}: the {axis} ladder ({fixed})", "",
                      "Fastest walk sustained (the hardest rung walked; what stopped the climb):",
                      "", fastest_table(rows, terrain, axis), ""]  # fmt: skip
            for mode in MODES:
                if any(r["ladder.mode"] == mode for r in mine):
                    lines += [f"### {mode}", "", rung_table(rows, terrain, axis, mode), ""]
    return "\n".join(lines).rstrip() + "\n"
