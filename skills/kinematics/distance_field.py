"""Euclidean distance field (EDT) of the static world on a voxel grid, world frame.

Occupied voxels come from a point cloud (any observed points) and from solid axis-aligned
boxes (the table); ``scipy.ndimage.distance_transform_edt`` gives, for every voxel, the
distance [m] to the nearest occupied voxel centre. Queries interpolate trilinearly inside
the grid; outside it they return a lower bound from the projection onto the grid (the
projection property of a convex box: |p - o|^2 >= |p - c|^2 + |c - o|^2).
"""

from __future__ import annotations

import time
from dataclasses import dataclass

import numpy as np
from scipy import ndimage

from core.errors import InvalidInput


@dataclass(frozen=True)
class GridSpec:
    """Axis-aligned voxel grid in the world frame.

    Attributes:
        lower_xyz: (3,) lower corner [m]; upper_xyz: (3,) upper corner [m].
        voxel_m: voxel edge [m].
    """

    lower_xyz: tuple[float, float, float] = (-0.05, -0.75, 0.55)
    upper_xyz: tuple[float, float, float] = (1.15, 0.75, 1.45)
    voxel_m: float = 0.01

    def __post_init__(self) -> None:
        if self.voxel_m <= 0 or any(u <= lo for lo, u in zip(self.lower_xyz, self.upper_xyz, strict=True)):
            raise InvalidInput(f"GridSpec: need voxel_m > 0 and upper > lower, got {self}")

    @property
    def shape(self) -> tuple[int, int, int]:
        n = np.ceil((np.array(self.upper_xyz) - np.array(self.lower_xyz)) / self.voxel_m).astype(int) + 1
        return int(n[0]), int(n[1]), int(n[2])


def box_distance(points: np.ndarray, center: np.ndarray, half_extents: np.ndarray) -> np.ndarray:
    """Signed distance [m] of points (N, 3) to an axis-aligned box (negative inside)."""
    d = np.abs(points - center) - half_extents  # (N, 3)
    outside = np.linalg.norm(np.maximum(d, 0.0), axis=1)
    inside = np.minimum(np.max(d, axis=1), 0.0)
    return outside + inside


class DistanceField:
    """EDT of points and solid boxes on a :class:`GridSpec` grid.

    Args:
        spec: the grid.
        points_world: (N, 3) occupied points [m], world; points outside the grid are dropped.
        boxes: solid axis-aligned boxes as (center (3,), half_extents (3,)) [m], world.

    Attributes:
        build_seconds: wall time of the EDT [s].
        n_occupied: occupied voxels.
    """

    def __init__(self, spec: GridSpec, points_world: np.ndarray | None = None,
                 boxes: tuple[tuple[np.ndarray, np.ndarray], ...] = ()) -> None:
        t0 = time.perf_counter()
        self.spec = spec
        self._lo = np.array(spec.lower_xyz, dtype=float)
        self._shape = np.array(spec.shape)
        self._hi = self._lo + (self._shape - 1) * spec.voxel_m
        occ = np.zeros(spec.shape, dtype=bool)
        for center, half in boxes:
            a = np.ceil((np.asarray(center) - half - self._lo) / spec.voxel_m - 1e-6).astype(int)
            b = np.floor((np.asarray(center) + half - self._lo) / spec.voxel_m + 1e-6).astype(int) + 1
            a, b = np.clip(a, 0, self._shape), np.clip(b, 0, self._shape)
            occ[a[0]:b[0], a[1]:b[1], a[2]:b[2]] = True
        if points_world is not None and len(points_world):
            pts = np.asarray(points_world, dtype=float).reshape(-1, 3)
            if not np.all(np.isfinite(pts)):
                raise InvalidInput("static points contain non-finite values")
            ijk = np.round((pts - self._lo) / spec.voxel_m).astype(int)
            keep = np.all((ijk >= 0) & (ijk < self._shape), axis=1)
            ijk = ijk[keep]
            occ[ijk[:, 0], ijk[:, 1], ijk[:, 2]] = True
        self.n_occupied = int(occ.sum())
        if self.n_occupied == 0:
            self._edt = np.full(spec.shape, np.inf, dtype=np.float32)
        else:
            self._edt = ndimage.distance_transform_edt(~occ, sampling=spec.voxel_m).astype(np.float32)
        self._flat = self._edt.ravel()
        nx, ny, nz = spec.shape
        self._strides = np.array([ny * nz, nz, 1], dtype=np.int64)
        self._bits = np.array([[(k >> 2) & 1, (k >> 1) & 1, k & 1] for k in range(8)], dtype=bool)  # (8, 3)
        self._corners = self._bits.astype(np.int64) @ self._strides  # (8,) flat offsets
        self.build_seconds = time.perf_counter() - t0

    def distance(self, points_world: np.ndarray) -> np.ndarray:
        """Distance [m] from each point (N, 3) to the nearest occupied voxel centre.

        Trilinear inside the grid, a lower bound outside; ``inf`` for an empty field.
        """
        p = np.asarray(points_world, dtype=float).reshape(-1, 3)
        c = np.clip(p, self._lo, self._hi)
        off = np.linalg.norm(p - c, axis=1)
        g = (c - self._lo) / self.spec.voxel_m
        i0 = np.minimum(np.floor(g).astype(np.int64), self._shape - 2)
        f = g - i0
        base = i0 @ self._strides  # (N,) flat index of the lower corner
        e = np.take(self._flat, base[:, None] + self._corners[None, :])  # (N, 8) corner values
        w = np.where(self._bits[None, :, 0], f[:, None, 0], 1 - f[:, None, 0]) \
            * np.where(self._bits[None, :, 1], f[:, None, 1], 1 - f[:, None, 1]) \
            * np.where(self._bits[None, :, 2], f[:, None, 2], 1 - f[:, None, 2])  # (N, 8) trilinear
        d = np.sum(e * w, axis=1)
        return np.sqrt(d.astype(float) ** 2 + off**2)
