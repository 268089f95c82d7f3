"""Parameters of the scaled rigid registration (frozen, checked on construction)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from core.errors import InvalidInput


@dataclass(frozen=True)
class ScaledRigidParams:
    """Scaled rigid registration parameters. Distances in m.

    Attributes:
        model_points: points sampled on the canonical model.
        max_cloud_points: the observed cloud is randomly subsampled to at most this many points.
        outer_iterations: correspondence updates (each followed by a robust least-squares solve).
        inner_evaluations: robust Gauss-Newton steps per outer iteration.
        max_correspondence_m: pairs farther apart than this are dropped.
        robust_scale_m: Huber scale of the residuals (distances above it count linearly).
        point_to_point_weight: weight of the point-to-point part of the cloud-to-model term
            (the point-to-plane part has weight 1).
        model_to_cloud_weight: weight of the camera-facing-model-to-cloud term.
        support_weight: weight of the table contact term (the lowest model points lie on the
            table plane), used when a plane is given.
        support_points: how many lowest model points the contact term uses.
        scale_prior_weight: pulls log(scale) toward 0 [m per unit of log scale].
        functional_weight: extra weight of model points near the functional point (a point at
            distance d weighs ``1 + functional_weight * exp(-d^2 / (2 functional_sigma_m^2))``),
            so the fit is best where the functional grasp is; 0 weighs all points alike.
        functional_sigma_m: the radius of that region [m].
        scale_min, scale_max: scale factors are bounded to this range; a fit on the bound
            is reported as diverged.
        inlier_m: inlier distance for the score and the residual.
        max_residual_m: above this residual the fit is ``registration_diverged``.
        min_score: below this inlier fraction the fit is ``registration_diverged``.
        seed: seed of the sampling.
    """

    model_points: int = 2500
    max_cloud_points: int = 1500
    outer_iterations: int = 30
    inner_evaluations: int = 3
    max_correspondence_m: float = 0.03
    robust_scale_m: float = 0.004
    point_to_point_weight: float = 0.3
    model_to_cloud_weight: float = 0.5
    support_weight: float = 1.0
    support_points: int = 10
    scale_prior_weight: float = 0.002
    functional_weight: float = 0.0
    functional_sigma_m: float = 0.04
    scale_min: float = 0.5
    scale_max: float = 2.0
    inlier_m: float = 0.006
    max_residual_m: float = 0.012
    min_score: float = 0.7
    seed: int = 0

    def __post_init__(self) -> None:
        positive = {k: getattr(self, k) for k in (
            "max_correspondence_m", "robust_scale_m", "inlier_m", "max_residual_m", "scale_min",
            "functional_sigma_m")}
        bad = [k for k, v in positive.items() if not (np.isfinite(v) and v > 0)]
        non_negative = {k: getattr(self, k) for k in (
            "point_to_point_weight", "model_to_cloud_weight", "support_weight", "scale_prior_weight",
            "functional_weight")}
        bad += [k for k, v in non_negative.items() if not (np.isfinite(v) and v >= 0)]
        counts = {k: getattr(self, k) for k in (
            "model_points", "max_cloud_points", "outer_iterations", "inner_evaluations", "support_points")}
        bad += [k for k, v in counts.items() if int(v) < 1]
        if bad:
            raise InvalidInput(f"ScaledRigidParams: invalid {', '.join(bad)} (counts >= 1, distances > 0)")
        if not self.scale_max > 1.0 > self.scale_min:
            raise InvalidInput(f"ScaledRigidParams: need scale_min < 1 < scale_max, got "
                               f"{self.scale_min}..{self.scale_max}")
        if not 0.0 <= self.min_score <= 1.0:
            raise InvalidInput(f"ScaledRigidParams: min_score must be in [0, 1], got {self.min_score}")
