"""Damped-least-squares IK on the PyBullet model, for scripted tests and demos of the stand-in.

Not on the runtime path: the pipeline's IK lives in ``skills/kinematics`` (pinocchio). This
helper solves for one arm's 7 joints so that a link reaches ``T_world_target``; it resets the
simulated joints while iterating and restores them afterwards.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pybullet as pb

from sim.robot import SimRobot


@dataclass(frozen=True)
class IkResult:
    """found: position within 1 mm and orientation within 0.01 rad; q: arm joints [rad]."""

    found: bool
    q: dict[str, float]
    position_error_m: float
    rotation_error_rad: float
    reason: str = ""


def _rot_error(R_cur: np.ndarray, R_goal: np.ndarray) -> np.ndarray:
    """Rotation vector (world frame) taking R_cur to R_goal [rad]."""
    R_err = R_goal @ R_cur.T
    angle = np.arccos(np.clip((np.trace(R_err) - 1.0) / 2.0, -1.0, 1.0))
    if angle < 1e-9:
        return np.zeros(3)
    axis = np.array([R_err[2, 1] - R_err[1, 2], R_err[0, 2] - R_err[2, 0], R_err[1, 0] - R_err[0, 1]])
    s = np.linalg.norm(axis)
    if s < 1e-9:  # angle near pi
        w, v = np.linalg.eigh(R_err + R_err.T)
        return v[:, -1] * angle
    return axis / s * angle


def solve_arm_ik(robot: SimRobot, arm: str, link: str, T_world_target: np.ndarray,
                 q_seed: dict[str, float] | None = None, iterations: int = 300,
                 damping: float = 0.05, orientation_weight: float = 0.3) -> IkResult:
    """Solve the 7 joints of ``arm`` ('left_arm'|'right_arm') so ``link`` reaches ``T_world_target``.

    Args:
        robot: the simulated robot; its joint states are restored before returning.
        arm: joint group to move.
        link: URDF link whose frame must reach the target.
        T_world_target: 4x4 goal pose in the world frame [m].
        q_seed: start configuration (defaults to the current one).
        iterations: DLS iterations; damping: DLS damping; orientation_weight: [m/rad].
    """
    names = robot.config.groups[arm]
    cols = [robot.index_of(n) for n in names]
    q_all, _, _ = robot.state()
    saved = q_all.copy()
    q = q_all.copy()
    if q_seed:
        for n, v in q_seed.items():
            q[robot.index_of(n)] = v
    movable = [i for i in range(pb.getNumJoints(robot.body, physicsClientId=robot.client))
               if pb.getJointInfo(robot.body, i, physicsClientId=robot.client)[2] != pb.JOINT_FIXED]
    order = {robot.joint_index[n]: k for k, n in enumerate(robot.names)}
    link_idx = robot.link_index[link]

    def set_q(qv: np.ndarray) -> None:
        for k, n in enumerate(robot.names):
            pb.resetJointState(robot.body, robot.joint_index[n], float(qv[k]), physicsClientId=robot.client)

    err_p, err_r = np.inf, np.inf
    for _ in range(iterations):
        set_q(q)
        T = robot.link_pose(link)
        e_p = T_world_target[:3, 3] - T[:3, 3]
        e_r = _rot_error(T[:3, :3], T_world_target[:3, :3])
        err_p, err_r = float(np.linalg.norm(e_p)), float(np.linalg.norm(e_r))
        if err_p < 1e-4 and err_r < 1e-3:
            break
        q_mov = [float(q[order[i]]) if i in order else 0.0 for i in movable]
        jl, ja = pb.calculateJacobian(robot.body, link_idx, [0.0, 0.0, 0.0], q_mov, [0.0] * len(q_mov),
                                      [0.0] * len(q_mov), physicsClientId=robot.client)
        mov_pos = {i: k for k, i in enumerate(movable)}
        J = np.vstack([np.asarray(jl), orientation_weight * np.asarray(ja)])
        J = J[:, [mov_pos[robot.joint_index[n]] for n in names]]
        e = np.concatenate([e_p, orientation_weight * e_r])
        dq = J.T @ np.linalg.solve(J @ J.T + damping**2 * np.eye(6), e)
        step = np.clip(dq, -0.2, 0.2)
        q[cols] = np.clip(q[cols] + step, robot.lower[cols], robot.upper[cols])
    set_q(saved)
    found = err_p < 1e-3 and err_r < 1e-2
    return IkResult(found, {n: float(q[c]) for n, c in zip(names, cols, strict=True)}, err_p, err_r,
                    "" if found else f"residual {err_p * 1000:.1f} mm / {err_r:.3f} rad")
