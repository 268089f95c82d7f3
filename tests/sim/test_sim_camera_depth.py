"""Head camera: K reprojects rendered points, plane depth follows the Kinect v2 noise model, seeded."""

from __future__ import annotations

from collections.abc import Iterator

import numpy as np
import pybullet as pb
import pytest

from sim.camera import HeadCamera
from sim.depth_noise import KinectNoiseParams, axial_sigma_m
from sim.world import SimWorld

ORIGIN = np.array([6.0, 6.0, 1.0])  # far from the robot and the table


@pytest.fixture(scope="module")
def world() -> Iterator[SimWorld]:
    with SimWorld() as w:
        yield w


def _camera_looking_along_x(position: np.ndarray) -> np.ndarray:
    """T_world_camera: optical z along world +x, x along world -y, y along world -z."""
    T = np.eye(4)
    T[:3, :3] = np.column_stack([[0.0, -1.0, 0.0], [0.0, 0.0, -1.0], [1.0, 0.0, 0.0]])
    T[:3, 3] = position
    return T


def _wall(w: SimWorld, distance_m: float, tilt_deg: float = 0.0) -> int:
    half = [0.005, 3.0, 3.0]
    col = pb.createCollisionShape(pb.GEOM_BOX, halfExtents=half, physicsClientId=w.client)
    vis = pb.createVisualShape(pb.GEOM_BOX, halfExtents=half, rgbaColor=[0.7, 0.7, 0.7, 1], physicsClientId=w.client)
    quat = pb.getQuaternionFromEuler([0.0, 0.0, np.radians(tilt_deg)])
    centre = ORIGIN + [distance_m + 0.005, 0.0, 0.0]
    return int(pb.createMultiBody(0.0, col, vis, basePosition=centre.tolist(), baseOrientation=quat,
                                  physicsClientId=w.client))


def test_projection_matches_K_for_rendered_markers(world: SimWorld) -> None:
    cam = HeadCamera(world.client, world.config.camera)
    T_wc = world.robot.link_pose("head_camera_optical")
    points = [np.array(p) for p in ([0.5, 0.0, 0.80], [0.6, 0.3, 0.78], [0.45, -0.25, 0.9])]
    ids = []
    for p in points:
        vis = pb.createVisualShape(pb.GEOM_SPHERE, radius=0.01, rgbaColor=[1, 0, 0, 1], physicsClientId=world.client)
        ids.append(pb.createMultiBody(0.0, -1, vis, basePosition=p.tolist(), physicsClientId=world.client))
    res = cam.render(T_wc, None)
    for p, body in zip(points, ids, strict=True):
        v, u = np.nonzero(res.segmentation == body)
        p_cam = np.linalg.inv(T_wc) @ np.r_[p, 1.0]
        uv = (cam.K @ p_cam[:3])[:2] / p_cam[2]
        assert np.abs(uv - [u.mean(), v.mean()]).max() < 0.5  # px
        assert res.depth_true[v, u].min() == pytest.approx(p_cam[2] - 0.01, abs=2e-3)
        pb.removeBody(body, physicsClientId=world.client)


@pytest.mark.parametrize("distance_m", [1.0, 2.0])
def test_plane_depth_matches_noise_model(world: SimWorld, distance_m: float) -> None:
    wall = _wall(world, distance_m)
    cam = HeadCamera(world.client, world.config.camera)
    res = cam.render(_camera_looking_along_x(ORIGIN), np.random.default_rng(0))
    pb.removeBody(wall, physicsClientId=world.client)
    h, w = res.depth.shape
    patch = res.depth[h // 2 - 50:h // 2 + 50, w // 2 - 50:w // 2 + 50].astype(float)
    true_patch = res.depth_true[h // 2 - 50:h // 2 + 50, w // 2 - 50:w // 2 + 50]
    assert np.abs(true_patch - distance_m).max() < 1e-3  # the linearised z-buffer itself
    valid = patch[patch > 0]
    assert valid.size > 0.99 * patch.size
    sigma = float(axial_sigma_m(np.array(distance_m), np.array(0.0), KinectNoiseParams()))
    assert abs(valid.mean() - distance_m) < 5 * sigma / np.sqrt(valid.size) + 3e-4
    assert valid.std() == pytest.approx(sigma, rel=0.1)


def test_grazing_plane_loses_depth_and_tilt_raises_noise(world: SimWorld) -> None:
    cam = HeadCamera(world.client, world.config.camera)
    stds, valid_fraction = [], []
    for tilt in (0.0, 60.0, 86.0):
        wall = _wall(world, 1.5, tilt)
        res = cam.render(_camera_looking_along_x(ORIGIN), np.random.default_rng(1))
        pb.removeBody(wall, physicsClientId=world.client)
        h, w = res.depth.shape
        patch = res.depth[h // 2 - 20:h // 2 + 20, w // 2 - 20:w // 2 + 20].astype(float)
        truth = res.depth_true[h // 2 - 20:h // 2 + 20, w // 2 - 20:w // 2 + 20].astype(float)
        ok = (patch > 0) & (truth > 0)
        valid_fraction.append(ok.mean())
        stds.append(float(np.std((patch - truth)[ok])) if ok.sum() > 10 else np.inf)
    assert valid_fraction[0] > 0.99 and valid_fraction[1] > 0.9
    assert valid_fraction[2] < 0.05  # beyond 80 deg incidence the Kinect returns nothing
    assert stds[1] > stds[0]


def test_noise_is_reproducible_for_a_seed(world: SimWorld) -> None:
    wall = _wall(world, 1.2, 30.0)
    cam = HeadCamera(world.client, world.config.camera)
    T = _camera_looking_along_x(ORIGIN)
    a = cam.render(T, np.random.default_rng(5)).depth
    b = cam.render(T, np.random.default_rng(5)).depth
    c = cam.render(T, np.random.default_rng(6)).depth
    pb.removeBody(wall, physicsClientId=world.client)
    assert np.array_equal(a, b)
    assert not np.array_equal(a, c)
