"""What the condensed and the sparse QP forms share: the polygon rows and the warm-start shift.

Both forms constrain the ZMP at the same samples of every solve at ``k``: the N MPC samples
``k + i m`` (i = 1..N), then the fine samples ``k + l`` (l = 1..m-1) of the first (executed)
period (:attr:`PolygonQP.offsets`); beyond the reference's end, the final polygon. The rows of a
sample's polygon are chosen once per walk (:class:`PolygonQP`):

* fixed directions, when the reference's polygons have at most ``2 E`` distinct edge normals
  (``E`` the largest edge count; a straight walk has 8 for E = 6): every sample has one row per
  normal ``d`` of the whole reference, bounded by its polygon's support function
  (:func:`support_bounds`), so the feasible set is each polygon exactly. The matrix is constant,
  a new polygon moves only bounds, and OSQP never refactorises (at N = 64 a refactorisation cost
  as much as 10 iterations);
* otherwise (e.g. a turning walk, every yaw adds normals) each polygon's own edges, padded to
  ``E`` rows by repeating the last (:func:`padded_halfspaces`): the numbers change, and OSQP
  refactorises, when the polygons in the horizon change.

Each solve after the first is warm-started from the previous solution moved one period on, the
last period repeated (:func:`shift_period`); the polygon multipliers of the first period's fine
samples, new samples, start at zero (:func:`shift_polygon_duals`).
"""

from __future__ import annotations

import numpy as np

from zmpbench.reference import ZmpReference, polygons_halfspaces

from .problem import MPCSetup, Params, polygon_bounds


def padded_halfspaces(
    halfspaces: list[tuple[np.ndarray, np.ndarray]], rows: int
) -> tuple[np.ndarray, np.ndarray]:
    """Every polygon's own edges ``A p <= b`` padded to ``rows`` rows by repeating its last edge,
    so all samples have the same row count (and the QP matrix the same sparsity).

    Returns ``(A, b)`` of shapes (n_polygons, rows, 2) and (n_polygons, rows).
    """
    A = np.empty((len(halfspaces), rows, 2))
    b = np.empty((len(halfspaces), rows))
    for i, (a_i, b_i) in enumerate(halfspaces):
        pad = rows - a_i.shape[0]
        A[i] = np.vstack([a_i, np.repeat(a_i[-1:], pad, axis=0)])
        b[i] = np.concatenate([b_i, np.repeat(b_i[-1:], pad)])
    return A, b


def distinct_directions(normals: np.ndarray, tol: float = 1e-9) -> np.ndarray:
    """The distinct rows of ``normals`` ((k, 2) unit vectors, equal within ``tol``), in order:
    each row that no earlier row equals within ``tol``."""
    n = np.asarray(normals, dtype=float)
    _, first = np.unique(n[:, 0] + 1j * n[:, 1], return_index=True)  # exact duplicates out
    u = n[np.sort(first)]
    same = (np.abs(u[:, None, 0] - u[None, :, 0]) <= tol) & (
        np.abs(u[:, None, 1] - u[None, :, 1]) <= tol
    )
    return u[~np.tril(same, k=-1).any(axis=1)]


def support_bounds(vertices: np.ndarray, directions: np.ndarray) -> np.ndarray:
    """Support function ``b_j = max_v d_j . v`` of a polygon in each direction [m].

    For a convex polygon whose own edge normals are among ``directions``, ``{p : D p <= b}`` is
    the polygon exactly: its own edges' rows are its half-planes, and every other row is a
    supporting line through a vertex, which cuts nothing off.
    """
    return np.max(np.asarray(vertices, dtype=float) @ np.asarray(directions).T, axis=0)


def _all_support_bounds(polygons, directions: np.ndarray) -> np.ndarray:
    """:func:`support_bounds` of every polygon (n_polygons, R), vectorised per vertex count."""
    out = np.empty((len(polygons), len(directions)))
    counts = np.array([len(v) for v in polygons])
    for c in np.unique(counts):
        which = np.flatnonzero(counts == c)
        v = np.array([polygons[i] for i in which], dtype=float)  # (P, c, 2)
        out[which] = np.max(v @ directions.T, axis=1)
    return out


def padded_zmp(reference: ZmpReference, tail: int) -> np.ndarray:
    """The reference's ZMP (n, 2) followed by ``tail`` copies of its final value: the reference a
    horizon reaching past the walk's end sees (the session's ``r`` of each tick, the dense QP's
    tabled gradient)."""
    z = np.asarray(reference.zmp, dtype=float)
    return np.vstack([z, np.repeat(z[-1:], tail, axis=0)])


def shift_period(src: np.ndarray, out: np.ndarray) -> None:
    """``out`` = ``src`` moved one period on along axis 0, its last period repeated (views of
    the callers' arrays, periods first)."""
    out[:-1] = src[1:]
    out[-1] = src[-1]


def shift_polygon_duals(mpc: np.ndarray, out: np.ndarray) -> None:
    """Polygon multipliers of the next solve: those of the N MPC samples ``mpc`` (N, R) shifted
    one period into ``out[:N]``; those of the first period's fine samples ``out[N:]`` zero."""
    N = mpc.shape[0]
    shift_period(mpc, out[:N])
    out[N:] = 0.0


class PolygonQP:
    """Base of both QP forms of one walk: the polygon rows of every constrained sample.

    Attributes:
        fixed: fixed-direction rows (else each polygon's own edges, padded).
        dirs: the fixed directions (R, 2), or None.
        polyA, polyb: rows per polygon, (n_polygons, R, 2) (a read-only broadcast of ``dirs``
            when fixed) and (n_polygons, R) [m].
        R: rows per constrained sample.
        axes: (R, 2), whether a row's normal can have a non-zero x, y component (the matrix's
            sparsity: fixed axis-aligned rows touch one axis only).
        offsets: the constrained samples ``k + offsets`` of a solve at ``k``, (N + m - 1,).
        support: the polygon index of each sample, padded past the end with the last.
    """

    def __init__(self, params: Params, s: MPCSetup, reference: ZmpReference) -> None:
        self.params, self.s = params, s
        N, m = params.horizon, s.m
        hs = polygons_halfspaces(reference.polygons)
        E = max(a.shape[0] for a, _ in hs)  # pad every polygon to E rows (repeat the last edge)
        dirs = distinct_directions(np.vstack([a for a, _ in hs]))
        self.fixed = len(dirs) <= 2 * E
        if self.fixed:
            self.dirs: np.ndarray | None = dirs
            self.polyb = _all_support_bounds(reference.polygons, dirs)
            self.polyA = np.broadcast_to(dirs, (len(hs), *dirs.shape))
            self.axes = dirs != 0.0
        else:
            self.dirs = None
            self.polyA, self.polyb = padded_halfspaces(hs, E)
            self.axes = np.ones((E, 2), dtype=bool)
        self.polyb = polygon_bounds(params, reference, self.polyb)  # the zmp_margin
        self.R = self.polyb.shape[1]
        self.offsets = np.concatenate([np.arange(1, N + 1) * m, np.arange(1, m)])
        sidx = np.asarray(reference.support_index, dtype=np.intp)
        self.support = np.concatenate([sidx, np.full(N * m + 1, sidx[-1])])

    def polygons(self, k: int) -> np.ndarray:
        """Polygon index (S,) of each constrained sample of the solve at ``k``."""
        return self.support[k + self.offsets]

    def condensed_rows(self, idx: np.ndarray) -> np.ndarray:
        """Dense polygon rows of the condensed QP, (S R, 2N), for the polygons ``idx`` (S,) of
        the samples: row ``(s, e)`` is ``a_e . (Zu[s] U_x, Zu[s] U_y)``."""
        a = self.dirs[None] if self.fixed else self.polyA[idx]  # (S or 1, R, 2)
        Zu = self.s.Zu
        return (a[:, :, :, None] * Zu[:, None, None, :]).reshape(Zu.shape[0] * self.R, -1)

    def condensed_bounds(self, idx: np.ndarray, X: np.ndarray, out: np.ndarray) -> None:
        """Upper bounds (S R,) of the condensed rows into ``out``: each row's polygon bound minus
        the free ZMP response ``Zx X`` (zero jerk) from the state X (3, 2) along its normal."""
        z = self.s.Zx @ X  # (S, 2)
        ub = out.reshape(-1, self.R)
        if self.fixed:
            np.subtract(self.polyb[idx], z @ self.dirs.T, out=ub)
        else:
            np.subtract(self.polyb[idx], np.einsum("sed,sd->se", self.polyA[idx], z), out=ub)

    def solve(self, k: int, X: np.ndarray, u_prev: np.ndarray, r: np.ndarray) -> np.ndarray:
        """First jerk (x, y) at sample ``k`` from state X (3, 2), last jerk, reference r (N, 2)."""
        raise NotImplementedError
