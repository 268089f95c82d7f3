"""Parameters of the in-hand pose refinement (frozen, checked on construction)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from core.errors import InvalidInput


@dataclass(frozen=True)
class InHandParams:
    """In-hand ICP parameters. Distances in m, angles in degrees.

    Attributes:
        hand_box_min_m, hand_box_max_m: the cuboid filtered out around the supportive gripper,
            in the ``left_ee`` frame (z approach, x closing). The default covers the gripper of
            config/robot/dualarm.urdf: palm 0.08-0.13 m behind the tool point, fingers at
            x = +-0.065 m reaching 0.03 m past it.
        radius_margin_m: points farther than the expected object's bounding radius plus this
            from its centre are dropped.
        max_depth_m: depth readings beyond this are dropped.
        voxel_m: voxel size of the observed cloud before ICP.
        model_points: points sampled on the registered mesh.
        coarse_correspondence_m, fine_correspondence_m, iterations: ICP settings (two stages).
        start_rotation_deg, start_translation_m: perturbed starts around the expected pose
            (+- about each object axis, +- along each axis) beside the expected pose itself.
        max_rotation_deg, max_translation_m: solutions that move the object farther than this
            from the expected pose are rejected (ICP flips, e.g. the 90-degree ones of the paper);
            a slip about the gripper's closing axis is counted apart, up to ``max_slip_deg``.
        slip_start_deg: starts turned by +- each of these about the closing axis through the tool point
            (an object held by its sides turns there under gravity while the arm moves it).
        max_slip_deg: the largest turn about the closing axis accepted (0: none beyond max_rotation_deg).
        wide_start_rotation_deg, wide_max_rotation_deg, wide_min_fitness: when every solution moved the object
            too far (the supportive grasp tipped it over), a second round starts turned by +- the first about
            each object axis and accepts turns up to the second (a slip counted like any turn), with at least
            the third fitness
            (wide_max_rotation_deg <= max_rotation_deg: no second round).
        inlier_m: inlier distance for fitness and RMSE.
        free_space_margin_m: margin of the free-space test that breaks ties between solutions.
        min_points: fewer observed object points than this is ``refinement_failed``.
        min_fitness: below this fitness the refinement is ``refinement_failed``.
        max_rmse_m: above this RMSE the refinement is ``refinement_failed``.
        score_margin: among solutions scoring within this of the best, the one that moves the object least
            is taken (an object rarely turns far in a closed gripper; near-equal fits of a symmetric or
            partly seen object differ mostly in how far they turn it); 0 takes the best score.
        seed: seed of the model sampling.
        min_correction_deg, min_correction_m: the Refine leaf keeps the grasp's estimate of the object in the
            gripper when the measured displacement is below both: a smaller correction lies within the
            measurement's own error (the registered model is not the object's true shape, and ICP fits its
            seen side to the view: 6-9 mm at the functional point on the white bottle). 0: always correct.
    """

    hand_box_min_m: tuple[float, float, float] = (-0.09, -0.06, -0.14)
    hand_box_max_m: tuple[float, float, float] = (0.09, 0.06, 0.04)
    radius_margin_m: float = 0.03
    max_depth_m: float = 3.0
    voxel_m: float = 0.003
    model_points: int = 3000
    coarse_correspondence_m: float = 0.025
    fine_correspondence_m: float = 0.008
    iterations: int = 30
    start_rotation_deg: float = 10.0
    start_translation_m: float = 0.015
    max_rotation_deg: float = 30.0
    max_translation_m: float = 0.06
    slip_start_deg: tuple[float, ...] = (25.0, 50.0)
    max_slip_deg: float = 60.0
    wide_start_rotation_deg: float = 35.0
    wide_max_rotation_deg: float = 70.0
    wide_min_fitness: float = 0.8
    inlier_m: float = 0.005
    free_space_margin_m: float = 0.012
    min_points: int = 100
    min_fitness: float = 0.7
    max_rmse_m: float = 0.004
    score_margin: float = 0.03
    seed: int = 0
    min_correction_deg: float = 7.0
    min_correction_m: float = 0.006

    def __post_init__(self) -> None:
        lo = np.asarray(self.hand_box_min_m, dtype=float)
        hi = np.asarray(self.hand_box_max_m, dtype=float)
        if lo.shape != (3,) or hi.shape != (3,) or not np.all(hi > lo):
            raise InvalidInput(f"InHandParams: need hand_box_min_m < hand_box_max_m (3 each), got {lo}, {hi}")
        positive = {k: getattr(self, k) for k in (
            "radius_margin_m", "max_depth_m", "voxel_m", "coarse_correspondence_m", "fine_correspondence_m",
            "max_rotation_deg", "max_translation_m", "inlier_m", "free_space_margin_m", "max_rmse_m")}
        bad = [k for k, v in positive.items() if not (np.isfinite(v) and v > 0)]
        bad += [k for k in ("model_points", "iterations", "min_points") if int(getattr(self, k)) < 1]
        bad += [k for k in ("start_rotation_deg", "start_translation_m", "max_slip_deg", "wide_start_rotation_deg",
                            "wide_max_rotation_deg", "min_correction_deg", "min_correction_m") if getattr(self, k) < 0]
        if not 0.0 <= self.wide_min_fitness <= 1.0:
            bad.append("wide_min_fitness")
        if any(not (np.isfinite(d) and d > 0) for d in self.slip_start_deg):
            bad.append("slip_start_deg")
        if bad:
            raise InvalidInput(f"InHandParams: invalid {', '.join(bad)} (must be positive)")
        if not 0.0 <= self.score_margin <= 1.0:
            raise InvalidInput(f"InHandParams: score_margin must be in [0, 1], got {self.score_margin}")
        if not 0.0 <= self.min_fitness <= 1.0:
            raise InvalidInput(f"InHandParams: min_fitness must be in [0, 1], got {self.min_fitness}")
