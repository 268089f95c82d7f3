"""Damped-least-squares inverse kinematics of one 7-DoF arm, within joint limits, multi-seed.

Seeds: ``q_ref`` first, then seeded uniform random configurations within the limits. Each
seed runs a few Gauss-Newton steps damped by lambda (Levenberg-Marquardt style) on the tool
frame's SE(3) error, clamping to the position limits after every step. Of the converged
solutions, the one closest to ``q_ref`` (Euclidean in joint space) is returned.

A cheap early reject runs first: the wrist centre (joint-6 origin, fixed in the tool frame
because joint 7 turns about an axis through it) must lie within the annulus the shoulder can
reach, ``[d_min, upper_arm + forearm]`` where ``d_min`` follows from the elbow limit.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from core.errors import InvalidInput
from skills.kinematics.model import FullConfig, RobotModel


@dataclass(frozen=True)
class IkParams:
    """Parameters of :func:`solve_ik`.

    Attributes:
        max_iters: DLS iterations per seed.
        n_seeds: seeds in total (q_ref first, the rest seeded random).
        n_solutions: stop after this many converged seeds (1 = first success).
        damping: lambda^2 of the damped pseudo-inverse [m^2].
        max_step_rad: cap of the largest joint step per iteration [rad].
        position_tol_m: convergence tolerance of the tool position [m].
        rotation_tol_rad: convergence tolerance of the tool orientation [rad].
        reach_margin_m: slack of the reachability early-reject [m].
        stall_window / stall_ratio: a seed is abandoned when its error (m + 0.1 m/rad) is not
            below ``stall_ratio`` x the error ``stall_window`` iterations earlier.
    """

    max_iters: int = 40
    n_seeds: int = 6
    n_solutions: int = 1
    damping: float = 1e-6
    max_step_rad: float = 0.6
    position_tol_m: float = 2e-4
    rotation_tol_rad: float = math.radians(0.1)
    reach_margin_m: float = 0.01
    stall_window: int = 8
    stall_ratio: float = 0.95

    def __post_init__(self) -> None:
        if self.max_iters < 1 or self.n_seeds < 1 or self.n_solutions < 1:
            raise InvalidInput("IkParams: max_iters, n_seeds and n_solutions must be >= 1")
        if self.damping < 0 or self.max_step_rad <= 0 or self.position_tol_m <= 0 or self.rotation_tol_rad <= 0:
            raise InvalidInput("IkParams: damping >= 0, max_step_rad/position_tol_m/rotation_tol_rad > 0")
        if self.stall_window < 1 or not 0 < self.stall_ratio <= 1:
            raise InvalidInput("IkParams: stall_window >= 1 and 0 < stall_ratio <= 1")


@dataclass(frozen=True)
class IkResult:
    """Result of one IK query.

    Attributes:
        found: True if a configuration within tolerance and limits was found.
        q: (7,) arm joint positions [rad] (the best attempt when not found; q_ref if rejected early).
        position_error_m: tool position error of ``q`` [m].
        rotation_error_rad: tool rotation error (angle of the residual rotation) of ``q`` [rad].
        reason: empty on success, else why (``unreachable: ...``, ``no convergence ...``).
        seconds: wall time of the query [s].
        seeds_tried: seeds actually run (0 when rejected early).
    """

    found: bool
    q: np.ndarray
    position_error_m: float
    rotation_error_rad: float
    reason: str
    seconds: float
    seeds_tried: int = 0


class _Solver:
    """Per-(model, arm) cached pieces; keeps pinocchio Data allocated between calls."""

    def __init__(self, robot: RobotModel, arm: str) -> None:
        self.chain = robot.chains[arm]
        self.data = self.chain.model.createData()
        pin.forwardKinematics(self.chain.model, self.data, np.zeros(7))
        M6_in_7 = self.data.oMi[7].actInv(self.data.oMi[6])
        p = np.array(M6_in_7.translation)
        # the wrist-centre early reject is valid only if joint 7 turns about an axis through it
        self.wrist_in_last: np.ndarray | None = p if np.linalg.norm(p[:2]) < 1e-9 else None
        lu, lf = self.chain.upper_arm_m, self.chain.forearm_m
        qmax = float(max(abs(self.chain.lower[3]), abs(self.chain.upper[3])))
        self.reach_max = lu + lf
        self.reach_min = math.sqrt(max(lu * lu + lf * lf + 2 * lu * lf * math.cos(qmax), 0.0))


def _solver(robot: RobotModel, arm: str) -> _Solver:
    cache: dict[str, _Solver] = robot.__dict__.setdefault("_ik_solvers", {})
    if arm not in cache:
        cache[arm] = _Solver(robot, arm)
    return cache[arm]


def reachable(robot: RobotModel, arm: str, T_world_tool: np.ndarray, T_last_tool: np.ndarray,
              margin_m: float = 0.01) -> tuple[bool, str]:
    """Cheap necessary condition for IK: is the wrist centre within the arm's reach annulus?

    Args:
        T_world_tool: (4, 4) target pose of the tool frame, world.
        T_last_tool: (4, 4) tool frame in the arm's last joint frame.
        margin_m: slack added to both bounds [m].

    Returns:
        (ok, reason) with reason empty when ok.
    """
    s = _solver(robot, arm)
    if s.wrist_in_last is None:
        return True, ""
    T_world_last = T_world_tool @ np.linalg.inv(T_last_tool)
    p_wrist = T_world_last[:3, :3] @ s.wrist_in_last + T_world_last[:3, 3]
    d = float(np.linalg.norm(p_wrist - s.chain.shoulder_world))
    if d > s.reach_max + margin_m:
        return False, f"unreachable: wrist {d:.3f} m from the shoulder > reach {s.reach_max:.3f} m"
    if d < s.reach_min - margin_m:
        return False, f"unreachable: wrist {d:.3f} m from the shoulder < elbow-limited {s.reach_min:.3f} m"
    return True, ""


def reachable_many(robot: RobotModel, arm: str, T_world_tools: np.ndarray, T_last_tool: np.ndarray,
                   margin_m: float = 0.01) -> np.ndarray:
    """:func:`reachable` of N tool poses (N, 4, 4) at once: (N,) bool."""
    T = np.asarray(T_world_tools, dtype=float).reshape(-1, 4, 4)
    s = _solver(robot, arm)
    if s.wrist_in_last is None:
        return np.ones(len(T), dtype=bool)
    T_world_last = T @ np.linalg.inv(T_last_tool)
    p_wrist = T_world_last[:, :3, :3] @ s.wrist_in_last + T_world_last[:, :3, 3]
    d = np.linalg.norm(p_wrist - s.chain.shoulder_world, axis=1)
    return (d <= s.reach_max + margin_m) & (d >= s.reach_min - margin_m)


def _errors(T_a: np.ndarray, T_b: np.ndarray) -> tuple[float, float]:
    """Position [m] and rotation [rad] distance between two poses."""
    dp = float(np.linalg.norm(T_a[:3, 3] - T_b[:3, 3]))
    c = (np.trace(T_a[:3, :3].T @ T_b[:3, :3]) - 1.0) / 2.0
    return dp, float(math.acos(min(1.0, max(-1.0, c))))


def solve_ik(robot: RobotModel, arm: str, T_world_target: np.ndarray, frame: str | None = None,
             q_ref: np.ndarray | None = None, params: IkParams | None = None,
             rng: np.random.Generator | None = None, q_full: FullConfig | None = None) -> IkResult:
    """IK of ``arm`` so that ``frame`` reaches ``T_world_target``.

    Args:
        robot: the robot model.
        arm: ``left`` or ``right``.
        T_world_target: (4, 4) target pose of ``frame`` in the world frame.
        frame: tool frame moved by the arm (default ``left_ee`` / ``right_palm_center``; any
            frame below the arm's last joint, e.g. ``right_index_tip``).
        q_ref: (7,) reference and first seed [rad]; default the arm's home.
        params: solver parameters.
        rng: random generator for the extra seeds (default seeded with 0: deterministic).
        q_full: full configuration supplying the hand joints (matters for finger-tip frames).

    Returns:
        IkResult; ``found=False`` is an expected outcome, not an exception.

    Raises:
        InvalidInput: unknown arm/frame or a malformed target.
    """
    t0 = time.perf_counter()
    params = params or IkParams()
    s = _solver(robot, arm)
    chain = s.chain
    T_world_target = np.asarray(T_world_target, dtype=float)
    if T_world_target.shape != (4, 4) or not np.all(np.isfinite(T_world_target)):
        raise InvalidInput(f"T_world_target must be a finite 4x4 pose, got shape {T_world_target.shape}")
    q_full_arr = robot.full_q(q_full)
    if q_ref is None:
        q_ref = q_full_arr[robot.group_indices(arm)]
    q_ref = np.clip(np.asarray(q_ref, dtype=float).reshape(7), chain.lower, chain.upper)
    frame = frame or robot.default_frame(arm)
    T_last_tool = robot.T_last_frame(q_full_arr, arm, frame)
    ok, why = reachable(robot, arm, T_world_target, T_last_tool, params.reach_margin_m)
    if not ok:
        return IkResult(False, q_ref, math.inf, math.inf, why, time.perf_counter() - t0, 0)
    M_last_tool = pin.SE3(T_last_tool)
    M_goal = pin.SE3(T_world_target)
    Ad_tool_last = M_last_tool.inverse().toActionMatrix()  # motion: last-joint frame -> tool frame
    rng = rng if rng is not None else np.random.default_rng(0)
    model, data = chain.model, s.data
    eye6 = np.eye(6)
    lower, upper = chain.lower, chain.upper
    p_goal = M_goal.translation
    solutions: list[np.ndarray] = []
    best = (math.inf, q_ref, math.inf, math.inf)
    seeds = 0
    for k in range(params.n_seeds):
        q = q_ref.copy() if k == 0 else rng.uniform(lower, upper)
        seeds += 1
        history: list[float] = []
        for it in range(params.max_iters):
            pin.computeJointJacobians(model, data, q)
            M_tool = data.oMi[7] * M_last_tool
            M_err = M_tool.actInv(M_goal)
            err = pin.log6(M_err).vector  # (6,) in the tool frame
            ep, er = float(np.linalg.norm(M_tool.translation - p_goal)), float(np.linalg.norm(err[3:]))
            if ep < params.position_tol_m and er < params.rotation_tol_rad:
                solutions.append(q.copy())
                break
            history.append(ep + 0.1 * er)
            if it >= params.stall_window and history[-1] > params.stall_ratio * history[-1 - params.stall_window]:
                break  # stalled (typically pinned at joint limits): next seed
            J = Ad_tool_last @ pin.getJointJacobian(model, data, 7, pin.LOCAL)
            J = pin.Jlog6(M_err.inverse()) @ J
            dq = J.T @ np.linalg.solve(J @ J.T + params.damping * eye6, err)
            step = float(np.abs(dq).max())
            if step > params.max_step_rad:
                dq *= params.max_step_rad / step
            q = np.minimum(np.maximum(q + dq, lower), upper)
        if not solutions or not np.array_equal(solutions[-1], q):
            pin.forwardKinematics(model, data, q)
            T_tool = (data.oMi[7] * M_last_tool).homogeneous
            ep, er = _errors(T_tool, T_world_target)
            if ep + 0.1 * er < best[0]:
                best = (ep + 0.1 * er, q.copy(), ep, er)
        if len(solutions) >= params.n_solutions:
            break
    if not solutions:
        return IkResult(False, best[1], best[2], best[3],
                        f"no convergence from {seeds} seeds (best {best[2] * 1000:.1f} mm, "
                        f"{math.degrees(best[3]):.2f} deg)", time.perf_counter() - t0, seeds)
    q_best = min(solutions, key=lambda qs: float(np.linalg.norm(qs - q_ref)))
    pin.forwardKinematics(model, data, q_best)
    ep, er = _errors((data.oMi[7] * M_last_tool).homogeneous, T_world_target)
    return IkResult(True, q_best, ep, er, "", time.perf_counter() - t0, seeds)
