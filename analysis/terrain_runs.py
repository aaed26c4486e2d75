"""The terrain runs of issue 4: every generator on every paper terrain, simulated (table).

``python -m analysis.terrain_runs [--generators A B] [--workers 2] [--out figures]`` walks each
registered generator (default: ``convolution_sum``, ``preview_control``, ``linear_mpc``) across
each terrain of :data:`RUNS` with :func:`analysis.terrain_walks.terrain_walk` (the planner's
footsteps, the paper's timing, 50 ms generator period, the engine's default physics) and writes
``terrain_runs.json`` (one :func:`~analysis.terrain_walks.terrain_summary` per walk, plus the
machine) and ``terrain_runs.md`` (the table of ``docs/terrain.md``). Runs are independent and go to
a process pool; the numbers do not depend on the number of workers (each walk is deterministic),
only the wall times do. About 5 s of wall time per walk on one core (PyBullet's default contact).

``--set PATH=VALUE`` (repeatable) changes a walk setting of every walk (e.g. ``contact.sole=box``,
``contact.solver=si``); the settings changed are recorded in the JSON (``settings``). Write
such runs elsewhere than the committed table (``--out benchmarks/results/...``).

A generator that refuses a terrain's plan (a ``ValidationError`` or ``CapabilityError``, e.g.
``herdt_mpc``, which chooses footsteps on flat ground only) gets a row that says so and why; the
other walks go on.

``--check`` writes nothing: it runs the selected walks and compares each with the committed
``<out>/terrain_runs.json`` run of the same generator and label, every number within 1e-9 and the
wall times ignored (:mod:`analysis.json_check`); it prints the differing keys and exits with 1
when a run differs or is missing. With the default selection the committed file must also hold no
other runs; ``--only`` / ``--generators`` check a subset.
"""

from __future__ import annotations

import argparse
import json
import time
import warnings
from collections.abc import Sequence
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path
from typing import Any

from analysis.metric_defs import upgrade_keys

#: (label, terrain name, terrain parameters): the paper's terrains and the rough ones past it.
RUNS: tuple[tuple[str, str, dict[str, Any]], ...] = (
    ("flat", "flat", {}),
    ("slope_up 5°", "slope_up", {"angle_deg": 5.0}),
    ("slope_up 10°", "slope_up", {"angle_deg": 10.0}),
    ("slope_up 15°", "slope_up", {"angle_deg": 15.0}),
    ("slope_down 5°", "slope_down", {"angle_deg": 5.0}),
    ("slope_down 10°", "slope_down", {"angle_deg": 10.0}),
    ("slope_down 15°", "slope_down", {"angle_deg": 15.0}),
    ("slope_transition 5°/10°/15°", "slope_transition", {}),
    ("stairs_up 30/125 mm", "stairs_up", {}),
    ("stairs_down 15/100 mm", "stairs_down", {}),
    ("rough 5 mm (seed 0)", "rough", {"max_height": 0.005, "seed": 0}),
    ("rough 5 mm (seed 1)", "rough", {"max_height": 0.005, "seed": 1}),
    ("rough 10 mm (seed 0)", "rough", {"max_height": 0.01, "seed": 0}),
    ("rough 10 mm (seed 1)", "rough", {"max_height": 0.01, "seed": 1}),
    ("rough 15 mm (seed 0)", "rough", {"max_height": 0.015, "seed": 0}),
)
#: Generators run by default (the convolution sum's recursive form walks as the direct one).
DEFAULT_GENERATORS = ("convolution_sum", "preview_control", "linear_mpc")
#: Rough terrains are run with the convolution sum only unless asked (they probe the method).
ROUGH_GENERATORS = ("convolution_sum",)


def run_one(
    label: str,
    terrain: str,
    params: dict[str, Any],
    generator: str,
    sim: dict[str, Any] | None = None,
) -> dict[str, Any]:
    """One walk: its :func:`terrain_summary` plus ``label`` and the wall time [s]; ``sim``:
    walk settings by dotted path."""
    warnings.filterwarnings("ignore")
    from analysis.terrain_walks import terrain_summary, terrain_walk
    from zmpbench.errors import CapabilityError, ValidationError
    from zmpbench.terrain import get_terrain

    t0 = time.perf_counter()
    try:
        res = terrain_walk(get_terrain(terrain, **params), generator, **(sim or {}))
    except (ValidationError, CapabilityError) as exc:  # e.g. a generator made for flat ground
        return {"generator": generator, "label": label, "refused": " ".join(str(exc).split()),
                "wall_s": time.perf_counter() - t0}  # fmt: skip
    s = terrain_summary(res)
    s["label"] = label
    s["wall_s"] = time.perf_counter() - t0
    return s


def _pct(v: Any) -> str:
    return "–" if v is None else f"{100.0 * float(v):.2f}"


def _result(s: dict[str, Any]) -> str:
    """ "completed", or when and why the walk ended (an IK stop shortened to the leg and limit),
    or why the generator refused the terrain's plan."""
    if "refused" in s:
        return f"refused: {s['refused']}"
    if s["completed"]:
        return "completed"
    why = str(s["fall_reason"])
    if why.startswith("ik:") and "unreachable: " in why:
        leg = why[3:].split(" target")[0].strip()
        why = f"IK stop, {leg}: {why.split('unreachable: ', 1)[1]}"
    verb = "fell" if s["fell"] else "stopped"
    return f"{verb} at t = {s['time_of_fall_s']:.2f} s: {why}"


def to_markdown(rows: Sequence[dict[str, Any]]) -> str:
    """The table of ``docs/terrain.md`` from the summaries."""
    head = (
        "| generator | terrain | steps walked / planned | result | ZMP in sole in SSP, strict / "
        "swing foot unloaded / projected sole [%] | max jerk x / y [m/s³] | ZMP shift from "
        "vertical CoM motion max / RMS [mm] | wall [s] |\n"
        "| --- | --- | --- | --- | --- | --- | --- | --- |\n"
    )
    lines = []
    for s in rows:
        if "refused" in s:  # no walk: no numbers
            lines.append(f"| {s['generator']} | {s['label']} | – | {_result(s)} | – | – | – | "
                         f"{s['wall_s']:.0f} |")  # fmt: skip
            continue
        s = upgrade_keys(s, "walk")  # a summary of an older terrain_runs.json
        lines.append(
            f"| {s['generator']} | {s['label']} | {s['steps_completed']} / {s['steps_planned']} "
            f"| {_result(s)} | {_pct(s['meas_zmp_inside_share_ss'])} / "
            f"{_pct(s['meas_zmp_inside_share_ss_contact'])} / "
            f"{_pct(s['meas_zmp_inside_share_ss_projected'])} "
            f"| {s['meas_jerk_max_abs_x_m_s3']:.1f} / {s['meas_jerk_max_abs_y_m_s3']:.1f} "
            f"| {1e3 * (s.get('zmp_vertical_error_max_m') or 0.0):.2f} / "
            f"{1e3 * (s.get('zmp_vertical_error_rms_m') or 0.0):.2f} | {s['wall_s']:.0f} |"
        )
    return head + "\n".join(lines) + "\n"


def write(doc: dict[str, Any], out: Path) -> None:
    """Write ``terrain_runs.json`` and ``terrain_runs.md`` into ``out`` (atomically)."""
    from analysis.jsonio import write_json
    from analysis.tables import atomic_write_text

    out.mkdir(parents=True, exist_ok=True)
    write_json(out / "terrain_runs.json", doc)
    rows = doc["runs"]
    md = (
        "# Terrain runs (`python -m analysis.terrain_runs`)\n\n"
        f"{len(rows)} walks, {doc['workers']} worker processes, {doc['wall_s']:.0f} s of wall "
        f"time on {doc['machine'].get('CPU', 'this machine')} "
        f"({doc['machine'].get('cores', '?')} cores).\n\n" + to_markdown(rows)
    )
    atomic_write_text(out / "terrain_runs.md", md)
    print(f"wrote {out / 'terrain_runs.md'} and {out / 'terrain_runs.json'}")


def check(rows: Sequence[dict[str, Any]], committed: dict[str, Any], complete: bool) -> list[str]:
    """Differences between the summaries ``rows`` and the committed document's runs, matched by
    (generator, label); ``complete``: the committed runs must be exactly ``rows``'s."""
    from analysis.json_check import differences

    old = {(r["generator"], r["label"]): r for r in committed.get("runs", [])}
    out: list[str] = []
    for r in rows:
        key = (r["generator"], r["label"])
        if key not in old:
            out.append(f"[{key[0]} / {key[1]}]: not committed")
        else:
            out += differences(old[key], r, path=f"[{key[0]} / {key[1]}]")
    if complete:
        new = {(r["generator"], r["label"]) for r in rows}
        out += [
            f"[{g} / {lab}]: committed, not run any more" for g, lab in old if (g, lab) not in new
        ]
    return out


def main(argv: list[str] | None = None) -> list[dict[str, Any]]:
    """Run the walks and write the two files (or, with ``--check``, compare them with the
    committed ones and exit); returns the summaries."""
    from analysis.report import machine

    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--generators", nargs="+", default=list(DEFAULT_GENERATORS))
    ap.add_argument("--rough-all", action="store_true", help="rough terrains with every generator")
    ap.add_argument("--only", nargs="+", default=None, help="labels or terrain names to run")
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--out", type=Path, default=Path(__file__).resolve().parents[1] / "figures")
    ap.add_argument("--check", action="store_true",
                    help="compare with <out>/terrain_runs.json instead of writing; exit 1 if any "
                    "number differs")  # fmt: skip
    ap.add_argument("--set", dest="walk_set", action="append", default=[], metavar="PATH=VALUE",
                    help="a walk setting for every walk, e.g. contact.sole=box")  # fmt: skip
    args = ap.parse_args(argv)
    sim = _parse_sets(args.walk_set)
    if args.check:  # read it first: a missing file fails before minutes of walks
        committed = json.loads((args.out / "terrain_runs.json").read_text(encoding="utf-8"))
    jobs = []
    for gen in args.generators:
        for label, name, params in RUNS:
            if args.only and label not in args.only and name not in args.only:
                continue
            if name == "rough" and gen not in ROUGH_GENERATORS and not args.rough_all:
                continue
            jobs.append((label, name, params, gen, sim))
    t0 = time.perf_counter()
    with ProcessPoolExecutor(max_workers=max(1, args.workers)) as pool:
        futures = [pool.submit(run_one, *job) for job in jobs]
        rows = []
        for job, fut in zip(jobs, futures, strict=True):
            rows.append(fut.result())
            print(f"{job[3]:>16} {job[0]:<28} {_result(rows[-1])}", flush=True)
    wall = time.perf_counter() - t0
    if args.check:
        from analysis.json_check import report

        complete = args.only is None and not args.rough_all
        complete = complete and list(args.generators) == list(DEFAULT_GENERATORS)
        diffs = check(rows, committed, complete)
        note = f"({len(rows)} walks, {wall:.0f} s)"
        print(report(str(args.out / "terrain_runs.json"), diffs, note=note))
        raise SystemExit(1 if diffs else 0)
    doc = {"machine": machine(), "workers": args.workers, "wall_s": wall, "runs": rows}
    if sim:
        doc["settings"] = sim
    write(doc, args.out)
    return rows


def _parse_sets(items: Sequence[str]) -> dict[str, Any]:
    """``--set`` items -> {dotted path: value}, typed by the setting and validated."""
    from analysis.run_params import coerce
    from analysis.sweep_grid import parse_assignment, sim_setting_types
    from zmpbench.errors import ParameterError
    from zmpbench.sim.settings import WalkSettings

    types = sim_setting_types()
    out: dict[str, Any] = {}
    for item in items:
        name, value = parse_assignment(item, "--set")
        if name not in types:
            raise ParameterError("--set", name, "a WalkSettings path")
        out[name] = coerce(name, types[name], value)
    WalkSettings().replace(out)  # a bad value fails here, before minutes of walks
    return out


if __name__ == "__main__":
    main()
