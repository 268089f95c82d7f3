"""The right arm's functional pregrasp at the handover pose: collision-free IK next to the held object."""

from __future__ import annotations

from typing import Any

import numpy as np

from skills.handover.params import PREGRASP_IK_TRIES, TRANSIT_TOUCH_M
from skills.robot import models


def right_pregrasp(kin: Any, T_pre: np.ndarray, f_star: np.ndarray, q_right_ref: np.ndarray, q_full: np.ndarray,
                   q_left: np.ndarray) -> Any | None:
    """The right arm's collision-free IK solution for the functional pregrasp ``T_pre`` of ``f_star`` with the left
    arm at ``q_left``, as the Handover leaf moves there (the caller sets the held object on the collision model),
    or None: the solution nearest ``q_right_ref`` first, then ``PREGRASP_IK_TRIES - 1`` from random references;
    only the right fingertips within ``TRANSIT_TOUCH_M`` of f* may come close to the held object."""
    from skills.kinematics.collision import AllowedContact

    f = f_star[:3, 3]
    near = (AllowedContact("right_hand", (float(f[0]), float(f[1]), float(f[2])), TRANSIT_TOUCH_M),)
    return models.collision_free_ik(kin, "right", T_pre, q_right_ref, q_full, PREGRASP_IK_TRIES,
                                     np.random.default_rng(0), allowed=near,
                                     q_check=kin.model.with_arm(q_full, "left", q_left))
