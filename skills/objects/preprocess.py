"""Mesh preprocessing for registration (paper §IV-B): even point density on the surface.

Linear (midpoint) subdivision splits every face whose longest edge exceeds ``max_edge_m``,
then vertex (quadric-error) clustering on a voxel grid reduces the mesh to about
``target_vertices`` vertices, so that a canonical or training mesh offers evenly spread
points whatever its tessellation. Also: exact point-to-surface distances (open3d ray casting).
"""

from __future__ import annotations

import numpy as np
import open3d as o3d
import trimesh

from core.errors import InvalidInput

_MAX_SUBDIVISION_ROUNDS = 12


def subdivide_to_edge(mesh: trimesh.Trimesh, max_edge_m: float) -> trimesh.Trimesh:
    """Split faces by edge midpoints until no edge is longer than ``max_edge_m`` [m] (shape unchanged)."""
    if not max_edge_m > 0:
        raise InvalidInput(f"max_edge_m must be positive, got {max_edge_m}")
    vertices, faces = trimesh.remesh.subdivide_to_size(np.asarray(mesh.vertices), np.asarray(mesh.faces),
                                                      max_edge=max_edge_m, max_iter=_MAX_SUBDIVISION_ROUNDS)
    return trimesh.Trimesh(vertices=vertices, faces=faces, process=False)


def cluster_vertices(mesh: trimesh.Trimesh, target_vertices: int) -> trimesh.Trimesh:
    """Vertex clustering (quadric error placement) down to about ``target_vertices`` vertices.

    The voxel size is searched by bisection so that the result has at most ``target_vertices``
    and at least about 70 % of them.
    """
    o3 = o3d.geometry.TriangleMesh(o3d.utility.Vector3dVector(np.asarray(mesh.vertices, dtype=float)),
                                   o3d.utility.Vector3iVector(np.asarray(mesh.faces, dtype=np.int32)))
    if len(mesh.vertices) <= target_vertices:
        return mesh.copy()
    lo, hi = 1e-5, float(np.max(mesh.extents))
    best = None
    for _ in range(30):
        voxel = float(np.sqrt(lo * hi))
        out = o3.simplify_vertex_clustering(voxel_size=voxel,
                                            contraction=o3d.geometry.SimplificationContraction.Quadric)
        n = len(out.vertices)
        if n > target_vertices:
            lo = voxel
        else:
            hi = voxel
            best = out
            if n >= 0.7 * target_vertices:
                break
    if best is None:
        best = o3.simplify_vertex_clustering(voxel_size=hi,
                                             contraction=o3d.geometry.SimplificationContraction.Quadric)
    best.remove_degenerate_triangles()
    best.remove_unreferenced_vertices()
    return trimesh.Trimesh(vertices=np.asarray(best.vertices), faces=np.asarray(best.triangles), process=False)


def preprocess_mesh(mesh: trimesh.Trimesh, target_vertices: int, max_edge_m: float) -> trimesh.Trimesh:
    """Subdivide faces larger than ``max_edge_m`` [m], then cluster to ~``target_vertices`` vertices.

    Args:
        mesh: any triangle mesh, metres, category frame.
        target_vertices: upper bound on the output's vertex count (>= 20).
        max_edge_m: longest edge allowed after subdivision [m]; choose it below the clustering
            voxel (about ``sqrt(area / target_vertices)``) so that large faces contribute points.

    Returns:
        A new mesh in the same frame with evenly spread vertices.

    Raises:
        InvalidInput: on a non-positive edge length or fewer than 20 target vertices.
    """
    if target_vertices < 20:
        raise InvalidInput(f"target_vertices must be >= 20, got {target_vertices}")
    return cluster_vertices(subdivide_to_edge(mesh, max_edge_m), target_vertices)


def surface_distance(mesh: trimesh.Trimesh, points: np.ndarray) -> np.ndarray:
    """Exact unsigned distance [m] of each of the (n, 3) ``points`` to the mesh surface -> (n,)."""
    scene = o3d.t.geometry.RaycastingScene()
    tensor = o3d.core.Tensor.from_numpy
    scene.add_triangles(tensor(np.ascontiguousarray(mesh.vertices, dtype=np.float32)),
                        tensor(np.ascontiguousarray(mesh.faces, dtype=np.uint32)))
    query = tensor(np.ascontiguousarray(np.asarray(points, dtype=np.float32).reshape(-1, 3)))
    return scene.compute_distance(query).numpy().astype(float)
