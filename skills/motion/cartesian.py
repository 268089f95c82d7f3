"""Cartesian straight-line motion of a tool frame (pregrasp -> grasp approaches, retreats).

The pose is interpolated from the current tool pose to the goal (position linearly, rotation
along the geodesic, i.e. SE(3) exp of a scaled log on each part), and IK tracks it step by
step seeded with the previous solution (one seed: continuity). A step whose joint motion
exceeds ``max_joint_step_rad`` (a branch flip) or that collides fails the whole approach.
"""

from __future__ import annotations

import time
from collections.abc import Sequence
from dataclasses import replace

import numpy as np
import pinocchio as pin

from skills.errors import InvalidInput
from skills.kinematics.collision import AllowedContact, CollisionModel
from skills.kinematics.ik import IkParams, solve_ik
from skills.kinematics.model import FullConfig, RobotModel
from skills.motion.planner import PlanResult
from skills.motion.resolution import edge_free, joint_resolution


def interpolate_pose(T_a: np.ndarray, T_b: np.ndarray, s: float) -> np.ndarray:
    """Pose (4x4) a fraction s in [0, 1] of the way from T_a to T_b (straight line + slerp)."""
    R_ab = T_a[:3, :3].T @ T_b[:3, :3]
    T = np.eye(4)
    T[:3, :3] = T_a[:3, :3] @ pin.exp3(s * pin.log3(R_ab))
    T[:3, 3] = (1.0 - s) * T_a[:3, 3] + s * T_b[:3, 3]
    return T


def linear_approach(model: RobotModel, arm: str, q_start: FullConfig, T_world_goal: np.ndarray,
                    steps: int = 10, frame: str | None = None, collision: CollisionModel | None = None,
                    allowed: Sequence[AllowedContact] = (), max_joint_step_rad: float = 0.25,
                    ik_params: IkParams | None = None) -> PlanResult:
    """Joint path (steps + 1, 7) moving ``frame`` of ``arm`` in a straight line to T_world_goal.

    Args:
        model: robot model.
        arm: ``left`` or ``right``.
        q_start: full configuration at the start (dict or (31,)); the other joints stay fixed.
        T_world_goal: (4, 4) goal pose of ``frame`` in the world.
        steps: number of Cartesian steps (>= 1).
        frame: tool frame (default the arm's tool frame).
        collision: if given, every edge is checked at 1 cm of motion (with ``allowed`` contacts).
        allowed: allowed contacts (e.g. the gripper on the object it approaches).
        max_joint_step_rad: largest joint change between two steps [rad].
        ik_params: IK parameters (one seed is used; tolerances as given).

    Returns:
        PlanResult (method ``linear``) over the arm's joints; found=False with the failing step.
    """
    t0 = time.perf_counter()
    if steps < 1:
        raise InvalidInput(f"steps must be >= 1, got {steps}")
    q_full = model.full_q(q_start)
    idx = model.group_indices(arm)
    names = model.arm_joint_names(arm)
    frame = frame or model.default_frame(arm)
    T_a = model.fk(q_full, frame)
    params = replace(ik_params or IkParams(), n_seeds=1, max_iters=60)
    res_rad = joint_resolution(collision, [arm], 0.01) if collision is not None else 0.0
    path = [q_full[idx].copy()]
    empty = np.zeros((0, 7))
    for k in range(1, steps + 1):
        T_k = interpolate_pose(T_a, np.asarray(T_world_goal, dtype=float), k / steps)
        r = solve_ik(model, arm, T_k, frame=frame, q_ref=path[-1], params=params, q_full=q_full)
        if not r.found:
            return PlanResult(False, empty, names, f"step {k}/{steps}: IK {r.reason}", time.perf_counter() - t0,
                              "linear")
        jump = float(np.max(np.abs(r.q - path[-1])))
        if jump > max_joint_step_rad:
            return PlanResult(False, empty, names, f"step {k}/{steps}: joint jump {jump:.2f} rad",
                              time.perf_counter() - t0, "linear")
        if collision is not None:
            ok, why = edge_free(collision, q_full, idx, path[-1], r.q, res_rad, allowed)
            if not ok:
                return PlanResult(False, empty, names, f"step {k}/{steps}: {why}", time.perf_counter() - t0,
                                  "linear")
        path.append(r.q)
    return PlanResult(True, np.array(path), names, "", time.perf_counter() - t0, "linear", res_rad)
