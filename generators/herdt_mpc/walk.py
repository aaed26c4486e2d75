"""What a Herdt MPC session reads from its reference once: footstep structure, centres, rectangles.

Per sample ``k`` of the reference (DSP ``j`` stands on footsteps ``j`` and ``j + 1``, SSP ``j``
on footstep ``j + 1``):

* the **centre** the ZMP is drawn to, linear in the footsteps: the reference's own construction
  ``P_j + w_k (P_{j+1} - P_j)`` with the plan's support points ``P`` (the initial and final
  stance midpoints, the support feet) and the reference's transfer weight ``w_k``, so
  ``centre_k = sum_l Cw[k, l] f_l``;
* the **rectangle** about that centre the ZMP must stay in: the support sole (its yaw, the
  step's rotation fixed by the plan) in single support; in double support the same sole
  rectangle when both feet have the same yaw (a sole translated to a convex combination of the
  two soles' centres lies in their convex hull), else the axis-aligned square inscribed in the
  disc of radius ``min(length, width) / 2`` (inside both soles, hence inside the hull too).
"""

from __future__ import annotations

import math

import numpy as np

from zmpbench.errors import ParameterError
from zmpbench.reference import ZmpReference

from .params import NAME

#: Largest height difference or tilt [m, rad] between footsteps counted as flat ground.
FLAT_TOLERANCE = 1e-9


def check_flat(reference: ZmpReference) -> None:
    """:class:`ParameterError` unless the reference has a plan on flat ground (every footstep at
    one height, level): this generator chooses footsteps on flat ground only."""
    plan = reference.plan
    if plan is None:
        raise ParameterError(
            f"{NAME}.reference", "a reference made from samples",
            "a reference with a footstep plan (its timing, feet and first stance)",
        )  # fmt: skip
    z = [f.position[2] for f in plan.footsteps]
    tilt = max(max(abs(f.roll), abs(f.pitch)) for f in plan.footsteps)
    if max(z) - min(z) > FLAT_TOLERANCE or tilt > FLAT_TOLERANCE:
        raise ParameterError(
            f"{NAME}.reference.plan",
            f"footstep heights {min(z):.4g}..{max(z):.4g} m, largest tilt {tilt:.3g} rad",
            "a plan on flat ground (every footstep at one height, level): herdt_mpc chooses "
            "footsteps on flat ground only",
        )


class WalkStructure:
    """The reference's footstep structure (module docstring).

    Attributes:
        n_swings: swings of the plan; footsteps ``0 .. n_swings + 1``, the first two fixed.
        plan_xy: the plan's footstep positions (n_swings + 2, 2) [m].
        yaw, left: each footstep's yaw [rad] and whether it is a left foot.
        t_land: landing time of each footstep [s] (-inf for the first two).
        Cw: (n, n_swings + 2) centre coefficients; ``rect_yaw`` (n,), ``rect_half`` (n, 2).
        vref: the velocity reference per sample (n, 2) [m/s]; velocity: its walking value.
    """

    def __init__(self, reference: ZmpReference, velocity: tuple[float, float] | None) -> None:
        check_flat(reference)
        plan = reference.plan
        fs = plan.footsteps
        n = plan.n_swings
        self.n_swings = n
        self.plan_xy = np.array([f.xy for f in fs])
        self.yaw = np.array([f.yaw for f in fs])
        self.left = np.array([f.foot == "left" for f in fs])
        b = plan.phase_times()
        self.t_land = np.full(n + 2, -np.inf)
        self.t_land[2:] = [float(b[2 * j + 3]) for j in range(n)]
        M = np.zeros((n + 2, n + 2))  # support points P = M f
        M[0, 0] = M[0, 1] = 0.5
        for i in range(1, n + 1):
            M[i, i] = 1.0
        M[n + 1, n] = M[n + 1, n + 1] = 0.5
        idx = np.asarray(reference.support_index)
        dsp = idx < n + 1
        j = np.where(dsp, idx, idx - (n + 1))
        pts = M @ self.plan_xy
        j_next = np.minimum(j + 1, n + 1)
        step = pts[j_next] - pts[j]
        length2 = np.einsum("ij,ij->i", step, step)
        w = np.einsum("ij,ij->i", np.asarray(reference.zmp) - pts[j], step)
        w = np.clip(np.where(length2 > 0, w / np.where(length2 > 0, length2, 1.0), 1.0), 0, 1)
        w = np.where(dsp, w, 1.0)
        w[np.asarray(reference.swing_index) < 0] = 0.0
        self.Cw = (1.0 - w)[:, None] * M[j] + w[:, None] * M[j_next]
        shape = plan.foot_shape
        half = np.array([shape.length / 2.0, shape.width / 2.0])
        square = min(half) / math.sqrt(2.0)
        a = np.where(dsp, j, j + 1)  # the feet standing: a (and a + 1 in DSP)
        same = ~dsp | (np.abs(self.yaw[a] - self.yaw[np.minimum(a + 1, n + 1)]) <= 1e-9)
        self.rect_yaw = np.where(same, self.yaw[a], 0.0)
        self.rect_half = np.where(same[:, None], half[None, :], square)
        # Walking: from the first single support to the middle of the last (the closing step's
        # support, where the ZMP rests on footstep n), when the ZMP has gone P_1 -> P_n.
        t0, t1 = float(b[2]), 0.5 * float(b[2 * n] + b[2 * n + 1])
        if velocity is None:
            v = (pts[n] - pts[1]) / (t1 - t0) if n >= 2 and t1 > t0 else np.zeros(2)
        else:
            v = np.asarray(velocity, dtype=float)
        t = np.asarray(reference.times)
        walking = (t >= t0 - 1e-9) & (t < t1 - 1e-9)
        self.vref = np.where(walking[:, None], v[None, :], 0.0)
        self.velocity = v

    def footstep_side(self, i: int) -> float:
        """+1 if footstep ``i`` is a left foot (lands on the +y side of the previous), else -1."""
        return 1.0 if self.left[i] else -1.0
