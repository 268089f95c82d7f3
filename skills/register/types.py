"""The common result of every registration method."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from core.failures import Cause


@dataclass(frozen=True)
class Registration:
    """A model of the category fitted to the observed cloud, carrying the functional grasp.

    Attributes:
        found: True when the fit is good enough to act on.
        deformed_mesh: trimesh.Trimesh of the fitted model in the world frame [m] (None if not found
            and nothing was fitted).
        T_world_object: (4, 4) rigid pose of the fitted model's object frame in the world.
        scale: (3,) per-axis scale factors along the category frame's x, y, z (ones for
            non-scaling methods).
        warp: maps (N, 3) canonical object-frame points [m] to world points [m]; for the scaled
            rigid fit ``p -> R (scale * p) + t``.
        functional_point_world: (3,) the canonical functional point carried through ``warp`` [m].
        T_world_palm_functional: (4, 4) the right hand's functional grasp (palm centre) in the
            world: position through ``warp``, orientation through the rigid part (orthonormal).
        latent: the shape-space latent vector (None for methods without one).
        score: fraction of observed points within the inlier distance of the fitted surface.
        residual_m: RMS observed-point-to-surface distance of those inliers [m].
        cause: ``registration_diverged`` when not found, else None.
        reason: one line saying how the fit went.
        seconds: ``{"mesh_registration": s}`` compute time.
        method: which registration method produced it.
    """

    found: bool
    deformed_mesh: Any
    T_world_object: np.ndarray
    scale: np.ndarray
    warp: Callable[[np.ndarray], np.ndarray]
    functional_point_world: np.ndarray
    T_world_palm_functional: np.ndarray
    latent: np.ndarray | None
    score: float
    residual_m: float
    cause: Cause | None
    reason: str
    seconds: dict[str, float] = field(default_factory=dict)
    method: str = "scaled_rigid"

    def mesh_in_object_frame(self) -> Any:
        """The fitted mesh expressed in its object frame (for in-hand refinement at another pose)."""
        mesh = self.deformed_mesh.copy()
        mesh.apply_transform(np.linalg.inv(self.T_world_object))
        return mesh
