"""Segment casts against a triangle mesh: Embree's BVH (open3d) finds the face, float64 the distance.

Used to find where closing fingers first touch the mesh. Rays are finite segments. open3d's
:class:`~open3d.t.geometry.RaycastingScene` traces in float32, so the mesh goes in relative to
its centroid (keeps the float32 error near 1e-8 m at object scale) and the hit distance is then
recomputed in float64 on the plane of the hit face (exact to rounding, and the segment end test
``t <= max_t`` is made on that value). Building and casting run on one thread.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import open3d as o3d

CAST_THREADS = 1  # a few thousand rays take ~0.2 ms on one core; more threads only contend on a shared CPU


@dataclass(frozen=True)
class RayHits:
    """First hits of R rays: ``hit`` (R,) bool, ``t`` (R,) distance along the unit direction [m]
    (inf where no hit), ``face`` (R,) face index (-1 where no hit), ``points`` (R, 3) [m]."""

    hit: np.ndarray
    t: np.ndarray
    face: np.ndarray
    points: np.ndarray


class MeshRaycaster:
    """Triangle mesh prepared for many segment casts (the BVH is built once, here; casts from
    several threads may share it).

    Args:
        vertices: (V, 3) vertices [m].
        faces: (F, 3) vertex indices.
    """

    def __init__(self, vertices: np.ndarray, faces: np.ndarray) -> None:
        vertices = np.asarray(vertices, dtype=float)
        faces = np.asarray(faces, dtype=np.int64)
        tri = vertices[faces]  # (F, 3, 3)
        self.v0 = tri[:, 0]
        n = np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0])
        norm = np.linalg.norm(n, axis=1, keepdims=True)
        self.normals = n / np.where(norm > 0, norm, 1.0)  # (F, 3) by winding; orientation not trusted
        self.offset = vertices.mean(axis=0)  # the scene is built relative to it (float32 precision)
        self._scene = o3d.t.geometry.RaycastingScene(nthreads=1)
        # (V, 3) / (F, 3) buffers the tensors share; kept alive with the scene
        self._buffers = (np.ascontiguousarray(vertices - self.offset, dtype=np.float32),
                         np.ascontiguousarray(faces, dtype=np.uint32))
        self._scene.add_triangles(*(o3d.core.Tensor.from_numpy(b) for b in self._buffers))
        # the BVH is built on the first cast: build it here, so that threads sharing a cached
        # caster only ever query it
        self._scene.cast_rays(o3d.core.Tensor.from_numpy(np.array([[0, 0, 0, 0, 0, 1]], dtype=np.float32)), nthreads=1)

    def cast(self, origins: np.ndarray, directions: np.ndarray, max_t: np.ndarray | float) -> RayHits:
        """First intersection of each segment ``origin + t * direction``, 0 <= t <= max_t.

        Args:
            origins: (R, 3) [m]. directions: (R, 3) unit vectors. max_t: (R,) or scalar [m].
        """
        origins = np.asarray(origins, dtype=float).reshape(-1, 3)
        directions = np.asarray(directions, dtype=float).reshape(-1, 3)
        R = len(origins)
        max_t = np.broadcast_to(np.asarray(max_t, dtype=float), (R,))
        rays = np.empty((R, 6), dtype=np.float32)  # (R, 6): origin relative to the offset, direction
        rays[:, :3] = origins - self.offset
        rays[:, 3:] = directions
        found = self._scene.cast_rays(o3d.core.Tensor.from_numpy(rays), nthreads=CAST_THREADS)
        face = found["primitive_ids"].numpy().astype(np.int64)
        hit = np.isfinite(found["t_hit"].numpy())
        face = np.where(hit, face, -1)
        # float64 distance on the hit face's plane
        f = np.maximum(face, 0)
        nrm = self.normals[f]
        denom = np.einsum("ij,ij->i", directions, nrm)
        t = np.einsum("ij,ij->i", self.v0[f] - origins, nrm) / np.where(np.abs(denom) > 1e-12, denom, 1.0)
        hit &= (np.abs(denom) > 1e-12) & (t >= 0.0) & (t <= max_t)
        t = np.where(hit, t, np.inf)
        face = np.where(hit, face, -1)
        points = origins + directions * np.where(hit, t, 0.0)[:, None]
        return RayHits(hit, t, face, points)

    def free(self, points: np.ndarray, margin_m: float) -> np.ndarray:
        """(P,) whether each point lies outside the mesh and at least ``margin_m`` from its surface (free
        space). Inside is decided by the parity of three rays' crossings (a majority: parts that overlap
        can fool one ray).

        Args:
            points: (P, 3) [m]. margin_m: distance from the surface [m].
        """
        pts = np.asarray(points, dtype=float).reshape(-1, 3)
        if len(pts) == 0:
            return np.zeros(0, dtype=bool)
        local = np.ascontiguousarray(pts - self.offset, dtype=np.float32)
        q = o3d.core.Tensor.from_numpy(local)
        free = self._scene.compute_occupancy(q, nthreads=CAST_THREADS, nsamples=3).numpy() < 0.5
        if margin_m > 0.0 and free.any():  # the distance only where outside (it costs most)
            out = np.nonzero(free)[0]
            d = self._scene.compute_distance(o3d.core.Tensor.from_numpy(np.ascontiguousarray(local[out])),
                                             nthreads=CAST_THREADS).numpy()
            free[out] = d >= margin_m
        return free
