"""Named test problems shared by the kinematics, motion and view-pose tests (qpsolvers style)."""

from __future__ import annotations

import numpy as np

from core.robot_config import load_robot_config
from skills.kinematics.ik import solve_ik
from skills.kinematics.model import RobotModel

CFG = load_robot_config()
MODEL = RobotModel.from_config(CFG)


def tool_down(p: list[float]) -> np.ndarray:
    """Tool pose (4, 4) at ``p`` [m], world, with its approach axis (z) pointing down."""
    T = np.eye(4)
    T[:3, :3] = np.diag([1.0, -1.0, -1.0])
    T[:3, 3] = p
    return T


def left_arm_at(p: list[float]) -> np.ndarray:
    """Full configuration (31,): home, with the left gripper pointing down at ``p`` [m]."""
    r = solve_ik(MODEL, "left", tool_down(p))
    assert r.found, r.reason
    return MODEL.with_arm(MODEL.home, "left", r.q)
