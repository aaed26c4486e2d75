"""The stabilizer hook of the control loop: the CoM command passes through it before the IK.

A stabilizer maps the generator's CoM command at a control tick and the estimated state
(:class:`~zmpbench.sim.estimation.StateEstimate`) to the CoM command the IK solves for. The
default, ``"identity"``, returns the command unchanged, so an open-loop walk reads its precomputed
joint targets (the paper's scheme); any other stabilizer makes the loop solve the IK online.
Stabilizers register by name (:func:`register_stabilizer`), as generators do; the robustness
issue adds published laws here.
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from typing import Any

import numpy as np

from zmpbench.errors import UnknownNameError


class UnknownStabilizerError(UnknownNameError):
    """No stabilizer is registered under the requested name."""

    kind = "stabilizer"


class Stabilizer(ABC):
    """Maps (time, CoM command (3,), estimate) to the CoM command (3,) the IK solves for."""

    name: str = ""
    #: Whether the stabilizer changes nothing (the loop then skips the online IK).
    is_identity: bool = False
    #: Whether it reads the estimate (the loop then runs the estimator at every control tick).
    needs_estimate: bool = True

    @abstractmethod
    def correct(self, t: float, com: np.ndarray, estimate: Any) -> np.ndarray:
        """The corrected CoM command [m] at time ``t`` [s]."""


class IdentityStabilizer(Stabilizer):
    """Changes nothing (the default)."""

    name = "identity"
    is_identity = True
    needs_estimate = False

    def correct(self, t: float, com: np.ndarray, estimate: Any) -> np.ndarray:
        return com


_STABILIZERS: dict[str, type[Stabilizer]] = {"identity": IdentityStabilizer}


def register_stabilizer(cls: type[Stabilizer]) -> type[Stabilizer]:
    """Register a :class:`Stabilizer` subclass under ``cls.name`` (a class decorator)."""
    if not (isinstance(cls, type) and issubclass(cls, Stabilizer)) or not cls.name:
        raise TypeError(f"{cls!r} is not a named Stabilizer subclass")
    _STABILIZERS[cls.name] = cls
    return cls


def list_stabilizers() -> list[str]:
    """Names of the registered stabilizers."""
    return sorted(_STABILIZERS)


def get_stabilizer(name: str) -> Stabilizer:
    """A stabilizer by name; :class:`UnknownStabilizerError` lists the known ones."""
    try:
        return _STABILIZERS[name]()
    except KeyError:
        raise UnknownStabilizerError(name, list_stabilizers()) from None
