"""Benchmark of a walk's video: the cost of a frame, and the walk's wall time with and without.

Run ``python benchmarks/video.py [--repeat N] [--frames N] [--out benchmarks/results]`` (from a git
worktree, with ``PYTHONPATH=.``: the script's folder, not the cwd, comes first on sys.path); writes
``video.md``. Two parts (issue 15):

* per frame, over ``--frames`` captured states of the paper walk: PyBullet's CPU renderer
  (``ER_TINY_RENDERER``) at 1280 x 720 and at the default internal 640 x 360 (the ground painted
  in image space, :mod:`zmpbench.sim.backdrop`, and for comparison drawn by the renderer as a
  textured quad), and the whole frame a worker makes (:func:`zmpbench.sim.video.draw_frame`:
  render at 640 x 360, scale up to 1280 x 720, draw the ZMP, support polygon and text), wall and
  CPU time, medians; and ffmpeg's CPU time per frame encoding those frames with x264's presets
  ``ultrafast`` (the one used) and ``veryfast``;
* the fig9 walk (paper walk, ``convolution_sum``, open loop) with and without
  ``video=<tmp>.mp4`` (1280 x 720, 30 fps, the default workers), medians of ``--repeat`` runs;
  the target is a ratio <= 2.

Other processes on the machine inflate wall times: the load average (1 min) is written beside
each part, and the CPU times are given too: the walk's own process, and its children (the render
workers and ffmpeg, from ``getrusage(RUSAGE_CHILDREN)``), from which the ratio an idle machine
would give is estimated (the work spread over the cores, the walk's own process not faster than
its CPU time).
"""

from __future__ import annotations

import argparse
import os
import platform
import resource
import statistics
import tempfile
import time
from pathlib import Path

from zmpbench.robots import get_robot
from zmpbench.sim import paper_plan, simulate_walk
from zmpbench.sim.backdrop import ground_quad
from zmpbench.sim.render import Camera, RenderScene, capture
from zmpbench.sim.video import FrameJob, VideoSpec, draw_frame
from zmpbench.terrain import get_terrain


def load() -> float:
    return os.getloadavg()[0]


def children_cpu() -> float:
    """CPU time [s] of this process' finished children (render workers, ffmpeg)."""
    r = resource.getrusage(resource.RUSAGE_CHILDREN)
    return r.ru_utime + r.ru_stime


def capture_states(n: int) -> list:
    """``n`` states of the paper walk, evenly spread in time."""
    plan = paper_plan()
    end = plan.phase_times()[-1]
    every = max(1, int(end * 1000 / n))
    states = []

    def on_step(t, world):
        if int(round(t * 1000)) % every == 0 and len(states) < n:
            states.append(capture(t, world))

    simulate_walk(plan, "convolution_sum", on_step=on_step)
    return states


def per_frame(states: list) -> tuple[dict[str, tuple[float, float]], list]:
    """Median (wall, CPU) [ms] per frame of each way of drawing one, and the whole frames."""
    out, frames = {}, []

    def cam(st, w, h):
        x, y, z = st.base_position
        return Camera((x, y, z - 0.04), 1.35, 0.0, -15.0, 32.0, w, h)

    with RenderScene(get_robot()) as scene, RenderScene(get_robot()) as quad:
        quad.ground = None  # the renderer draws the ground: the textured quad
        ground_quad(quad.client, get_terrain("flat"))

        def whole(st):
            job = FrameJob(st, cam(st, 1280, 720), ("generator", f"t = {st.time:6.2f} s", "step"))
            frames.append(draw_frame(scene, job, 0.5))

        cases = {
            "render 1280 x 720": lambda st: (scene.pose(st), scene.render(cam(st, 1280, 720))),
            "render 640 x 360": lambda st: (scene.pose(st), scene.render(cam(st, 640, 360))),
            "render 640 x 360, the ground drawn by the renderer (before)": lambda st: (
                quad.pose(st),
                quad.render(cam(st, 640, 360)),
            ),
            "whole frame (640 x 360 -> 1280 x 720, overlays)": whole,
        }
        for name, fn in cases.items():
            fn(states[0])  # warm-up
            frames.clear()
            walls, cpus = [], []
            for st in states:
                t0, c0 = time.perf_counter(), time.process_time()
                fn(st)
                walls.append(time.perf_counter() - t0)
                cpus.append(time.process_time() - c0)
            out[name] = (statistics.median(walls) * 1e3, statistics.median(cpus) * 1e3)
    return out, frames


def encoding(frames: list) -> dict[str, float]:
    """ffmpeg's CPU time [ms] per 1280 x 720 frame for x264 presets (the frames twice over)."""
    import imageio_ffmpeg

    out = {}
    with tempfile.TemporaryDirectory() as tmp:
        for preset in ("ultrafast", "veryfast"):
            k0 = children_cpu()
            w = imageio_ffmpeg.write_frames(
                f"{tmp}/{preset}.mp4", (1280, 720), fps=30.0, codec="libx264", quality=None,
                pix_fmt_out="yuv420p", output_params=["-preset", preset, "-crf", "20"],
            )  # fmt: skip
            w.send(None)
            for f in frames + frames:
                w.send(f)
            w.close()
            out[preset] = (children_cpu() - k0) / (2 * len(frames)) * 1e3
    return out


def walks(repeat: int) -> dict[str, float]:
    """Median wall time of the fig9 walk without and with a 1280 x 720 MP4."""
    plan = paper_plan()
    simulate_walk(plan, "convolution_sum")  # warm-up
    plain, video, cpu_plain, cpu_video, cpu_kids, loads = [], [], [], [], [], []
    with tempfile.TemporaryDirectory() as tmp:
        for _ in range(repeat):
            loads.append(load())
            c0 = time.process_time()
            plain.append(simulate_walk(plan, "convolution_sum").wall_time_s)
            cpu_plain.append(time.process_time() - c0)
            spec = VideoSpec(Path(tmp) / "walk.mp4", progress=False)
            c0, k0 = time.process_time(), children_cpu()
            res = simulate_walk(plan, "convolution_sum", video=spec)
            cpu_video.append(time.process_time() - c0)
            cpu_kids.append(children_cpu() - k0)
            video.append(res.wall_time_s)
            size = spec.path.stat().st_size
            loads.append(load())
    return {
        "plain": statistics.median(plain), "video": statistics.median(video),
        "cpu_plain": statistics.median(cpu_plain), "cpu_video": statistics.median(cpu_video),
        "cpu_kids": statistics.median(cpu_kids),
        "sim_t": res.duration, "frames": int(res.duration * 30) + 1, "size_mb": size / 1e6,
        "workers": spec.workers, "load_min": min(loads), "load_max": max(loads),
    }  # fmt: skip


def main(argv: list[str] | None = None) -> str:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=2)
    ap.add_argument("--frames", type=int, default=40)
    ap.add_argument("--out", type=Path, default=Path(__file__).with_name("results"))
    args = ap.parse_args(argv)
    l0 = load()
    frames, pictures = per_frame(capture_states(args.frames))
    enc = encoding(pictures)
    l1 = load()
    w = walks(args.repeat)
    ratio = w["video"] / w["plain"]
    cores = os.cpu_count() or 1
    est = max(w["cpu_video"], (w["cpu_video"] + w["cpu_kids"]) / cores) / w["cpu_plain"]
    lines = [
        "# Benchmark: a walk's video (`benchmarks/video.py`)",
        "",
        f"Machine: {platform.machine()}, {os.cpu_count()} cores, Python "
        f"{platform.python_version()}. Other processes share the cores: the load average "
        "(1 min) is given beside each part.",
        "",
        f"## One frame ({args.frames} states of the paper walk; load {l0:.1f} -> {l1:.1f})",
        "",
        "| drawing | wall [ms] | CPU [ms] |",
        "| --- | --- | --- |",
        *[f"| {k} | {a:.1f} | {b:.1f} |" for k, (a, b) in frames.items()],
        *[
            f"| ffmpeg encoding it, x264 preset {k}{' (used)' if k == 'ultrafast' else ''} | | "
            f"{v:.1f} |"
            for k, v in enc.items()
        ],
        "",
        f"## The fig9 walk with and without video (median of {args.repeat}; load "
        f"{w['load_min']:.1f} to {w['load_max']:.1f})",
        "",
        "| quantity | value |",
        "| --- | --- |",
        f"| simulated time, frames at 30 fps | {w['sim_t']:.3f} s, {w['frames']} |",
        f"| walk without video (wall) | {w['plain']:.2f} s |",
        f"| walk with a 1280 x 720 MP4 (wall, {w['workers']} render workers) | "
        f"{w['video']:.2f} s |",
        f"| with / without | {ratio:.2f} (target <= 2: {'PASS' if ratio <= 2 else 'FAIL'}) |",
        f"| CPU time of the walk's process, without / with | {w['cpu_plain']:.2f} s / "
        f"{w['cpu_video']:.2f} s |",
        f"| CPU time of the render workers and ffmpeg | {w['cpu_kids']:.2f} s "
        f"({w['cpu_kids'] / w['frames'] * 1e3:.0f} ms per frame) |",
        f"| with / without on an idle {cores}-core machine, estimated from the CPU times: "
        f"max(walk's process, all / {cores}) / without | {est:.2f} |",
        f"| MP4 size | {w['size_mb']:.1f} MB |",
        "",
    ]
    text = "\n".join(lines)
    args.out.mkdir(parents=True, exist_ok=True)
    (args.out / "video.md").write_text(text)
    print(text)
    return text


if __name__ == "__main__":
    main()
