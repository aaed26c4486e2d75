"""Each step is planned in its trajectory frame T and placed in the world through it (seed paper
Sec. III): the ZMP reference into a gravity-aligned frame, a trajectory back out of it."""

from __future__ import annotations

import dataclasses

import numpy as np

from zmpbench.errors import ParameterError
from zmpbench.frames import Frame
from zmpbench.reference import ZmpReference
from zmpbench.trajectory import Trajectory


def reference_in_frame(reference: ZmpReference, frame: Frame) -> ZmpReference:
    """The ZMP reference (world xy) expressed in the gravity-aligned ``frame``'s xy.

    The ZMP samples, the support polygons and the plan's footsteps are all transformed, so a
    generator sees a consistent problem in ``frame``'s coordinates.
    """
    if not frame.is_gravity_aligned:
        raise ParameterError("frame", frame.name, "a gravity-aligned frame (z = world z)")
    zmp = frame.xy_from_world(reference.zmp)
    zmp.setflags(write=False)
    polys = tuple(frame.xy_from_world(p) for p in reference.polygons)
    plan = reference.plan
    if plan is not None:
        yaw = frame.yaw
        steps = tuple(
            dataclasses.replace(
                f, position=tuple(frame.from_world(np.asarray(f.position))), yaw=f.yaw - yaw
            )
            for f in plan.footsteps
        )
        plan = dataclasses.replace(plan, footsteps=steps)
    return dataclasses.replace(reference, zmp=zmp, polygons=polys, plan=plan)


def trajectory_to_world(
    traj: Trajectory, frame: Frame, world_reference: ZmpReference
) -> Trajectory:
    """A trajectory computed in the gravity-aligned ``frame`` placed in the world (xy)."""
    r2 = frame.rotation[:2, :2]
    com = frame.xy_to_world(traj.com)
    return dataclasses.replace(
        traj,
        com=com,
        com_velocity=traj.com_velocity @ r2.T,
        com_acceleration=traj.com_acceleration @ r2.T,
        com_jerk=traj.com_jerk @ r2.T,
        zmp=frame.xy_to_world(traj.zmp),
        reference=world_reference,
    )
