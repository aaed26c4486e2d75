"""Headless pictures of a walk: a side camera, its projection, and a render-only scene.

Rendering never touches the physics. A walk's states are captured with :func:`capture` (from the
:class:`~zmpbench.sim.world.World` seam: :meth:`~zmpbench.sim.world.World.read`, which reads and
changes nothing) and drawn in a :class:`RenderScene`: a PyBullet client of its own (``p.DIRECT``)
holding only the robot's URDF and the terrain, the robot coloured apart from the terrain
(:data:`ROBOT_RGBA` via ``changeVisualShape``), posed with ``resetJointState`` and rendered by
PyBullet's CPU renderer (``ER_TINY_RENDERER``, no shadows: its shadow map leaves a ghost).

:class:`Camera` holds the view and projection matrices PyBullet renders with, and
:meth:`Camera.project` applies the same matrices to world points, so anything drawn in image
space (the ZMP, the support polygon: the CPU renderer draws no debug lines) lands where the
renderer puts the world, and a test can check the whole robot is in the frame.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, replace
from typing import Any

import numpy as np
import pybullet as p
from pybullet_utils.bullet_client import BulletClient

from zmpbench.checks import in_range, integer, positive
from zmpbench.errors import ParameterError
from zmpbench.sim.backdrop import Ground, ground_of, paint

#: Robot colours (RGBA) by link-name prefix: the near (right) leg bright, the far (left) leg
#: darker, so the legs read apart in a side view; everything else the first entry.
ROBOT_RGBA: dict[str, tuple[float, float, float, float]] = {
    "": (0.93, 0.48, 0.13, 1.0),  # pelvis, torso, head: orange
    "RLEG": (0.96, 0.58, 0.18, 1.0),
    "LLEG": (0.62, 0.26, 0.10, 1.0),
    "RARM": (0.90, 0.45, 0.12, 1.0),
    "LARM": (0.60, 0.30, 0.12, 1.0),
}
#: The sole boxes and force-sensor pads: near black, so the contact reads against the ground.
FOOT_RGBA = (0.15, 0.15, 0.18, 1.0)
#: Light from the camera's side, above and ahead; ambient kept high so the far side is not black.
LIGHT = {
    "lightDirection": (0.5, -1.0, 1.6),
    "lightColor": (1.0, 1.0, 1.0),
    "lightAmbientCoeff": 0.55,
    "lightDiffuseCoeff": 0.55,
    "lightSpecularCoeff": 0.05,
    "shadow": 0,
}


@dataclass(frozen=True)
class Camera:
    """A pinhole camera aimed at ``target`` from ``distance`` [m], ``yaw`` / ``pitch`` [deg]
    (PyBullet's ``computeViewMatrixFromYawPitchRoll``, z up: yaw 0 looks along +y, i.e. sees a
    robot walking along +x from its right), vertical field of view ``fov`` [deg], an image of
    ``width`` x ``height`` pixels."""

    target: tuple[float, float, float]
    distance: float = 1.5
    yaw: float = 0.0
    pitch: float = -12.0
    fov: float = 30.0
    width: int = 1280
    height: int = 720
    near: float = 0.05
    far: float = 10.0

    def __post_init__(self) -> None:
        t = tuple(float(v) for v in np.asarray(self.target, dtype=float).reshape(-1))
        if len(t) != 3 or not all(math.isfinite(v) for v in t):
            raise ParameterError("camera.target", self.target, "three finite coordinates [m]")
        object.__setattr__(self, "target", t)
        positive("camera.distance", self.distance, ParameterError)
        in_range("camera.pitch", self.pitch, -89.0, 89.0, error=ParameterError)
        in_range("camera.fov", self.fov, 1.0, 150.0, error=ParameterError)
        integer("camera.width", self.width, 16, 7680, ParameterError)
        integer("camera.height", self.height, 16, 4320, ParameterError)
        positive("camera.near", self.near, ParameterError)
        if not self.far > self.near:
            raise ParameterError("camera.far", self.far, f"> camera.near = {self.near}")

    @property
    def view_matrix(self) -> tuple[float, ...]:
        """PyBullet's view matrix (16 floats, column-major)."""
        return tuple(
            p.computeViewMatrixFromYawPitchRoll(
                list(self.target), self.distance, self.yaw, self.pitch, 0.0, 2
            )
        )

    @property
    def projection_matrix(self) -> tuple[float, ...]:
        """PyBullet's projection matrix (16 floats, column-major)."""
        return tuple(
            p.computeProjectionMatrixFOV(self.fov, self.width / self.height, self.near, self.far)
        )

    def project(self, points: Any) -> np.ndarray:
        """World points (n, 3) [m] -> pixel coordinates (n, 2) (column, row from the top-left
        corner, as in the image array) by the same matrices the renderer uses; points behind
        the camera get NaN."""
        pts = np.atleast_2d(np.asarray(points, dtype=float))
        v = np.array(self.view_matrix).reshape(4, 4).T
        pr = np.array(self.projection_matrix).reshape(4, 4).T
        h = np.c_[pts, np.ones(len(pts))] @ (pr @ v).T
        w = h[:, 3:4]
        with np.errstate(divide="ignore", invalid="ignore"):
            ndc = np.where(w > 0, h[:, :2] / w, np.nan)
        return np.c_[(ndc[:, 0] + 1.0) * 0.5 * self.width, (1.0 - ndc[:, 1]) * 0.5 * self.height]

    def scaled(self, factor: float) -> Camera:
        """The same camera with an image ``factor`` times as wide and tall (rounded)."""
        return Camera(
            self.target, self.distance, self.yaw, self.pitch, self.fov,
            max(16, round(self.width * factor)), max(16, round(self.height * factor)),
            self.near, self.far,
        )  # fmt: skip


@dataclass(frozen=True)
class RobotState:
    """What a picture of the robot needs at one instant (world frame).

    Attributes:
        time: [s]. base_position, base_orientation: the pelvis' inertial frame (as the engine
        reports it) [m] and its (x, y, z, w) quaternion. joint_angles: by joint name [rad].
        zmp: the sensor ZMP (x, y, z) [m], or None without contact. contact: (left, right) whether
        each foot is loaded.
    """

    time: float
    base_position: tuple[float, float, float]
    base_orientation: tuple[float, float, float, float]
    joint_angles: Mapping[str, float]
    zmp: tuple[float, float, float] | None = None
    contact: tuple[bool, bool] = (False, False)


def capture(t: float, world: Any, threshold_n: float | None = None) -> RobotState:
    """The :class:`RobotState` of ``world`` now (one :meth:`World.read`): pose, joints, and the
    noise-free sensor ZMP over the pads loaded above ``threshold_n`` (default: the estimator's
    contact threshold), at the loaded pads' mean height."""
    from zmpbench.sim.estimation import CONTACT_THRESHOLD_N

    thr = CONTACT_THRESHOLD_N if threshold_n is None else threshold_n
    m = world.read()
    f = np.asarray(m.pad_forces, dtype=float)
    loaded = f > thr
    half = f.size // 2
    zmp = None
    if loaded.any():
        pts = np.asarray(m.pad_positions)[loaded]
        xy = f[loaded] @ pts[:, :2] / f[loaded].sum()
        zmp = (float(xy[0]), float(xy[1]), float(pts[:, 2].mean()))
    return RobotState(
        float(t), tuple(map(float, m.base_position)), tuple(map(float, m.base_orientation)),
        dict(zip(world.joint_names, map(float, m.joint_angles), strict=True)), zmp,
        (bool(loaded[:half].any()), bool(loaded[half:].any())),
    )  # fmt: skip


class RenderScene:
    """A render-only PyBullet client with ``robot`` (its URDF) on ``terrain`` (None: flat ground
    at z = 0); :meth:`pose` places the robot, :meth:`render` takes a picture. The ground plane
    is no body of the renderer's scene: :meth:`render` paints it as a lined walkway in image
    space (:class:`zmpbench.sim.backdrop.Ground`, ~4x cheaper than the renderer's shading)."""

    def __init__(self, robot: Any, terrain: Any = None) -> None:
        from zmpbench.terrain import get_terrain

        self.robot = robot
        self.client = c = BulletClient(connection_mode=p.DIRECT)
        terrain = get_terrain("flat") if terrain is None else terrain
        if terrain.blocks:
            replace(terrain, ground_height=None).build(c)  # the blocks; the ground is ours
        self.ground: Ground | None = None
        if terrain.ground_height is not None:
            self.ground = ground_of(c, terrain, LIGHT)
        self.body = c.loadURDF(str(robot.urdf_path), flags=p.URDF_USE_INERTIA_FROM_FILE)
        self.joint_index: dict[str, int] = {}
        self.link_index: dict[str, int] = {}
        for j in range(c.getNumJoints(self.body)):
            info = c.getJointInfo(self.body, j)
            self.link_index[info[12].decode()] = j
            if info[2] == p.JOINT_REVOLUTE:
                self.joint_index[info[1].decode()] = j
        feet = {n for s in ("L", "R") for n in robot.foot_links(s)}
        for link, j in [("ROOT", -1), *self.link_index.items()]:
            if link in feet:
                rgba = FOOT_RGBA
            else:
                rgba = next(
                    (v for k, v in ROBOT_RGBA.items() if k and link.startswith(k)), ROBOT_RGBA[""]
                )
            c.changeVisualShape(self.body, j, rgbaColor=rgba)
        self.soles = [self.link_index[robot.sole_link(s)] for s in ("L", "R")]

    def pose(self, state: RobotState) -> None:
        """Place the robot as in ``state``."""
        c = self.client
        c.resetBasePositionAndOrientation(self.body, state.base_position, state.base_orientation)
        for name, q in state.joint_angles.items():
            c.resetJointState(self.body, self.joint_index[name], q)

    def render(self, camera: Camera) -> np.ndarray:
        """An RGB image (height, width, 3) uint8 of the scene as posed."""
        img = self.client.getCameraImage(
            camera.width, camera.height, viewMatrix=camera.view_matrix,
            projectionMatrix=camera.projection_matrix, renderer=p.ER_TINY_RENDERER,
            flags=p.ER_NO_SEGMENTATION_MASK, **LIGHT,
        )  # fmt: skip
        h, w = camera.height, camera.width
        rgba = np.array(np.reshape(img[2], (h, w, 4)), dtype=np.uint8)  # a copy of our own
        paint(rgba, np.reshape(np.asarray(img[3]), (h, w)), camera, self.ground)
        return rgba[:, :, :3].copy()

    def robot_box_corners(self) -> np.ndarray:
        """The corners (n, 3) of every robot link's world bounding box, as posed."""
        c = self.client
        out = []
        for j in [-1, *self.link_index.values()]:
            lo, hi = (np.asarray(v) for v in c.getAABB(self.body, j))
            for k in range(8):
                out.append([(hi if (k >> i) & 1 else lo)[i] for i in range(3)])
        return np.array(out)

    def sole_corners(self) -> list[np.ndarray]:
        """Each foot's sole rectangle (4, 3) in the world (left, right), as posed."""
        c, s = self.client, self.robot.sole
        local = np.array(
            [[s.centre_ahead + a * s.length / 2, b * s.width / 2, 0.0]
             for a, b in ((1, 1), (1, -1), (-1, -1), (-1, 1))]
        )  # fmt: skip
        out = []
        for j in self.soles:
            pos, orn = c.getLinkState(self.body, j, computeForwardKinematics=True)[4:6]
            r = np.array(c.getMatrixFromQuaternion(orn)).reshape(3, 3)
            out.append(local @ r.T + np.asarray(pos))
        return out

    def support_centre(self, contact: tuple[bool, bool]) -> tuple[float, float, float] | None:
        """The mean of the loaded soles' centres [m], as posed (None: no foot loaded)."""
        soles = [c.mean(axis=0) for c, on in zip(self.sole_corners(), contact, strict=True) if on]
        return tuple(map(float, np.mean(soles, axis=0))) if soles else None

    def close(self) -> None:
        if getattr(self, "client", None) is not None:
            try:
                self.client.disconnect()
            finally:
                self.client = None  # type: ignore[assignment]

    def __enter__(self) -> RenderScene:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


@dataclass(frozen=True)
class Snapshot:
    """One rendered instant: ``time`` [s], ``steps`` landed by then, the RGB ``image``, the
    robot's smallest distance from the frame's edges ``margin_px`` (:func:`frame_bounds_check`)
    and ``support``, the mean of the loaded soles' centres [m] (None: no foot loaded)."""

    time: float
    steps: int
    image: np.ndarray
    margin_px: float
    support: tuple[float, float, float] | None = None


def steps_landed(plan: Any, t: float) -> int:
    """How many of ``plan``'s swings have landed by time ``t`` [s]."""
    b = plan.phase_times()
    return sum(1 for j in range(plan.n_swings) if b[2 * j + 3] <= t + 1e-9)


def side_camera(
    state: RobotState, width: int, height: int, distance: float = 1.5, pitch: float = -12.0,
    fov: float = 30.0, below_pelvis: float = 0.06,
) -> Camera:  # fmt: skip
    """The camera seeing the robot from its right, aimed ``below_pelvis`` [m] under the pelvis."""
    x, y, z = state.base_position
    return Camera((x, y, z - below_pelvis), distance, 0.0, pitch, fov, width, height)


def frame_bounds_check(camera: Camera, points: Sequence[Sequence[float]]) -> float:
    """The smallest distance [px] of the projected ``points`` from the frame's edges (negative:
    some point is outside; NaN: behind the camera)."""
    uv = camera.project(points)
    if not np.isfinite(uv).all():
        return math.nan
    return float(
        min(uv[:, 0].min(), uv[:, 1].min(), camera.width - uv[:, 0].max(),
            camera.height - uv[:, 1].max())
    )  # fmt: skip


class StateSampler:
    """An ``on_step`` hook keeping the robot's state every ``every`` [s] of simulated time
    (:func:`capture`: it changes nothing), for pictures drawn after the walk."""

    def __init__(self, every: float = 0.25) -> None:
        self.every = positive("every", every, ParameterError)
        self.states: list[RobotState] = []
        self._next = 0.0

    def __call__(self, t: float, world: Any) -> None:
        if t + 1e-9 >= self._next:
            self.states.append(capture(t, world))
            self._next = (math.floor(t / self.every + 1e-9) + 1) * self.every

    def pick(self, n: int) -> list[RobotState]:
        """``n`` states evenly spread from the first to the last kept (fewer if fewer kept)."""
        if not self.states:
            return []
        idx = np.unique(np.round(np.linspace(0, len(self.states) - 1, n)).astype(int))
        return [self.states[i] for i in idx]


def film_strip(
    scene: RenderScene, states: Sequence[RobotState], captions: Sequence[str],
    camera: Any = None, width: int = 240, height: int = 200,
) -> np.ndarray:  # fmt: skip
    """One image (rows, columns, 3) uint8: each state rendered side by side (by
    ``camera(state, width, height)``, default :func:`side_camera` from 1.3 m), its caption under
    it."""
    from PIL import Image, ImageDraw, ImageFont

    cam_of = camera or (lambda st, w, h: side_camera(st, w, h, distance=1.3, pitch=-8.0,
                                                      below_pelvis=0.03))  # fmt: skip
    font = ImageFont.load_default(size=max(9, height // 14))
    band = height // 8
    sheet = Image.new("RGB", (width * len(states), height + band), (255, 255, 255))
    draw = ImageDraw.Draw(sheet)
    for k, (st, text) in enumerate(zip(states, captions, strict=True)):
        scene.pose(st)
        sheet.paste(Image.fromarray(scene.render(cam_of(st, width, height))), (k * width, 0))
        draw.text((k * width + width / 2, height + band / 2), text, font=font,
                  fill=(30, 30, 30), anchor="mm")  # fmt: skip
        if k:
            draw.line([(k * width, 0), (k * width, height)], fill=(255, 255, 255), width=2)
    return np.asarray(sheet)
