"""Vectorised ray-triangle intersection (Moller-Trumbore) with bounding-sphere pruning.

Used to find where closing fingers first touch the mesh. Rays are finite segments.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class RayHits:
    """First hits of R rays: ``hit`` (R,) bool, ``t`` (R,) distance along the unit direction [m]
    (inf where no hit), ``face`` (R,) face index (-1 where no hit), ``points`` (R, 3) [m]."""

    hit: np.ndarray
    t: np.ndarray
    face: np.ndarray
    points: np.ndarray


class MeshRaycaster:
    """Triangle mesh prepared for many segment casts.

    Args:
        vertices: (V, 3) vertices [m].
        faces: (F, 3) vertex indices.
    """

    def __init__(self, vertices: np.ndarray, faces: np.ndarray) -> None:
        tri = np.asarray(vertices, float)[np.asarray(faces, int)]  # (F, 3, 3)
        self.v0 = tri[:, 0]
        self.e1 = tri[:, 1] - tri[:, 0]
        self.e2 = tri[:, 2] - tri[:, 0]
        centre = tri.mean(axis=1)  # (F, 3) bounding-sphere centres (centroid)
        self.radius = np.linalg.norm(tri - centre[:, None], axis=2).max(axis=1)  # (F,)
        self.offset = centre.mean(axis=0)  # pruning works relative to the mesh (less cancellation)
        self.center = centre - self.offset
        self.lo = tri.min(axis=1)
        self.hi = tri.max(axis=1)
        self.center_sq = np.einsum("ij,ij->i", self.center, self.center)
        n = np.cross(self.e1, self.e2)
        norm = np.linalg.norm(n, axis=1, keepdims=True)
        self.normals = n / np.where(norm > 0, norm, 1.0)  # (F, 3) by winding; orientation not trusted

    def cast(self, origins: np.ndarray, directions: np.ndarray, max_t: np.ndarray | float) -> RayHits:
        """First intersection of each segment ``origin + t * direction``, 0 <= t <= max_t.

        Args:
            origins: (R, 3) [m]. directions: (R, 3) unit vectors. max_t: (R,) or scalar [m].
        """
        origins = np.asarray(origins, float)
        directions = np.asarray(directions, float)
        R = len(origins)
        max_t = np.broadcast_to(np.asarray(max_t, float), (R,))
        # prune with each face's bounding sphere: distance of its centre to the ray's line and
        # position along the segment, all pairs at once through matrix products (R, F)
        ends = origins + directions * max_t[:, None]
        seg_lo = np.minimum(origins, ends) - 1e-9
        seg_hi = np.maximum(origins, ends) + 1e-9
        best_t = np.full(R, np.inf)
        best_f = np.full(R, -1, dtype=int)
        chunk = max(1, 4_000_000 // max(len(self.v0), 1))
        for s in range(0, R, chunk):
            sl = slice(s, min(R, s + chunk))
            o, d = origins[sl] - self.offset, directions[sl]
            along = self.center @ d.T - np.einsum("ij,ij->i", o, d)[None]  # (F, r): (c - o) . d
            dist2 = (self.center_sq[:, None] - 2.0 * (self.center @ o.T) + np.einsum("ij,ij->i", o, o)[None]
                     - along ** 2)
            rad = self.radius[:, None]
            near = (dist2 <= (rad + 1e-6) ** 2) & (along >= -rad) & (along <= max_t[sl][None] + rad)
            fi, ri = np.nonzero(near)
            ri = ri + s
            # then each face's bounding box against the segment's (catches long slivers)
            box = np.all((self.lo[fi] <= seg_hi[ri]) & (self.hi[fi] >= seg_lo[ri]), axis=1)
            fi, ri = fi[box], ri[box]
            if len(ri) == 0:
                continue
            d = directions[ri]
            e1, e2 = self.e1[fi], self.e2[fi]
            p = np.cross(d, e2)
            det = np.einsum("ij,ij->i", e1, p)
            good = np.abs(det) > 1e-14
            inv = 1.0 / np.where(good, det, 1.0)
            tv = origins[ri] - self.v0[fi]
            u = np.einsum("ij,ij->i", tv, p) * inv
            q = np.cross(tv, e1)
            v = np.einsum("ij,ij->i", d, q) * inv
            t = np.einsum("ij,ij->i", e2, q) * inv
            good &= (u >= -1e-9) & (v >= -1e-9) & (u + v <= 1 + 1e-9) & (t >= 0) & (t <= max_t[ri])
            ri, fi, t = ri[good], fi[good], t[good]
            order = np.lexsort((t, ri))
            ri, fi, t = ri[order], fi[order], t[order]
            first = np.ones(len(ri), bool)
            first[1:] = ri[1:] != ri[:-1]
            ri, fi, t = ri[first], fi[first], t[first]
            better = t < best_t[ri]
            best_t[ri[better]] = t[better]
            best_f[ri[better]] = fi[better]
        hit = best_f >= 0
        points = origins + directions * np.where(hit, best_t, 0.0)[:, None]
        return RayHits(hit, best_t, best_f, points)
