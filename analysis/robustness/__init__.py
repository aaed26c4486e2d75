"""The robustness study (issue 13, section 3): how hard each generator x feedback mode can be
pushed, per terrain, direction and gait phase, against the physical limit.

* :mod:`.cells`: the configuration (:class:`~.cells.StudyConfig`), presets ``ci`` and ``full``;
* :mod:`.bisection`: the largest impulse survived within a bracket;
* :mod:`.bounds`: the ankle-strategy bound ``m omega d``, standing and walking;
* :mod:`.walks`: one group's walks from a state saved just before the push;
* :mod:`.random_sets`: survival rates over seeded random pushes;
* :mod:`.runner`: executors, the resumable journal, CSV and Parquet;
* :mod:`.report`: ``report.md`` and the polar plots; :mod:`.command`: ``zmpbench robustness``.
"""

from analysis.robustness.bisection import Bisection, largest_survived
from analysis.robustness.bounds import impulse_bound, walking_bound
from analysis.robustness.cells import PRESETS, RandomSets, StudyConfig, preset
from analysis.robustness.runner import StudyOutcome, run_study

__all__ = [
    "PRESETS",
    "Bisection",
    "RandomSets",
    "StudyConfig",
    "StudyOutcome",
    "impulse_bound",
    "largest_survived",
    "preset",
    "run_study",
    "walking_bound",
]
