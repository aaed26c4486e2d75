"""Seed paper Fig. 10: snapshots of the simulated HOAP-2 walking upstairs (30 mm / 125 mm) and
downstairs (15 mm / 100 mm).

Run ``python -m paper_repro.fig10 [--generator NAME] [--out DIR]``; writes ``fig10.png``, ``.svg``
and ``.json``. Each walk is :func:`analysis.terrain_walks.terrain_walk` on the named terrain (one
footstep per tread, the paper's 1.5 s steps, DSPs from the 20 m/s^3 bound, 50 ms generator period)
and is rendered headless with PyBullet's software renderer (``ER_TINY_RENDERER``) at evenly spread
mid-swing instants, seen from the robot's right. The JSON holds one summary per walk
(:func:`analysis.terrain_walks.terrain_summary`: the fig8/fig9 keys plus ``terrain`` and
``terrain_params``) and the snapshot times. If a walk stops early (a fall or an unreachable IK
target) its last snapshot is the last instant simulated and the panel title says why.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from typing import Any

import matplotlib.pyplot as plt
import numpy as np
import pybullet as p

from analysis.terrain_walks import terrain_summary
from paper_repro._common import RC, save_figure
from paper_repro.fig9 import parse_args
from zmpbench.sim import simulate_walk
from zmpbench.sim.walk import PAPER_GENERATOR_DT_S
from zmpbench.terrain import Terrain, get_terrain
from zmpbench.terrain.footsteps import terrain_plan

NAME = "fig10"
#: Rendered image size [px] and the number of snapshots per walk.
IMAGE_W, IMAGE_H = 320, 240
N_SNAPSHOTS = 5
#: Camera: distance to the target [m], elevation [deg]; it looks at the pelvis from the right.
CAMERA_DISTANCE_M = 0.95
CAMERA_PITCH_DEG = -12.0


def render(world: Any, target: Sequence[float]) -> np.ndarray:
    """One RGB image (IMAGE_H, IMAGE_W, 3) uint8 of the world, the camera aimed at ``target``."""
    c = world.client
    view = c.computeViewMatrixFromYawPitchRoll(
        cameraTargetPosition=list(target), distance=CAMERA_DISTANCE_M, yaw=0.0,
        pitch=CAMERA_PITCH_DEG, roll=0.0, upAxisIndex=2,
    )  # fmt: skip
    proj = c.computeProjectionMatrixFOV(
        fov=28.0, aspect=IMAGE_W / IMAGE_H, nearVal=0.05, farVal=5.0
    )
    img = c.getCameraImage(
        IMAGE_W, IMAGE_H, viewMatrix=view, projectionMatrix=proj, renderer=p.ER_TINY_RENDERER,
        lightDirection=[0.4, -1.0, 1.5], shadow=1,
    )  # fmt: skip
    rgba = np.reshape(np.asarray(img[2], dtype=np.uint8), (IMAGE_H, IMAGE_W, 4))
    return rgba[:, :, :3].copy()


def snapshot_walk(
    terrain: Terrain, generator: str, n_snapshots: int = N_SNAPSHOTS
) -> tuple[dict[str, Any], list[tuple[float, np.ndarray]]]:
    """Walk ``terrain`` with ``generator`` and render ``n_snapshots`` mid-swing instants.

    Returns the walk's summary (:func:`terrain_summary`) and the (time, image) snapshots; if the
    walk ends early, the last snapshot is its last instant.
    """
    plan = terrain_plan(terrain)
    b = plan.phase_times()
    mids = np.array([(b[2 * j + 2] + b[2 * j + 3]) / 2.0 for j in range(plan.n_swings)])
    pick = np.unique(np.round(np.linspace(0, len(mids) - 1, n_snapshots)).astype(int))
    wanted = list(mids[pick])
    shots: list[tuple[float, np.ndarray]] = []
    last: dict[str, Any] = {}

    def on_step(t: float, world: Any) -> None:
        last["world"] = world
        last["t"] = t
        if wanted and t >= wanted[0] - 1e-9:
            wanted.pop(0)
            shots.append((t, _frame(world)))
        elif int(round(t * 1000)) % 250 == 0:
            last["image"] = (t, _frame(world))

    res = simulate_walk(
        plan, generator, generator_dt=PAPER_GENERATOR_DT_S, terrain=terrain, on_step=on_step
    )
    if wanted and "image" in last and (not shots or last["image"][0] > shots[-1][0]):
        shots.append(last["image"])  # the walk ended early: its last rendered instant
    return terrain_summary(res), shots


def _frame(world: Any) -> np.ndarray:
    pelvis = world.client.getBasePositionAndOrientation(world.body)[0]
    return render(world, (pelvis[0] + 0.05, pelvis[1], pelvis[2] - 0.02))


def status(s: dict[str, Any]) -> str:
    """One line: completed or why not, steps, the ZMP shares in single support."""
    if s["completed"]:
        head = f"completed, {s['steps_completed']} steps"
    else:
        why = s["fall_reason"] or "stopped"
        if why.startswith("ik:"):
            why = "IK: " + why.split("unreachable: ")[-1].split(" outside")[0]
        head = f"stopped at t = {s['time_of_fall_s']:.2f} s after {s['steps_completed']} of {s['steps_planned']} steps ({why})"
    inside = s.get("meas_zmp_inside_share_ss")
    ca = s.get("meas_zmp_inside_share_ss_contact")
    tail = (
        f"ZMP in sole (single support): {100 * inside:.1f} % strict, {100 * ca:.1f} % swing foot unloaded"
        if inside is not None and ca is not None
        else ""
    )
    return head + ("\n" + tail if tail else "")


def draw(walks: list[tuple[str, dict[str, Any], list[tuple[float, np.ndarray]]]], title: str):
    """Rows of snapshots, one row (a subfigure titled with the walk's status) per walk."""
    ncols = max(len(sh) for _, _, sh in walks)
    with plt.rc_context(RC):
        fig = plt.figure(figsize=(2.4 * ncols, 2.35 * len(walks) + 0.4), layout="constrained")
        rows = fig.subfigures(len(walks), 1, squeeze=False)[:, 0]
        for sub, (label, s, shots) in zip(rows, walks, strict=True):
            axes = sub.subplots(1, ncols, squeeze=False)[0]
            for k, ax in enumerate(axes):
                ax.set_axis_off()
                if k < len(shots):
                    t, img = shots[k]
                    ax.imshow(img)
                    ax.set_title(f"t = {t:.2f} s", fontsize=7.5)
            sub.suptitle(f"{label}: {status(s)}", fontsize=7.5)
        fig.suptitle(title, fontsize=8.5)
    return fig


def main(argv: Sequence[str] | None = None) -> list[Path]:
    """Simulate both stair walks, draw Fig. 10 into ``--out``; returns the files written."""
    args = parse_args(argv, __doc__.splitlines()[0])
    walks = []
    data: dict[str, Any] = {"figure": NAME, "generator": args.generator, "walks": {}}
    for name, params, label in (
        ("stairs_up", {"height": 0.03, "length": 0.125}, "upstairs 30 mm / 125 mm"),
        ("stairs_down", {"height": 0.015, "length": 0.1}, "downstairs 15 mm / 100 mm"),
    ):
        s, shots = snapshot_walk(get_terrain(name, **params), args.generator)
        s["snapshot_times_s"] = [round(t, 3) for t, _ in shots]
        walks.append((label, s, shots))
        data["walks"][name] = s
    fig = draw(
        walks,
        f"Fig. 10 (seed paper): HOAP-2 (PyBullet) on stairs, {args.generator}, "
        f"step 1.5 s, $T_s$ = {PAPER_GENERATOR_DT_S * 1e3:g} ms, one footstep per tread",
    )
    return save_figure(fig, data, args.out, NAME)


if __name__ == "__main__":
    main()
