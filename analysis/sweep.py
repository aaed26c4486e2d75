"""Parameter sweeps: grids of runs, executors (serial, local process pool, Dask), resumable tables.

A sweep is a list of :class:`~analysis.runs.RunSpec` (built from a grid by :func:`grid_specs`),
each run independent of the others. :func:`run_sweep` hands the runs not yet done to an executor
and writes each row the moment its run finishes:

* ``runs.jsonl`` is the journal: one JSON line per finished run, appended with one ``write`` and
  ``fsync`` (a line is whole or, after a crash mid-write, a torn last line that the next reader
  drops). An interrupted sweep (Ctrl-C, a killed job) started again with the same output folder
  reads the journal and runs only the missing keys.
* ``results.csv`` and ``results.parquet`` (typed, pyarrow) hold the sweep's rows in the order of
  the specs, rewritten atomically (temp file + ``os.replace``) at the end, on interrupt and on
  resume; ``traces/<key>.npz`` the series for plots.

Executors share one small interface, :class:`Executor` (``imap_unordered(fn, items)``): the code
path is the same whichever runs the work, so the same sweep gives the same table (timing columns
aside, :data:`analysis.runs.TIMING_COLUMNS`). :class:`SerialExecutor` runs in this process,
:class:`ProcessExecutor` on a ``concurrent.futures.ProcessPoolExecutor`` (the default),
:class:`DaskExecutor` on a ``dask.distributed`` cluster (a scheduler address, or a ``Client``).
"""

from __future__ import annotations

import io
import itertools
import json
import math
import os
import signal
import sys
import threading
import time
from collections.abc import Callable, Iterable, Iterator, Mapping, Sequence
from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait
from dataclasses import dataclass, fields, replace
from pathlib import Path
from typing import Any, Protocol

import numpy as np

from analysis.jsonio import dumps, json_line, loads
from analysis.metric_defs import upgrade_keys
from analysis.runs import (
    PlanSettings,
    RunSpec,
    SimSettings,
    build_plan,
    check_terrain,
    coerce,
    execute_with_traces,
    parameter_types,
    split_params,
)
from analysis.tables import atomic_write_bytes, to_csv
from zmpbench.errors import ParameterError

JOURNAL = "runs.jsonl"
CSV = "results.csv"
PARQUET = "results.parquet"
TRACES = "traces"

RunFn = Callable[[RunSpec], tuple[dict[str, Any], dict[str, np.ndarray] | None]]

#: Most runs of one grid by default (``--max-runs`` raises it, up to :data:`MAX_RUNS_LIMIT`).
MAX_RUNS = 10_000
#: The largest ``max_runs`` accepted (a million specs already take about a gigabyte).
MAX_RUNS_LIMIT = 1_000_000
#: Most processes of a local pool (``--workers``).
MAX_WORKERS = 256


# -- grids ----------------------------------------------------------------------------------------
PLAN_FIELDS = {f.name: f.type for f in fields(PlanSettings)}


def _plan_types() -> dict[str, Any]:
    import typing

    return typing.get_type_hints(PlanSettings)


def sim_setting_types() -> dict[str, Any]:
    """Every walk setting by dotted path, and the flat names of earlier versions, with its type."""
    from zmpbench.sim.settings import FLAT_NAMES

    types = SimSettings.types()
    return {**types, **{flat: types[path] for flat, path in FLAT_NAMES.items()}}


def grid_keys_help() -> str:
    """One line naming what a grid axis may be."""
    return (
        f"plan fields {sorted(PLAN_FIELDS)}; sim.<any walk setting by dotted path, e.g. sim.swing.height, sim.feedback.mode>; "
        "seed; param.NAME or param.GENERATOR.NAME; terrain.NAME"
    )


def parse_assignment(text: str, option: str) -> tuple[str, str]:
    """``"NAME=VALUE"`` -> (NAME, VALUE); :class:`ParameterError` naming ``option`` otherwise."""
    name, eq, value = text.partition("=")
    if not eq or not name.strip():
        raise ParameterError(option, text, "NAME=VALUE")
    return name.strip(), value.strip()


def parse_grid(items: Iterable[str]) -> dict[str, list[str]]:
    """``["max_jerk=10,20", "param.horizon=16,32"]`` -> ``{"max_jerk": ["10", "20"], ...}``."""
    grid: dict[str, list[str]] = {}
    for item in items:
        name, values = parse_assignment(item, "--grid")
        vals = [v.strip() for v in values.split(",") if v.strip()]
        if not vals:
            raise ParameterError(f"--grid {name}", values, "one or more comma-separated values")
        if name in grid:
            raise ParameterError("--grid", name, "each axis once")
        grid[name] = vals
    return grid


def grid_specs(
    generators: Sequence[str],
    terrains: Sequence[str] = ("flat",),
    grid: Mapping[str, Sequence[Any]] | None = None,
    *,
    plan: PlanSettings | None = None,
    sim: SimSettings | None = None,
    params: Mapping[str, Any] | None = None,
    mode: str = "model",
    seed: int = 0,
    validate: bool = True,
    max_runs: int = MAX_RUNS,
) -> list[RunSpec]:
    """Every run of a grid, in a deterministic order (generator, terrain, then the grid axes).

    Args:
        generators: registered names. terrains: names from :func:`analysis.runs.known_terrains`.
        grid: axis -> values (text or typed). An axis is a :class:`PlanSettings` field
            (``max_jerk``, ``step_length``, ``step_duration``, ``dsp_duration``, ``dt``,
            ``shape`` ...), ``sim.<field>``, ``seed``, ``terrain.<name>``, ``param.<name>`` (every
            generator with that parameter; the others run once per remaining point) or
            ``param.<generator>.<name>``.
        plan, sim: the base settings the axes vary. params: fixed generator parameters
            (names as in :func:`analysis.runs.split_params`). mode, seed: of every run.
        validate: build each distinct plan now, so that a grid value the plan rejects (a jerk bound
            with no DSP, Eq. 9) is a :class:`ParameterError` here and not a failed run later.
        max_runs: the most runs the grid may hold (default :data:`MAX_RUNS`, at most
            :data:`MAX_RUNS_LIMIT`): a larger grid is a :class:`ParameterError` naming its size,
            raised before any spec is built.

    Raises:
        ParameterError: an unknown axis, generator parameter or terrain; a bad value (naming it
            and its accepted range).
    """
    max_runs = check_max_runs(max_runs)
    plan = plan or PlanSettings()
    sim = sim or SimSettings()
    grid = {k: list(v) for k, v in (grid or {}).items()}
    for terrain in terrains:
        check_terrain(terrain)
    fixed = split_params(generators, params or {})
    plan_types, sim_types = _plan_types(), sim_setting_types()
    common: list[tuple[str, list[Any]]] = []
    param_axes: list[tuple[str, str | None, list[str]]] = []
    for axis, values in grid.items():
        if axis.startswith("param."):
            rest = axis[len("param.") :]
            gen, dot, name = rest.partition(".")
            if dot:
                if gen not in generators:
                    raise ParameterError(
                        f"--grid {axis}", gen, f"a generator being run, one of {list(generators)}"
                    )
                if name not in parameter_types(gen):
                    raise ParameterError(
                        f"--grid {axis}",
                        name,
                        f"a parameter of {gen}: {sorted(parameter_types(gen))}",
                    )
                param_axes.append((name, gen, values))
            else:
                if not any(rest in parameter_types(g) for g in generators):
                    known = sorted({n for g in generators for n in parameter_types(g)})
                    raise ParameterError(
                        f"--grid {axis}", rest, f"a parameter of {list(generators)}: one of {known}"
                    )
                param_axes.append((rest, None, values))
        elif axis == "seed":
            common.append((axis, [coerce("seed", int, v) for v in values]))
        elif axis.startswith("sim."):
            name = axis[4:]
            if name not in sim_types:
                raise ParameterError("--grid", axis, grid_keys_help())
            common.append((axis, [coerce(axis, sim_types[name], v) for v in values]))
        elif axis.startswith("terrain."):
            common.append((axis, [parse_terrain_value(v, f"--grid {axis}") for v in values]))
        elif axis in plan_types:
            common.append((axis, [coerce(f"plan.{axis}", plan_types[axis], v) for v in values]))
        else:
            raise ParameterError("--grid", axis, grid_keys_help())

    size = grid_size(generators, terrains, common, param_axes)
    if size > max_runs:
        axes = [(a, v) for a, v in common] + [(f"param.{n}", v) for n, _, v in param_axes]
        shape = " x ".join(f"{len(v)} {a}" for a, v in axes)
        raise ParameterError(
            "grid size",
            size,
            f"at most {max_runs:,} runs (the cap; --max-runs N or max_runs=N raises it, up to "
            f"{MAX_RUNS_LIMIT:,})",
            f"{len(generators)} generators x {len(terrains)} terrains x {shape or 'no axis'}",
        )

    specs: list[RunSpec] = []
    seen_plans: set[tuple[PlanSettings, str]] = set()
    for gen in generators:
        own = [
            (name, values)
            for name, g, values in param_axes
            if (g == gen) or (g is None and name in parameter_types(gen))
        ]
        names = [a for a, _ in common] + [f"param.{n}" for n, _ in own]
        value_lists = [v for _, v in common] + [v for _, v in own]
        for terrain in terrains:
            for point in itertools.product(*value_lists):
                p_over: dict[str, Any] = {}
                s_over: dict[str, Any] = {}
                t_params: dict[str, Any] = {}
                g_params = dict(fixed[gen])
                run_seed = seed
                for axis, value in zip(names, point, strict=True):
                    if axis == "seed":
                        run_seed = value
                    elif axis.startswith("sim."):
                        s_over[axis[4:]] = value
                    elif axis.startswith("terrain."):
                        t_params[axis[len("terrain.") :]] = value
                    elif axis.startswith("param."):
                        g_params[axis[len("param.") :]] = value
                    else:
                        p_over[axis] = value
                run_plan = replace(plan, **p_over) if p_over else plan
                spec = RunSpec.make(
                    gen,
                    g_params,
                    terrain=terrain,
                    terrain_params=t_params,
                    plan=run_plan,
                    mode=mode,
                    seed=run_seed,
                    sim=sim.replace(s_over) if s_over else sim,
                )
                if validate and (run_plan, terrain) not in seen_plans:
                    seen_plans.add((run_plan, terrain))
                    build_plan(spec)
                specs.append(spec)
    keys = [s.key for s in specs]
    if len(set(keys)) != len(keys):
        specs = list({s.key: s for s in specs}.values())
    return specs


def grid_size(
    generators: Sequence[str],
    terrains: Sequence[str],
    common: Sequence[tuple[str, Sequence[Any]]],
    param_axes: Sequence[tuple[str, str | None, Sequence[Any]]],
) -> int:
    """How many runs :func:`grid_specs` builds (before duplicates are dropped): per generator,
    the terrains times the common axes times the parameter axes that generator has."""
    base = len(terrains) * math.prod(len(v) for _, v in common)
    total = 0
    for gen in generators:
        own = [
            len(values)
            for name, g, values in param_axes
            if (g == gen) or (g is None and name in parameter_types(gen))
        ]
        total += base * math.prod(own)
    return total


def check_max_runs(value: Any, name: str = "max_runs") -> int:
    """``value`` as a grid-size cap: an integer in [1, :data:`MAX_RUNS_LIMIT`]."""
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)):
        raise ParameterError(name, value, f"an integer in [1, {MAX_RUNS_LIMIT}]")
    if not 1 <= value <= MAX_RUNS_LIMIT:
        raise ParameterError(name, value, f"an integer in [1, {MAX_RUNS_LIMIT}]")
    return int(value)


def parse_terrain_value(text: Any, name: str = "terrain") -> Any:
    """A terrain parameter from text (``--terrain-param``, a ``terrain.NAME`` grid axis): int,
    float, bool or the text itself; a value that is not text is returned as it is. A number
    that is not finite (``nan``, ``inf``, ``1e400``) is a :class:`ParameterError` naming ``name``."""
    if not isinstance(text, str):
        return text
    for tp in (int, float, bool):
        try:
            value = coerce(name, tp, text)
        except ParameterError:
            continue
        if tp is float and not math.isfinite(value):
            raise ParameterError(name, text, "a finite number")
        return value
    return text


# -- executors ------------------------------------------------------------------------------------
class Executor(Protocol):
    """Runs ``fn`` on each item and yields the results as they finish (any order)."""

    name: str
    workers: int

    def imap_unordered(self, fn: Callable[[Any], Any], items: Sequence[Any]) -> Iterator[Any]: ...

    def close(self) -> None: ...


class SerialExecutor:
    """Runs in this process, one item after the other."""

    name = "serial"
    workers = 1

    def imap_unordered(self, fn: Callable[[Any], Any], items: Sequence[Any]) -> Iterator[Any]:
        for item in items:
            yield fn(item)

    def close(self) -> None:
        pass


#: Seconds between two looks of a worker at its parent (:func:`end_with_parent`).
PARENT_POLL_S = 0.5
_PR_SET_PDEATHSIG = 1  # <linux/prctl.h>


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:  # it exists, owned by someone else
        return True
    return True


def _pdeathsig(sig: int) -> bool:
    """Linux: have the kernel send ``sig`` to this process when its parent thread ends
    (``prctl(PR_SET_PDEATHSIG)``). False where that is not available."""
    if not sys.platform.startswith("linux"):
        return False
    try:
        import ctypes

        libc = ctypes.CDLL(None, use_errno=True)
        return libc.prctl(_PR_SET_PDEATHSIG, int(sig), 0, 0, 0) == 0
    except (OSError, AttributeError):
        return False


def end_with_parent(parent: int, *, pdeathsig: bool = True, poll: float = PARENT_POLL_S) -> None:
    """Make this (worker) process end when process ``parent`` ends, however it ends (a SIGKILL
    gives it no chance to stop its workers).

    Two guards: on Linux, ``prctl(PR_SET_PDEATHSIG, SIGKILL)`` (the kernel kills this process
    when the thread that started it ends; skipped with ``pdeathsig=False``, e.g. for a pool
    started from a thread that may end first); everywhere, a daemon thread that looks every
    ``poll`` seconds whether this process was re-parented or ``parent`` is gone, and then
    leaves with ``os._exit``. A parent already gone when this is called ends this process now.
    """
    if pdeathsig:
        _pdeathsig(signal.SIGKILL)
    ppid = os.getppid()
    if not _alive(parent):
        os._exit(1)

    def watch() -> None:  # pragma: no cover - runs in the worker processes
        while True:
            time.sleep(poll)
            if os.getppid() != ppid or not _alive(parent):
                os._exit(1)

    threading.Thread(target=watch, name="zmpbench-parent-watch", daemon=True).start()


def _worker_init(parent: int, pdeathsig: bool) -> None:  # pragma: no cover - in the workers
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    end_with_parent(parent, pdeathsig=pdeathsig)


def check_workers(value: Any, name: str = "--workers") -> int:
    """``value`` as a number of local worker processes: an integer in [1, :data:`MAX_WORKERS`]."""
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)):
        raise ParameterError(name, value, f"an integer in [1, {MAX_WORKERS}]")
    if not 1 <= value <= MAX_WORKERS:
        raise ParameterError(name, value, f"an integer in [1, {MAX_WORKERS}] (cap MAX_WORKERS)")
    return int(value)


class ProcessExecutor:
    """A local ``concurrent.futures.ProcessPoolExecutor`` of ``workers`` processes (at most
    :data:`MAX_WORKERS`).

    Workers ignore SIGINT: Ctrl-C reaches this process only, which cancels the runs not started;
    the runs in progress finish and their rows are kept. Workers end with this process
    (:func:`end_with_parent`): a sweep killed with SIGKILL leaves no orphan behind.
    """

    name = "process"

    def __init__(self, workers: int | None = None) -> None:
        default = min(os.cpu_count() or 1, MAX_WORKERS)
        self.workers = check_workers(default if workers is None else workers)
        self._pool: ProcessPoolExecutor | None = None
        #: results of the runs that finished while an interrupt shut the pool down
        self.leftovers: list[Any] = []

    def imap_unordered(self, fn: Callable[[Any], Any], items: Sequence[Any]) -> Iterator[Any]:
        if self._pool is None:
            # the pool starts its processes from the thread that submits: the kernel's guard
            # (PR_SET_PDEATHSIG) follows that thread, so it is used from the main thread only
            main = threading.current_thread() is threading.main_thread()
            self._pool = ProcessPoolExecutor(
                self.workers,
                initializer=_worker_init,
                initargs=(os.getpid(), main),
            )
        pool = self._pool
        pending = {pool.submit(fn, item) for item in items}
        try:
            while pending:
                done, pending = wait(pending, return_when=FIRST_COMPLETED)
                for fut in done:
                    yield fut.result()
        except BaseException:
            for fut in pending:
                fut.cancel()
            pool.shutdown(wait=True, cancel_futures=True)
            self._pool = None
            for fut in pending:  # runs in progress at the interrupt finished during shutdown
                if fut.done() and not fut.cancelled() and fut.exception() is None:
                    self.leftovers.append(fut.result())
            raise

    def close(self) -> None:
        if self._pool is not None:
            self._pool.shutdown(wait=True)
            self._pool = None


class DaskExecutor:
    """A ``dask.distributed`` cluster: ``address`` of a scheduler (``tcp://host:8786``) or an
    existing ``distributed.Client``. A client this executor opened it also closes."""

    name = "dask"

    def __init__(self, address: Any) -> None:
        from distributed import Client

        if isinstance(address, Client):
            self.client, self._own = address, False
        else:
            address = check_scheduler(address)
            try:
                self.client, self._own = Client(address, timeout="10s"), True
            except Exception as exc:  # OSError, TimeoutError, ValueError of a bad address ...
                why = " ".join(str(exc).split()) or type(exc).__name__
                raise ParameterError(
                    "--scheduler", address, "the address of a running Dask scheduler", why
                ) from None
        self.workers = max(1, len(self.client.scheduler_info().get("workers", {})))

    def imap_unordered(self, fn: Callable[[Any], Any], items: Sequence[Any]) -> Iterator[Any]:
        from distributed import as_completed

        futures = self.client.map(fn, list(items), pure=False)
        try:
            for fut in as_completed(futures):
                yield fut.result()
        except BaseException:
            self.client.cancel(futures)
            raise

    def close(self) -> None:
        if self._own:
            self.client.close()


#: Protocols of a Dask scheduler address (``tcp://host:8786``; ``host:8786`` means tcp).
SCHEDULER_PROTOCOLS = ("tcp", "tls", "inproc", "ucx", "ws", "wss")


def check_scheduler(address: Any) -> str:
    """``address`` if it looks like a Dask scheduler address (``[PROTOCOL://]HOST:PORT``, port
    1-65535, protocol one of :data:`SCHEDULER_PROTOCOLS`; ``inproc://`` takes any name);
    a :class:`ParameterError` otherwise (before any connection is tried)."""
    accepted = (
        "a Dask scheduler address [PROTOCOL://]HOST:PORT, e.g. tcp://10.0.0.1:8786 "
        f"(PROTOCOL one of {', '.join(SCHEDULER_PROTOCOLS)})"
    )
    if not isinstance(address, str) or not address.strip() or any(c.isspace() for c in address):
        raise ParameterError("--scheduler", address, accepted)
    proto, sep, rest = address.partition("://")
    if not sep:
        proto, rest = "tcp", address
    if proto not in SCHEDULER_PROTOCOLS:
        raise ParameterError("--scheduler", address, accepted, f"unknown protocol {proto!r}")
    if proto == "inproc":
        return address
    host, colon, port = rest.rpartition(":")
    if not colon or not host or not port.isdigit() or not 1 <= int(port) <= 65535:
        raise ParameterError("--scheduler", address, accepted, "no HOST:PORT with a port 1-65535")
    return address


def make_executor(kind: str = "process", workers: int | None = None, scheduler: Any = None):
    """An executor by name: ``"serial"``, ``"process"`` (default) or ``"dask"`` (needs
    ``scheduler``). A scheduler address alone means Dask; with ``"serial"`` it is an error."""
    if scheduler is not None and kind == "serial":
        raise ParameterError(
            "--scheduler", scheduler, "no scheduler with --executor serial (a scheduler means dask)"
        )
    if scheduler is not None and kind in ("process", "dask"):
        return DaskExecutor(scheduler)
    if kind == "dask":
        raise ParameterError("--scheduler", None, "a Dask scheduler address for --executor dask")
    if kind == "serial":
        return SerialExecutor()
    if kind == "process":
        return ProcessExecutor(workers)
    raise ParameterError("--executor", kind, "one of ['serial', 'process', 'dask']")


# -- the journal and the tables -------------------------------------------------------------------
def read_journal(path: str | os.PathLike[str]) -> dict[str, dict[str, Any]]:
    """Rows of a journal by key (the last row wins); a torn last line is dropped; a column
    renamed since (:data:`analysis.metric_defs.RENAMED`, ``"run"``) is read under its new name."""
    rows: dict[str, dict[str, Any]] = {}
    p = Path(path)
    if not p.exists():
        return rows
    for line in p.read_bytes().split(b"\n"):
        if not line.strip():
            continue
        try:
            row = loads(line)
        except json.JSONDecodeError:
            continue  # only a torn last line can be invalid: each line is one write
        if isinstance(row, dict) and "key" in row:
            rows[row["key"]] = upgrade_keys(row, "run")  # a journal of a renamed column
    return rows


class Journal:
    """Append-only JSON-lines file of finished rows; each row is one ``os.write`` + ``fsync``."""

    def __init__(self, path: str | os.PathLike[str]) -> None:
        self.path = Path(path)
        self.path.parent.mkdir(parents=True, exist_ok=True)
        self._repair()
        self._fd = os.open(self.path, os.O_WRONLY | os.O_APPEND | os.O_CREAT, 0o644)

    def _repair(self) -> None:
        """Cut a torn last line (no newline), so the next row starts on its own line."""
        if not self.path.exists():
            return
        data = self.path.read_bytes()
        if data and not data.endswith(b"\n"):
            cut = data.rfind(b"\n") + 1
            with open(self.path, "r+b") as fh:
                fh.truncate(cut)
                fh.flush()
                os.fsync(fh.fileno())

    def append(self, row: Mapping[str, Any]) -> None:
        data = json_line(row)
        written = os.write(self._fd, data)
        if written != len(data):  # pragma: no cover - a full disk
            raise OSError(f"short write to {self.path}: {written} of {len(data)} bytes")
        os.fsync(self._fd)

    def close(self) -> None:
        if self._fd >= 0:
            os.close(self._fd)
            self._fd = -1

    def __enter__(self) -> Journal:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


def _column_values(rows: Sequence[Mapping[str, Any]], col: str) -> list[Any]:
    vals = [row.get(col) for row in rows]
    kinds = {type(v) for v in vals if v is not None}
    if kinds <= {int, float} and float in kinds:
        return [None if v is None else float(v) for v in vals]
    if len(kinds) > 1:  # e.g. a parameter that is a name in one row and a number in another
        return [None if v is None else str(v) for v in vals]
    return vals


def to_parquet_bytes(rows: Sequence[Mapping[str, Any]], columns: Sequence[str]) -> bytes:
    """The rows as a Parquet file (pyarrow; each column one type, a mixed column as text)."""
    import pyarrow as pa
    import pyarrow.parquet as pq

    arrays = {}
    for col in columns:
        vals = _column_values(rows, col)
        if all(v is None for v in vals):
            arrays[col] = pa.array(vals, type=pa.null())
        else:
            arrays[col] = pa.array(vals)
    table = pa.table(arrays)
    sink = io.BytesIO()
    pq.write_table(table, sink)
    return sink.getvalue()


def read_table(folder: str | os.PathLike[str]) -> list[dict[str, Any]]:
    """The rows of ``folder/results.parquet`` as dicts (typed)."""
    import pyarrow.parquet as pq

    return pq.read_table(Path(folder) / PARQUET).to_pylist()


def table_columns(rows: Sequence[Mapping[str, Any]]) -> list[str]:
    """Identity columns first (key, generator, terrain, mode, seed, shape, plan.*, sim.*,
    terrain.*, param.*), then the result columns in order of first appearance."""
    seen: dict[str, None] = {}
    for row in rows:
        for k in row:
            seen.setdefault(k, None)
    cols = list(seen)
    head = ["key", "generator", "terrain", "mode", "seed", "shape"]
    # ``terrain`` is an identity column and the prefix of ``terrain.<name>``: it goes once, first
    prefixed = [
        c
        for c in cols
        if c not in head and c.split(".", 1)[0] in ("plan", "sim", "terrain", "param")
    ]
    rest = [c for c in cols if c not in head and c not in prefixed]
    return [c for c in head if c in seen] + prefixed + rest


def write_tables(rows: Sequence[Mapping[str, Any]], folder: str | os.PathLike[str]) -> list[Path]:
    """``results.csv`` and ``results.parquet`` in ``folder``, each written atomically."""
    folder = Path(folder)
    return [atomic_write_bytes(folder / name, data) for name, data in table_bytes(rows).items()]


def table_bytes(rows: Sequence[Mapping[str, Any]]) -> dict[str, bytes]:
    """The contents of ``results.csv`` and ``results.parquet`` (nothing for no rows): both made
    before either is written, so a row the table cannot hold writes neither."""
    if not rows:
        return {}
    cols = table_columns(rows)
    return {CSV: to_csv(rows, cols).encode("utf-8"), PARQUET: to_parquet_bytes(rows, cols)}


def write_traces(folder: Path, key: str, traces: Mapping[str, np.ndarray]) -> Path:
    """``folder/traces/<key>.npz`` (atomic)."""
    buf = io.BytesIO()
    np.savez_compressed(buf, **{k: np.asarray(v) for k, v in traces.items()})
    return atomic_write_bytes(folder / TRACES / f"{key}.npz", buf.getvalue())


def read_traces(folder: str | os.PathLike[str], key: str) -> dict[str, np.ndarray] | None:
    """The traces of run ``key`` in ``folder``, or None."""
    path = Path(folder) / TRACES / f"{key}.npz"
    if not path.exists():
        return None
    with np.load(path) as data:
        return {k: data[k] for k in data.files}


# -- the sweep ------------------------------------------------------------------------------------
@dataclass
class SweepOutcome:
    """What :func:`run_sweep` did.

    Attributes:
        rows: the rows of the sweep's specs, in the specs' order.
        executed: runs executed now. skipped: runs found done in the journal.
        paths: the files written.
    """

    rows: list[dict[str, Any]]
    executed: int
    skipped: int
    paths: list[Path]


def _task(args: tuple[RunFn, RunSpec, bool]) -> tuple[dict[str, Any], dict[str, np.ndarray] | None]:
    fn, spec, with_traces = args
    row, traces = fn(spec)
    return row, (traces if with_traces else None)


def run_sweep(
    specs: Sequence[RunSpec],
    out: str | os.PathLike[str],
    executor: Executor | None = None,
    *,
    run: RunFn = execute_with_traces,
    traces: bool = True,
    progress: bool | None = None,
    on_row: Callable[[dict[str, Any]], None] | None = None,
) -> SweepOutcome:
    """Run every spec not yet in ``out/runs.jsonl``; write each row as it finishes; write tables.

    Args:
        specs: the runs (e.g. from :func:`grid_specs`); duplicate keys run once.
        out: output folder (created). Re-running with the same folder resumes.
        executor: where runs execute (default: a :class:`ProcessExecutor`); closed by the caller.
        run: what runs a spec -> (row, traces); a picklable module-level function.
        traces: keep each run's traces in ``out/traces/<key>.npz``.
        progress: a tqdm bar on stderr (runs done, time left); default: when stderr is a TTY.
        on_row: called with each new row.

    Interrupted (``KeyboardInterrupt`` or any error from a run), the journal keeps every row
    finished so far, the tables are rewritten from it, and the exception propagates.
    """
    from tqdm import tqdm

    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    unique = list({s.key: s for s in specs}.values())
    own_executor = executor is None
    executor = executor or ProcessExecutor()
    done = read_journal(out / JOURNAL)
    todo = [s for s in unique if s.key not in done]
    skipped = len(unique) - len(todo)
    show = progress if progress is not None else _stderr_tty()
    bar = tqdm(total=len(unique), initial=skipped, unit="run", disable=not show, dynamic_ncols=True)
    executed = 0

    def keep(journal: Journal, result: tuple[dict[str, Any], Any]) -> None:
        nonlocal executed
        row, tr = result
        if traces and tr is not None:
            write_traces(out, row["key"], tr)
        journal.append(row)
        done[row["key"]] = row
        executed += 1
        bar.update(1)
        if on_row is not None:
            on_row(row)

    try:
        with Journal(out / JOURNAL) as journal:
            if isinstance(executor, ProcessExecutor):
                executor.leftovers = []
            try:
                items = [(run, s, traces) for s in todo]
                for result in executor.imap_unordered(_task, items):
                    keep(journal, result)
            except BaseException:
                for result in getattr(executor, "leftovers", []) or []:
                    keep(journal, result)
                raise
    finally:
        bar.close()
        rows = [_json_roundtrip(done[s.key]) for s in unique if s.key in done]
        paths = write_tables(rows, out)
        if own_executor:
            executor.close()
    return SweepOutcome(rows=rows, executed=executed, skipped=skipped, paths=paths)


def _json_roundtrip(row: Mapping[str, Any]) -> dict[str, Any]:
    """The row as the journal stores it, so fresh and resumed rows are the same values."""
    return loads(dumps(row))


def _stderr_tty() -> bool:
    import sys

    try:
        return sys.stderr.isatty()
    except (AttributeError, ValueError):
        return False


__all__ = [
    "CSV",
    "JOURNAL",
    "PARQUET",
    "DaskExecutor",
    "Executor",
    "Journal",
    "ProcessExecutor",
    "SerialExecutor",
    "SweepOutcome",
    "grid_specs",
    "make_executor",
    "parse_grid",
    "read_journal",
    "read_table",
    "read_traces",
    "run_sweep",
    "write_tables",
]
