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
from pathlib import Path
from typing import Any

import numpy as np

from zmpbench.checks import in_range, integer, positive
from zmpbench.errors import ParameterError
from zmpbench.sim.render import Camera, RenderScene, RobotState, capture, steps_landed
from zmpbench.sim.video_frame import (  # noqa: F401  (re-exported)
    POLYGON_FILL_RGBA,
    POLYGON_RGBA,
    TEXT_BOX_RGBA,
    ZMP_RGBA,
    FrameJob,
    draw_frame,
    gif_palette,
    support_polygon,
)

#: The file types written, by suffix.
FORMATS = (".mp4", ".gif")
#: The following camera's low-pass time constant [s].
FOLLOW_TIME_CONSTANT_S = 0.4
#: Frames rendered ahead of the encoder per worker before the walk waits for them.
AHEAD_PER_WORKER = 4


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


# -- the worker side ------------------------------------------------------------------------------
_scene: RenderScene | None = None
_slots: np.ndarray | None = None


def _init_worker(robot: Any, terrain: Any, slots: np.ndarray | None) -> None:
    global _scene, _slots
    _scene = RenderScene(robot, terrain)
    _slots = slots  # forked: the parent's shared mapping itself


def _work(job: FrameJob, render_scale: float, slot: int) -> np.ndarray | int:
    """The frame, written into shared slot ``slot`` (returning ``slot``) when there are slots."""
    assert _scene is not None
    frame = draw_frame(_scene, job, render_scale)
    if _slots is None:
        return frame
    _slots[slot] = frame
    return slot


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


def with_title(spec: VideoSpec, title: str) -> VideoSpec:
    """``spec`` with ``title`` when it has none."""
    return spec if spec.title else replace(spec, title=title)
