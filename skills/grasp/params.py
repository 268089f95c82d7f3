"""Settings of the supportive grasp: the tree config's skills.grasp section and the lift's fixed distances."""

from __future__ import annotations

from dataclasses import dataclass

from core.errors import InvalidInput

LIFT_M = 0.12
LIFT_SEEN_TOL_M = 0.035  # the object may have moved in the grasp (refine measures it later)
DIRECT_SEEN_TOL_M = 0.03  # the object moves in the right hand as it closes on it on the table
PUT_DOWN_CLEARANCE_M = 0.02  # a held object is let go with its lowest point this far above the table
PUT_DOWN_IK_TRIES = 8  # IK attempts (the current arm, then random references) for a collision-free put-down


@dataclass(frozen=True)
class SupportiveGraspParams:
    """Settings of the ``SupportiveGrasp`` leaf (``skills.grasp`` in the tree config).

    Attributes:
        side_regrasp_m: when one side finger (B or C) closes on nothing on the table while finger A and the
            other stop on the object, open, shift the gripper this far along its y axis toward the finger that
            held (the object's end lies between the grasp centre and the missing finger) and close again [m];
            held by A and one side finger the object turns in the gripper once lifted. 0: keep such a hold.
        side_regrasp_tries: shifts at most per grasp.
        side_regrasp_keep_off_m: no shift brings the grasp centre closer than this to the functional point
            (the right hand closes there) [m].
        side_regrasp_categories: the object categories it applies to (empty: all).
    """

    side_regrasp_m: float = 0.0
    side_regrasp_tries: int = 1
    side_regrasp_keep_off_m: float = 0.06
    side_regrasp_categories: tuple[str, ...] = ()

    def __post_init__(self) -> None:
        if not 0.0 <= self.side_regrasp_m <= 0.1:
            raise InvalidInput(f"side_regrasp_m must lie in [0, 0.1] m, got {self.side_regrasp_m}")
        if self.side_regrasp_tries < 0:
            raise InvalidInput(f"side_regrasp_tries must be >= 0, got {self.side_regrasp_tries}")
        if isinstance(self.side_regrasp_categories, str) or not all(
                isinstance(c, str) for c in self.side_regrasp_categories):
            raise InvalidInput(f"side_regrasp_categories must be a list of category names, got "
                               f"{self.side_regrasp_categories!r}")
        object.__setattr__(self, "side_regrasp_categories", tuple(self.side_regrasp_categories))
        if not self.side_regrasp_keep_off_m >= 0.0:
            raise InvalidInput(f"side_regrasp_keep_off_m must be >= 0, got {self.side_regrasp_keep_off_m}")
