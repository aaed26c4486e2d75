"""A video of a simulated walk (MP4 or GIF), rendered headless while the walk runs.

``simulate_walk(plan, generator, video="walk.mp4")`` (or a :class:`VideoSpec`) and
``zmpbench run ... --video FILE`` record one frame per ``1 / fps`` of *simulated* time. The
:class:`VideoRecorder` is the walk's ``on_step`` hook: at each frame time it captures the robot's
state (:func:`zmpbench.sim.render.capture`: one ``World.read``, which changes nothing, so the
numbers are those of a walk without video) and hands it to worker processes, each with its own
render-only scene (:class:`~zmpbench.sim.render.RenderScene`), so rendering runs beside the
physics on the other cores. A worker renders at ``render_scale`` of the output size with
PyBullet's CPU renderer (the robot and the terrain's blocks; the sky and the ground plane are
painted in image space, :mod:`zmpbench.sim.backdrop`: the renderer's cost grows with the pixels
it shades, ``benchmarks/results/video.md``), scales the picture up to the output size and draws
on it, at full resolution, from the camera's own projection
(:meth:`~zmpbench.sim.render.Camera.project`): the measured ZMP, the support polygon (the convex
hull of the loaded soles), the time, the steps landed and the generator's name. Frames are
encoded in order by ffmpeg through imageio-ffmpeg (its own ffmpeg binary): H.264 for ``.mp4``
(x264's preset ``ultrafast``: ~10 ms of CPU per 1280 x 720 frame against ~26 ms for
``veryfast``, for a file ~3x larger); for ``.gif`` one palette of 255 colours taken from the
first frame and the terrain's colours (:func:`gif_palette`), not dithered.

The camera follows the robot from its right: aimed at the pelvis, low-pass filtered (time
constant :data:`FOLLOW_TIME_CONSTANT_S`) so the pelvis' sway does not shake the picture.
"""

from __future__ import annotations

import math
import mmap
import multiprocessing as mp
import os
import shutil
import tempfile
from collections import deque
from collections.abc import Callable
from dataclasses import dataclass, replace
from functools import lru_cache
from pathlib import Path
from typing import Any

import numpy as np

from zmpbench.checks import in_range, integer, positive
from zmpbench.errors import ParameterError
from zmpbench.sim.render import Camera, RenderScene, RobotState, capture, steps_landed

#: The file types written, by suffix.
FORMATS = (".mp4", ".gif")
#: The following camera's low-pass time constant [s].
FOLLOW_TIME_CONSTANT_S = 0.4
#: Frames rendered ahead of the encoder per worker before the walk waits for them.
AHEAD_PER_WORKER = 4
#: Overlay colours (RGBA 0-255): the ZMP, the support polygon, the text box.
ZMP_RGBA = (220, 20, 40, 255)
POLYGON_RGBA = (20, 150, 60, 255)
POLYGON_FILL_RGBA = (40, 200, 90, 70)
TEXT_BOX_RGBA = (255, 255, 255, 200)


@dataclass(frozen=True)
class VideoSpec:
    """Where and how to record a walk's video.

    Attributes:
        path: the file, ``.mp4`` or ``.gif`` (its folder must exist).
        width, height: the frame size [px] (default 1280 x 720).
        fps: frames per second of simulated time (default 30).
        render_scale: the renderer draws at this share of the frame size and the picture is
            scaled up (default 0.5: 640 x 360 for 1280 x 720; 1: full resolution, ~4x slower).
        workers: render processes (default: 2, or 1 on a one-core machine; 0: render in the
            walk's own process, between physics steps).
        progress: show a progress bar (tqdm) of the frames written.
        distance, pitch, fov: the side camera's distance [m], elevation [deg] and vertical
            field of view [deg].
        title: drawn on every frame after the generator's name (e.g. the terrain).
    """

    path: Path
    width: int = 1280
    height: int = 720
    fps: float = 30.0
    render_scale: float = 0.5
    workers: int | None = None
    progress: bool = True
    distance: float = 1.35
    pitch: float = -15.0
    fov: float = 32.0
    title: str = ""

    def __post_init__(self) -> None:
        path = Path(self.path)
        if path.suffix.lower() not in FORMATS:
            raise ParameterError("video", str(path), f"a file ending in {' or '.join(FORMATS)}")
        if not path.parent.is_dir():
            raise ParameterError("video", str(path), "a file in an existing folder")
        object.__setattr__(self, "path", path)
        integer("video.width", self.width, 64, 7680, ParameterError)
        integer("video.height", self.height, 64, 4320, ParameterError)
        in_range("video.fps", self.fps, 1.0, 240.0, error=ParameterError)
        in_range("video.render_scale", self.render_scale, 0.1, 1.0, error=ParameterError)
        if self.workers is None:
            object.__setattr__(self, "workers", min(2, os.cpu_count() or 1))
        integer("video.workers", self.workers, 0, 64, ParameterError)
        if not isinstance(self.progress, bool):
            raise ParameterError("video.progress", self.progress, "True or False")
        positive("video.distance", self.distance, ParameterError)
        Camera((0.0, 0.0, 0.0), self.distance, 0.0, self.pitch, self.fov)  # checks the angles
        if not isinstance(self.title, str):
            raise ParameterError("video.title", self.title, "a string")


def video_spec(video: Any) -> VideoSpec:
    """A :class:`VideoSpec` from a path (str or :class:`os.PathLike`) or a spec."""
    if isinstance(video, VideoSpec):
        return video
    if isinstance(video, str | os.PathLike):
        return VideoSpec(Path(video))
    raise ParameterError("video", video, "a file path (.mp4 or .gif), a VideoSpec, or None")


@dataclass(frozen=True)
class FrameJob:
    """What a worker needs to draw one frame."""

    state: RobotState
    camera: Camera
    lines: tuple[str, ...]


# -- the worker side ------------------------------------------------------------------------------
_scene: RenderScene | None = None
_slots: np.ndarray | None = None


def _init_worker(robot: Any, terrain: Any, slots: np.ndarray | None) -> None:
    global _scene, _slots
    _scene = RenderScene(robot, terrain)
    _slots = slots  # forked: the parent's shared mapping itself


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


def _work(job: FrameJob, render_scale: float, slot: int) -> np.ndarray | int:
    """The frame, written into shared slot ``slot`` (returning ``slot``) when there are slots."""
    assert _scene is not None
    frame = draw_frame(_scene, job, render_scale)
    if _slots is None:
        return frame
    _slots[slot] = frame
    return slot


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


# -- the walk's side ------------------------------------------------------------------------------
class VideoRecorder:
    """The ``on_step`` hook that records ``spec``'s video of a walk (module docstring).

    Use as a context manager around the walk; :meth:`finish` writes the last frames and closes
    the file, leaving the context without it (an error) deletes the partial file.
    """

    def __init__(
        self, spec: VideoSpec, robot: Any, terrain: Any, plan: Any, generator: str,
        duration: float,
    ) -> None:  # fmt: skip
        self.spec = spec
        self.plan = plan
        self.generator = generator
        self.robot = robot
        self.terrain = terrain
        self.n_planned = plan.n_swings
        self.expected = int(math.floor(duration * spec.fps + 1e-9)) + 1
        self.frames_written = 0
        self._next = 0
        self._target: np.ndarray | None = None
        self._t_last = 0.0
        self._pending: deque = deque()
        self._pool = None
        self._scene: RenderScene | None = None
        self._shm: mmap.mmap | None = None
        self._slots: np.ndarray | None = None
        self._submitted = 0
        self._tmp: str | None = None
        self._writer = None
        self._bar = None
        self._done = False

    # context --------------------------------------------------------------------------------
    def __enter__(self) -> VideoRecorder:
        try:
            self._open()
        except BaseException:
            self._close(abort=True)
            raise
        return self

    def _open(self) -> None:
        spec = self.spec
        if spec.workers:
            ctx = mp.get_context("fork" if "fork" in mp.get_all_start_methods() else "spawn")
            slots = None
            if ctx.get_start_method() == "fork":  # frames come back through shared memory
                n = AHEAD_PER_WORKER * spec.workers + 2  # > the frames ever in flight
                self._shm = mmap.mmap(-1, n * spec.height * spec.width * 3)
                slots = np.ndarray((n, spec.height, spec.width, 3), np.uint8, buffer=self._shm)
            self._slots = slots
            self._pool = ctx.Pool(spec.workers, _init_worker, (self.robot, self.terrain, slots))
        else:
            self._scene = RenderScene(self.robot, self.terrain)
        if spec.path.suffix.lower() != ".gif":  # a GIF's writer waits for its palette
            self._start_writer(None)
        if spec.progress:
            from tqdm import tqdm

            self._bar = tqdm(total=self.expected, unit="frame", desc=f"video {spec.path.name}")

    def __exit__(self, exc_type: Any, *rest: Any) -> None:
        if exc_type is not None or not self._done:
            self._close(abort=True)

    def chain(self, on_step: Callable[[float, Any], None] | None) -> Callable[[float, Any], None]:
        """This recorder's hook, calling ``on_step`` first when there is one."""
        if on_step is None:
            return self

        def both(t: float, world: Any) -> None:
            on_step(t, world)
            self(t, world)

        return both

    # the hook -------------------------------------------------------------------------------
    def __call__(self, t: float, world: Any) -> None:
        if t + 1e-9 < self._next / self.spec.fps:
            return
        self._next = int(math.floor(t * self.spec.fps + 1e-9)) + 1
        state = capture(t, world)
        self._submit(FrameJob(state, self._camera(state), self._lines(t)))

    def _camera(self, state: RobotState) -> Camera:
        spec = self.spec
        aim = np.asarray(state.base_position) - (0.0, 0.0, 0.04)
        if self._target is None:
            self._target = aim
        else:
            a = 1.0 - math.exp(-(state.time - self._t_last) / FOLLOW_TIME_CONSTANT_S)
            self._target = self._target + a * (aim - self._target)
        self._t_last = state.time
        return Camera(tuple(self._target), spec.distance, 0.0, spec.pitch, spec.fov,
                      spec.width, spec.height)  # fmt: skip

    def _lines(self, t: float) -> tuple[str, ...]:
        head = self.generator + (f"  ·  {self.spec.title}" if self.spec.title else "")
        return (head, f"t = {t:6.2f} s", f"step {steps_landed(self.plan, t)} of {self.n_planned}")

    def _submit(self, job: FrameJob) -> None:
        if self._pool is None:
            assert self._scene is not None
            self._write(draw_frame(self._scene, job, self.spec.render_scale))
            return
        slot = self._submitted % len(self._slots) if self._slots is not None else 0
        self._submitted += 1
        self._pending.append(self._pool.apply_async(_work, (job, self.spec.render_scale, slot)))
        limit = AHEAD_PER_WORKER * int(self.spec.workers or 1)
        while self._pending and (self._pending[0].ready() or len(self._pending) > limit):
            self._write(self._result(self._pending.popleft().get()))

    def _result(self, got: np.ndarray | int) -> np.ndarray:
        return got if self._slots is None else self._slots[got]

    def _start_writer(self, first: np.ndarray | None) -> None:
        """ffmpeg through imageio-ffmpeg: H.264, or for a GIF one palette of 255 colours from
        the first frame and the terrain's and overlays' colours, not dithered (ffmpeg's fixed
        3-3-2 palette, dithered, makes files ~15x larger)."""
        import imageio_ffmpeg

        spec = self.spec
        if first is None:
            kw: dict[str, Any] = {
                "codec": "libx264", "quality": None, "pix_fmt_out": "yuv420p",
                "output_params": ["-preset", "ultrafast", "-crf", "20"], "macro_block_size": 16,
            }  # fmt: skip
        else:
            self._tmp = tempfile.mkdtemp(prefix="zmpbench_gif_")
            palette = Path(self._tmp) / "palette.png"
            gif_palette(first, self.terrain).save(palette)
            kw = {
                "codec": "gif", "quality": None, "pix_fmt_out": "pal8", "macro_block_size": 1,
                "output_params": ["-lavfi", f"movie={palette}[p];[0:v][p]paletteuse=dither=none"],
            }  # fmt: skip
        self._writer = imageio_ffmpeg.write_frames(
            str(spec.path), (spec.width, spec.height), fps=spec.fps, **kw
        )
        self._writer.send(None)

    def _write(self, frame: np.ndarray) -> None:
        if self._writer is None:
            self._start_writer(frame)
        self._writer.send(np.ascontiguousarray(frame))
        self.frames_written += 1
        if self._bar is not None:
            self._bar.update(1)

    def finish(self) -> Path:
        """Write the frames still being rendered, close the file; returns its path."""
        while self._pending:
            self._write(self._result(self._pending.popleft().get()))
        self._close(abort=False)
        self._done = True
        return self.spec.path

    def _close(self, abort: bool) -> None:
        if self._pool is not None:
            (self._pool.terminate if abort else self._pool.close)()
            self._pool.join()
            self._pool = None
        if self._scene is not None:
            self._scene.close()
            self._scene = None
        self._slots = None
        if self._shm is not None:
            self._shm.close()
            self._shm = None
        if self._writer is not None:
            try:
                self._writer.close()
            finally:
                self._writer = None
        if self._bar is not None:
            self._bar.close()
            self._bar = None
        if self._tmp is not None:
            shutil.rmtree(self._tmp, ignore_errors=True)
            self._tmp = None
        if abort:
            self._pending.clear()
            self.spec.path.unlink(missing_ok=True)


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


def with_title(spec: VideoSpec, title: str) -> VideoSpec:
    """``spec`` with ``title`` when it has none."""
    return spec if spec.title else replace(spec, title=title)
