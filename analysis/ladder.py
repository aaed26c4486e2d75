"""The speed ladder (issue 13, section 0): how fast each generator walks before it falls.

Two ladders, each a sequence of rungs from the seed paper's walk (0.1 m steps in 1.5 s) towards
harder walks:

* ``duration``: the step duration T goes down (:data:`DURATIONS`), the step length stays 0.1 m;
* ``length``: the step length L goes up (:data:`LENGTHS`), the step duration stays 1.5 s.

**Double support, a stated rule.** Every rung's double support is ``ds_fraction * T``
(:data:`DS_FRACTION` = 0.2 by default), the same share on every rung, so that a rung differs from
the previous one in its speed only. (The jerk bound of Eqs. 9-12 would give 0.355 s at every
rung of 0.1 m steps, whatever T: 24 % of the paper's 1.5 s step but 71 % of a 0.5 s one, and
no single support at all below 0.36 s.)

**The climb.** A *chain* is one generator (or a variant with parameters) in one feedback mode
(:data:`MODES`: ``open_loop``; ``replan``, where the generator's
:class:`~zmpbench.registry.Capabilities` say ``replans_from_state``; ``com_zmp``, the CoM-ZMP
stabilizer on the open-loop plan) on one terrain and one ladder. Each chain walks its rungs in
order and stops at the first rung it does not walk; the rungs above are not run (a faster walk is
taken to be harder). A rung's outcome (:func:`outcome`) is ``walked``, ``fell``, ``ik`` (the legs'
inverse kinematics could not follow: counted apart from falls, as the legs' reach is not the
generator's balance), ``error`` (the generator or the run raised, e.g. an infeasible QP) or
``stopped``. The chains' rungs run in waves (rung k of every chain still climbing), each wave on
a sweep executor (:mod:`analysis.sweep_executors`) through :func:`analysis.sweep.run_sweep`: the
journal ``runs.jsonl`` makes an interrupted ladder resume.

**Discrimination.** The negative-control baseline ``smoothed_reference`` (no dynamics,
``Capabilities.baseline``) climbs every ladder beside the pattern generators; a rung *does not
discriminate* in a mode (:func:`non_discriminating`) when no pattern generator walks it that the
baseline does not (the baseline walks it too, or nobody does). The report
(:mod:`analysis.ladder_report`) flags those rungs.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from analysis.run_spec import PlanSettings, RunSpec
from zmpbench.checks import as_float, integer
from zmpbench.errors import ParameterError
from zmpbench.sim.settings import WalkSettings

#: The ladders and their default rungs.
AXES = ("duration", "length")
DURATIONS = (1.5, 1.2, 1.0, 0.8, 0.7, 0.6, 0.5, 0.45, 0.4, 0.35, 0.3)
LENGTHS = (0.1, 0.125, 0.15, 0.175, 0.2, 0.225, 0.25)
#: The fixed coordinate of each ladder: step length [m] of the duration ladder, step duration
#: [s] of the length ladder (the paper's walk).
BASE_LENGTH_M = 0.1
BASE_DURATION_S = 1.5
#: Double support as a share of the step duration (module docstring).
DS_FRACTION = 0.2
#: Feedback modes and the walk settings each sets.
MODES: dict[str, dict[str, Any]] = {
    "open_loop": {},
    "replan": {"feedback.mode": "replan"},
    "com_zmp": {"feedback.stabilizer": "com_zmp"},
}
OUTCOMES = ("walked", "fell", "ik", "error", "stopped")
#: The negative control.
BASELINE = "smoothed_reference"
#: Most rungs of one ladder.
MAX_RUNGS = 100


@dataclass(frozen=True)
class Rung:
    """One rung: ``axis`` (:data:`AXES`), its ``index`` (0 = the gentlest), step duration [s],
    step length [m]."""

    axis: str
    index: int
    step_duration: float
    step_length: float

    @property
    def speed(self) -> float:
        """The walk's mean forward speed, step length / step duration [m/s]."""
        return self.step_length / self.step_duration


@dataclass(frozen=True)
class Chain:
    """One climb: ``label`` (the generator, with its parameters when any), generator, params
    (sorted pairs), feedback ``mode``, ``terrain``, ``axis``."""

    label: str
    generator: str
    params: tuple[tuple[str, Any], ...]
    mode: str
    terrain: str
    axis: str


def _values(name: str, values: Any, low: float, high: float, unit: str, down: bool) -> tuple:
    if isinstance(values, (str, bytes)) or not isinstance(values, Sequence) or not values:
        raise ParameterError(name, values, f"a non-empty sequence of values [{unit}]")
    if len(values) > MAX_RUNGS:
        raise ParameterError(f"len({name})", len(values), f"at most {MAX_RUNGS} rungs")
    out = []
    for v in values:
        x = as_float(name, v, ParameterError)
        if not low < x <= high:
            raise ParameterError(name, v, f"values in ({low:g}, {high:g}] {unit}")
        out.append(x)
    ordered = all((a > b) if down else (a < b) for a, b in zip(out, out[1:], strict=False))
    if not ordered:
        raise ParameterError(name, values, f"strictly {'de' if down else 'in'}creasing values")
    return tuple(out)


def ladder_rungs(axis: str, durations: Sequence[float] = DURATIONS,
                 lengths: Sequence[float] = LENGTHS) -> tuple[Rung, ...]:  # fmt: skip
    """The rungs of ladder ``axis``: durations strictly decreasing in (0, 60] s (the duration
    ladder, at :data:`BASE_LENGTH_M`) or lengths strictly increasing in (0, 1] m (the length
    ladder, at :data:`BASE_DURATION_S`); a :class:`ParameterError` otherwise."""
    if axis == "duration":
        ts = _values("durations", durations, 0.0, 60.0, "s", down=True)
        return tuple(Rung(axis, i, t, BASE_LENGTH_M) for i, t in enumerate(ts))
    if axis == "length":
        ls = _values("lengths", lengths, 0.0, 1.0, "m", down=False)
        return tuple(Rung(axis, i, BASE_DURATION_S, s) for i, s in enumerate(ls))
    raise ParameterError("axis", axis, f"one of {list(AXES)}")


@dataclass(frozen=True)
class LadderConfig:
    """What to climb.

    Attributes:
        variants: ``(label, generator, params)`` triples; build with :func:`variants`.
        modes: feedback modes (:data:`MODES`); ``replan`` runs only for generators that
            replan from the state.
        terrains: terrain names. axes: ladders (:data:`AXES`).
        durations, lengths: the rungs (:func:`ladder_rungs`).
        ds_fraction: double support / step duration, in (0, 0.5].
        n_steps: forward steps of each walk (a closing step follows), in [2, 100].
        sim: the walk settings every rung starts from (engine, contact, ...).
    """

    variants: tuple[tuple[str, str, tuple[tuple[str, Any], ...]], ...]
    modes: tuple[str, ...] = tuple(MODES)
    terrains: tuple[str, ...] = ("flat",)
    axes: tuple[str, ...] = AXES
    durations: tuple[float, ...] = DURATIONS
    lengths: tuple[float, ...] = LENGTHS
    ds_fraction: float = DS_FRACTION
    n_steps: int = 6
    sim: WalkSettings = field(default_factory=WalkSettings)

    def __post_init__(self) -> None:
        from analysis.run_params import check_terrain

        if not self.variants:
            raise ParameterError("generators", self.variants, "at least one generator")
        for name, values, known in (("modes", self.modes, MODES), ("axes", self.axes, AXES)):
            if not values or any(v not in known for v in values) or len(set(values)) < len(values):
                raise ParameterError(name, values, f"distinct values among {list(known)}")
        if not self.terrains:
            raise ParameterError("terrains", self.terrains, "at least one terrain")
        for t in self.terrains:
            check_terrain(t)
        for axis in AXES:  # both checked, also the one not climbed
            ladder_rungs(axis, self.durations, self.lengths)
        f = as_float("ds_fraction", self.ds_fraction, ParameterError)
        if not 0.0 < f <= 0.5:
            raise ParameterError("ds_fraction", self.ds_fraction, "a share in (0, 0.5]")
        integer("n_steps", self.n_steps, 2, 100, ParameterError)
        if not isinstance(self.sim, WalkSettings):
            raise ParameterError("sim", self.sim, "a WalkSettings")

    def chains(self) -> list[Chain]:
        """Every chain: variants x modes (``replan`` only where the generator replans from the
        state) x terrains x axes."""
        from zmpbench.registry import generator_class

        out = []
        for label, gen, params in self.variants:
            caps = generator_class(gen).capabilities
            for mode in self.modes:
                if mode == "replan" and not caps.replans_from_state:
                    continue
                for terrain in self.terrains:
                    out += [Chain(label, gen, params, mode, terrain, a) for a in self.axes]
        return out

    def spec(self, chain: Chain, rung: Rung) -> RunSpec:
        """The sim-mode run of ``chain`` on ``rung``."""
        t = rung.step_duration
        plan = PlanSettings(
            n_steps=self.n_steps, step_length=rung.step_length, step_duration=t,
            dsp_duration=self.ds_fraction * t,
        )  # fmt: skip
        return RunSpec.make(
            chain.generator, dict(chain.params), terrain=chain.terrain, plan=plan, mode="sim",
            sim=self.sim.replace(MODES[chain.mode]),
        )  # fmt: skip


def variants(generators: Sequence[str], extra: Sequence[tuple[str, Mapping[str, Any]]] = ()
             ) -> tuple[tuple[str, str, tuple[tuple[str, Any], ...]], ...]:  # fmt: skip
    """``(label, generator, params)`` for each generator (no parameters) and each ``(generator,
    params)`` of ``extra`` (label ``generator[name=value,...]``); names and parameters checked."""
    from analysis.run_params import check_generator_params, coerce_params
    from zmpbench.registry import generator_class

    out = []
    for gen, params in [(g, {}) for g in generators] + [(g, dict(p)) for g, p in extra]:
        generator_class(gen)  # an UnknownGeneratorError names the known ones
        typed = coerce_params(gen, params)
        check_generator_params(gen, typed)
        pairs = tuple(sorted(typed.items()))
        label = gen if not pairs else f"{gen}[{','.join(f'{k}={v}' for k, v in pairs)}]"
        out.append((label, gen, pairs))
    labels = [v[0] for v in out]
    if len(set(labels)) < len(labels):
        raise ParameterError("generators", labels, "each generator or variant once")
    return tuple(out)


def outcome(row: Mapping[str, Any]) -> str:
    """A run row's outcome (:data:`OUTCOMES`): an IK stop (``fall_reason`` starting ``ik``) is
    ``ik``, not a fall."""
    status = row.get("status")
    if status in ("walked", "fell", "error"):
        return str(status)
    if str(row.get("fall_reason") or "").startswith("ik"):
        return "ik"
    return "stopped"


RunFn = Callable[[RunSpec], tuple[dict[str, Any], Any]]


def climb(
    config: LadderConfig,
    out: str | Path,
    executor: Any = None,
    *,
    run: RunFn | None = None,
    progress: bool | None = None,
    on_wave: Callable[[int, int], None] | None = None,
) -> list[dict[str, Any]]:
    """Climb every chain of ``config`` (module docstring); rows of the rungs run, each the run's
    row plus ``ladder.label``, ``ladder.mode``, ``ladder.axis``, ``ladder.rung``,
    ``ladder.step_duration``, ``ladder.step_length``, ``ladder.speed`` and ``ladder.outcome``.

    ``run`` (default :func:`analysis.runs.execute_with_traces`) maps a spec to (row, traces) and
    must be picklable for a process pool; ``executor`` defaults to a process pool. Finished runs
    in ``out/runs.jsonl`` are not run again. ``on_wave(k, n)`` is called before wave ``k`` with
    its ``n`` runs."""
    from analysis.runs import execute_with_traces
    from analysis.sweep import run_sweep

    run = execute_with_traces if run is None else run
    ladders = {a: ladder_rungs(a, config.durations, config.lengths) for a in config.axes}
    climbing = config.chains()
    rows: list[dict[str, Any]] = []
    k = 0
    while climbing:
        todo = [(c, ladders[c.axis][k]) for c in climbing if k < len(ladders[c.axis])]
        if not todo:
            break
        specs = [config.spec(c, r) for c, r in todo]
        if on_wave is not None:
            on_wave(k, len(specs))
        got = run_sweep(specs, out, executor, run=run, traces=False, progress=progress)
        by_key = {r["key"]: r for r in got.rows}
        climbing = []
        for (chain, rung), spec in zip(todo, specs, strict=True):
            row = dict(by_key[spec.key])
            row.update({
                "ladder.label": chain.label, "ladder.mode": chain.mode, "ladder.axis": rung.axis,
                "ladder.rung": rung.index, "ladder.step_duration": rung.step_duration,
                "ladder.step_length": rung.step_length, "ladder.speed": rung.speed,
                "ladder.outcome": outcome(row),
            })  # fmt: skip
            rows.append(row)
            if row["ladder.outcome"] == "walked":
                climbing.append(chain)
        k += 1
    return rows


def _chain_key(row: Mapping[str, Any]) -> tuple:
    return (row["terrain"], row["ladder.axis"], row["ladder.mode"], row["ladder.label"])


def fastest(rows: Sequence[Mapping[str, Any]]) -> dict[tuple, dict[str, Any]]:
    """Per chain ``(terrain, axis, mode, label)``: ``best`` (the row of the hardest rung walked
    before the first failure, or None), ``stop`` (the first rung not walked, or None: the top
    was reached) and ``rungs`` (how many were run)."""
    out: dict[tuple, dict[str, Any]] = {}
    for row in sorted(rows, key=lambda r: (_chain_key(r), r["ladder.rung"])):
        entry = out.setdefault(_chain_key(row), {"best": None, "stop": None, "rungs": 0})
        entry["rungs"] += 1
        if entry["stop"] is not None:
            continue
        if row["ladder.outcome"] == "walked":
            entry["best"] = row
        else:
            entry["stop"] = row
    return out


def non_discriminating(rows: Sequence[Mapping[str, Any]], baseline: str = BASELINE
                       ) -> dict[tuple, str]:  # fmt: skip
    """The rungs ``(terrain, axis, mode, rung)`` that do not discriminate, with why: ``"baseline
    walks"`` or ``"none walks"`` (a rung not run counts as not walked: the chain fell lower).
    A mode the baseline does not run in (``replan``) is compared with the baseline open loop."""
    walked: dict[tuple, set[str]] = {}
    rungs: set[tuple] = set()
    modes: dict[tuple, set[str]] = {}
    for r in rows:
        key = (r["terrain"], r["ladder.axis"], r["ladder.mode"], r["ladder.rung"])
        rungs.add(key)
        modes.setdefault(key[:3], set()).add(r["ladder.label"])
        if r["ladder.outcome"] == "walked":
            walked.setdefault(key, set()).add(r["ladder.label"])
    out: dict[tuple, str] = {}
    for key in sorted(rungs):
        ref_mode = key[2] if baseline in modes.get(key[:3], ()) else "open_loop"
        base_walks = baseline in walked.get((key[0], key[1], ref_mode, key[3]), set())
        pattern = {g for g in walked.get(key, set()) if g != baseline}
        if base_walks:
            out[key] = "baseline walks"
        elif not pattern:
            out[key] = "none walks"
    return out
