"""Geometric perception (the fallback method): table plane, clusters, size test, PCA + ICP pose.

No ground truth: the depth image, the camera model and pose and the canonical model are all
it sees. The category's size range picks the cluster (nearby pieces of one object merged); the
pose is the best-scoring ICP of the cluster against the canonical model, stretched per axis to
the cluster's extents, from every axis assignment of the cluster's principal axes that keeps the
object lying on its side. The score is the ICP fitness discounted by free-space violations (the
camera saw through the posed model) and by support violations (the model sinks into or floats
above the table). The distinct best solutions are kept as hypotheses for the registration.
"""

from __future__ import annotations

import time
from typing import Any

import numpy as np
from scipy.spatial import cKDTree

from core.failures import Cause
from skills.perceive.cloud import depth_to_world
from skills.perceive.icp import sample_model
from skills.perceive.params import PerceiveParams
from skills.perceive.pose_icp import estimate_pose
from skills.perceive.segment import Cluster, TablePlane, above_table, cluster_points, fit_table_plane, select_cluster
from skills.perceive.types import ObjectObservation, failed_observation


def perceive_geometric(depth: np.ndarray, K: np.ndarray, T_world_camera: np.ndarray, canonical_mesh: Any,
                       params: PerceiveParams) -> ObjectObservation:
    """Find the category's object on the table and estimate its pose.

    Args:
        depth: (H, W) depth along the optical z [m]; 0/NaN = missing.
        K: (3, 3) pinhole intrinsics of the depth image.
        T_world_camera: (4, 4) optical camera frame (z forward, x right, y down) in the world.
        canonical_mesh: trimesh.Trimesh of the category's canonical model, object frame [m].
        params: see :class:`PerceiveParams`.

    Returns:
        An ObjectObservation; ``found=False`` with cause ``perception_no_object`` when no cluster
        has the category's size, ``perception_low_confidence`` when the best ICP score is below
        ``params.min_score`` (the pose is still reported).

    Raises:
        InvalidInput: malformed depth, K or pose.
    """

    t0 = time.perf_counter()
    depth = np.asarray(depth)
    shape = (int(depth.shape[0]), int(depth.shape[1])) if depth.ndim == 2 else (0, 0)
    K = np.asarray(K, dtype=float)
    T_world_camera = np.asarray(T_world_camera, dtype=float)
    points, pixel_index = depth_to_world(depth, K, T_world_camera, params.max_depth_m)
    viewpoint = T_world_camera[:3, 3].copy()

    def fail(cause: Cause, reason: str, table_plane: np.ndarray | None = None) -> ObjectObservation:
        return failed_observation(params.category, cause, reason, shape, viewpoint,
                                  {"segmentation": time.perf_counter() - t0, "pose_estimation_icp": 0.0},
                                  table_plane=table_plane)

    if len(points) < params.plane_min_points:
        return fail("perception_no_object", f"only {len(points)} valid depth pixels")
    found = _resting_clusters(points, params)
    if found is None:
        return fail("perception_no_object", "no horizontal support plane found in the depth image")
    table, candidates, labels, clusters, chosen = found
    if chosen is None:
        seen = ", ".join(np.array2string(c.extents_m, precision=3) for c in clusters[:4]) or "none"
        return fail("perception_no_object",
                    f"no cluster above the table has the {params.category} size range "
                    f"{params.extent_min_m}..{params.extent_max_m} m (cluster extents: {seen})", table.plane)

    # Full-resolution object points: above the table and nearest to a point of the chosen cluster.
    full_above = above_table(points, table, params)
    dist, nearest = cKDTree(candidates).query(points[full_above], k=1)
    members = np.asarray(chosen.members if chosen.members else (chosen.label,))
    in_object = np.isin(labels[nearest], members) & (dist < 2.0 * params.voxel_m)
    object_index = np.flatnonzero(full_above)[in_object]
    mask = np.zeros(shape[0] * shape[1], dtype=bool)
    mask[pixel_index[object_index]] = True
    mask = mask.reshape(shape)
    t_segmentation = time.perf_counter() - t0

    t1 = time.perf_counter()
    model = sample_model(canonical_mesh, params.model_points, seed=params.seed)
    rng = np.random.default_rng(params.seed)
    solutions, tried = estimate_pose(chosen.points, model, viewpoint, table.plane, depth, K, T_world_camera,
                                     params, rng)
    best = solutions[0]
    hypotheses = tuple((f.T_world_object, f.scale) for f in solutions if f.score >= params.min_score)
    seconds = {"segmentation": t_segmentation, "pose_estimation_icp": time.perf_counter() - t1}
    common: dict[str, Any] = dict(points_world=points[object_index], T_world_object=best.T_world_object,
                                  score=best.score, fitness=best.fitness, rmse_m=best.rmse_m, mask=mask,
                                  model_scale=best.scale, hypotheses=hypotheses)
    if best.score < params.min_score:
        return failed_observation(
            params.category, "perception_low_confidence",
            f"best ICP score {best.score:.2f} (fitness {best.fitness:.2f}, free-space violation "
            f"{best.free_space_violation:.2f}, support violation {best.support_violation:.2f}) below "
            f"{params.min_score} over {tried} initial orientations",
            shape, viewpoint, seconds, table_plane=table.plane, **common)
    return ObjectObservation(
        found=True, category=params.category, viewpoint_world=viewpoint, table_plane=table.plane, cause=None,
        reason=(f"{len(object_index)} points, extents {np.array2string(chosen.extents_m, precision=3)} m, "
                f"model scale {np.round(best.scale, 2).tolist()}, ICP score {best.score:.2f} "
                f"(fitness {best.fitness:.2f}, rmse {1000 * best.rmse_m:.1f} mm) "
                f"best of {tried} orientations"),
        seconds=seconds, **common)


def _resting_clusters(points: np.ndarray, params: PerceiveParams
                      ) -> tuple[TablePlane, np.ndarray, np.ndarray, list[Cluster], Cluster | None] | None:
    """The table plane, the down-sampled points above it with their cluster labels, the clusters, and
    the one of the category's size resting on the table (None if none); None without a table."""
    import open3d as o3d

    down = np.asarray(o3d.geometry.PointCloud(o3d.utility.Vector3dVector(points))
                      .voxel_down_sample(params.voxel_m).points)
    table = fit_table_plane(down, params)
    if table is None:
        return None
    candidates = down[above_table(down, table, params)]
    labels, clusters = cluster_points(candidates, params)
    # the object rests on the table: clusters hanging above it (a hand, an arm) are not candidates
    resting = [c for c in clusters if float(np.min(table.height(c.points))) <= params.max_rest_gap_m]
    return table, candidates, labels, clusters, select_cluster(resting, params)


def object_on_table(depth: np.ndarray, K: np.ndarray, T_world_camera: np.ndarray, params: PerceiveParams) -> bool:
    """Whether an object of the category's size rests on the table in this depth frame (segmentation
    only, no pose): after a handover, the object lying there means the hands lost it."""
    points, _ = depth_to_world(np.asarray(depth), np.asarray(K, dtype=float), np.asarray(T_world_camera, dtype=float),
                               params.max_depth_m)
    if len(points) < params.plane_min_points:
        return False
    found = _resting_clusters(points, params)
    return found is not None and found[4] is not None
