"""In-hand refinement: ICP with the gripper cuboid filtered out inverts a known displacement."""

from __future__ import annotations

import numpy as np
import pytest
import trimesh
from scipy.spatial.transform import Rotation
from test_perceive_render import HEAD_CAMERA, intrinsics, look_at, pose, render_depth, spray_like_mesh, transformed

from core.errors import InvalidInput
from skills.refine.correction import applied_in_hand_pose, corrected_functional_grasp, corrected_object_pose
from skills.refine.in_hand import refine_in_hand
from skills.refine.params import InHandParams

W, H = 480, 270
# left_ee pointing down (z approach = -z world), closing along world x; so ee y = -y world.
T_WORLD_EE = np.array([[1.0, 0.0, 0.0, 0.50], [0.0, -1.0, 0.0, 0.20], [0.0, 0.0, -1.0, 1.10], [0, 0, 0, 1.0]])
# The object lies across the fingers: body axis (object z) along world -y, object y up, body middle at the ee.
T_WORLD_OBJECT_EXPECTED = pose([np.pi / 2, 0.0, 0.0], [0.50, 0.20 + 0.09, 1.10])


def _gripper_meshes() -> list[trimesh.Trimesh]:
    """Palm and three fingers around the tool point (ee frame as in config/robot/dualarm.urdf), in the world."""
    parts = []
    finger = [0.02, 0.026, 0.11]
    for extents, centre in (([0.15, 0.11, 0.05], [0.0, 0.0, -0.105]), (finger, [-0.046, 0.0, -0.025]),
                            (finger, [0.046, 0.032, -0.025]), (finger, [0.046, -0.032, -0.025])):
        box = trimesh.creation.box(extents=extents)
        box.apply_translation(centre)
        parts.append(transformed(box, T_WORLD_EE))
    return parts


def _capture(T_world_object: np.ndarray | None, seed: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    camera = look_at(HEAD_CAMERA[:3, 3], T_WORLD_OBJECT_EXPECTED[:3, 3])
    meshes = _gripper_meshes()
    if T_world_object is not None:
        meshes.append(transformed(spray_like_mesh(), T_world_object))
    K = intrinsics(W, H)
    depth, _ = render_depth(meshes, K, camera, W, H, noise_m=0.001, rng=np.random.default_rng(seed))
    return depth, K, camera


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_icp_inverts_a_known_in_hand_displacement(seed: int) -> None:
    rng = np.random.default_rng(seed)
    axis = rng.normal(size=3)
    delta = pose(np.radians(rng.uniform(3.0, 8.0)) * axis / np.linalg.norm(axis), rng.uniform(-0.012, 0.012, 3))
    T_actual = T_WORLD_OBJECT_EXPECTED @ delta
    depth, K, camera = _capture(T_actual, seed)
    res = refine_in_hand(depth, K, camera, T_WORLD_EE, T_WORLD_OBJECT_EXPECTED, spray_like_mesh(), InHandParams())
    assert res.found, res.reason
    assert np.linalg.norm(res.T_view[:3, 3] - delta[:3, 3]) < 0.002
    err = Rotation.from_matrix(res.T_view[:3, :3].T @ delta[:3, :3]).magnitude()
    assert np.degrees(err) < 1.0, res.reason
    np.testing.assert_allclose(corrected_object_pose(T_WORLD_OBJECT_EXPECTED, res.T_view), res.T_world_object)
    assert res.seconds["in_hand_pose_correction"] > 0 and res.n_points >= 100


def test_corrected_functional_grasp_follows_the_object() -> None:
    T_object_palm = pose([0.0, -np.pi / 2, 0.0], [0.11, 0.0, 0.17])
    T_view = pose([0.02, 0.1, -0.05], [0.01, 0.0, -0.02])
    T_world_object_star = pose([0.3, 0.2, 0.1], [0.4, 0.1, 1.2])  # at the handover configuration
    f_star = T_world_object_star @ T_object_palm
    f_prime = corrected_functional_grasp(f_star, T_world_object_star, T_view)
    np.testing.assert_allclose(f_prime, T_world_object_star @ T_view @ T_object_palm, atol=1e-12)


def test_empty_hand_is_refinement_failed() -> None:
    depth, K, camera = _capture(None, 0)
    res = refine_in_hand(depth, K, camera, T_WORLD_EE, T_WORLD_OBJECT_EXPECTED, spray_like_mesh(), InHandParams())
    assert not res.found and res.cause == "refinement_failed"
    np.testing.assert_allclose(res.T_view, np.eye(4))


def test_object_turned_far_in_the_hand_is_refinement_failed() -> None:
    T_actual = T_WORLD_OBJECT_EXPECTED @ pose([0.0, 0.0, np.radians(90.0)], [0.0, 0.0, 0.0])
    depth, K, camera = _capture(T_actual, 0)
    res = refine_in_hand(depth, K, camera, T_WORLD_EE, T_WORLD_OBJECT_EXPECTED, spray_like_mesh(), InHandParams())
    assert not res.found and res.cause == "refinement_failed", res.reason


@pytest.mark.parametrize("slip_deg", [-45.0, 40.0])
def test_object_slipped_about_the_closing_axis_is_found(slip_deg: float) -> None:
    """Gravity turns an object held by its sides about the fingers' closing axis: far past max_rotation_deg."""
    turn = np.eye(4)
    turn[:3, :3] = Rotation.from_rotvec(np.radians(slip_deg) * T_WORLD_EE[:3, 0]).as_matrix()
    turn[:3, 3] = T_WORLD_EE[:3, 3] - turn[:3, :3] @ T_WORLD_EE[:3, 3]  # about the axis through the tool point
    T_actual = turn @ T_WORLD_OBJECT_EXPECTED
    depth, K, camera = _capture(T_actual, 3)
    res = refine_in_hand(depth, K, camera, T_WORLD_EE, T_WORLD_OBJECT_EXPECTED, spray_like_mesh(), InHandParams())
    assert res.found, res.reason
    assert np.linalg.norm(res.T_world_object[:3, 3] - T_actual[:3, 3]) < 0.003
    err = Rotation.from_matrix(res.T_world_object[:3, :3].T @ T_actual[:3, :3]).magnitude()
    assert np.degrees(err) < 1.5 and abs(res.rotation_deg - abs(slip_deg)) < 1.5
    strict = refine_in_hand(depth, K, camera, T_WORLD_EE, T_WORLD_OBJECT_EXPECTED, spray_like_mesh(),
                            InHandParams(slip_start_deg=(), max_slip_deg=0.0))
    assert not strict.found  # without the slip starts and bound: turned too far


def test_object_tipped_past_the_first_round_is_found_by_the_wide_round() -> None:
    """Tipped 45 deg about an axis across the closing axis (the grasp pushed one end): beyond max_rotation_deg."""
    T_actual = T_WORLD_OBJECT_EXPECTED @ pose([0.0, np.radians(45.0), 0.0], [0.0, 0.0, 0.0])
    depth, K, camera = _capture(T_actual, 4)
    res = refine_in_hand(depth, K, camera, T_WORLD_EE, T_WORLD_OBJECT_EXPECTED, spray_like_mesh(), InHandParams())
    assert res.found, res.reason
    assert "wide search" in res.reason
    err = Rotation.from_matrix(res.T_world_object[:3, :3].T @ T_actual[:3, :3]).magnitude()
    assert np.degrees(err) < 2.0 and np.linalg.norm(res.T_world_object[:3, 3] - T_actual[:3, 3]) < 0.004
    narrow = refine_in_hand(depth, K, camera, T_WORLD_EE, T_WORLD_OBJECT_EXPECTED, spray_like_mesh(),
                            InHandParams(wide_max_rotation_deg=0.0))
    assert not narrow.found


def test_bad_pose_raises_invalid_input() -> None:
    depth, K, camera = _capture(None, 0)
    with pytest.raises(InvalidInput):
        refine_in_hand(depth, K, camera, np.eye(3), T_WORLD_OBJECT_EXPECTED, spray_like_mesh(), InHandParams())


def test_a_correction_within_the_measurement_error_keeps_the_expected_pose() -> None:
    """Below both bounds the grasp's estimate stands; past either one the measurement is taken."""
    expected, measured = np.eye(4), pose(np.radians(5.0) * np.array([1.0, 0.0, 0.0]), [0.004, 0.0, 0.0])
    p = InHandParams()
    kept, applied = applied_in_hand_pose(expected, measured, 5.0, 0.004, p.min_correction_deg, p.min_correction_m)
    assert not applied
    np.testing.assert_allclose(kept, expected)
    for rot, trans in ((8.0, 0.004), (5.0, 0.007)):
        taken, applied = applied_in_hand_pose(expected, measured, rot, trans, p.min_correction_deg, p.min_correction_m)
        assert applied
        np.testing.assert_allclose(taken, measured)
    _, applied = applied_in_hand_pose(expected, measured, 0.1, 0.0001, 0.0, 0.0)  # bounds 0: always corrected
    assert applied
    with pytest.raises(InvalidInput, match="min_correction_deg"):
        InHandParams(min_correction_deg=-1.0)
