"""Whether PyBullet can open its window here: :func:`require_gui`.

A PyBullet GUI connection on a machine without a display, or with a ``DISPLAY`` that is set but
cannot be reached, ends the whole interpreter (PyBullet calls ``exit`` when X refuses it). So the
connection is tried first in a child process, and a failure there is a
:class:`~zmpbench.errors.DisplayError` in the caller, which lives on. A display that worked is
remembered for the process (per value of ``DISPLAY`` and ``WAYLAND_DISPLAY``).
"""

from __future__ import annotations

import os
import subprocess
import sys

from zmpbench.errors import DisplayError

#: What the child process runs: open PyBullet's window, close it, exit 0.
GUI_PROBE = (
    "import sys\n"
    "import pybullet as p\n"
    "c = p.connect(p.GUI)\n"
    "if c < 0:\n"
    "    sys.exit(3)\n"
    "p.disconnect(c)\n"
)
#: How long the child may take to open the window [s].
GUI_PROBE_TIMEOUT_S = 30.0
ACCEPTED = "False, or True on a machine where PyBullet can open its window (a desktop, xvfb-run)"

_working: set[tuple[str | None, str | None]] = set()


def _where() -> tuple[tuple[str | None, str | None], str]:
    key = (os.environ.get("DISPLAY"), os.environ.get("WAYLAND_DISPLAY"))
    text = ", ".join(
        f"{name}={value!r}" if value else f"{name} unset"
        for name, value in zip(("DISPLAY", "WAYLAND_DISPLAY"), key, strict=True)
    )
    return key, text


def require_gui() -> None:
    """Return if a PyBullet GUI connection can be opened here, else raise
    :class:`~zmpbench.errors.DisplayError` (named ``gui``) with the child's last words."""
    key, where = _where()
    if key in _working:
        return
    try:
        proc = subprocess.run(
            [sys.executable, "-c", GUI_PROBE],
            stdin=subprocess.DEVNULL,
            capture_output=True,
            text=True,
            timeout=GUI_PROBE_TIMEOUT_S,
            check=False,
        )
    except subprocess.TimeoutExpired:
        raise DisplayError(
            "gui", True, ACCEPTED,
            f"PyBullet's window did not open within {GUI_PROBE_TIMEOUT_S:g} s ({where})",
        ) from None  # fmt: skip
    except OSError as exc:
        raise DisplayError(
            "gui", True, ACCEPTED, f"the display check could not run: {exc}"
        ) from None
    if proc.returncode != 0:
        lines = [ln.strip() for ln in (proc.stderr + "\n" + proc.stdout).splitlines() if ln.strip()]
        said = lines[-1] if lines else f"exit status {proc.returncode}"
        raise DisplayError(
            "gui", True, ACCEPTED, f"PyBullet could not open its window ({where}): {said}"
        )
    _working.add(key)
