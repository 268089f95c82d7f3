"""Applying the in-hand displacement T_view to poses attached to the object (pure numpy).

``T_view = inv(T_world_object_expected) @ T_world_object_actual`` (see
:class:`skills.refine.types.InHandResult`). A frame ``x`` rigidly attached to the object, planned
as ``T_object_x`` on the expected pose, must really be at ``T_object_expected_x' = T_view @
T_object_x``; written as the paper's right-multiplied correction of a palm pose ``f*`` (in the
world or relative to the gripper), ``f' = f* @ T_view_palm`` with ``T_view_palm =
inv(T_object_palm) @ T_view @ T_object_palm``.
"""

from __future__ import annotations

import numpy as np


def corrected_object_pose(T_world_object_expected: np.ndarray, T_view: np.ndarray) -> np.ndarray:
    """The actual object pose (4, 4) at any configuration where the expected one is given."""
    return np.asarray(T_world_object_expected) @ np.asarray(T_view)


def view_correction_in_palm_frame(T_object_palm: np.ndarray, T_view: np.ndarray) -> np.ndarray:
    """T_view expressed for right-multiplying a palm pose: ``f' = f* @ result`` (4, 4)."""
    return np.linalg.inv(T_object_palm) @ np.asarray(T_view) @ np.asarray(T_object_palm)


def corrected_functional_grasp(T_world_palm_star: np.ndarray, T_world_object_star: np.ndarray,
                               T_view: np.ndarray) -> np.ndarray:
    """f' (4, 4): the functional palm pose ``f*`` planned for the object at ``T_world_object_star``
    (both at the handover configuration), corrected for the measured in-hand displacement."""
    T_object_palm = np.linalg.inv(T_world_object_star) @ np.asarray(T_world_palm_star)
    return np.asarray(T_world_palm_star) @ view_correction_in_palm_frame(T_object_palm, T_view)


def applied_in_hand_pose(T_ee_object_expected: np.ndarray, T_ee_object_measured: np.ndarray, rotation_deg: float,
                         translation_m: float, min_deg: float, min_m: float) -> tuple[np.ndarray, bool]:
    """The object's pose in the gripper to go on with, and whether the measurement was applied: the
    measured one, unless its displacement from the expected one (``rotation_deg``, ``translation_m``) is
    below both ``min_deg`` and ``min_m``, within the measurement's own error; then the expected one."""
    if rotation_deg < min_deg and translation_m < min_m:
        return np.asarray(T_ee_object_expected, dtype=float), False
    return np.asarray(T_ee_object_measured, dtype=float), True
