"""Generate a biped's URDF from its :class:`~zmpbench.robots.model.BipedDescription`.

Every link carries an explicit ``<inertial>`` (zero mass for the frame and sensor-pad links, so that
PyBullet does not substitute its default 1 kg), and primitive boxes (spheres for the sensor pads)
as collision and visual shapes. Numbers are written with ``repr``-exact formatting so the output
is byte-stable. Each robot package has a ``build_urdf`` module that rewrites (or ``--check``\\ s)
its shipped file through :func:`urdf_main`.
"""

from __future__ import annotations

import argparse
import math
from collections.abc import Callable
from pathlib import Path

from zmpbench.robots.model import AXIS_VECTORS, BipedDescription, Box, LinkSpec, Shape, build_links


def _f(x: float) -> str:
    """Format a float compactly and exactly (shortest repr, ``-0`` written as ``0``)."""
    if x == 0.0:
        return "0"
    return repr(float(x))


def _v(v: tuple[float, ...]) -> str:
    return " ".join(_f(x) for x in v)


def _shape_xml(tag: str, shape: Shape, indent: str) -> list[str]:
    if isinstance(shape, Box):
        geom = f'<box size="{_v(shape.size)}"/>'
    else:
        geom = f'<sphere radius="{_f(shape.radius)}"/>'
    lines = [
        f"{indent}<{tag}>",
        f'{indent}  <origin xyz="{_v(shape.centre)}" rpy="0 0 0"/>',
        f"{indent}  <geometry>{geom}</geometry>",
    ]
    if tag == "visual":
        lines.append(f'{indent}  <material name="grey"/>')
    lines.append(f"{indent}</{tag}>")
    return lines


def _link_xml(lk: LinkSpec) -> list[str]:
    i = lk.inertia
    out = [
        f'  <link name="{lk.name}">',
        "    <inertial>",
        f'      <origin xyz="{_v(lk.com)}" rpy="0 0 0"/>',
        f'      <mass value="{_f(lk.mass)}"/>',
        f'      <inertia ixx="{_f(i.ixx)}" ixy="{_f(i.ixy)}" ixz="{_f(i.ixz)}" '
        f'iyy="{_f(i.iyy)}" iyz="{_f(i.iyz)}" izz="{_f(i.izz)}"/>',
        "    </inertial>",
    ]
    for shape in lk.collision:
        out += _shape_xml("visual", shape, "    ")
        out += _shape_xml("collision", shape, "    ")
    out.append("  </link>")
    return out


def _joint_xml(lk: LinkSpec, max_torque: float, max_velocity: float) -> list[str]:
    out = [
        f'  <joint name="{lk.joint}" type="{lk.joint_type}">',
        f'    <parent link="{lk.parent}"/>',
        f'    <child link="{lk.name}"/>',
        f'    <origin xyz="{_v(lk.origin)}" rpy="0 0 0"/>',
    ]
    if lk.joint_type == "revolute":
        assert lk.axis is not None and lk.limit_deg is not None
        lo, hi = (math.radians(a) for a in lk.limit_deg)
        out.append(f'    <axis xyz="{_v(AXIS_VECTORS[lk.axis])}"/>')
        out.append(
            f'    <limit lower="{_f(lo)}" upper="{_f(hi)}" effort="{_f(max_torque)}" '
            f'velocity="{_f(max_velocity)}"/>'
        )
    out.append("  </joint>")
    return out


def build_urdf(description: BipedDescription, comment: str) -> str:
    """The URDF text of ``description`` (deterministic); ``comment`` (lines, no ``--``) goes into
    the XML comment at the top."""
    lines = [
        '<?xml version="1.0"?>',
        f"<!-- {comment} -->",
        f'<robot name="{description.name}">',
        '  <material name="grey"><color rgba="0.7 0.7 0.75 1"/></material>',
    ]
    for lk in build_links(description):
        lines += _link_xml(lk)
        if lk.parent is not None:
            lines += _joint_xml(lk, description.max_torque, description.max_velocity)
    lines.append("</robot>")
    return "\n".join(lines) + "\n"


def urdf_main(
    build: Callable[[], str], default_out: Path, doc: str, argv: list[str] | None = None
) -> int:
    """Write ``build()`` to ``--out`` (default ``default_out``), or with ``--check`` compare the
    file with it; return the exit status (1: the file differs)."""
    ap = argparse.ArgumentParser(description=doc.splitlines()[0])
    ap.add_argument("--check", action="store_true", help="only compare, do not write")
    ap.add_argument("--out", type=Path, default=default_out, help="output path")
    args = ap.parse_args(argv)
    text = build()
    if args.check:
        same = args.out.exists() and args.out.read_text() == text
        print(f"{args.out}: {'up to date' if same else 'DIFFERS from builder output'}")
        return 0 if same else 1
    args.out.write_text(text)
    print(f"wrote {args.out}")
    return 0
