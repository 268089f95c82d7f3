"""The common result of every perception method."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from core.failures import Cause


@dataclass(frozen=True)
class ObjectObservation:
    """One perceived object, or why none was found.

    Attributes:
        found: True when an object of ``category`` was found with enough confidence.
        category: the category that was looked for.
        points_world: (N, 3) the object's points in the world frame [m] (empty when not found).
        T_world_object: (4, 4) the object (category) frame in the world; identity when not found.
        score: confidence in [0, 1]: ICP fitness times the fraction of free-space-consistent points.
        fitness: fraction of object points within the inlier distance of the posed model.
        rmse_m: RMS point-to-model distance of those inliers [m].
        mask: (H, W) bool, the object's pixels in the depth image.
        viewpoint_world: (3,) the camera centre in the world [m] (for visibility in registration).
        table_plane: (4,) plane ``n . x + d = 0`` of the support surface, unit ``n`` pointing up
            (world frame); NaN when no plane was found.
        cause: a DESIGN.md §6 cause when not found (``perception_no_object``,
            ``perception_low_confidence``), else None.
        reason: one line saying what was found or why not.
        seconds: compute time per paper component: ``segmentation``, ``pose_estimation_icp`` [s].
        method: which perception method produced it.
        model_scale: (3,) per-axis scale of the canonical model that was fitted along the object
            axes (the registration's initial scale); ones for methods that do not scale.
        hypotheses: distinct pose hypotheses ``(T_world_object (4, 4), model_scale (3,))`` above
            the confidence threshold, best first (the first is ``T_world_object``); registration
            may try them all to escape symmetric ICP flips.
    """

    found: bool
    category: str
    points_world: np.ndarray
    T_world_object: np.ndarray
    score: float
    fitness: float
    rmse_m: float
    mask: np.ndarray
    viewpoint_world: np.ndarray
    table_plane: np.ndarray
    cause: Cause | None
    reason: str
    seconds: dict[str, float] = field(default_factory=dict)
    method: str = "geometric"
    model_scale: np.ndarray = field(default_factory=lambda: np.ones(3))
    hypotheses: tuple[tuple[np.ndarray, np.ndarray], ...] = ()


def failed_observation(category: str, cause: Cause, reason: str, image_shape: tuple[int, int],
                       viewpoint_world: np.ndarray, seconds: dict[str, float],
                       table_plane: np.ndarray | None = None, method: str = "geometric",
                       points_world: np.ndarray | None = None, T_world_object: np.ndarray | None = None,
                       score: float = 0.0, fitness: float = 0.0, rmse_m: float = float("nan"),
                       mask: np.ndarray | None = None, model_scale: np.ndarray | None = None,
                       hypotheses: tuple[tuple[np.ndarray, np.ndarray], ...] = ()) -> ObjectObservation:
    """An ``ObjectObservation`` with ``found=False`` and the given cause (a value, not an exception)."""
    return ObjectObservation(
        found=False, category=category,
        points_world=np.zeros((0, 3)) if points_world is None else points_world,
        T_world_object=np.eye(4) if T_world_object is None else T_world_object,
        score=score, fitness=fitness, rmse_m=rmse_m,
        mask=np.zeros(image_shape, dtype=bool) if mask is None else mask,
        viewpoint_world=np.asarray(viewpoint_world, dtype=float),
        table_plane=np.full(4, np.nan) if table_plane is None else table_plane,
        cause=cause, reason=reason, seconds=seconds, method=method,
        model_scale=np.ones(3) if model_scale is None else np.asarray(model_scale, dtype=float),
        hypotheses=hypotheses)
