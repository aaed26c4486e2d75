"""The picture behind the robot, drawn in image space: the sky and the lined ground plane.

PyBullet's CPU renderer (``ER_TINY_RENDERER``) shades every pixel a triangle covers at a cost
that dwarfs the rest of a frame: the ground, filling most of a side view, took ~24 of the ~40 ms
of CPU a 640 x 360 picture cost (``benchmarks/results/video.md``). The ground is a flat plane
whose two colours (the walkway and its lines, no shadows) the renderer shades uniformly, so
:class:`RenderScene <zmpbench.sim.render.RenderScene>` leaves it out of the renderer's scene and
:meth:`Ground.draw` paints it from the camera's own matrices: each pixel's ray meets the plane at
a point; the pixel is the ground's where that point lies on the walkway and is nearer than
whatever the renderer drew there (the depth buffer's value for it is computed as the renderer's
is: the buried parts of terrain blocks stay hidden). The two colours are read from the renderer
itself (:func:`ground_of`: two small pictures of the textured walkway at scene build), so the
ground looks as when the renderer drew it.
"""

from __future__ import annotations

import math
import tempfile
from dataclasses import dataclass
from typing import Any

import numpy as np
import pybullet as p

#: The sky's colour at the top and at the bottom of the frame (the renderer leaves it white).
SKY_RGB = ((0.70, 0.80, 0.92), (0.93, 0.95, 0.97))
#: The depth buffer's value where the renderer drew nothing (float32 just below 1).
CLEAR_DEPTH = 0.9999999
#: The ground drawn: a walkway reaching ``GROUND_BEYOND_M`` beyond the terrain's blocks along x
#: and to each side of the walk (beyond it, the sky), with a line across it every
#: ``LINE_EVERY_M`` (one step of the paper's walk) to see the robot move against when the camera
#: follows it; a line is the first ``LINE_TEXELS`` of ``TEXTURE_TEXELS`` of each ``LINE_EVERY_M``.
GROUND_BEYOND_M = (2.0, 0.5)
LINE_EVERY_M = 0.1
TEXTURE_TEXELS, LINE_TEXELS = 64, 5


def sky(height: int) -> np.ndarray:
    """One colour per image row (height, 3) uint8: the sky's vertical gradient."""
    top, bottom = (np.asarray(c) for c in SKY_RGB)
    a = np.linspace(0.0, 1.0, height)[:, None]
    return np.round(255 * ((1 - a) * top + a * bottom)).astype(np.uint8)


def packed(rgb: Any) -> np.ndarray:
    """Colours (..., 3) uint8 as RGBA pixels (...) uint32, opaque: the view of an RGBA
    picture (h, w, 4) uint8 as (h, w) uint32 in which whole pixels are copied at once."""
    rgb = np.asarray(rgb, dtype=np.uint8)
    rgba = np.concatenate([rgb, np.full(rgb.shape[:-1] + (1,), 255, np.uint8)], axis=-1)
    return np.ascontiguousarray(rgba).view(np.uint32)[..., 0]


def paint(rgba: np.ndarray, depth: np.ndarray, camera: Any, ground: Ground | None) -> None:
    """The sky and ``ground`` (if any) into the renderer's picture ``rgba`` (h, w, 4) uint8
    (C-contiguous, changed in place) where its depth buffer ``depth`` (h, w) says they show."""
    image = rgba.view(np.uint32)[..., 0]
    np.copyto(image, packed(sky(rgba.shape[0]))[:, None], where=depth >= CLEAR_DEPTH)
    if ground is not None:
        ground.draw(image, depth, camera)


@dataclass(frozen=True)
class Ground:
    """The walkway: the plane z = ``height`` [m] for x in [``x0``, ``x1``] and |y| <=
    ``half_width`` [m], in ``rgb`` (uint8) with lines in ``line_rgb`` (module constants)."""

    height: float
    x0: float
    x1: float
    half_width: float
    rgb: tuple[int, int, int]
    line_rgb: tuple[int, int, int]

    def draw(self, image: np.ndarray, depth: np.ndarray, camera: Any) -> None:
        """Paint the ground into ``image`` (h, w) uint32 (an RGBA picture, :func:`packed`)
        where it is nearer than ``depth`` (the renderer's depth buffer (h, w) for ``camera``'s
        picture)."""
        h, w = camera.height, camera.width
        v = np.array(camera.view_matrix, dtype=np.float64).reshape(4, 4).T
        rot, eye = v[:3, :3], -v[:3, :3].T @ v[:3, 3]
        if eye[2] <= self.height:
            return  # the camera under the plane sees only its underside: not drawn
        ty = math.tan(math.radians(camera.fov) / 2.0)
        xe = ((np.arange(w, dtype=np.float32) + 0.5) * (2.0 / w) - 1.0) * (ty * w / h)
        ye = (1.0 - (np.arange(h, dtype=np.float32) + 0.5) * (2.0 / h)) * ty
        dz_row = rot[1, 2] * ye - rot[2, 2]  # the ray's z per row (plus rot[0, 2] * xe)
        rows = np.nonzero(dz_row - abs(rot[0, 2]) * np.abs(xe).max() < 0.0)[0]
        if rows.size == 0:
            return  # every ray looks up
        r0, r1 = int(rows[0]), int(rows[-1]) + 1  # the rows some ray of which looks down
        xe, ye = xe[None, :], ye[r0:r1, None]

        def ray(k: int) -> np.ndarray:  # the ray's world component k (eye-space z = -1)
            a, b, c = (np.float32(rot[i, k]) for i in range(3))
            return (a * xe) + (b * ye - c)

        dz = ray(2)
        with np.errstate(divide="ignore", invalid="ignore"):
            t = np.float32(self.height - eye[2]) / dz  # the eye depth of the hit [m]
            zbuf = (
                np.float32(far_n := camera.far / (camera.far - camera.near))
                - np.float32(far_n * camera.near) / t
            )  # the renderer's depth buffer value there
        x = np.float32(eye[0]) + t * ray(0)
        y = np.float32(eye[1]) + t * ray(1)
        on = (t >= camera.near) & (t <= camera.far) & (np.abs(y) <= self.half_width)
        on &= (x >= self.x0) & (x <= self.x1) & (zbuf < depth[r0:r1])
        x *= np.float32(1.0 / LINE_EVERY_M)
        line = (x - np.floor(x)) < np.float32(LINE_TEXELS / TEXTURE_TEXELS)
        colour = np.where(line, packed(self.line_rgb), packed(self.rgb))
        part = image[r0:r1]
        np.copyto(part, colour, where=on)


def walkway(terrain: Any) -> tuple[float, float, float, float]:
    """The walkway's (height, x0, x1, half width) [m] for ``terrain`` (module constants)."""
    lo, hi = terrain.x_extent if terrain.blocks else (0.0, 0.0)
    bx, by = GROUND_BEYOND_M
    return float(terrain.ground_height), lo - bx, hi + bx, by


def ground_quad(client: Any, terrain: Any) -> int:
    """The walkway as one textured quad in ``client`` (the renderer's version of the ground,
    two triangles, the line texture repeated along x); returns its body."""
    from PIL import Image

    z, x0, x1, by = walkway(terrain)
    n = LINE_EVERY_M
    vis = client.createVisualShape(
        p.GEOM_MESH, vertices=[[x0, -by, z], [x1, -by, z], [x1, by, z], [x0, by, z]],
        indices=[0, 1, 2, 0, 2, 3], uvs=[[x0 / n, 0], [x1 / n, 0], [x1 / n, 1], [x0 / n, 1]],
        normals=[[0.0, 0.0, 1.0]] * 4,
    )  # fmt: skip
    body = client.createMultiBody(baseMass=0.0, baseVisualShapeIndex=vis)
    base = np.asarray(terrain.ground_rgba[:3])
    tex = np.empty((4, TEXTURE_TEXELS, 3), dtype=np.uint8)
    tex[:] = np.round(255 * base)
    tex[:, :LINE_TEXELS] = np.round(255 * 0.8 * base)
    with tempfile.TemporaryDirectory(prefix="zmpbench_ground_") as tmp:
        path = f"{tmp}/lines.png"
        Image.fromarray(tex).save(path)
        texture = client.loadTexture(path)
    client.changeVisualShape(body, -1, textureUniqueId=texture, rgbaColor=[1.0, 1.0, 1.0, 1.0])
    return body


def ground_of(client: Any, terrain: Any, light: dict) -> Ground:
    """The :class:`Ground` of ``terrain``, its colours as the renderer shades the textured quad
    (:func:`ground_quad`) under ``light``: the centre pixel of a small picture looking down on
    the middle of a line and of the space between two lines. The quad is removed after."""
    z, x0, x1, by = walkway(terrain)
    body = ground_quad(client, terrain)
    vm = p.computeViewMatrix  # straight down, x to the right of the picture
    pm = p.computeProjectionMatrixFOV(1.0, 1.0, 0.01, 1.0)
    colours = []
    for x in (LINE_EVERY_M * (1.0 + LINE_TEXELS / TEXTURE_TEXELS) / 2.0,
              LINE_EVERY_M * LINE_TEXELS / TEXTURE_TEXELS / 2.0):  # fmt: skip
        img = client.getCameraImage(
            9, 9, viewMatrix=vm([x, 0.0, z + 0.1], [x, 0.0, z], [0.0, 1.0, 0.0]),
            projectionMatrix=pm, renderer=p.ER_TINY_RENDERER, flags=p.ER_NO_SEGMENTATION_MASK,
            **light,
        )  # fmt: skip
        colours.append(tuple(int(c) for c in np.reshape(np.asarray(img[2]), (9, 9, 4))[4, 4, :3]))
    client.removeBody(body)
    return Ground(z, x0, x1, by, colours[0], colours[1])
