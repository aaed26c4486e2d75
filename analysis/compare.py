"""Run several registered generators on the same plan and tabulate their metrics.

Generators are found by name through the registry (:func:`zmpbench.get_generator`); this module
imports none of them, so a generator registered today is compared today.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

from analysis.metric_defs import names
from analysis.metrics import summary
from zmpbench.errors import ParameterError
from zmpbench.lipm import LIPM
from zmpbench.plan import FootstepPlan
from zmpbench.reference import ZmpReference, zmp_reference
from zmpbench.registry import get_generator, list_generators
from zmpbench.trajectory import Trajectory

#: The columns a comparison table shows by default: the metrics of the registry's ``"compare"``
#: view (every :func:`summary` key is in the rows).
TABLE_COLUMNS: tuple[str, ...] = ("generator", "online", *names(view="compare"))


def _names_and_params(
    generators: Sequence[str] | None, params: Mapping[str, Mapping[str, Any]] | None
) -> tuple[list[str], dict[str, dict[str, Any]]]:
    names = list_generators() if generators is None else list(generators)
    params = dict(params or {})
    for key in params:
        if key not in names:
            raise ParameterError(
                "params",
                key,
                f"a generator being compared, one of {names}",
                "parameters for a generator not run",
            )
    return names, {k: dict(v) for k, v in params.items()}


def run_generators(
    reference: ZmpReference,
    model: LIPM,
    generators: Sequence[str] | None = None,
    params: Mapping[str, Mapping[str, Any]] | None = None,
    online: bool = False,
) -> dict[str, Trajectory]:
    """Each named generator's trajectory on ``reference``, keyed by generator name.

    Args:
        reference: the ZMP reference every generator tracks.
        model: the LIPM every generator uses.
        generators: registered names (default: every registered generator, sorted).
        params: per generator name, keyword parameters for :func:`zmpbench.get_generator`.
        online: compute tick by tick (``generate(..., online=True)``).

    Raises:
        UnknownGeneratorError: a name is not registered.
        ParameterError: ``params`` names a generator not in ``generators``, or a bad parameter.
    """
    names, per = _names_and_params(generators, params)
    return {
        name: get_generator(name, **per.get(name, {})).generate(reference, model, online=online)
        for name in names
    }


def rows_from_trajectories(
    trajectories: Mapping[str, Trajectory], include_params: bool = False
) -> list[dict[str, Any]]:
    """One :func:`analysis.metrics.summary` row per trajectory, in the mapping's order."""
    return [summary(traj, include_params=include_params) for traj in trajectories.values()]


def compare_generators(
    plan: FootstepPlan,
    model: LIPM,
    dt: float,
    shape: str = "linear",
    generators: Sequence[str] | None = None,
    params: Mapping[str, Mapping[str, Any]] | None = None,
    online: bool = False,
    include_params: bool = False,
) -> list[dict[str, Any]]:
    """Metrics of each generator on the ZMP reference of ``plan``, one row (dict) per generator.

    The reference is ``zmp_reference(plan, dt, shape)``; each row is the generator's
    :func:`analysis.metrics.summary` (keys carry units), plus ``shape``. Write the rows with
    :func:`analysis.tables.write_markdown` / :func:`analysis.tables.write_csv`
    (``columns=TABLE_COLUMNS`` for the short table).
    """
    reference = zmp_reference(plan, dt, shape)
    trajs = run_generators(reference, model, generators, params, online)
    rows = rows_from_trajectories(trajs, include_params=include_params)
    for row in rows:
        row["shape"] = shape
    return rows
