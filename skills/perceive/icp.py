"""Rigid ICP of an observed cloud against a model sampled as points (open3d), and its scoring.

Shared by perception (pose refinement against the canonical model) and in-hand refinement
(against the registered mesh): both register the *observed* cloud (source, world frame) onto
the *model* (target, object frame), so the result is ``T_object_world``.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np
from scipy.spatial import cKDTree

from skills.perceive.cloud import count_seen_through


@dataclass(frozen=True)
class ModelPoints:
    """A mesh sampled evenly as points with outward normals, in the mesh's own frame.

    Attributes:
        points: (M, 3) [m]; normals: (M, 3) unit; tree: KD-tree over ``points``.
    """

    points: np.ndarray
    normals: np.ndarray
    tree: cKDTree
    pcd: Any  # open3d.geometry.PointCloud with normals, the ICP target


def sample_model(mesh: Any, n_points: int, seed: int = 0) -> ModelPoints:
    """Sample ``n_points`` on the surface of a trimesh (area-weighted, seeded) with face normals."""
    import open3d as o3d
    import trimesh

    points, face_index = trimesh.sample.sample_surface(mesh, int(n_points), seed=seed)
    normals = np.asarray(mesh.face_normals)[face_index]
    pcd = o3d.geometry.PointCloud(o3d.utility.Vector3dVector(np.asarray(points, dtype=float)))
    pcd.normals = o3d.utility.Vector3dVector(np.asarray(normals, dtype=float))
    return ModelPoints(points=np.asarray(points, dtype=float), normals=np.asarray(normals, dtype=float),
                       tree=cKDTree(points), pcd=pcd)


def scaled_model(model: ModelPoints, scale: np.ndarray) -> ModelPoints:
    """The model stretched by (3,) per-axis factors of its own frame (normals transform by the inverse)."""
    import open3d as o3d

    s = np.asarray(scale, dtype=float).reshape(3)
    points = model.points * s
    normals = model.normals / s
    normals /= np.linalg.norm(normals, axis=1, keepdims=True)
    pcd = o3d.geometry.PointCloud(o3d.utility.Vector3dVector(points))
    pcd.normals = o3d.utility.Vector3dVector(normals)
    return ModelPoints(points=points, normals=normals, tree=cKDTree(points), pcd=pcd)


@dataclass(frozen=True)
class IcpFit:
    """One ICP solution.

    Attributes:
        T_world_object: (4, 4) the model (object) frame in the world.
        fitness: fraction of observed points within ``inlier_m`` of the posed model.
        rmse_m: RMS point-to-plane distance of those inliers [m].
        free_space_violation: fraction of camera-facing model points that lie in front of
            observed free space (the camera saw past them); 0 when no depth image was given.
        support_violation: with a table plane: the fraction of model points more than the
            margin below the table, or how far (in margins, at most 1) the lowest point floats
            above it, whichever is larger; 0 without a plane.
        score: ``fitness * (1 - free_space_violation) * (1 - support_violation)``.
        scale: (3,) per-axis scale of the model that was fitted (ones when unscaled).
    """

    T_world_object: np.ndarray
    fitness: float
    rmse_m: float
    free_space_violation: float
    score: float
    support_violation: float = 0.0
    scale: np.ndarray = field(default_factory=lambda: np.ones(3))


def icp(points_world: np.ndarray, model: ModelPoints, T_world_object_init: np.ndarray,
        max_correspondence_m: float, iterations: int) -> np.ndarray:
    """Point-to-plane ICP with a Tukey kernel; returns the refined T_world_object (4, 4)."""
    import open3d as o3d

    reg = o3d.pipelines.registration
    source = o3d.geometry.PointCloud(o3d.utility.Vector3dVector(points_world))
    estimation = reg.TransformationEstimationPointToPlane(reg.TukeyLoss(k=max_correspondence_m))
    result = reg.registration_icp(
        source, model.pcd, max_correspondence_m, np.linalg.inv(T_world_object_init), estimation,
        reg.ICPConvergenceCriteria(relative_fitness=1e-7, relative_rmse=1e-7, max_iteration=int(iterations)))
    T_object_world = np.asarray(result.transformation, dtype=float)
    return np.linalg.inv(T_object_world)


def score_fit(points_world: np.ndarray, model: ModelPoints, T_world_object: np.ndarray, inlier_m: float,
              depth: np.ndarray | None = None, K: np.ndarray | None = None,
              T_world_camera: np.ndarray | None = None, free_space_margin_m: float = 0.01,
              table_plane: np.ndarray | None = None) -> IcpFit:
    """Score a pose: cloud-to-model fitness and RMSE, and (with a depth image) free-space consistency.

    Args:
        points_world: (N, 3) observed object points [m].
        model: the model sampled in the object frame.
        T_world_object: (4, 4) the pose to score.
        inlier_m: a point is an inlier when its point-to-model distance is below this [m].
        depth, K, T_world_camera: the capture; when given, camera-facing model points are
            projected and count as violations where the camera measured a depth more than
            ``free_space_margin_m`` beyond them.
        table_plane: (4,) support plane (n up); when given, the model must rest on it (within
            ``free_space_margin_m``): neither sink into it nor float above it.
    """
    T_object_world = np.linalg.inv(T_world_object)
    p_object = points_world @ T_object_world[:3, :3].T + T_object_world[:3, 3]
    dist, idx = model.tree.query(p_object, k=1)
    plane = np.abs(np.einsum("ij,ij->i", p_object - model.points[idx], model.normals[idx]))
    d = np.minimum(dist, np.maximum(plane, dist - 0.004))  # point-to-plane near the sample, else point
    inliers = d < inlier_m
    fitness = float(np.mean(inliers)) if len(d) else 0.0
    rmse = float(np.sqrt(np.mean(d[inliers] ** 2))) if np.any(inliers) else float("inf")
    violation = 0.0
    if depth is not None and K is not None and T_world_camera is not None:
        violation = free_space_violation(model, T_world_object, depth, K, T_world_camera, free_space_margin_m)
    support = 0.0
    if table_plane is not None and np.all(np.isfinite(table_plane)):
        heights = (model.points @ T_world_object[:3, :3].T + T_world_object[:3, 3]) @ table_plane[:3] + table_plane[3]
        sunk = float(np.mean(heights < -free_space_margin_m))
        floating = float(np.clip((heights.min() - free_space_margin_m) / free_space_margin_m, 0.0, 1.0))
        support = max(sunk, floating)
    return IcpFit(T_world_object=T_world_object, fitness=fitness, rmse_m=rmse, free_space_violation=violation,
                  score=fitness * (1.0 - violation) * (1.0 - support), support_violation=support)


def free_space_violation(model: ModelPoints, T_world_object: np.ndarray, depth: np.ndarray, K: np.ndarray,
                         T_world_camera: np.ndarray, margin_m: float) -> float:
    """Fraction of camera-facing model points that the camera saw through (observed depth beyond them)."""
    points = model.points @ T_world_object[:3, :3].T + T_world_object[:3, 3]
    normals = model.normals @ T_world_object[:3, :3].T
    facing = np.einsum("ij,ij->i", T_world_camera[:3, 3] - points, normals) > 0.0
    if not np.any(facing):
        return 1.0
    n_inside, n_through = count_seen_through(points[facing], depth, K, T_world_camera, margin_m)
    if n_inside == 0:
        return 1.0
    return float(n_through) / float(n_inside)
