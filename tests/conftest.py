"""Shared test settings: a non-interactive matplotlib backend and the path to ../shared."""

from __future__ import annotations

import os

os.environ.setdefault("MPLBACKEND", "Agg")
