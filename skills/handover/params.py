"""Settings of the handover: the tree config's skills.handover section and the retreat's fixed distances."""

from __future__ import annotations

from dataclasses import dataclass

from core.loader import check_ranges

RETREAT_M = 0.15
PREGRASP_IK_TRIES = 4  # IK attempts (different random seeds) for a collision-free right pregrasp
HELD_TOL_M = 0.02  # the left hand carried it to the handover pose: allow a little slip
TRANSIT_TOUCH_M = 0.06  # right-hand spheres this close to f* may touch the held object before the approach [m]


@dataclass(frozen=True)
class HandoverLeafParams:
    """Settings of the ``Handover`` leaf (``skills.handover`` in the tree config).

    Attributes:
        carry_speed: share (0, 1] of the velocity limits while the left hand carries the object to the
            view pose (the Observe leaf reads it too) and to the handover pose (acceleration and jerk scale
            with its square and cube).
        remeasure: measure the object in the left gripper again at the handover pose (in-hand ICP with the
            right hand's pixels removed): a fit shows it is still there.
        follow_remeasure: also move f* with that measurement (the object turns upright on the way and slips;
            but the fit there is noisier than at the view pose: off by default).
        remeasure_max_deg, remeasure_max_m: largest correction accepted there [deg], [m] (a wider second round
            looks for turns up to the refinement's ``wide_max_rotation_deg``).
        remeasure_min_fitness: the fit's fitness accepted there (both rounds): the camera sees the object from
            another side than at the view pose, where the registered model (not the object's true shape) fits
            it less well (a fitness near 0.6 even when started at the true pose); to tell whether the object
            turned in the gripper (``moved_deg``) such a fit still serves.
        remeasure_min_m: smaller corrections of f* need no new right pregrasp [m].
        moved_deg, moved_m: a re-measurement this far from the refined pose [deg], [m] means the object turned or
            slid in the left gripper on the way: the right hand does not try, the tree measures the object again
            at a view pose (``functional_grasp_missed`` with the left hand still holding it).
        seen_tol_m: the final check looks for the object within this of where the right hand should hold it [m].
        squeeze_on_release: the right hand closes again as soon as the left hand has opened (before the left arm
            backs away), on the object that has just settled into it.
        verify_lift_m: once the left arm is away, the right hand lifts this far straight up before its hold is
            checked [m] (0: checked where the handover left it): an object the handover pose left resting on the
            table beside the right fingers looks held from the camera and the fingers, lifted it stays behind.
    """

    carry_speed: float = 0.5
    remeasure: bool = True
    follow_remeasure: bool = False
    remeasure_max_deg: float = 45.0
    remeasure_min_fitness: float = 0.5
    remeasure_max_m: float = 0.04
    remeasure_min_m: float = 0.003
    moved_deg: float = 12.0
    moved_m: float = 0.05
    seen_tol_m: float = 0.025
    squeeze_on_release: bool = False
    verify_lift_m: float = 0.0

    def __post_init__(self) -> None:
        check_ranges(self, share=("carry_speed",), fraction=("remeasure_min_fitness",),
                     non_negative=("remeasure_max_deg", "remeasure_max_m", "remeasure_min_m", "moved_deg", "moved_m",
                                   "seen_tol_m", "verify_lift_m"))
