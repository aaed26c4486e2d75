"""Emulated sole force sensors and ZMP against PyBullet's contact forces and the CoM."""

from __future__ import annotations

import numpy as np
import pytest

from zmpbench.robots.hoap2 import HoapWorld, contact_zmp, foot_forces, params, sensor_zmp
from zmpbench.robots.hoap2.sensors import zmp_from_forces

# Standing still, the ZMP equals the CoM's ground projection up to the (small) residual motion.
COM_PROJECTION_TOL_M = 0.002


def test_zmp_from_forces() -> None:
    f = np.array([1.0, 3.0, 0.0])
    pos = np.array([[0.0, 0.0, 0.0], [1.0, 2.0, 0.0], [5.0, 5.0, 0.0]])
    np.testing.assert_allclose(zmp_from_forces(f, pos), [0.75, 1.5])
    assert np.isnan(zmp_from_forces(np.zeros(3), pos)).all()


def test_sensor_layout_inside_the_sole() -> None:
    """Pads at +-0.040 x, +-0.025 y from the sole centre, inside the V6 sole 0.098 x 0.063 m."""
    half = np.array(params.SOLE_SIZE_M) / 2
    for dx, dy in params.SENSOR_OFFSETS_M:
        assert abs(dx) + params.PAD_RADIUS_M < half[0] and abs(dy) + params.PAD_RADIUS_M < half[1]
    assert params.SENSOR_OFFSETS_M[0] == (0.040, 0.025)


@pytest.mark.parametrize(
    ("pose", "waist_deg"),
    [(params.stand_pose, 0.0), (params.walk_pose, 0.0), (params.walk_pose, 30.0)],
)
def test_double_stance_sensor_zmp(pose, waist_deg: float) -> None:  # noqa: ANN001
    q = pose()
    q["waist_pitch"] = np.radians(waist_deg)
    with HoapWorld() as w:
        w.reset_pose(q)
        w.step(1500)
        r = sensor_zmp(w)
        ref = contact_zmp(w)
        com = w.com()
        assert r.contact == {"R": True, "L": True}
        assert r.total_force == pytest.approx(w.total_mass * 9.81, rel=5e-3)
        assert np.abs(r.both - ref).max() < 1e-3
        assert np.abs(r.both - com[:2]).max() < COM_PROJECTION_TOL_M
        # each foot's own ZMP lies under that foot
        for foot, z in (("R", r.right), ("L", r.left)):
            sole = w.link_pose(f"{foot}LEGEE")[:3, 3]
            assert abs(z[1] - sole[1]) <= 0.025 + 1e-6
        f = foot_forces(w)
        assert f["R"].shape == (4,) and (f["R"] >= 0).all()
    if waist_deg:
        assert r.both[0] > 0.015  # the forward bend moved the ZMP forward of the 0.009 sole centre


def test_no_contact_gives_nan() -> None:
    with HoapWorld() as w:
        w.reset_pose(params.stand_pose())
        b = w.client.getBasePositionAndOrientation(w.robot)
        w.client.resetBasePositionAndOrientation(w.robot, (b[0][0], b[0][1], b[0][2] + 0.1), b[1])
        w.step(1)
        r = sensor_zmp(w)
        assert r.contact == {"R": False, "L": False}
        assert np.isnan(r.both).all() and np.isnan(r.right).all()
        assert np.isnan(contact_zmp(w)).all()


def test_sensors_read_terrain_blocks_too() -> None:
    """Standing on a stair tread (a terrain block, not the plane), the pads carry the whole weight
    and their ZMP equals the CoP of all contact points: the sensors see every ground body."""
    from zmpbench.terrain import get_terrain

    terrain = get_terrain("stairs_up")
    x = 0.475  # pelvis over the middle of the 2nd tread (0.425-0.55 m): the soles are fully on it
    with HoapWorld(terrain=terrain) as world:
        world.reset_pose(params.walk_pose(), (x, 0.0, 0.0), ground_height=terrain.height(x, 0.0))
        world.step(1000)
        forces = foot_forces(world)
        total = sum(float(f.sum()) for f in forces.values())
        assert total == pytest.approx(world.total_mass * 9.81, rel=0.02)
        np.testing.assert_allclose(sensor_zmp(world).both, contact_zmp(world), atol=1e-3)
        assert abs(sensor_zmp(world).both[0] - x) < 0.03
