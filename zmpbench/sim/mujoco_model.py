"""The MuJoCo model of a robot on a terrain, for :class:`~zmpbench.sim.mujoco_world.MuJoCoWorld`.

**Robot.** MuJoCo's own URDF parser reads the robot's generated URDF (the file PyBullet loads,
so masses, CoMs, inertias, joint axes, limits and collision boxes are those of one file) into an
``mujoco.MjSpec``; the spec is then edited in Python rather than written as MJCF: a free joint on
the root link, static bodies kept (``fusestatic`` off, so that the sole and pad links stay
bodies to read), a servo per joint (a joint-equality constraint and a motor for its torque
limit), the sole model, collision filters, the ground and the contact parameters. No
self-collision (as PyBullet's URDF default). Joints locked at an angle (``servo.lock_upper_body``)
are read from the same locked copy of the URDF as PyBullet's (:mod:`zmpbench.sim.joint_lock`):
fixed joints, no servo.

**Soles** (``contact.sole``): ``"pads"`` keeps the URDF's four sensor spheres as the only
colliding geoms of the sole, each read by a MuJoCo touch sensor (and a contact sensor on each
foot link counts its contacts); ``"box"`` disables them and adds a box of :data:`BOX_SOLE_SIZE_M`
under each sole frame (bottom face on the sole surface, centred under the sole centre).

**Contact.** MuJoCo's contact is a soft constraint whose spring and damper are given per unit
of the contact's effective mass, not in N/m. With ``solref = (-K, -B)`` (MuJoCo's direct form)
and a constant impedance ``d`` (``solimp = (d, d, ...)``), the constraint's regulariser is
``R = (1 - d)/d * A`` with ``A`` MuJoCo's approximation of the contact's inverse mass (the
body's ``body_invweight0``), the reference acceleration is ``-(B/d) v - (K/d^2) d r``, and at rest
(``R f = aref``) the normal force is ``f = K r / ((1 - d) A)``; the damping enters the same way.
:func:`soft_solref` therefore sets ``K = k (1 - d) A`` and ``B = c (1 - d) A`` for a physical
spring ``k`` [N/m] and damper ``c`` [N s/m] per contact point: the static sinkage under a load is
the spring's (``f / k``) and the time constant ``c / k`` is the damper's, exactly; the contact's
dynamics are those of the spring-damper with the contact mass scaled by ``1/(1 - d)``
(``docs/simulation.md``). Cones are elliptic, so the normal force is one constraint row.
Without ``contact.stiffness`` the contact is MuJoCo's near-rigid one (:func:`stiff_solref`).
"""

from __future__ import annotations

import os
from collections.abc import Mapping
from typing import Any

import mujoco
import numpy as np

from zmpbench.sim.joint_lock import locked_urdf
from zmpbench.terrain.mujoco_geometry import add_terrain

#: The Webots-like box sole [m]: length, width, thickness (``Hoap2.proto``'s sole box).
BOX_SOLE_SIZE_M = (0.094, 0.062, 0.015)
#: The constant impedance ``d`` of a soft (``contact.stiffness``) contact: the share of the
#: constraint MuJoCo resolves implicitly. Sinkage and time constant do not depend on it; the
#: contact's oscillation is that of a mass ``1/(1 - d)`` times the contact's, and its damping
#: is explicit in the share ``1 - d``: stable while ``h c (1 - d) / m_contact < 2``. At 0.5 the
#: Webots damper (500 N s/m) on a pad (m_contact ~ 0.1 kg) rang at half the step rate; 0.9.
SOFT_IMPEDANCE = 0.9
#: The stiff default contact: critically damped with the shortest time constant MuJoCo keeps
#: stable, ``STIFF_TIME_STEPS`` physics steps (its ``refsafe`` floor; MuJoCo's default is 20 ms),
#: and impedance 0.99 -> 0.999 over 1 mm (MuJoCo's default: 0.9 -> 0.95). The impedance sets
#: the constraint's regularisation ``(1 - d)/d``, the share of the contact that gives like a
#: soft spring. On the fig9 walk (18 Dec): 0.95 -> 0.99 (the default until then) 35.7 m/s^3
#: measured jerk and 99.35 % ZMP in the sole, 0.99 -> 0.999 13.1 and 99.58 %, 0.995 -> 0.9995
#: 11.2 and 99.65 % (PyBullet's rigid pads: 8.5, 100 %), 0.998 -> 0.9998 10.5 at a 20 % slower
#: step (more solver iterations). 0.995 -> 0.9995 lets the convolution sum fall on the 10 mm rough
#: terrain (seed 1) at 18.8 s, which PyBullet and 0.99 -> 0.999 walk: this one keeps all 35
#: terrain-run verdicts PyBullet's (docs/simulation.md).
STIFF_TIME_STEPS = 2.0
#: MuJoCo's ``refsafe``: a contact's time constant is held at 2 physics steps or more (kept on;
#: ``benchmarks/mujoco_rtf.py`` turns it off to measure shorter ones at larger steps).
REFSAFE = True
STIFF_SOLIMP = (0.99, 0.999, 0.001, 0.5, 2.0)
#: The servos' constraint impedance: the share of each joint-servo constraint MuJoCo resolves
#: as prescribed (the rest, 1 %, lets the unconstrained acceleration through).
SERVO_IMPEDANCE = 0.99
#: Collision classes: robot geoms collide with the ground only.
ROBOT_CONTYPE, ROBOT_CONAFFINITY = 1, 0
GROUND_CONTYPE, GROUND_CONAFFINITY = 0, 1


def stiff_solref(timestep: float) -> tuple[float, float]:
    """The stiff contact's ``solref`` (time constant [s], damping ratio) at ``timestep``."""
    return STIFF_TIME_STEPS * timestep, 1.0


def soft_solref(stiffness: float, damping: float, inv_mass: float, d: float) -> tuple[float, float]:
    """MuJoCo's direct ``solref = (-K, -B)`` of a contact spring ``stiffness`` [N/m] and damper
    ``damping`` [N s/m] at constant impedance ``d`` on a body of MuJoCo inverse weight
    ``inv_mass`` [1/kg] (module docstring)."""
    scale = (1.0 - d) * inv_mass
    return -stiffness * scale, -damping * scale


def servo_solref(bandwidth: float, timestep: float) -> tuple[float, float]:
    """MuJoCo's direct ``solref = (-K, -B)`` of a joint servo of bandwidth ``bandwidth``
    ``lambda`` [1/s] at ``timestep`` ``h``: ``K = lambda / h`` and ``B = 1 / h``. The constraint's
    reference acceleration ``a = -v / h - lambda r / h`` (``r`` the angle error) makes the next
    velocity ``v + h a = -lambda r``: PyBullet's velocity-level position servo (its motor with
    position gain ``lambda h`` and velocity gain 1 drives the next velocity to ``lambda`` times
    the error), and Webots' motor model (``velocity = P error``) with ``lambda = P``; stable for
    ``lambda h < 2``, without overshoot for ``lambda h <= 1``."""
    return -bandwidth / timestep, -1.0 / timestep


def build_model(
    robot: Any,
    *,
    timestep: float,
    bandwidth: float,
    sole: str,
    stiffness: float | None,
    damping: float | None,
    friction: float,
    iterations: int,
    terrain: Any = None,
    locked: Mapping[str, float] | None = None,
    noslip_iterations: int = 0,
) -> mujoco.MjModel:
    """The compiled model (module docstring). Geoms are named: ``ground``/``block<i>`` for the
    terrain, ``<link>_pad`` for the pads, ``<sole link>_box`` for the box soles. ``locked``:
    joint name -> angle [rad] of the joints fixed at that angle (servos on the others only).
    ``noslip_iterations``: MuJoCo's no-slip solver after the main one (0: none), which removes the
    creep the soft friction constraint allows under a tangential load."""
    spec = _spec(
        robot, timestep, bandwidth, sole, friction, iterations, terrain, locked or {},
        noslip_iterations,
    )  # fmt: skip
    contact_geoms = _sole_geoms(spec, robot, sole)
    if sole == "pads":
        _add_foot_contact_sensors(spec, robot)
    if stiffness is None:
        return spec.compile()
    model = spec.compile()
    d = SOFT_IMPEDANCE
    for g in contact_geoms:
        inv = float(model.body_invweight0[model.geom(g.name).bodyid[0], 0])
        g.solref = list(soft_solref(stiffness, float(damping), inv, d))
        g.solimp = [d, d, 0.001, 0.5, 2.0]
    return spec.compile()


def _spec(
    robot: Any,
    timestep: float,
    bandwidth: float,
    sole: str,
    friction: float,
    iterations: int,
    terrain: Any,
    locked: Mapping[str, float],
    noslip_iterations: int = 0,
) -> Any:
    if locked:
        path = locked_urdf(robot.urdf_path, locked)
        try:
            spec = mujoco.MjSpec.from_file(path)
        finally:
            os.remove(path)
    else:
        spec = mujoco.MjSpec.from_file(str(robot.urdf_path))
    spec.compiler.fusestatic = False
    spec.compiler.discardvisual = True
    spec.option.timestep = timestep
    spec.option.gravity = [0.0, 0.0, -9.81]
    spec.option.integrator = mujoco.mjtIntegrator.mjINT_IMPLICITFAST
    spec.option.cone = mujoco.mjtCone.mjCONE_ELLIPTIC
    spec.option.iterations = int(iterations)
    spec.option.noslip_iterations = int(noslip_iterations)
    if not REFSAFE:
        spec.option.disableflags |= int(mujoco.mjtDisableBit.mjDSBL_REFSAFE)
    root = spec.body(_root_link(robot))
    root.add_freejoint()
    stiff = stiff_solref(timestep)
    for g in spec.geoms:
        g.contype, g.conaffinity = ROBOT_CONTYPE, ROBOT_CONAFFINITY
        g.friction = [friction, 0.0, 0.0]
        g.solref, g.solimp = list(stiff), list(STIFF_SOLIMP)
    solref = servo_solref(bandwidth, timestep)
    tau = float(robot.max_torque)
    for name in (n for n in robot.joint_names if n not in locked):
        servo = spec.add_equality()  # the servo, solved with the contacts
        servo.name = name
        servo.type = mujoco.mjtEq.mjEQ_JOINT
        servo.objtype = mujoco.mjtObj.mjOBJ_JOINT
        servo.name1 = name
        servo.data = np.zeros(12)
        servo.solref = list(solref)
        servo.solimp = [SERVO_IMPEDANCE, SERVO_IMPEDANCE, 0.001, 0.5, 2.0]
        act = spec.add_actuator()  # the torque limit's motor, used while a servo saturates
        act.name = name
        act.trntype = mujoco.mjtTrn.mjTRN_JOINT
        act.target = name
        act.set_to_motor()
        act.ctrllimited = mujoco.mjtLimited.mjLIMITED_TRUE
        act.ctrlrange = [-tau, tau]
    add_terrain(
        spec, terrain, friction=friction, contype=GROUND_CONTYPE, conaffinity=GROUND_CONAFFINITY,
        solref=stiff, solimp=STIFF_SOLIMP,
    )  # fmt: skip
    return spec


def _root_link(robot: Any) -> str:
    """The URDF's root link (the one that is no joint's child)."""
    import xml.etree.ElementTree as ET

    tree = ET.parse(robot.urdf_path).getroot()
    children = {j.find("child").get("link") for j in tree.iter("joint")}
    roots = [lk.get("name") for lk in tree.iter("link") if lk.get("name") not in children]
    if len(roots) != 1:
        raise RuntimeError(f"{robot.urdf_path}: {len(roots)} root links")
    return roots[0]


def _sole_geoms(spec: Any, robot: Any, sole: str) -> list[Any]:
    """Name the pad spheres, add the box soles for ``"box"``; the geoms that touch the ground."""
    out = []  # priority 1: the contact takes these geoms' solref, solimp and friction
    for side in ("L", "R"):
        for link in robot.pad_links(side):
            (geom,) = [g for g in spec.body(link).geoms]
            geom.name = f"{link}_pad"
            if sole == "box":
                geom.contype = geom.conaffinity = 0
            else:
                geom.priority = 1
                out.append(geom)
                _add_touch_sensor(spec, link, geom)
        if sole == "box":
            length, width, thick = BOX_SOLE_SIZE_M
            box = spec.body(robot.sole_link(side)).add_geom()
            box.name = f"{robot.sole_link(side)}_box"
            box.type = mujoco.mjtGeom.mjGEOM_BOX
            box.size = [length / 2, width / 2, thick / 2]
            box.pos = [robot.sole.centre_ahead, 0.0, thick / 2]
            box.contype, box.conaffinity = ROBOT_CONTYPE, ROBOT_CONAFFINITY
            box.friction = list(spec.geoms[0].friction)
            box.priority = 1
            out.append(box)
    return out


def _add_touch_sensor(spec: Any, link: str, geom: Any) -> None:
    """A touch sensor ``<link>_touch`` on a pad: MuJoCo sums, in C at each step, the normal
    force of the pad body's contacts whose point lies inside the sensor's site, a sphere of
    twice the pad's radius around it. Each contact's normal force is its elliptic-cone normal
    row, so the reading is the sum the pad's contacts give in contact order, bit for bit
    (tested against the contact rows)."""
    site = spec.body(link).add_site()
    site.name = f"{link}_touch"
    site.type = mujoco.mjtGeom.mjGEOM_SPHERE
    site.size = [2.0 * float(geom.size[0]), 0.0, 0.0]
    site.pos = list(geom.pos)
    sensor = spec.add_sensor()
    sensor.name = f"{link}_touch"
    sensor.type = mujoco.mjtSensor.mjSENS_TOUCH
    sensor.objtype = mujoco.mjtObj.mjOBJ_SITE
    sensor.objname = site.name


def _add_foot_contact_sensors(spec: Any, robot: Any) -> None:
    """A contact sensor ``<link>_found`` on each foot link (``robot.foot_links``), after the
    pads' touch sensors: the number of the link's contacts. The robot has no self-collision, so
    a step whose contact count exceeds their sum has a link that is not a foot's on the ground
    (read in C, instead of a Python scan of the contacts at every step)."""
    for side in ("L", "R"):
        for link in robot.foot_links(side):
            sensor = spec.add_sensor()
            sensor.name = f"{link}_found"
            sensor.type = mujoco.mjtSensor.mjSENS_CONTACT
            sensor.objtype = mujoco.mjtObj.mjOBJ_BODY
            sensor.objname = link
            sensor.intprm[:3] = [1, 0, 1]  # data "found", no reduction, one contact


def joint_qpos_address(model: mujoco.MjModel, names: tuple[str, ...]) -> np.ndarray:
    """qpos addresses of the named hinge joints."""
    return np.array([model.jnt_qposadr[model.joint(n).id] for n in names], dtype=int)


def joint_dof_address(model: mujoco.MjModel, names: tuple[str, ...]) -> np.ndarray:
    """qvel addresses of the named hinge joints."""
    return np.array([model.jnt_dofadr[model.joint(n).id] for n in names], dtype=int)
