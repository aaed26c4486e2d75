"""The whole-body CoM of a link tree, batched by depth (:func:`whole_body_com`).

:meth:`zmpbench.robots.kinematics.LegKinematics.whole_body_com` is this function; its first form,
from ``link_poses``, is ``whole_body_com_reference`` (the estimator and the online loop call it at
every 5 ms knot: 0.7-0.8 ms a call in that form, 0.05-0.1 ms in this one). The same arithmetic:

* only the links with mass and their ancestors are placed;
* each joint transform has the entries ``np.eye``, the origin and ``rot_x/y/z`` gave it
  (``math.cos``, ``math.sin``);
* the 4x4 frame products are numpy's, one ``matmul`` per depth of the tree over that depth's
  links (consecutive rows of one array): a stacked ``matmul`` calls BLAS per matrix as the single
  product does, and a product written out in floats rounds differently in the last bit; so are
  the 3x3 rotations of the links' CoM;
* the mass weighting is elementwise (IEEE, the same in any order) and the sum over the links, in
  table order, and the division by the total mass are on Python floats.

Equal to the reference bit for bit (``tests/robots/test_fast_com.py``).
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import numpy as np

from zmpbench.robots.model import LinkSpec


@dataclass(frozen=True)
class ComPlan:
    """What :func:`whole_body_com` computes each call from (:func:`_com_plan`).

    Attributes:
        size: the links placed (those with mass and their ancestors), as rows by depth in the
            tree (in table order within one; 0 the root).
        joints: their revolute joints.
        transforms: (size, 4, 4) joint transforms (rows) with the origins, identity rotations.
        cos_at, sin_at, minus_sin_at: flat indices in ``transforms`` of each joint's rotation
            entries; cos_of, sin_of, minus_sin_of: the matching indices in the (cos, sin) pairs.
        levels: per depth, its rows ``lo:hi`` and their parents' rows (placed before).
        massive (rows), masses (k, 1), coms (k, 3, 1): the links with mass, in table order.
        total: their mass [kg], summed in that order.
    """

    size: int
    joints: tuple[str, ...]
    transforms: np.ndarray
    cos_at: np.ndarray
    cos_of: np.ndarray
    sin_at: np.ndarray
    sin_of: np.ndarray
    minus_sin_at: np.ndarray
    minus_sin_of: np.ndarray
    levels: tuple[tuple[int, int, np.ndarray], ...]
    massive: np.ndarray
    masses: np.ndarray
    coms: np.ndarray
    total: float


#: Per joint axis: the rotation entries (row, column) holding cos, sin and -sin (rot_x/y/z).
_ENTRIES = {
    "X": (((1, 1), (2, 2)), ((2, 1),), ((1, 2),)),
    "Y": (((0, 0), (2, 2)), ((0, 2),), ((2, 0),)),
    "Z": (((0, 0), (1, 1)), ((1, 0),), ((0, 1),)),
}


def com_plan(links: Sequence[LinkSpec]) -> ComPlan:
    """:class:`ComPlan` of a link table (parents before children)."""
    by_name = {lk.name: lk for lk in links}
    needed: set[str] = set()
    for lk in links:
        name = lk.name if lk.mass > 0.0 else None
        while name is not None and name not in needed:
            needed.add(name)
            name = by_name[name].parent
    kept = [lk for lk in links if lk.name in needed]
    if not kept or kept[0].parent is not None or any(lk.parent is None for lk in kept[1:]):
        raise RuntimeError("the link table does not start with its only root")
    index = {lk.name: i for i, lk in enumerate(kept)}
    depth = [0] * len(kept)
    for i, lk in enumerate(kept[1:], start=1):
        if lk.parent not in index or index[lk.parent] >= i:
            raise RuntimeError(f"link {lk.name} comes before its parent {lk.parent}")
        depth[i] = depth[index[lk.parent]] + 1
    # rows by depth (table order within one): a level's links are one slice of the frames
    order = sorted(range(len(kept)), key=lambda i: (depth[i], i))
    row = {i: r for r, i in enumerate(order)}
    transforms = np.tile(np.eye(4), (len(kept), 1, 1))
    joints: list[str] = []
    at: list[list[int]] = [[], [], []]  # flat indices of cos, sin, -sin
    of: list[list[int]] = [[], [], []]
    for i in order[1:]:
        lk, r = kept[i], row[i]
        transforms[r, :3, 3] = lk.origin
        if lk.joint_type != "revolute":
            continue
        if lk.axis not in _ENTRIES or lk.joint is None:
            raise RuntimeError(f"revolute link {lk.name} without a joint about X, Y or Z")
        k = len(joints)
        joints.append(lk.joint)
        for kind, entries in enumerate(_ENTRIES[lk.axis]):
            for e_row, e_col in entries:
                at[kind].append(16 * r + 4 * e_row + e_col)
                of[kind].append(2 * k + (0 if kind == 0 else 1))
    levels = []
    for d in range(1, max(depth) + 1):
        members = [i for i in order if depth[i] == d]  # consecutive rows
        parents = [row[index[kept[i].parent]] for i in members]
        levels.append((row[members[0]], row[members[-1]] + 1, np.array(parents)))
    massive = [i for i, lk in enumerate(kept) if lk.mass > 0.0]  # table order: the sum's
    total = 0.0
    for i in massive:
        total += kept[i].mass
    ints = [np.array(v, dtype=int) for v in (*at, *of)]
    return ComPlan(
        size=len(kept), joints=tuple(joints), transforms=transforms,
        cos_at=ints[0], sin_at=ints[1], minus_sin_at=ints[2],
        cos_of=ints[3], sin_of=ints[4], minus_sin_of=ints[5],
        levels=tuple(levels), massive=np.array([row[i] for i in massive]),
        masses=np.array([[kept[i].mass] for i in massive]),
        coms=np.array([np.asarray(kept[i].com, dtype=float)[:, None] for i in massive]),
        total=total,
    )  # fmt: skip


def whole_body_com(
    plan: ComPlan, q: Mapping[str, float] | None = None, base: np.ndarray | None = None
) -> np.ndarray:
    """Mass-weighted whole-body CoM (m) of ``plan``'s tree for joint angles ``q`` (missing:
    zero), in the root frame (or world, given the root pose ``base``) (module docstring)."""
    q = q or {}
    frames = np.empty((plan.size, 4, 4))
    frames[0] = np.eye(4) if base is None else np.asarray(base, dtype=float)
    cos, sin, get = math.cos, math.sin, q.get
    angles = [float(get(joint, 0.0)) for joint in plan.joints]
    values = np.array([f(a) for a in angles for f in (cos, sin)])
    joints = plan.transforms.copy()
    flat = joints.reshape(-1)
    flat[plan.cos_at] = values[plan.cos_of]
    flat[plan.sin_at] = values[plan.sin_of]
    flat[plan.minus_sin_at] = -values[plan.minus_sin_of]
    for lo, hi, parents in plan.levels:
        np.matmul(frames.take(parents, axis=0), joints[lo:hi], out=frames[lo:hi])
    placed = frames.take(plan.massive, axis=0)
    arms = (placed[:, :3, :3] @ plan.coms)[:, :, 0]
    terms = (plan.masses * (arms + placed[:, :3, 3])).tolist()
    ax = ay = az = 0.0
    for tx, ty, tz in terms:
        ax += tx
        ay += ty
        az += tz
    total = plan.total
    return np.array([ax / total, ay / total, az / total])
