"""Plug-ins found by name through entry points: one loader for the generator and robot
registries (and any other kind a package registers the same way)."""

from __future__ import annotations

import warnings
from importlib.metadata import entry_points


def load_entry_points(group: str, registry: dict[str, type], base: type, kind: str) -> None:
    """Add every entry point of ``group`` not yet in ``registry`` (name -> class).

    A plug-in that fails to load, or loads something that is not a ``base`` subclass, is skipped
    with a warning (a broken plug-in must not hide the others); one whose class carries another
    ``name`` is registered under its entry-point name, with a warning.
    """
    for ep in entry_points(group=group):
        if ep.name in registry:
            continue
        try:
            cls = ep.load()
        except Exception as exc:  # a broken plug-in must not hide the others
            warnings.warn(f"{kind} plug-in {ep.name!r} failed to load: {exc}", stacklevel=3)
            continue
        if not (isinstance(cls, type) and issubclass(cls, base)):
            warnings.warn(
                f"{kind} plug-in {ep.name!r} loads {cls!r}, not a {base.__name__}", stacklevel=3
            )
            continue
        if getattr(cls, "name", None) != ep.name:
            warnings.warn(
                f"{kind} plug-in {ep.name!r} loads {cls!r} whose name is "
                f"{getattr(cls, 'name', None)!r}; registered under {ep.name!r}",
                stacklevel=3,
            )
        registry[ep.name] = cls
