"""One exception family for zmpbench.

Every error the toolkit raises on purpose derives from :class:`ZmpBenchError`, so a user can catch
the family in one place. Errors about bad input also derive from :class:`ValueError` and carry the
offending value and the accepted range as attributes, not only as text.
"""

from __future__ import annotations

import reprlib
from typing import Any

#: Longest text of a value quoted in an error message (the value itself stays in ``.value``).
MAX_VALUE_TEXT = 300


def value_text(value: Any) -> str:
    """``repr(value)``, shortened for a message on one line: long containers and strings are
    abbreviated before their text is built (a ten-million-item list is not printed), line breaks
    (a 2-D array's) become spaces, and the text is cut at :data:`MAX_VALUE_TEXT` characters."""
    try:
        if isinstance(value, (str, bytes)) and len(value) > MAX_VALUE_TEXT:
            text = repr(value[:MAX_VALUE_TEXT])
        elif isinstance(value, (list, tuple, dict, set, frozenset)) and len(value) > 20:
            short = reprlib.Repr()
            short.maxlist = short.maxtuple = short.maxdict = short.maxset = 10
            text = short.repr(value)
        else:
            text = repr(value)
    except Exception:  # a value whose repr fails is still named
        text = f"<{type(value).__name__}>"
    if "\n" in text:  # e.g. a 2-D array: one line
        text = " ".join(text.split())
    if len(text) > MAX_VALUE_TEXT:
        text = text[: MAX_VALUE_TEXT - 3] + "..."
    return text


def _restore(cls: type, args: tuple, state: dict) -> ZmpBenchError:
    """An error of class ``cls`` with these ``args`` and attributes, its ``__init__`` not run
    (:meth:`ZmpBenchError.__reduce__`)."""
    err = cls.__new__(cls, *args)
    err.args = args
    err.__dict__.update(state)
    return err


class ZmpBenchError(Exception):
    """Base class of every error zmpbench raises on purpose.

    Every one pickles with its message and attributes, whatever its constructor's signature: an
    error raised in a worker process (a sweep's, the terrain runs') reaches the caller as itself,
    not as a broken process pool (``Exception``'s own pickling calls ``cls(*args)``, which the
    typed constructors refuse).
    """

    def __reduce__(self) -> tuple:
        return (_restore, (type(self), self.args, dict(self.__dict__)))


class ValidationError(ZmpBenchError, ValueError):
    """A value is outside what is accepted.

    Attributes:
        name: which parameter or field is wrong (e.g. ``"ssp_durations[3]"``).
        value: the value received.
        accepted: a human-readable statement of the accepted range.
    """

    def __init__(self, name: str, value: Any, accepted: str, why: str | None = None) -> None:
        self.name = name
        self.value = value
        self.accepted = accepted
        self.why = why
        msg = f"{name} = {value_text(value)} is not accepted: expected {accepted}"
        if why:
            msg += f" ({' '.join(str(why).split())})"  # one line, whatever text it quotes
        super().__init__(msg)


class PlanError(ValidationError):
    """A footstep plan field is invalid (position, timing, foot order)."""


class JerkBoundError(ValidationError):
    """A jerk bound too tight for the CoM speed: Eq. 9 of the seed paper has no positive solution."""


class ParameterError(ValidationError):
    """A generator (or other component) was given an unknown or out-of-range parameter."""


class DisplayError(ParameterError):
    """``gui=True`` where PyBullet cannot open its window (no display, or one that cannot be
    reached); checked in a child process (:func:`zmpbench.sim.display.require_gui`)."""


class UnknownNameError(ZmpBenchError, KeyError):
    """Nothing of this kind is registered under the requested name.

    Attributes:
        name: the requested name.
        known: the registered names.
    """

    kind: str = "name"

    def __init__(self, name: str, known: list[str]) -> None:
        self.name = name
        self.known = list(known)
        super().__init__(
            f"unknown {self.kind} {name!r}; known {self.kind}s: {', '.join(self.known)}"
        )

    def __str__(self) -> str:  # KeyError would quote the whole message
        return str(self.args[0])


class UnknownGeneratorError(UnknownNameError):
    """No generator is registered under the requested name."""

    kind = "generator"


class UnknownRobotError(UnknownNameError):
    """No robot is registered under the requested name (:func:`zmpbench.robots.get_robot`)."""

    kind = "robot"

    def __init__(self, name: str, known: list[str]) -> None:
        super().__init__(name, known)
        if not self.known:  # the built-in robots come from the package's entry points
            self.args = (
                f"{self.args[0]}(none: is zmpbench installed, e.g. `pip install -e .`, with the "
                "entry points of its pyproject.toml?)",
            )


class CapabilityError(ZmpBenchError, TypeError):
    """A generator was asked for something it cannot do (see ``PatternGenerator.capabilities``).

    Attributes:
        generator: the generator's name.
        capability: the capability asked for (e.g. ``"replans_from_state"``).
        why: why it lacks it.
    """

    def __init__(self, generator: str, capability: str, why: str) -> None:
        self.generator = generator
        self.capability = capability
        self.why = why
        super().__init__(f"generator {generator!r} has no capability {capability!r}: {why}")


class SolverError(ZmpBenchError):
    """A numerical solver failed or reported the problem infeasible.

    Attributes:
        time: the sample time [s] at which the solve failed.
        status: the solver's own status text.
        solver: the solver's name.
    """

    def __init__(self, time: float, status: str, solver: str) -> None:
        self.time = time
        self.status = status
        self.solver = solver
        super().__init__(f"{solver} failed at t = {time:.3f} s with status {status!r}")
