"""Geometric perception on ray-cast depth images of a known scene (seeded noise, no ground truth fed in)."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.spatial.transform import Rotation
from test_perceive_render import (
    HEAD_CAMERA,
    intrinsics,
    lying_pose,
    render_depth,
    spray_like_mesh,
    table_meshes,
    transformed,
)

from core.errors import InvalidInput
from skills.perceive.geometric import perceive_geometric
from skills.perceive.params import PerceiveParams, extent_range_from_mesh

W, H = 480, 270


def _params() -> PerceiveParams:
    lo, hi = extent_range_from_mesh(spray_like_mesh().extents)
    return PerceiveParams(category="spray_bottle", extent_min_m=lo, extent_max_m=hi)


def _pose_error(T_est: np.ndarray, T_true: np.ndarray) -> tuple[float, float]:
    dt = float(np.linalg.norm(T_est[:3, 3] - T_true[:3, 3]))
    dr = float(np.degrees(Rotation.from_matrix(T_est[:3, :3].T @ T_true[:3, :3]).magnitude()))
    return dt, dr


@pytest.mark.parametrize("yaw_deg", [-45.0, 0.0, 30.0])
def test_perceive_finds_lying_object_on_table_within_1cm_10deg(yaw_deg: float) -> None:
    mesh = spray_like_mesh()
    T_true = lying_pose(mesh, yaw_deg)
    K = intrinsics(W, H)
    rng = np.random.default_rng(7)
    depth, geometry = render_depth([transformed(mesh, T_true), *table_meshes()], K, HEAD_CAMERA, W, H,
                                   noise_m=0.001, rng=rng)
    obs = perceive_geometric(depth, K, HEAD_CAMERA, mesh, _params())
    assert obs.found, obs.reason
    dt, dr = _pose_error(obs.T_world_object, T_true)
    assert dt < 0.01 and dr < 10.0, (dt, dr, obs.reason)
    truth = geometry == 0
    iou = np.count_nonzero(obs.mask & truth) / np.count_nonzero(obs.mask | truth)
    assert iou > 0.8, iou
    assert obs.seconds["segmentation"] > 0 and obs.seconds["pose_estimation_icp"] > 0


def test_empty_table_is_perception_no_object() -> None:
    K = intrinsics(W, H)
    depth, _ = render_depth(table_meshes(), K, HEAD_CAMERA, W, H, noise_m=0.001)
    obs = perceive_geometric(depth, K, HEAD_CAMERA, spray_like_mesh(), _params())
    assert not obs.found and obs.cause == "perception_no_object"
    assert np.all(np.isfinite(obs.table_plane)) and abs(obs.table_plane[3] + 0.75) < 0.005


def test_object_of_the_wrong_size_is_perception_no_object() -> None:
    mesh = spray_like_mesh()
    big = mesh.copy()
    big.apply_scale(2.5)
    K = intrinsics(W, H)
    depth, _ = render_depth([transformed(big, lying_pose(big, 0.0)), *table_meshes()], K, HEAD_CAMERA, W, H)
    obs = perceive_geometric(depth, K, HEAD_CAMERA, mesh, _params())
    assert not obs.found and obs.cause == "perception_no_object"
    assert "size range" in obs.reason


def test_bad_inputs_raise_invalid_input() -> None:
    with pytest.raises(InvalidInput):
        perceive_geometric(np.zeros(5), intrinsics(), HEAD_CAMERA, spray_like_mesh(), _params())
    with pytest.raises(InvalidInput):
        PerceiveParams(category="spray_bottle", extent_min_m=(0.2, 0.1, 0.1), extent_max_m=(0.1, 0.1, 0.1))
