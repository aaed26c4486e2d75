"""PyBullet's constraint solver for a world: the sequential-impulse (projected Gauss-Seidel)
solver that is PyBullet's own default, or Bullet's direct MLCP solver (Dantzig's pivoting
method), with a global constraint-force mixing (CFM) term.

Why the choice matters for this robot (``docs/simulation.md``, PyBullet speed against
fidelity): the four rigid pads of a foot are statically indeterminate, and an iterative solver
stopped after ``solver_iterations`` sweeps leaves their force split, the measured ZMP and the
CoM's jerk unconverged. Dantzig solves the regularised problem exactly at each step.
"""

from __future__ import annotations

import contextlib
import ctypes
import os
import sys
from collections.abc import Iterator
from typing import Any

import pybullet as p

from zmpbench.checks import in_range, integer
from zmpbench.errors import ParameterError
from zmpbench.sim.settings_parts import MAX_PYBULLET_CFM, PYBULLET_SOLVERS

#: ``contact.solver`` -> PyBullet's ``constraintSolverType`` (None: leave PyBullet's default).
_TYPES: dict[str, int | None] = {"si": None, "dantzig": p.CONSTRAINT_SOLVER_LCP_DANTZIG}


def configure_solver(
    client: Any, timestep: float, solver: str, cfm: float, iterations: int
) -> None:
    """Set the step, the solver, its CFM and its iterations (Dantzig's: those of the
    sequential-impulse fallback Bullet runs if the pivoting fails) on a freshly reset client."""
    if solver not in PYBULLET_SOLVERS:
        raise ParameterError("solver", solver, f"one of {list(PYBULLET_SOLVERS)}")
    cfm = in_range("cfm", cfm, 0.0, MAX_PYBULLET_CFM, error=ParameterError)
    iterations = integer("solver_iterations", iterations, 1, 10000, ParameterError)
    params: dict[str, Any] = {
        "fixedTimeStep": timestep,
        "numSolverIterations": int(iterations),
        "numSubSteps": 0,
        "deterministicOverlappingPairs": 1,
        "globalCFM": cfm,
    }
    kind = _TYPES[solver]
    if kind is None:
        client.setPhysicsEngineParameter(**params)
        return
    with _quiet_stdout():  # Bullet prints two lines on every switch of the solver
        client.setPhysicsEngineParameter(constraintSolverType=kind, **params)


@contextlib.contextmanager
def _quiet_stdout() -> Iterator[None]:
    """Send what C code prints to file descriptor 1 to the null device meanwhile (C's own
    buffer flushed before the descriptor is given back, or the lines would come out later)."""
    try:
        fd = sys.__stdout__.fileno() if sys.__stdout__ is not None else 1
        libc = ctypes.CDLL(None)
    except (AttributeError, OSError, ValueError):  # no C library or no real stdout: say it
        yield
        return
    sys.stdout.flush()
    saved = os.dup(fd)
    try:
        with open(os.devnull, "w") as null:
            os.dup2(null.fileno(), fd)
            try:
                yield
            finally:
                libc.fflush(None)
                os.dup2(saved, fd)
    finally:
        os.close(saved)
