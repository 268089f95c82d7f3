"""Parameters of the geometric perception (frozen, checked on construction)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from core.errors import InvalidInput


@dataclass(frozen=True)
class PerceiveParams:
    """Geometric perception parameters. Distances in m, angles in degrees.

    Attributes:
        category: the category looked for (reported in the observation).
        extent_min_m, extent_max_m: accepted extents of the object's cluster, sorted in
            descending order (longest first). A partial view sees less than the whole object, so
            the lower bounds must allow for the hidden side (see :func:`extent_range_from_mesh`).
        voxel_m: voxel size of the downsampled cloud.
        max_depth_m: depth readings beyond this are dropped.
        plane_distance_m, plane_iterations: RANSAC inlier distance and iterations of the table fit.
        plane_max_tilt_deg: the table normal must be within this of world +z.
        plane_min_points: a plane needs at least this many (downsampled) inliers.
        max_planes: at most this many planes are tried before giving up on a horizontal one.
        above_table_min_m, above_table_max_m: object points lie this high above the table.
        table_margin_m: object points project inside the table inliers' xy box grown by this.
        cluster_eps_m, cluster_min_points: DBSCAN neighbourhood radius and density.
        max_rest_gap_m: a candidate cluster's lowest point is at most this high above the table [m]
            (the object rests on it; a hand or arm above the table is not the object).
        merge_gap_m: clusters closer than this are merged into one object while the union fits
            the upper extents (one view often breaks an object into pieces).
        model_points: points sampled on the canonical model for ICP.
        coarse_points: observed points used by the coarse ICP of every initial orientation.
        coarse_correspondence_m, fine_correspondence_m: ICP correspondence distances.
        coarse_iterations, fine_iterations: ICP iterations.
        fine_candidates: how many of the best coarse solutions are refined.
        lying_max_tilt_deg: initial orientations keep the category z axis within this of the
            horizontal (the object lies on its side); None tries every orientation.
        inlier_m: inlier distance for fitness and RMSE.
        free_space_margin_m: a model point is seen through when the depth lies this far beyond it.
        min_score: below this best score the result is ``perception_low_confidence``.
        scale_model: fit the canonical model stretched per axis to the cluster's extents for
            each initial orientation (instances differ in size by tens of percent, too much
            for a rigid ICP at the canonical size); clipped to ``model_scale_min..model_scale_max``.
        seed: seed of the model sampling.
    """

    category: str
    extent_min_m: tuple[float, float, float]
    extent_max_m: tuple[float, float, float]
    voxel_m: float = 0.004
    max_depth_m: float = 3.0
    plane_distance_m: float = 0.008
    plane_iterations: int = 300
    plane_max_tilt_deg: float = 20.0
    plane_min_points: int = 200
    max_planes: int = 4
    above_table_min_m: float = 0.01
    above_table_max_m: float = 0.6
    table_margin_m: float = 0.02
    cluster_eps_m: float = 0.015
    cluster_min_points: int = 15
    merge_gap_m: float = 0.04
    max_rest_gap_m: float = 0.03
    model_points: int = 3000
    coarse_points: int = 600
    coarse_correspondence_m: float = 0.03
    fine_correspondence_m: float = 0.012
    coarse_iterations: int = 20
    fine_iterations: int = 40
    fine_candidates: int = 4
    lying_max_tilt_deg: float | None = 45.0
    inlier_m: float = 0.006
    free_space_margin_m: float = 0.012
    min_score: float = 0.35
    scale_model: bool = True
    model_scale_min: float = 0.5
    model_scale_max: float = 2.0
    seed: int = 0

    def __post_init__(self) -> None:
        lo = np.asarray(self.extent_min_m, dtype=float)
        hi = np.asarray(self.extent_max_m, dtype=float)
        if lo.shape != (3,) or hi.shape != (3,) or not np.all(np.isfinite(lo)) or not np.all(np.isfinite(hi)):
            raise InvalidInput("PerceiveParams: extent_min_m and extent_max_m must be 3 finite numbers each")
        if np.any(lo < 0) or np.any(hi <= lo):
            raise InvalidInput(f"PerceiveParams: need 0 <= extent_min_m < extent_max_m, got {lo} and {hi}")
        positive = {k: getattr(self, k) for k in (
            "voxel_m", "max_depth_m", "plane_distance_m", "cluster_eps_m", "coarse_correspondence_m",
            "fine_correspondence_m", "inlier_m", "free_space_margin_m")}
        bad = [k for k, v in positive.items() if not (np.isfinite(v) and v > 0)]
        if bad:
            raise InvalidInput(f"PerceiveParams: {', '.join(bad)} must be positive")
        counts = {k: getattr(self, k) for k in (
            "plane_iterations", "plane_min_points", "max_planes", "cluster_min_points", "model_points",
            "coarse_points", "coarse_iterations", "fine_iterations", "fine_candidates")}
        bad = [k for k, v in counts.items() if int(v) < 1]
        if bad:
            raise InvalidInput(f"PerceiveParams: {', '.join(bad)} must be at least 1")
        if not 0.0 <= self.min_score <= 1.0:
            raise InvalidInput(f"PerceiveParams: min_score must be in [0, 1], got {self.min_score}")
        if self.above_table_max_m <= self.above_table_min_m:
            raise InvalidInput("PerceiveParams: above_table_max_m must exceed above_table_min_m")


def extent_range_from_mesh(mesh_extents_m: np.ndarray, low: float = 0.35, high: float = 1.6,
                           ) -> tuple[tuple[float, float, float], tuple[float, float, float]]:
    """A cluster extent range (sorted, descending) from the canonical model's extents.

    Args:
        mesh_extents_m: (3,) axis-aligned extents of the canonical model [m].
        low: lower factor (a partial view and smaller instances see less).
        high: upper factor (larger instances; noise).

    Returns:
        (extent_min_m, extent_max_m), each three floats, longest first.
    """
    e = np.sort(np.asarray(mesh_extents_m, dtype=float).reshape(3))[::-1]
    lo = tuple(float(v) for v in low * e)
    hi = tuple(float(v) for v in high * e)
    return lo, hi  # type: ignore[return-value]


def params_for_category(category: str, extent_min_m: np.ndarray, extent_max_m: np.ndarray,
                        partial_view_factor: float = 0.6, **overrides: object) -> PerceiveParams:
    """PerceiveParams from a category's size prior (``CategoryConfig.extent_min_m/extent_max_m``).

    The prior bounds whole objects; one view sees only the facing side, so the lower bounds are
    multiplied by ``partial_view_factor`` (in (0, 1]).

    Args:
        category: category name.
        extent_min_m, extent_max_m: (3,) sorted (descending) whole-object extents [m].
        partial_view_factor: shrinks the lower bounds for the hidden side.
        overrides: any other PerceiveParams field.
    """
    if not 0.0 < partial_view_factor <= 1.0:
        raise InvalidInput(f"partial_view_factor must be in (0, 1], got {partial_view_factor}")
    lo = np.sort(np.asarray(extent_min_m, dtype=float).reshape(3))[::-1] * partial_view_factor
    hi = np.sort(np.asarray(extent_max_m, dtype=float).reshape(3))[::-1]
    return PerceiveParams(category=category, extent_min_m=tuple(float(v) for v in lo),  # type: ignore[arg-type]
                          extent_max_m=tuple(float(v) for v in hi), **overrides)  # type: ignore[arg-type]
