"""Geometric error measures between meshes and points (open3d ray-casting scene, exact distances)."""

from __future__ import annotations

from typing import Any

import numpy as np


def surface_distances(mesh: Any, points: np.ndarray) -> np.ndarray:
    """Unsigned distance [m] of (N, 3) points to a triangle mesh (trimesh.Trimesh), (N,)."""
    import open3d as o3d

    scene = o3d.t.geometry.RaycastingScene()
    scene.add_triangles(o3d.core.Tensor.from_numpy(np.ascontiguousarray(mesh.vertices, dtype=np.float32)),
                        o3d.core.Tensor.from_numpy(np.ascontiguousarray(mesh.faces, dtype=np.uint32)))
    query = o3d.core.Tensor.from_numpy(np.ascontiguousarray(points, dtype=np.float32))
    return scene.compute_distance(query).numpy().astype(float)


def chamfer_m(mesh_a: Any, mesh_b: Any, n_points: int = 5000, seed: int = 0) -> float:
    """Symmetric Chamfer distance [m]: the mean of both directions' mean point-to-surface distances,
    with ``n_points`` area-weighted samples on each mesh (seeded)."""
    import trimesh

    a, _ = trimesh.sample.sample_surface(mesh_a, n_points, seed=seed)
    b, _ = trimesh.sample.sample_surface(mesh_b, n_points, seed=seed + 1)
    return 0.5 * float(np.mean(surface_distances(mesh_b, np.asarray(a)))
                       + np.mean(surface_distances(mesh_a, np.asarray(b))))
