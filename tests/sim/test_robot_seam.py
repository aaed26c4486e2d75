"""The robot seam: the simulation, the footstep planner and the terrain code reach a robot only
through ``zmpbench.robots`` (the Robot interface), and every registered robot walks the paper's
flat walk through the same code."""

import ast
from pathlib import Path

import numpy as np
import pytest

from zmpbench.robots import get_robot, list_robots
from zmpbench.sim import paper_plan, simulate_walk
from zmpbench.sim.settings import WalkSettings

ROOT = Path(__file__).resolve().parents[2]
#: Code that must not know any particular robot.
SEAM_USERS = ("zmpbench/sim", "zmpbench/terrain", "analysis", "generators")


def _imports(path: Path):
    tree = ast.parse(path.read_text(), filename=str(path))
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            for a in node.names:
                yield node.lineno, a.name
        elif isinstance(node, ast.ImportFrom) and node.module:
            yield node.lineno, node.module
            for a in node.names:
                yield node.lineno, f"{node.module}.{a.name}"


def test_sim_planner_and_terrain_never_import_a_particular_robot():
    robots = [f"zmpbench.robots.{name}" for name in list_robots()]
    found = []
    for folder in SEAM_USERS:
        for path in sorted((ROOT / folder).rglob("*.py")):
            for line, mod in _imports(path):
                if any(mod == r or mod.startswith(r + ".") for r in robots):
                    found.append(f"{path.relative_to(ROOT)}:{line} imports {mod}")
    assert len(robots) >= 2
    assert not found, "\n".join(found)


@pytest.mark.slow
@pytest.mark.parametrize("robot", list_robots())
def test_every_robot_walks_the_paper_walk(robot):
    """The flat paper walk (10 steps of 0.1 m in 1.5 s, DSP from the jerk bound at the robot's
    own CoM height) completes without a fall, the sensor ZMP inside the sole in single support
    nearly always, and the measured CoM within 2 cm of the plan throughout."""
    h = get_robot(robot).walking_com_height()[0]
    res = simulate_walk(
        paper_plan(com_height=h), "convolution_sum", settings=WalkSettings(robot=robot)
    )
    assert res.completed and not res.fell, res.fall_reason
    assert res.steps_completed == 11
    assert res.distance_m == pytest.approx(1.0, abs=0.03)
    assert np.abs(res.com[:, :2] - res.com_target[:, :2]).max() < 0.02
    ok = ~np.isnan(res.zmp[:, 0])
    assert ok.mean() > 0.99
