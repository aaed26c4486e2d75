"""The feet of a walk: where each sole is at every time (:class:`FeetPlanning`).

A foot rests at its footstep; during single support ``j`` the swing foot follows
:mod:`zmpbench.sim.swing`, computed in the step's T frame. On uneven terrain a swing that is not
level travels over a window of the swing under a clearance bump grown until the sole clears the
terrain, a swing up pitches heel-off about the front pads and rises early, a swing down keeps a
toe-down pitch. Each rule, with its measured reasons:

* **Swing foot** (:func:`zmpbench.sim.swing.terrain_swing_positions`, :attr:`swing_shapes`): a
  swing that is not level (different heights or tilts at its ends, or terrain under its path
  above the lift-off height) travels from lift-off to landing over ``[w0, 1 - w1]`` of the swing
  only, under a clearance bump ``h (1 - cos 2 pi u) / 2`` spanning the whole swing. ``w0 =
  swing_window[0]`` (0.1) if the sole's path crosses an edge up (a riser ahead: the foot rises
  before travelling), ``w1 = swing_window[1]`` (0.2) if it crosses an edge down (the foot comes
  down almost vertically). Why these numbers: with a 20 mm bump, 30 mm / 125 mm stairs up leave
  the toe 17 mm below the riser's edge without the first window; 15 mm / 100 mm stairs down leave
  the heel 9 mm above a 15 mm edge with 0.1 and 21 mm with 0.2; a longer first window keeps the
  rear foot back while the CoM moves on, and its ankle passes -60 deg. The bump ``h`` starts at
  ``swing_height`` and grows by 5 mm until the sole's lowest point stays at least half the
  nominal bump above the terrain over phases 0.1-0.9. Ankle roll and pitch go sinusoidally (over
  the travel) from lift-off to the landing footstep's (the terrain's gradient there). A level
  swing is exactly the flat-ground raised cosine.
* **Swing up: heel-off and early rise** (a swing landing higher than it lifts off: stairs up,
  upslopes). Without them the rear leg runs out of range on 30 mm / 125 mm stairs and the 15 deg
  upslope (over the whole walk, limits ignored: ankle pitch -77 deg against -60, hip pitch -87
  against -81, ankle roll 27 against 24, reach 2.5 mm short), because the rear foot rises
  *behind* the hip with its sole level (or toe up, on a slope) and the swing leg folds under a
  clearance bump grown to 60-85 mm. So, as human climbers do:

  - the foot pitches toe-down about its front pads (:func:`swing.pitch_about`, the pads stay
    put), heel up, by a C1 bump (:func:`swing.toe_off_bump`) that starts ``heel_off_share``
    (0.1) of the swing's duration *before lift-off* (in the double support, when the ZMP is
    already on the front foot), peaks at ``swing_toe_peak`` (0.28) of the swing with the sole
    ``swing_toe_pitch_deg`` (28 deg) toe-down from the horizontal, and is gone by
    ``swing_toe_end`` (0.7), before the landing orientation is approached;
  - the vertical travel is done by ``swing_rise_end`` (0.45) of the swing
    (:func:`swing.terrain_swing_positions`), so the clearance bump stays at ``swing_height``;
  - the CoM rises ``swing_up_com_lift`` (15 mm) more during the single support, ``sin^2`` over
    it (:func:`zmpbench.sim.com_height.com_height_schedule`), so the swing leg folds less.

  Why these numbers: without the CoM lift, 28 deg at a 0.28 peak is the only toe pitch that
  leaves every joint in range over whole walks of the stairs up, the 15 deg upslope and the
  transition, by 0.06-0.1 deg on the swing leg's ankle roll (24 deg: the sole pitched toe-down
  under a folded leg leaning sideways over the stance foot), and a transition of 0.15 m slopes
  still fails by 1.4 deg; 30 deg at 0.25 leaves the ankle pitch 0.6 deg short on the stairs,
  26 deg at 0.25 the ankle roll on the slopes. A CoM lift of 10 mm leaves every joint of those
  walks, of 7.5 mm rough tiles and of the downward terrains 0.57 deg or more in range, 15 mm
  1.1 deg or more on the swings up (more does not help: the stance legs limit then). Measured
  walks are in ``docs/terrain.md``.
* **Swing down** keeps the sole's toe-down pitch of 10 deg (:data:`DOWN_SWING_TOE_PITCH_DEG`)
  times :func:`swing.toe_off_bump` (peak at 30 % of the swing, zero at both ends, about the
  sole centre):
  the rear foot leaving a higher tread or a slope passes -60 deg otherwise. Its CoM rises
  ``swing_down_com_lift`` (5 mm) more over the single support, ``sin^2`` like a swing up's:
  the stance hip then leans less for the same lateral sway. Without it the MPC's wider sway
  takes the left hip roll to -15.006 deg (limit -15) on the 15 deg downslope; with 5 mm every
  generator keeps 0.2 deg or more there (the convolution sum 0.9 deg, from 0.57), with 10 mm
  the stance leg's reach comes within 0.4 mm.

:class:`FeetPlanning` is the part of the
:class:`~zmpbench.sim.controller.WalkingController` that does this; it reads the controller's
plan, phase times, segment frames, terrain and swing settings.
"""

from __future__ import annotations

import math

import numpy as np

from zmpbench.errors import ParameterError
from zmpbench.frames import Frame, matrix_rpy
from zmpbench.sim import swing

FEET = ("left", "right")
#: Toe-down pitch added to a swing down or across at 30 % of the swing [deg] (module docstring).
DOWN_SWING_TOE_PITCH_DEG = 10.0
#: Swing phase at which that pitch peaks.
DOWN_SWING_TOE_PEAK = 0.3
#: Most the controller raises a swing's clearance bump above ``swing_height`` [m].
MAX_EXTRA_SWING_M = 0.1
#: A rise of the terrain under the sole's path by more than this between samples 2 mm apart
#: counts as an edge [m] (a slope would need 26 deg).
EDGE_STEP_M = 0.001


def rpy_matrices(rpy: np.ndarray) -> np.ndarray:
    """Vectorised ``Rz(yaw) Ry(pitch) Rx(roll)`` for rows (roll, pitch, yaw), shape (n, 3, 3)."""
    r, p, y = np.asarray(rpy, dtype=float).T
    cr, sr, cp, sp, cy, sy = np.cos(r), np.sin(r), np.cos(p), np.sin(p), np.cos(y), np.sin(y)
    out = np.empty((r.size, 3, 3))
    out[:, 0, 0] = cy * cp
    out[:, 0, 1] = cy * sp * sr - sy * cr
    out[:, 0, 2] = cy * sp * cr + sy * sr
    out[:, 1, 0] = sy * cp
    out[:, 1, 1] = sy * sp * sr + cy * cr
    out[:, 1, 2] = sy * sp * cr - cy * sr
    out[:, 2, 0] = -sp
    out[:, 2, 1] = cp * sr
    out[:, 2, 2] = cp * cr
    return out


def _rpy(f) -> np.ndarray:
    return rpy_matrices(np.array([[f.roll, f.pitch, f.yaw]]))[0]


class FeetPlanning:
    """Sole poses over the walk (module docstring); mixed into the walking controller, whose
    ``plan``, ``phase_times``, ``segment_frames()``, ``terrain``, ``swing_height``,
    ``swing_window``, ``swing_toe_*``, ``heel_off_share``, ``swing_rise_end`` and ``toe_pivot``
    it reads."""

    @property
    def swing_shapes(self) -> list[tuple[float, tuple[float, float] | None]]:
        """Per swing: its clearance bump height [m] and its travel windows (None: the level
        raised-cosine swing of :func:`swing.swing_positions`, bump ``swing_height``).

        With a terrain, a swing whose path crosses an edge up gets ``swing_window[0]``, an edge
        down ``swing_window[1]`` (an edge: the highest terrain under the sole rises or falls by
        more than ``EDGE_STEP_M`` between path samples 2 mm apart); the bump starts at
        ``swing_height`` and grows by 5 mm until the sole's lowest point stays at least half the
        nominal bump ``swing_height * c(u)`` above the terrain for ``u`` in [0.1, 0.9]
        (:meth:`swing_clearance`), at most by ``MAX_EXTRA_SWING_M``.
        """
        cached = getattr(self, "_swing_shapes", None)
        if cached is not None:
            return cached
        fs = self.plan.footsteps
        out: list[tuple[float, tuple[float, float] | None]] = []
        self._swing_shapes = out
        for j in range(self.plan.n_swings):
            src, dst = fs[j], fs[j + 2]
            z0, z1 = src.position[2], dst.position[2]
            level = abs(z1 - z0) < 1e-9 and abs(src.pitch) + abs(src.roll) < 1e-12
            up = down = False
            if self.terrain is not None:
                profile = self._profile_under_path(src, dst)
                d = np.diff(profile)
                up, down = bool(np.any(d > EDGE_STEP_M)), bool(np.any(d < -EDGE_STEP_M))
                level = level and not (up or down) and float(np.nanmax(profile)) <= z0 + 1e-9
            windows = (self.swing_window[0] if up else 0.0, self.swing_window[1] if down else 0.0)
            out.append((self.swing_height, None if level else windows))
            if self.terrain is None or level:
                continue
            h = self.swing_height
            while h < self.swing_height + MAX_EXTRA_SWING_M - 1e-12:
                out[j] = (h, windows)
                u, margin = self.swing_clearance(j)
                need = 0.5 * self.swing_height * swing.clearance(u)[0]
                if np.all(margin >= need - 1e-12):
                    break
                h += 0.005
            out[j] = (h, windows)
        return out

    def swing_clearance(self, j: int, n: int = 81) -> tuple[np.ndarray, np.ndarray]:
        """Phases ``u`` (in [0.1, 0.9]) and the lowest sole point's height above the terrain [m]
        at each, for swing ``j`` (sole sampled on an 11 x 3 grid, the pads' radius ignored)."""
        u = np.linspace(0.1, 0.9, n)
        pos, rot = self._swing_pose(j, u)
        shape = self.plan.foot_shape
        gx, gy = np.meshgrid(
            np.linspace(-shape.length / 2, shape.length / 2, 11),
            np.linspace(-shape.width / 2, shape.width / 2, 3),
        )
        local = np.column_stack([gx.ravel(), gy.ravel(), np.zeros(gx.size)])
        pts = pos[:, None, :] + np.einsum("nij,mj->nmi", rot, local)
        ground = self.terrain.height(pts[..., 0], pts[..., 1])
        return u, np.nanmin(pts[..., 2] - ground, axis=1)

    def _check_heel_off(self) -> None:
        """The heel-off of every swing up must fit in the double support before its lift-off."""
        b = self.phase_times
        for j in range(self.plan.n_swings):
            if not self.is_swing_up(j):
                continue
            dsp, ssp = float(b[2 * j + 2] - b[2 * j + 1]), float(b[2 * j + 3] - b[2 * j + 2])
            if self.heel_off_share * ssp > dsp + 1e-9:
                raise ParameterError(
                    "heel_off_share", self.heel_off_share,
                    f"<= {dsp / ssp:.4f} (swing {j}'s double support, {dsp:.4f} s, over its "
                    f"single support, {ssp:.4f} s): the heel-off must fit in the double support",
                )  # fmt: skip

    def is_swing_up(self, j: int) -> bool:
        """Whether swing ``j`` lands higher than it lifts off (module docstring: heel-off)."""
        fs = self.plan.footsteps
        return fs[j + 2].position[2] > fs[j].position[2] + 1e-9

    def _swing_angles_t(self, j: int) -> tuple[Frame, np.ndarray, np.ndarray]:
        """Swing ``j``'s frame T and its lift-off and landing (roll, pitch, yaw) in T."""
        fs = self.plan.footsteps
        src, dst = fs[j], fs[j + 2]
        frame = self.segment_frames()[j][2]
        a0 = np.array(matrix_rpy(frame.rotation_from_world(_rpy(src))))
        a1 = np.array(matrix_rpy(frame.rotation_from_world(_rpy(dst))))
        a1[2] = a0[2] + math.remainder(a1[2] - a0[2], 2 * math.pi)
        return frame, a0, a1

    def toe_off_amplitude(self, j: int) -> float:
        """Toe-down pitch [rad] swing up ``j`` adds at its peak: ``swing_toe_pitch_deg`` from the
        horizontal, less the sole's own pitch there (toe-up on an upslope: more); >= 0."""
        _, a0, a1 = self._swing_angles_t(j)
        window = self.swing_shapes[j][1] or (0.0, 0.0)
        v = (self.swing_toe_peak - window[0]) / (1.0 - window[0] - window[1])
        s, _ = swing.raised_cosine(min(1.0, max(0.0, v)))
        nominal = a0[1] + (a1[1] - a0[1]) * float(s[0])
        return max(0.0, self.swing_toe_pitch - nominal)

    def toe_off_profile(self, j: int, u: np.ndarray) -> np.ndarray:
        """Toe-down pitch [rad] of swing up ``j`` at swing phases ``u`` (negative: before
        lift-off, the heel-off in the double support)."""
        bump = swing.toe_off_bump(u, -self.heel_off_share, self.swing_toe_peak, self.swing_toe_end)
        return self.toe_off_amplitude(j) * bump

    def _swing_ends(self, j: int) -> tuple[Frame, np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """Swing ``j``'s frame T, lift-off and landing angles in T, lift-off and landing
        positions in T (what :meth:`_swing_pose` starts from)."""
        fs = self.plan.footsteps
        src, dst = fs[j], fs[j + 2]
        frame, a0, a1 = self._swing_angles_t(j)
        p0 = frame.from_world(np.asarray(src.position))
        p1 = frame.from_world(np.asarray(dst.position))
        return frame, a0, a1, p0, p1

    def _swing_pose(
        self, j: int, u: np.ndarray, ends: tuple | None = None, toe_amplitude: float | None = None
    ) -> tuple[np.ndarray, np.ndarray]:
        """World sole-centre positions (n, 3) and rotations (n, 3, 3) of swing ``j`` at phases
        ``u``, computed in the step's T frame (module docstring). ``ends``: its
        :meth:`_swing_ends` and ``toe_amplitude`` its :meth:`toe_off_amplitude`, if known."""
        frame, a0, a1, p0, p1 = self._swing_ends(j) if ends is None else ends
        h, window = self.swing_shapes[j]
        if window is None:
            path = swing.swing_positions(p0, p1, h, u)
            ang = swing.swing_angles(a0, a1, u)
            return frame.to_world(path), frame.rotation @ rpy_matrices(ang)
        uu = np.atleast_1d(np.asarray(u, dtype=float))
        v = np.clip((uu - window[0]) / (1.0 - window[0] - window[1]), 0.0, 1.0)
        ang = swing.swing_angles(a0, a1, v)
        if self.is_swing_up(j):
            path = swing.terrain_swing_positions(p0, p1, h, uu, window, self.swing_rise_end)
            if toe_amplitude is None:
                toe = self.toe_off_profile(j, uu)
            else:  # toe_off_profile's product, its amplitude known
                bump = swing.toe_off_bump(
                    uu, -self.heel_off_share, self.swing_toe_peak, self.swing_toe_end
                )
                toe = toe_amplitude * bump
            path, rot = swing.pitch_about(path, rpy_matrices(ang), toe, self.toe_pivot)
            return frame.to_world(path), frame.rotation @ rot
        path = swing.terrain_swing_positions(p0, p1, h, uu, window)
        bump = swing.toe_off_bump(uu, 0.0, DOWN_SWING_TOE_PEAK, 1.0)
        ang[:, 1] += math.radians(DOWN_SWING_TOE_PITCH_DEG) * bump
        return frame.to_world(path), frame.rotation @ rpy_matrices(ang)

    def _profile_under_path(self, src, dst) -> np.ndarray:
        """Highest terrain point [m] under the sole at each sample (2 mm apart) of the straight
        horizontal path from ``src`` to ``dst``."""
        shape = self.plan.foot_shape
        hl, hw = shape.length / 2.0, shape.width / 2.0
        a, b = np.asarray(src.position[:2]), np.asarray(dst.position[:2])
        n = max(2, int(np.linalg.norm(b - a) / 0.002) + 1)
        s = np.linspace(0.0, 1.0, n)
        yaw = src.yaw + (dst.yaw - src.yaw) * s
        gx, gy = np.meshgrid(np.linspace(-hl, hl, 50), np.linspace(-hw, hw, 5))
        gx, gy = gx.ravel(), gy.ravel()
        cx = a[0] + (b[0] - a[0]) * s
        cy = a[1] + (b[1] - a[1]) * s
        px = cx[:, None] + np.cos(yaw)[:, None] * gx - np.sin(yaw)[:, None] * gy
        py = cy[:, None] + np.sin(yaw)[:, None] * gx + np.cos(yaw)[:, None] * gy
        return np.nanmax(self.terrain.height(px, py), axis=1)

    def feet_poses(self, t: np.ndarray) -> dict[str, tuple[np.ndarray, np.ndarray]]:
        """Sole-centre positions (n, 3) [m] and rotations (n, 3, 3) of each foot at times ``t``."""
        t = np.asarray(t, dtype=float)
        fs = self.plan.footsteps
        b = self.phase_times
        out: dict[str, tuple[np.ndarray, np.ndarray]] = {}
        for foot in FEET:
            first = next(i for i in (0, 1) if fs[i].foot == foot)
            pos = np.tile(np.asarray(fs[first].position), (t.size, 1))
            rpy = np.tile([fs[first].roll, fs[first].pitch, fs[first].yaw], (t.size, 1))
            rot = rpy_matrices(rpy)
            for j in range(self.plan.n_swings):
                dst = fs[j + 2]
                if dst.foot != foot:
                    continue
                t_lift, t_land = float(b[2 * j + 2]), float(b[2 * j + 3])
                after = t >= t_land
                pos[after] = dst.position
                rot[after] = rpy_matrices(np.array([[dst.roll, dst.pitch, dst.yaw]]))[0]
                u_all = (t - t_lift) / (t_land - t_lift)
                heel = (u_all >= -self.heel_off_share) & (t < t_lift)
                if self.heel_off_share > 0 and self.is_swing_up(j) and np.any(heel):
                    # the heel-off: the foot still at its footstep, pitched about its front pads
                    pos[heel], rot[heel] = swing.pitch_about(
                        pos[heel], rot[heel], self.toe_off_profile(j, u_all[heel]),
                        self.toe_pivot,
                    )  # fmt: skip
                during = (t >= t_lift) & (t < t_land)
                if not np.any(during):
                    continue
                pos[during], rot[during] = self._swing_pose(j, u_all[during])
            out[foot] = (pos, rot)
        return out

    def foot_pose_at(self, foot: str, t: float) -> tuple[np.ndarray, np.ndarray]:
        """``feet_poses(np.array([t]))[foot]``, bit for bit (position (1, 3), rotation
        (1, 3, 3)), for the estimator's one sole at one time (:meth:`sole_pose`, at every 5 ms
        knot): the same operations on the same one-row arrays for the swings whose rules change
        the pose at ``t``, and what does not depend on ``t`` (the rest poses, each swing's ends
        and toe-off amplitude) computed once per plan."""
        tt = np.array([float(t)])
        t = float(tt[0])
        consts = self._foot_constants()
        pos, rot = consts["rest"][foot]
        share = self.heel_off_share
        for j, t_lift, t_land, up in consts["swings"][foot]:
            if t >= t_land:
                pos, rot = consts["landed"][j]
                continue
            heel = share > 0 and up and t < t_lift
            if not (heel or t_lift <= t):
                continue
            u = (tt - t_lift) / (t_land - t_lift)
            if heel and u[0] >= -share:  # the heel-off (feet_poses)
                toe = consts["toe"][j] * swing.toe_off_bump(
                    u, -share, self.swing_toe_peak, self.swing_toe_end
                )
                pos, rot = swing.pitch_about(pos, rot, toe, self.toe_pivot)
            if t_lift <= t:
                pos, rot = self._swing_pose(j, u, consts["ends"][j], consts["toe"][j])
        return pos.copy(), rot.copy()

    def _foot_constants(self) -> dict:
        """:meth:`foot_pose_at`'s poses and swing data that do not depend on the time, for the
        current plan and segment frames."""
        self.segment_frames()  # fills _segments, the frames of the current plan
        segments = self._segments
        cached = getattr(self, "_foot_cache", None)
        if cached is not None and cached[0] is self.plan and cached[1] is segments:
            return cached[2]
        fs = self.plan.footsteps
        b = self.phase_times
        rest, swings = {}, {}
        for foot in FEET:
            first = fs[next(i for i in (0, 1) if fs[i].foot == foot)]
            pos = np.tile(np.asarray(first.position), (1, 1))
            rest[foot] = (pos, rpy_matrices(np.tile([first.roll, first.pitch, first.yaw], (1, 1))))
            swings[foot] = [
                (j, float(b[2 * j + 2]), float(b[2 * j + 3]), self.is_swing_up(j))
                for j in range(self.plan.n_swings)
                if fs[j + 2].foot == foot
            ]
        landed, ends, toe = {}, {}, {}
        for j in range(self.plan.n_swings):
            dst = fs[j + 2]
            pos = np.empty((1, 3))
            rot = np.empty((1, 3, 3))
            pos[0] = dst.position
            rot[0] = rpy_matrices(np.array([[dst.roll, dst.pitch, dst.yaw]]))[0]
            landed[j] = (pos, rot)
            ends[j] = self._swing_ends(j)
            toe[j] = self.toe_off_amplitude(j) if self.is_swing_up(j) else None
        out = {"rest": rest, "swings": swings, "landed": landed, "ends": ends, "toe": toe}
        self._foot_cache = (self.plan, segments, out)
        return out
