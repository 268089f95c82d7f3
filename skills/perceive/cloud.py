"""Depth images to world point clouds and back (pinhole, optical frame: z forward, x right, y down)."""

from __future__ import annotations

import numpy as np

from core.errors import InvalidInput


def check_camera_inputs(depth: np.ndarray, K: np.ndarray, T_world_camera: np.ndarray) -> None:
    """Raise InvalidInput unless depth is (H, W), K is (3, 3) and T_world_camera is a finite (4, 4) pose."""
    if depth.ndim != 2 or depth.size == 0:
        raise InvalidInput(f"depth must be a non-empty (H, W) array, got shape {depth.shape}")
    if K.shape != (3, 3) or not np.all(np.isfinite(K)) or K[0, 0] <= 0 or K[1, 1] <= 0:
        raise InvalidInput(f"K must be a finite (3, 3) pinhole matrix with positive focal lengths, got {K!r}")
    if T_world_camera.shape != (4, 4) or not np.all(np.isfinite(T_world_camera)):
        raise InvalidInput(f"T_world_camera must be a finite (4, 4) pose, got shape {T_world_camera.shape}")


def depth_to_world(depth: np.ndarray, K: np.ndarray, T_world_camera: np.ndarray,
                   max_depth_m: float = 4.5) -> tuple[np.ndarray, np.ndarray]:
    """Back-project every valid depth pixel into the world frame.

    Args:
        depth: (H, W) depth along the optical z [m]; 0, NaN or beyond ``max_depth_m`` = missing.
        K: (3, 3) pinhole intrinsics.
        T_world_camera: (4, 4) optical camera frame in the world.
        max_depth_m: readings farther than this are dropped [m].

    Returns:
        points_world (N, 3) [m] and pixel_index (N,) flat indices ``v * W + u`` into the image.
    """
    check_camera_inputs(depth, K, T_world_camera)
    z = np.asarray(depth, dtype=float)
    valid = np.isfinite(z) & (z > 0.0) & (z <= max_depth_m)
    pixel_index = np.flatnonzero(valid)
    v, u = np.divmod(pixel_index, z.shape[1])
    zz = z.reshape(-1)[pixel_index]
    x = (u - K[0, 2]) * zz / K[0, 0]
    y = (v - K[1, 2]) * zz / K[1, 1]
    points_camera = np.stack([x, y, zz], axis=1)  # (N, 3)
    points_world = points_camera @ T_world_camera[:3, :3].T + T_world_camera[:3, 3]
    return points_world, pixel_index


def project_to_image(points_world: np.ndarray, K: np.ndarray, T_world_camera: np.ndarray,
                     image_shape: tuple[int, int]) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Project world points into the image.

    Returns:
        pixel_index (N,) flat index (-1 where outside the image or behind the camera),
        z_camera (N,) depth along the optical z [m], and inside (N,) bool.
    """
    T_camera_world = np.linalg.inv(T_world_camera)
    p = points_world @ T_camera_world[:3, :3].T + T_camera_world[:3, 3]
    z = p[:, 2]
    with np.errstate(divide="ignore", invalid="ignore"):
        u = np.round(K[0, 0] * p[:, 0] / z + K[0, 2])
        v = np.round(K[1, 1] * p[:, 1] / z + K[1, 2])
    h, w = image_shape
    inside = (z > 1e-6) & (u >= 0) & (u < w) & (v >= 0) & (v < h)
    pixel_index = np.full(len(p), -1, dtype=np.int64)
    pixel_index[inside] = v[inside].astype(np.int64) * w + u[inside].astype(np.int64)
    return pixel_index, z, inside


def count_seen_through(points_world: np.ndarray, depth: np.ndarray, K: np.ndarray, T_world_camera: np.ndarray,
                       margin_m: float, min_z_m: float = 1e-6) -> tuple[int, int]:
    """Free-space evidence against points: (how many project into the image at least ``min_z_m`` in
    front of the camera, how many of those the camera sees *through*: a valid depth reading more than
    ``margin_m`` behind the point, so nothing is there). Points hidden behind something nearer, or
    without a reading, are neither seen through nor counted against."""
    pix, z, inside = project_to_image(np.asarray(points_world, dtype=float).reshape(-1, 3), K, T_world_camera,
                                      np.asarray(depth).shape)
    inside &= z > min_z_m
    observed = np.asarray(depth, dtype=float).reshape(-1)[pix[inside]]
    measured = np.isfinite(observed) & (observed > 0.0)
    return int(np.count_nonzero(inside)), int(np.count_nonzero(measured & (observed > z[inside] + margin_m)))
