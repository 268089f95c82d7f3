"""Scaled rigid registration recovers a known per-axis scaling and pose from a noisy partial view."""

from __future__ import annotations

import numpy as np
import pytest
import trimesh
from scipy.spatial.transform import Rotation
from test_perceive_render import (
    FUNCTIONAL_POINT,
    HEAD_CAMERA,
    intrinsics,
    lying_pose,
    pose,
    render_depth,
    spray_like_mesh,
    table_meshes,
    transformed,
)

from core.errors import InvalidInput
from skills.perceive.cloud import depth_to_world
from skills.register.params import ScaledRigidParams
from skills.register.scaled_rigid import register_scaled_rigid

W, H = 480, 270
TRUE_SCALE = np.array([1.1, 0.9, 1.05])
T_OBJECT_PALM = pose([0.0, -np.pi / 2, 0.0], [0.11, 0.0, 0.17])  # a palm pose beside the trigger


def _partial_view(mesh: trimesh.Trimesh, T_world_object: np.ndarray, seed: int) -> np.ndarray:
    """The object's points of a noisy ray-cast depth image (the render's hit ids stand in for a mask)."""
    K = intrinsics(W, H)
    depth, geometry = render_depth([transformed(mesh, T_world_object), *table_meshes(with_floor=False)], K,
                                   HEAD_CAMERA, W, H, noise_m=0.001, rng=np.random.default_rng(seed))
    points, pixel_index = depth_to_world(depth, K, HEAD_CAMERA)
    return points[geometry.reshape(-1)[pixel_index] == 0]


def _scaled(mesh: trimesh.Trimesh, s: np.ndarray) -> trimesh.Trimesh:
    out = mesh.copy()
    out.vertices = np.asarray(mesh.vertices) * s
    return out


def test_registration_recovers_known_per_axis_scale_and_pose() -> None:
    canonical = spray_like_mesh()
    instance = _scaled(canonical, TRUE_SCALE)
    T_true = lying_pose(instance, 20.0)
    points = _partial_view(instance, T_true, seed=3)
    T_init = T_true @ pose([0.03, -0.05, 0.06], [0.008, -0.006, 0.004])  # ~4.5 deg, ~1.1 cm off
    plane = np.array([0.0, 0.0, 1.0, -0.75])
    reg = register_scaled_rigid(points, T_init, canonical, T_OBJECT_PALM, FUNCTIONAL_POINT, ScaledRigidParams(),
                                viewpoint_world=HEAD_CAMERA[:3, 3], table_plane=plane)
    assert reg.found, reg.reason
    np.testing.assert_allclose(reg.scale, TRUE_SCALE, rtol=0.03)
    assert np.linalg.norm(reg.T_world_object[:3, 3] - T_true[:3, 3]) < 0.004
    angle = Rotation.from_matrix(reg.T_world_object[:3, :3].T @ T_true[:3, :3]).magnitude()
    assert np.degrees(angle) < 2.0
    fp_true = T_true[:3, :3] @ (TRUE_SCALE * FUNCTIONAL_POINT) + T_true[:3, 3]
    assert np.linalg.norm(reg.functional_point_world - fp_true) < 0.004
    R_palm = reg.T_world_palm_functional[:3, :3]
    np.testing.assert_allclose(R_palm.T @ R_palm, np.eye(3), atol=1e-9)
    # the hand is rigid: the palm keeps its canonical offset from the (warped) functional point
    np.testing.assert_allclose(reg.T_world_palm_functional[:3, 3] - reg.functional_point_world,
                               reg.T_world_object[:3, :3] @ (T_OBJECT_PALM[:3, 3] - FUNCTIONAL_POINT), atol=1e-9)
    np.testing.assert_allclose(reg.warp(FUNCTIONAL_POINT[None])[0], reg.functional_point_world)
    assert reg.residual_m < 0.003 and reg.seconds["mesh_registration"] > 0
    assert reg.latent is None and reg.method == "scaled_rigid"
    back = reg.mesh_in_object_frame()
    np.testing.assert_allclose(back.vertices, np.asarray(canonical.vertices) * reg.scale, atol=1e-9)


def test_gross_misfit_is_registration_diverged() -> None:
    canonical = spray_like_mesh()
    other = trimesh.creation.box(extents=[0.30, 0.22, 0.12])  # a flat box, nothing like a bottle
    T_box = pose([0.0, 0.0, 0.3], [0.6, 0.0, 0.81])
    points = _partial_view(other, T_box, seed=4)
    T_init = lying_pose(canonical, 0.0, xy=(0.6, 0.0))
    T_init[2, 3] += 0.05  # the model's top near the box's top: the optimiser has correspondences to work on
    reg = register_scaled_rigid(points, T_init, canonical, T_OBJECT_PALM, FUNCTIONAL_POINT, ScaledRigidParams(),
                                viewpoint_world=HEAD_CAMERA[:3, 3], table_plane=np.array([0.0, 0.0, 1.0, -0.75]))
    assert not reg.found and reg.cause == "registration_diverged", reg.reason
    assert reg.residual_m > 0.015 and reg.score < 0.5, reg.reason


def test_bad_inputs_raise_invalid_input() -> None:
    with pytest.raises(InvalidInput):
        register_scaled_rigid(np.zeros((3, 3)), np.eye(4), spray_like_mesh(), np.eye(4), FUNCTIONAL_POINT,
                              ScaledRigidParams())
    with pytest.raises(InvalidInput):
        ScaledRigidParams(scale_min=1.2)
