"""One frame of a walk's video: the rendered robot and terrain scaled to the output size, and
the overlays drawn on it from the camera's projection (the measured ZMP, the support polygon, the
text box); the GIF palette from the first frame. :mod:`zmpbench.sim.video` runs these in its
worker processes; the names are importable from there too.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import lru_cache
from typing import Any

import numpy as np

from zmpbench.sim.render import Camera, RenderScene, RobotState

#: Overlay colours (RGBA 0-255): the ZMP, the support polygon, the text box.
ZMP_RGBA = (220, 20, 40, 255)
POLYGON_RGBA = (20, 150, 60, 255)
POLYGON_FILL_RGBA = (40, 200, 90, 70)
TEXT_BOX_RGBA = (255, 255, 255, 200)


@dataclass(frozen=True)
class FrameJob:
    """What a worker needs to draw one frame."""

    state: RobotState
    camera: Camera
    lines: tuple[str, ...]


def draw_frame(scene: RenderScene, job: FrameJob, render_scale: float) -> np.ndarray:
    """One finished frame (height, width, 3) uint8: rendered at ``render_scale``, scaled up, the
    support polygon, the ZMP and the text drawn on it."""
    from PIL import Image, ImageDraw

    cam = job.camera
    scene.pose(job.state)
    small = scene.render(cam.scaled(render_scale) if render_scale < 1.0 else cam)
    img = Image.fromarray(small)
    if img.size != (cam.width, cam.height):
        img = img.resize((cam.width, cam.height), Image.BILINEAR)
    d = ImageDraw.Draw(img, "RGBA")  # RGBA colours blend into the RGB picture
    s = cam.height / 720.0
    hull = support_polygon(scene.sole_corners(), job.state.contact)
    if hull is not None:
        uv = cam.project(hull)
        if np.isfinite(uv).all():
            pts = [tuple(map(float, q)) for q in uv]
            d.polygon(pts, fill=POLYGON_FILL_RGBA, outline=POLYGON_RGBA, width=max(1, round(3 * s)))
    if job.state.zmp is not None:
        u, v = cam.project([job.state.zmp])[0]
        if math.isfinite(u) and math.isfinite(v):
            r = 7 * s
            d.ellipse((u - r, v - r, u + r, v + r), fill=ZMP_RGBA, outline=(255, 255, 255, 255),
                      width=max(1, round(2 * s)))  # fmt: skip
    _text_box(d, job.lines, s)
    return np.asarray(img)


@lru_cache(maxsize=4)
def _font(size: int) -> Any:
    from PIL import ImageFont

    return ImageFont.load_default(size=size)


def _text_box(d: Any, lines: tuple[str, ...], s: float) -> None:
    font = _font(max(10, round(26 * s)))
    pad, gap = round(14 * s), round(8 * s)
    sizes = [d.textbbox((0, 0), ln, font=font) for ln in lines]
    w = max(b[2] - b[0] for b in sizes) + 2 * pad
    line_h = max(b[3] - b[1] for b in sizes) + gap
    h = line_h * len(lines) + 2 * pad - gap
    x0 = y0 = round(16 * s)
    d.rounded_rectangle((x0, y0, x0 + w, y0 + h), radius=round(8 * s), fill=TEXT_BOX_RGBA)
    for k, ln in enumerate(lines):
        d.text((x0 + pad, y0 + pad + k * line_h), ln, font=font, fill=(20, 20, 20, 255))
    legend_y = y0 + h + gap
    r = 7 * s
    cx = x0 + pad + r
    cy = legend_y + pad + r
    d.rounded_rectangle((x0, legend_y, x0 + w, legend_y + 2 * pad + 2 * r + line_h),
                        radius=round(8 * s), fill=TEXT_BOX_RGBA)  # fmt: skip
    d.ellipse((cx - r, cy - r, cx + r, cy + r), fill=ZMP_RGBA)
    d.text((cx + 2 * r, cy - r * 1.4), "measured ZMP", font=font, fill=(20, 20, 20, 255))
    cy2 = cy + line_h
    d.polygon([(cx - r, cy2 - r), (cx + r, cy2 - r), (cx + r, cy2 + r), (cx - r, cy2 + r)],
              fill=POLYGON_FILL_RGBA, outline=POLYGON_RGBA)  # fmt: skip
    d.text((cx + 2 * r, cy2 - r * 1.4), "support polygon", font=font, fill=(20, 20, 20, 255))


def support_polygon(soles: list[np.ndarray], contact: tuple[bool, bool]) -> np.ndarray | None:
    """The convex hull (m, 3) in the horizontal plane of the loaded feet's sole corners (each
    vertex keeps its height), or None when no foot is loaded."""
    pts = np.concatenate(
        [c for c, on in zip(soles, contact, strict=True) if on] or [np.empty((0, 3))]
    )
    if len(pts) < 3:
        return None
    from scipy.spatial import ConvexHull

    return pts[ConvexHull(pts[:, :2]).vertices]


def gif_palette(first: np.ndarray, terrain: Any) -> Any:
    """A 16 x 16 image of the 255 colours (median cut, Pillow) of the first frame beside swatches
    of the terrain's colours in ten shades and of the overlays' colours."""
    from PIL import Image

    colours = [np.asarray(b.rgba[:3]) for b in getattr(terrain, "blocks", ())]
    if terrain is not None:
        colours.append(np.asarray(terrain.ground_rgba[:3]))
    swatch = [np.clip(255 * c * k, 0, 255) for c in colours for k in np.linspace(0.4, 1.1, 10)]
    swatch += [np.asarray(c[:3], float) for c in (ZMP_RGBA, POLYGON_RGBA, POLYGON_FILL_RGBA)]
    rows = np.repeat(np.array(swatch, dtype=np.uint8)[None, :, :], 8, axis=0)
    rows = np.repeat(rows, max(1, first.shape[1] // max(1, len(swatch))), axis=1)
    sheet = np.zeros((first.shape[0] + 8, first.shape[1], 3), np.uint8)
    sheet[: first.shape[0]] = first
    sheet[first.shape[0] :, : rows.shape[1]] = rows[:, : first.shape[1]]
    q = Image.fromarray(sheet).quantize(colors=255, method=Image.Quantize.MEDIANCUT)
    pal = np.zeros((256, 3), np.uint8)
    got = np.array(q.getpalette()[: 255 * 3], np.uint8).reshape(-1, 3)
    pal[: len(got)] = got
    return Image.fromarray(pal.reshape(16, 16, 3))
