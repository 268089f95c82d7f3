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

from core.errors import InvalidInput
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


def swivel_line(model: RobotModel, arm: str, q_start: FullConfig, T_world_goal: np.ndarray, steps: int = 10,
                collision: CollisionModel | None = None, allowed: Sequence[AllowedContact] = (),
                max_joint_step_rad: float = 0.25, swivel_step_deg: float = 5.0, layer_size: int = 30,
                edge_retries: int = 5, lift_m: float = 0.0) -> PlanResult:
    """Joint path (steps + 1, 7) moving the arm's tool frame along the straight line and the shortest rotation
    to T_world_goal, its elbow free to move: for an S-R-S arm, every step's pose solved in closed form over a
    grid of elbow swivels (:func:`skills.kinematics.srs_ik.srs_ik`), and the collision-free solutions of
    consecutive steps chained by dynamic programming (least joint motion, no step over
    ``max_joint_step_rad`` in any joint). Numeric IK that tracks the line from the previous solution cannot
    move the elbow out of the way: it can drive the forearm into the table where the gripper turns in front of
    the camera. Other arms: :func:`linear_approach`.

    Args:
        model / arm / q_start / T_world_goal / steps / collision / allowed / max_joint_step_rad: as in
            :func:`linear_approach` (the other joints stay at ``q_start``).
        swivel_step_deg: grid of elbow swivel angles [deg].
        layer_size: collision-free solutions kept per step (the cheapest to reach first; at most four times as
            many are checked).
        edge_retries: how many times a path whose edge collides (checked at 1 cm of motion) is searched again
            without that edge.
        lift_m: the line bulges up by this much at its middle (a parabola over the line, world z) [m]: where
            the gripper turns low over the table, the forearm needs the room above it.

    Returns:
        PlanResult (method ``swivel_line``); its last configuration reaches T_world_goal but is the one the
        line leads to, not a given one.
    """
    from skills.kinematics.srs_ik import srs_arm, srs_ik

    t0 = time.perf_counter()
    if steps < 1:
        raise InvalidInput(f"steps must be >= 1, got {steps}")
    q_full = model.full_q(q_start)
    frame = model.default_frame(arm)
    geometry = srs_arm(model, arm, frame, q_full)
    if geometry is None:
        return linear_approach(model, arm, q_start, T_world_goal, steps, None, collision, allowed, max_joint_step_rad)
    idx = model.group_indices(arm)
    names = model.arm_joint_names(arm)
    T_a, T_b = model.fk(q_full, frame), np.asarray(T_world_goal, dtype=float)
    grid = np.radians(np.arange(-180.0, 180.0, swivel_step_deg))
    res_rad = joint_resolution(collision, [arm], 0.01) if collision is not None else 0.0
    empty = np.zeros((0, 7))

    def fail(why: str) -> PlanResult:
        return PlanResult(False, empty, names, why, time.perf_counter() - t0, "swivel_line")

    # layers of collision-free solutions; reach[k][i, j]: layer k's node i -> layer k + 1's node j within the step
    layers = [q_full[idx][None, :]]
    poses = [T_a]
    reach: list[np.ndarray] = []
    cost = np.zeros(1)
    for k in range(1, steps + 1):
        T_k = interpolate_pose(T_a, T_b, k / steps)
        T_k[2, 3] += 4.0 * lift_m * (k / steps) * (1.0 - k / steps)
        poses.append(T_k)
        qs, ok = srs_ik(geometry, T_k, grid)
        qs = qs[ok]
        if not len(qs):
            return fail(f"step {k}/{steps}: the pose is out of reach")
        prev = layers[-1]
        near = np.max(np.abs(prev[:, None, :] - qs[None, :, :]), axis=2) <= max_joint_step_rad
        step_cost = np.where(near, cost[:, None] + np.linalg.norm(prev[:, None, :] - qs[None, :, :], axis=2), np.inf)
        best = step_cost.min(axis=0)
        keep: list[int] = []
        for checked, j in enumerate(np.argsort(best)):  # at most 4 x layer_size collision checks per step
            if not np.isfinite(best[j]) or len(keep) >= layer_size or checked >= 4 * layer_size:
                break
            if collision is None or collision.is_free(model.with_arm(q_full, arm, qs[j]), allowed):
                keep.append(int(j))
        if not keep:
            return fail(f"step {k}/{steps}: no collision-free solution within {max_joint_step_rad} rad of the last")
        layers.append(qs[keep])
        reach.append(near[:, keep])
        cost = best[keep]
    banned: set[tuple[int, int, int]] = set()
    for _ in range(edge_retries + 1):
        # dynamic programming over the layers, edges that collided left out
        costs, parents = [np.zeros(1)], []
        for k in range(1, len(layers)):
            prev, cur = layers[k - 1], layers[k]
            c = np.where(reach[k - 1], costs[-1][:, None] + np.linalg.norm(prev[:, None, :] - cur[None, :, :], axis=2),
                         np.inf)
            for (kk, i, j) in banned:
                if kk == k:
                    c[i, j] = np.inf
            parents.append(np.argmin(c, axis=0))
            costs.append(c.min(axis=0))
        j = int(np.argmin(costs[-1]))
        if not np.isfinite(costs[-1][j]):
            return fail(f"no chain of collision-free steps ({len(banned)} edges collided)")
        chain = [j]
        for k in range(len(layers) - 1, 0, -1):
            chain.append(int(parents[k - 1][chain[-1]]))
        chain.reverse()
        path = np.array([layers[k][i] for k, i in enumerate(chain)])
        bad = _colliding_edge(collision, q_full, idx, path, res_rad, allowed)
        if bad is None:
            # the swivel grid makes the chain step like a staircase (one step turns the elbow a grid cell, the
            # next does not): smoothed, the arm moves evenly and the timing along the path can go faster
            smooth = _smoothed(model, arm, path, poses, q_full, max_joint_step_rad)
            if smooth is not None and _colliding_edge(collision, q_full, idx, smooth, res_rad, allowed) is None:
                path = smooth
            return PlanResult(True, path, names, "", time.perf_counter() - t0, "swivel_line", res_rad)
        banned.add((bad, chain[bad - 1], chain[bad]))
    return fail(f"every chain found had a colliding edge ({len(banned)} tried)")


def _colliding_edge(collision: CollisionModel | None, q_full: np.ndarray, idx: np.ndarray, path: np.ndarray,
                    res_rad: float, allowed: Sequence[AllowedContact]) -> int | None:
    """The first k whose edge path[k - 1] -> path[k] collides, or None."""
    if collision is None:
        return None
    for k in range(1, len(path)):
        if not edge_free(collision, q_full, idx, path[k - 1], path[k], res_rad, allowed)[0]:
            return k
    return None


def _smoothed(model: RobotModel, arm: str, path: np.ndarray, poses: Sequence[np.ndarray], q_full: np.ndarray,
              max_joint_step_rad: float, rounds: int = 4) -> np.ndarray | None:
    """The path with each inner waypoint moved to the IK solution of its pose nearest the mean of its
    neighbours (a few rounds: the elbow's swivel evens out while every waypoint stays on the line), or None
    when an IK fails or a step grows over ``max_joint_step_rad``."""
    params = IkParams(n_seeds=1, max_iters=30)
    out = path.copy()
    for _ in range(rounds):
        for k in range(1, len(out) - 1):
            r = solve_ik(model, arm, poses[k], q_ref=0.5 * (out[k - 1] + out[k + 1]), params=params, q_full=q_full)
            if not r.found:
                return None
            out[k] = r.q
    if np.max(np.abs(np.diff(out, axis=0))) > max_joint_step_rad:
        return None
    return out
