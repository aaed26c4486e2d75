"""Headless pictures: the camera's projection against the renderer, the robot in the frames of
Figs. 10-11, the overlays where the projection puts them."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pybullet as p
import pytest

from zmpbench.errors import ParameterError
from zmpbench.robots import get_robot
from zmpbench.sim.pybullet_world import PyBulletWorld
from zmpbench.sim.render import (
    Camera,
    RenderScene,
    capture,
    frame_bounds_check,
    side_camera,
    steps_landed,
)
from zmpbench.sim.video import ZMP_RGBA, FrameJob, draw_frame, support_polygon
from zmpbench.terrain import get_terrain

ROOT = Path(__file__).resolve().parents[2]


@pytest.fixture(scope="module")
def standing():
    """A captured state of the robot standing on flat ground (after 20 physics steps)."""
    robot = get_robot()
    with PyBulletWorld(robot) as w:
        w.reset_pose(robot.standing_pose())
        w.step(20)
        return capture(0.02, w)


def _mask(scene: RenderScene, cam: Camera) -> np.ndarray:
    img = scene.client.getCameraImage(
        cam.width, cam.height, viewMatrix=cam.view_matrix,
        projectionMatrix=cam.projection_matrix, renderer=p.ER_TINY_RENDERER,
    )  # fmt: skip
    return np.reshape(np.asarray(img[4]), (cam.height, cam.width))


def test_the_projection_puts_each_link_where_the_renderer_draws_the_robot(standing):
    """Each link's box centre, projected by the camera's matrices, falls on a pixel the
    renderer's segmentation mask gives to the robot; and the robot's pixels lie inside the
    box spanned by its projected link-box corners."""
    robot = get_robot()
    with RenderScene(robot) as scene:
        scene.pose(standing)
        cam = side_camera(standing, 320, 240, distance=1.2, pitch=-20.0)
        mask = _mask(scene, cam) == scene.body
        c = scene.client
        centres = [
            (np.asarray(lo) + np.asarray(hi)) / 2
            for lo, hi in (c.getAABB(scene.body, j) for j in range(-1, c.getNumJoints(scene.body)))
        ]
        uv = cam.project(centres)
        cols, rows = np.clip(uv[:, 0].astype(int), 0, 319), np.clip(uv[:, 1].astype(int), 0, 239)
        assert mask[rows, cols].all()
        corners = cam.project(scene.robot_box_corners())
        r, q = np.nonzero(mask)
        assert r.size > 500
        assert corners[:, 0].min() - 1 <= q.min() and q.max() <= corners[:, 0].max() + 1
        assert corners[:, 1].min() - 1 <= r.min() and r.max() <= corners[:, 1].max() + 1


def test_points_behind_the_camera_project_to_nan():
    cam = Camera((0.0, 0.0, 0.0), distance=1.0, pitch=0.0)
    uv = cam.project([[0.0, 0.0, 0.0], [0.0, -5.0, 0.0]])  # yaw 0: the camera is at y = -1
    assert np.isfinite(uv[0]).all() and np.isnan(uv[1]).all()
    assert uv[0] == pytest.approx([cam.width / 2, cam.height / 2])
    assert np.isnan(frame_bounds_check(cam, [[0.0, -5.0, 0.0]]))


@pytest.mark.parametrize(
    ("field", "value"),
    [("target", (0.0, np.nan, 0.0)), ("target", (0.0, 1.0)), ("distance", 0.0),
     ("pitch", 90.0), ("fov", 0.0), ("width", 8), ("height", 1.5), ("far", 0.01)],
)  # fmt: skip
def test_a_bad_camera_is_a_typed_error(field, value):
    kw = {"target": (0.0, 0.0, 0.0), field: value}
    with pytest.raises(ParameterError, match=f"camera.{field}"):
        Camera(**kw)


def test_the_committed_snapshots_hold_the_whole_robot():
    """Every snapshot of figures/fig10.json and fig11.json has the robot's projected link
    boxes inside the frame (margin > 0 px), and its captions' steps and sole heights rise on
    the stairs up and the slope."""
    walks = list(json.loads((ROOT / "figures/fig10.json").read_text())["walks"].values())
    walks.append(json.loads((ROOT / "figures/fig11.json").read_text()))
    for w in walks:
        assert len(w["snapshot_robot_margin_px"]) == len(w["snapshot_times_s"]) >= 5
        assert min(w["snapshot_robot_margin_px"]) > 0
        assert w["snapshot_steps_landed"] == sorted(w["snapshot_steps_landed"])
    up, down, slope = walks
    for rising in (up, slope):
        z = rising["snapshot_support_z_m"]
        assert z[-1] > z[0] + 0.1
    assert down["snapshot_support_z_m"][-1] < down["snapshot_support_z_m"][0] - 0.05


@pytest.mark.slow
def test_the_snapshot_camera_frames_the_whole_robot_climbing_stairs():
    """From captured states of a walk up the paper's stairs (every 0.25 s), the Fig. 10 camera
    has every link box of the robot inside the frame."""
    from paper_repro.fig10 import snapshot_camera
    from zmpbench.sim import simulate_walk
    from zmpbench.terrain.footsteps import terrain_plan

    terrain = get_terrain("stairs_up", height=0.03, length=0.125)
    states = []

    def on_step(t, world):
        if int(round(t * 1000)) % 250 == 0:
            states.append(capture(t, world))

    res = simulate_walk(terrain_plan(terrain, n_steps=5), "convolution_sum", terrain=terrain,
                        on_step=on_step, generator_dt=0.05)  # fmt: skip
    assert res.completed and len(states) > 20
    assert steps_landed(res.plan, res.duration) == res.steps_completed
    with RenderScene(get_robot(), terrain) as scene:
        margins = []
        for st in states:
            scene.pose(st)
            margins.append(frame_bounds_check(snapshot_camera(st), scene.robot_box_corners()))
        heights = [scene.support_centre(st.contact) for st in states[-2:]]
    assert min(margins) > 5.0
    assert all(h is not None and h[2] > 0.05 for h in heights)  # on the treads by then


def test_the_zmp_and_the_support_polygon_are_drawn_where_the_projection_says(standing):
    robot = get_robot()
    with RenderScene(robot) as scene:
        scene.pose(standing)
        cam = side_camera(standing, 640, 360, distance=1.0, pitch=-30.0)
        frame = draw_frame(scene, FrameJob(standing, cam, ("a", "b")), 0.5)
        hull = support_polygon(scene.sole_corners(), standing.contact)
        corners = np.concatenate(scene.sole_corners())
    assert frame.shape == (360, 640, 3)
    u, v = cam.project([standing.zmp])[0]
    assert np.abs(frame[int(v), int(u)].astype(int) - ZMP_RGBA[:3]).max() < 10
    assert standing.contact == (True, True)
    # the hull's vertices are sole corners (both feet loaded), and every corner is inside it
    assert {tuple(np.round(h, 9)) for h in hull} <= {tuple(np.round(c, 9)) for c in corners}
    a, b = hull[:, :2], np.roll(hull[:, :2], -1, axis=0)  # counter-clockwise edges
    for q in corners[:, :2]:
        cross = (b[:, 0] - a[:, 0]) * (q[1] - a[:, 1]) - (b[:, 1] - a[:, 1]) * (q[0] - a[:, 0])
        assert (cross >= -1e-12).all()


def test_no_loaded_foot_has_no_support_polygon():
    soles = [np.zeros((4, 3)), np.ones((4, 3))]
    assert support_polygon(soles, (False, False)) is None


@pytest.mark.parametrize("terrain", [None, "stairs_up"])
def test_the_ground_painted_in_image_space_is_the_one_the_renderer_draws(standing, terrain):
    """The walkway painted from the camera's matrices (backdrop.Ground) against the renderer
    drawing the textured quad itself: the same pixels but for line edges, the terrain blocks'
    buried parts hidden as the renderer hides them, both of the ground's colours present."""
    from zmpbench.sim.backdrop import ground_quad

    terr = get_terrain(terrain, height=0.03, length=0.125) if terrain else get_terrain("flat")
    with RenderScene(get_robot(), terr) as scene:
        scene.pose(standing)
        cam = Camera((0.3, 0.0, 0.2), 1.35, 0.0, -15.0, 32.0, 480, 270)
        painted = scene.render(cam)
        ground, scene.ground = scene.ground, None
        ground_quad(scene.client, terr)
        drawn = scene.render(cam)
    differ = np.abs(painted.astype(int) - drawn.astype(int)).max(axis=2) > 0
    assert differ.mean() < 0.03
    colours = {tuple(c) for c in drawn.reshape(-1, 3)}
    assert {ground.rgb, ground.line_rgb} <= colours
    assert ground.rgb != ground.line_rgb
