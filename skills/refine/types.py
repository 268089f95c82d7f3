"""The result of in-hand pose refinement."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np


@dataclass(frozen=True)
class InHandResult:
    """The measured object pose in the hand and its displacement from the expected one.

    Convention: ``T_view = inv(T_world_object_expected) @ T_world_object``, the actual object
    frame expressed in the expected object frame, so ``T_world_object = T_world_object_expected
    @ T_view``. Being relative to the object it holds at any arm configuration, as long as the
    object does not move in the gripper again. See :mod:`skills.refine.correction` to apply it to
    the functional grasp (the paper's ``f' = f* T_view``).

    Attributes:
        found: True when the refinement is trustworthy.
        T_world_object: (4, 4) measured object pose (the expected pose when not found).
        T_view: (4, 4) displacement defined above (identity when not found).
        fitness: fraction of observed object points within the inlier distance of the model.
        rmse_m: RMS point-to-model distance of those inliers [m].
        n_points: observed points left after the hand cuboid and radius filters.
        rotation_deg, translation_m: size of T_view.
        cause: ``refinement_failed`` when not found, else None.
        reason: one line.
        seconds: ``{"in_hand_pose_correction": s}``.
    """

    found: bool
    T_world_object: np.ndarray
    T_view: np.ndarray
    fitness: float
    rmse_m: float
    n_points: int
    rotation_deg: float
    translation_m: float
    cause: str | None
    reason: str
    seconds: dict[str, float] = field(default_factory=dict)
