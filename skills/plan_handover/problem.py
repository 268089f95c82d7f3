"""The handover problem of a registration, built the same way by the PlanHandover leaf and the planning bench."""

from __future__ import annotations

from typing import Any

import numpy as np

from core.objects.category import CategoryConfig
from skills.kinematics.collision import CollisionModel
from skills.kinematics.model import RobotModel
from skills.plan_handover.algorithm import HandoverProblem
from skills.plan_handover.params import HandoverParams, closed_hand_check_targets, left_fingers


def registration_problem(reg: Any, category: CategoryConfig, robot: RobotModel, collision: CollisionModel,
                         params: HandoverParams, q_base: np.ndarray, finger_thickness_m: float,
                         deterministic: bool) -> HandoverProblem:
    """The handover problem of the registered object ``reg`` where it lies: its functional grasp, pose, deformed
    mesh and functional point; the category's right-hand pregrasp offset and closed fingers (when
    ``params.closed_hand_check``); the left fingers per supportive grasp (``params.left_hand_fingers``, pads
    ``finger_thickness_m`` thick [m]); the hands of ``q_base`` (31,)."""
    grasp = category.grasp
    return HandoverProblem(
        reg.T_world_palm_functional, robot, collision, params,
        T_world_object=reg.T_world_object,
        object_points_world=np.asarray(reg.deformed_mesh.vertices),
        q_base=q_base,
        functional_point_world=reg.functional_point_world,
        functional_pregrasp_offset_m=grasp.pregrasp_offset_m,
        right_hand_closed=closed_hand_check_targets(params, grasp.open_map(), grasp.closed_map()),
        left_hand=left_fingers(params, robot, finger_thickness_m),
        deterministic=deterministic)
