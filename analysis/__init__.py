"""Analysis of generated (and later measured) walking patterns: metrics, comparisons, tables,
benchmarks and the numbers behind the paper's figures.

Every metric takes plain arrays, so the same functions judge a generator's model-only
:class:`~zmpbench.trajectory.Trajectory` and the signals a simulation records.
"""

from analysis.compare import compare_generators, rows_from_trajectories, run_generators
from analysis.metrics import (
    TrackingError,
    compute_time_per_sample,
    jerk_from_positions,
    max_abs,
    max_abs_jerk,
    peak_speed,
    share_inside,
    summary,
    support_margins,
    tracking_error,
)
from analysis.tables import to_markdown, write_csv, write_markdown

__all__ = [
    "TrackingError",
    "compare_generators",
    "compute_time_per_sample",
    "jerk_from_positions",
    "max_abs",
    "max_abs_jerk",
    "peak_speed",
    "rows_from_trajectories",
    "run_generators",
    "share_inside",
    "summary",
    "support_margins",
    "to_markdown",
    "tracking_error",
    "write_csv",
    "write_markdown",
]
