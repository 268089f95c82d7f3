"""Geometric segmentation: table plane by RANSAC, Euclidean clusters above it, size test."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from skills.perceive.params import PerceiveParams

PLANE_STREAM = 7  # the RANSAC draws' stream of ``params.seed`` (its model sampling uses the seed alone)


@dataclass(frozen=True)
class TablePlane:
    """The support plane ``n . x + d = 0`` (world frame, unit n pointing up) and its inliers' xy box [m]."""

    plane: np.ndarray  # (4,)
    xy_min: np.ndarray  # (2,)
    xy_max: np.ndarray  # (2,)
    n_inliers: int

    def height(self, points: np.ndarray) -> np.ndarray:
        """Signed height of (N, 3) points above the plane [m]."""
        return points @ self.plane[:3] + self.plane[3]


@dataclass(frozen=True)
class Cluster:
    """One Euclidean cluster (or a union of nearby ones) above the table: points (N, 3), sorted extents (3,) [m]."""

    points: np.ndarray
    extents_m: np.ndarray
    label: int
    members: tuple[int, ...] = ()  # DBSCAN labels of a merged cluster (empty: just ``label``)


def fit_table_plane(points: np.ndarray, params: PerceiveParams) -> TablePlane | None:
    """The support plane: RANSAC planes are peeled off one by one (at most ``max_planes``);
    among the horizontal ones, the highest that has at least a quarter of the largest one's
    inliers wins (the table, not the floor beyond it). None when no horizontal plane is found.
    The RANSAC draws come from ``params.seed``, so one cloud always gives one plane.
    """
    remaining = np.asarray(points, dtype=float)
    horizontal: list[TablePlane] = []
    cos_tilt = np.cos(np.radians(params.plane_max_tilt_deg))
    rng = np.random.default_rng([params.seed, PLANE_STREAM])
    for _ in range(params.max_planes):
        if len(remaining) < max(params.plane_min_points, 3):
            break
        found = ransac_plane(remaining, params.plane_distance_m, params.plane_iterations, rng)
        if found is None:
            break
        plane, inlier_index = found
        if len(inlier_index) < params.plane_min_points:
            break
        if plane[2] >= cos_tilt:
            xy = remaining[inlier_index, :2]
            horizontal.append(TablePlane(plane=plane, xy_min=xy.min(axis=0), xy_max=xy.max(axis=0),
                                         n_inliers=len(inlier_index)))
        keep = np.ones(len(remaining), dtype=bool)
        keep[inlier_index] = False
        remaining = remaining[keep]
    if not horizontal:
        return None
    largest = max(p.n_inliers for p in horizontal)
    supported = [p for p in horizontal if p.n_inliers >= 0.25 * largest]
    return max(supported, key=lambda p: -p.plane[3] / p.plane[2])  # height of the plane at x = y = 0


def ransac_plane(points: np.ndarray, distance_m: float, iterations: int, rng: np.random.Generator,
                 chunk: int = 32) -> tuple[np.ndarray, np.ndarray] | None:
    """The plane ``n . x + d = 0`` (unit n, n_z >= 0) with the most of (N, 3) ``points`` within ``distance_m``
    among ``iterations`` planes through three random points, refined by least squares on its inliers; and the
    indices of its inliers. None when no three points span a plane."""
    n = len(points)
    if n < 3:
        return None
    best_count, best_plane = -1, None
    for start in range(0, iterations, chunk):
        k = min(chunk, iterations - start)
        tri = points[rng.integers(0, n, size=(k, 3))]  # (k, 3, 3)
        normal = np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0])
        norm = np.linalg.norm(normal, axis=1)
        ok = norm > 1e-12
        if not ok.any():
            continue
        normal = normal[ok] / norm[ok, None]
        d = -np.einsum("ij,ij->i", normal, tri[ok, 0])
        counts = (np.abs(points @ normal.T + d) <= distance_m).sum(axis=0)
        i = int(np.argmax(counts))
        if counts[i] > best_count:
            best_count, best_plane = int(counts[i]), np.append(normal[i], d[i])
    if best_plane is None:
        return None
    inliers = np.flatnonzero(np.abs(points @ best_plane[:3] + best_plane[3]) <= distance_m)
    if len(inliers) >= 3:  # least squares: the normal is the inliers' direction of least spread
        centre = points[inliers].mean(axis=0)
        normal = np.linalg.svd(points[inliers] - centre, full_matrices=False)[2][2]
        best_plane = np.append(normal, -normal @ centre)
        inliers = np.flatnonzero(np.abs(points @ best_plane[:3] + best_plane[3]) <= distance_m)
    if best_plane[2] < 0:
        best_plane = -best_plane
    return best_plane, inliers


def above_table(points: np.ndarray, table: TablePlane, params: PerceiveParams) -> np.ndarray:
    """(N,) bool: points in the object height band above the plane and over the table's xy box."""
    h = table.height(points)
    m = params.table_margin_m
    inside = np.all((points[:, :2] >= table.xy_min - m) & (points[:, :2] <= table.xy_max + m), axis=1)
    return (h > params.above_table_min_m) & (h < params.above_table_max_m) & inside


def cluster_points(points: np.ndarray, params: PerceiveParams) -> tuple[np.ndarray, list[Cluster]]:
    """DBSCAN clusters of (N, 3) points; returns the labels (N,) (-1 = noise) and the clusters."""
    import open3d as o3d

    if len(points) == 0:
        return np.zeros(0, dtype=np.int64), []
    pcd = o3d.geometry.PointCloud(o3d.utility.Vector3dVector(points))
    labels = np.asarray(pcd.cluster_dbscan(eps=params.cluster_eps_m, min_points=params.cluster_min_points,
                                           print_progress=False), dtype=np.int64)
    clusters = []
    for label in range(int(labels.max()) + 1 if len(labels) else 0):
        pts = points[labels == label]
        if len(pts) >= params.cluster_min_points:
            clusters.append(Cluster(points=pts, extents_m=principal_extents(pts), label=label))
    return labels, clusters


def principal_extents(points: np.ndarray) -> np.ndarray:
    """Extents of (N, 3) points along their principal axes, longest first [m]."""
    centred = points - points.mean(axis=0)
    _, vecs = np.linalg.eigh(centred.T @ centred)
    spans = np.ptp(centred @ vecs, axis=0)
    return np.sort(spans)[::-1]


def select_cluster(clusters: list[Cluster], params: PerceiveParams) -> Cluster | None:
    """The largest cluster, or union of nearby clusters, whose sorted extents fit the category's range.

    A partial view often breaks one object into pieces (depth shadows at its edges, self
    occlusion), so clusters closer than ``params.merge_gap_m`` are merged, largest first, as long
    as the union stays within the upper extents. None when nothing fits.
    """
    from scipy.spatial import cKDTree

    lo = np.asarray(params.extent_min_m)
    hi = np.asarray(params.extent_max_m)
    candidates: list[Cluster] = []
    order = sorted(clusters, key=lambda c: len(c.points), reverse=True)
    for seed in order:
        merged = seed
        grown = True
        while grown:
            grown = False
            tree = cKDTree(merged.points)
            for other in order:
                if other.label in _labels(merged):
                    continue
                gap = float(np.min(tree.query(other.points, k=1)[0]))
                if gap > params.merge_gap_m:
                    continue
                union = np.vstack([merged.points, other.points])
                extents = principal_extents(union)
                if np.all(extents <= hi):
                    merged = Cluster(points=union, extents_m=extents, label=merged.label,
                                     members=(*_labels(merged), other.label))
                    tree = cKDTree(merged.points)
                    grown = True
        if np.all(merged.extents_m >= lo) and np.all(merged.extents_m <= hi):
            candidates.append(merged)
    if not candidates:
        return None
    return max(candidates, key=lambda c: len(c.points))


def _labels(cluster: Cluster) -> tuple[int, ...]:
    return cluster.members if cluster.members else (cluster.label,)
