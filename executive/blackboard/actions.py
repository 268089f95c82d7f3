"""Robot actions shared by the execution leaves: plan (OMPL) + time (ruckig) + execute (driver).

Every function runs in a leaf's worker thread and returns ``None`` on success or a
:class:`~executive.blackboard.skill.Failed` with the cause; ``cancel`` is polled between steps
(a halted leaf cancels the running goal, and the driver holds the arms).
"""

from __future__ import annotations

import threading
from dataclasses import dataclass
from typing import Any

import numpy as np

from executive.blackboard.context import SkillContext
from executive.blackboard.skill import Failed

_local = threading.local()


@dataclass
class Kinematics:
    """Per-thread robot model and collision model (pinocchio Data is not thread-safe)."""

    model: Any
    collision: Any
    points_key: int | None = None


def kinematics(ctx: SkillContext) -> Kinematics:
    """This thread's RobotModel and CollisionModel for ``ctx.robot``."""
    from skills.kinematics.collision import CollisionModel
    from skills.kinematics.model import RobotModel

    kin = getattr(_local, "kin", None)
    if kin is None or kin.model.cfg is not ctx.robot:
        model = RobotModel.from_config(ctx.robot)
        kin = Kinematics(model, CollisionModel(model))
        _local.kin = kin
    return kin


def set_obstacles(kin: Kinematics, points_world: np.ndarray | None) -> None:
    """Observed points as static obstacles (EDT rebuilt only when they change)."""
    key = None if points_world is None else id(points_world)
    if key != kin.points_key:
        kin.collision.set_static_points(points_world)
        kin.points_key = key


def translation(xyz: Any) -> np.ndarray:
    """A pure translation (4, 4) by ``xyz`` (3,) [m] (right-multiply for an offset in a tool frame)."""
    T = np.eye(4)
    T[:3, 3] = np.asarray(xyz, dtype=float)
    return T


def transform_points(T: np.ndarray, points: np.ndarray) -> np.ndarray:
    """(N, 3) points moved by the pose ``T`` (4, 4): ``R p + t``."""
    return np.asarray(points) @ T[:3, :3].T + T[:3, 3]


def object_seen_in_hand(ctx: SkillContext, q: dict[str, float], side: str, frame: Any, registration: Any,
                        T_world_object: np.ndarray, tol_m: float, min_z_world: float = -np.inf) -> int:
    """Depth points of ``frame`` on the registered surface placed at ``T_world_object``, not counting
    the neighbourhood of ``side``'s hand links at ``q`` (the fingers touch the surface) nor points
    at or below ``min_z_world`` [m]."""
    from skills.grasp.inhand import HAND_LINKS, depth_points_world, surface_points_seen

    kin = kinematics(ctx)
    surface = transform_points(T_world_object, registration.mesh_in_object_frame().vertices)
    hand = np.array([kin.model.fk(q, link)[:3, 3] for link in HAND_LINKS[side]])
    cloud = depth_points_world(frame.depth, frame.K, frame.T_world_camera)
    cloud = cloud[cloud[:, 2] > min_z_world]
    return surface_points_seen(cloud, surface, tol_m, hand, 0.03)


def object_box(registration: Any) -> tuple[np.ndarray, float]:
    """Box centre (3,) of the registered mesh in its object frame and its bounding radius [m]."""
    v = np.asarray(registration.mesh_in_object_frame().vertices)
    center = 0.5 * (v.min(axis=0) + v.max(axis=0))
    return center, float(np.linalg.norm(v - center, axis=1).max())


def measured_q(ctx: SkillContext) -> dict[str, float]:
    """The robot's measured joint positions by name [rad]."""
    return ctx.client.joint_state().as_dict()


def start_state(ctx: SkillContext) -> dict[str, float]:
    """The measured joint positions projected into the position limits [rad]: after contact a joint
    may sit a hair outside its limit, and a motion planned from there would be refused."""
    limits = ctx.robot.limits
    return {j: min(max(v, limits[j].lower), limits[j].upper) if j in limits else v for j, v in measured_q(ctx).items()}


def arm_goal(ctx: SkillContext, arm: str, q_arm: np.ndarray) -> dict[str, float]:
    names = ctx.robot.groups[f"{arm}_arm"]
    return {n: float(v) for n, v in zip(names, q_arm, strict=True)}


def execute(ctx: SkillContext, trajectory: Any, cancel: threading.Event, what: str) -> Failed | None:
    """Send a timed trajectory and wait for it; ``motion_execution_failed`` unless it succeeded."""
    if cancel.is_set():
        return Failed("motion_execution_failed", f"{what}: cancelled")
    result = ctx.client.execute(trajectory)
    if result.status == "driver_lost":
        return Failed("driver_lost", f"{what}: {result.message or 'driver lost'}")
    if result.status == "driver_timeout":
        return Failed("driver_timeout", f"{what}: {result.message or 'no result'}")
    if not result.success:
        cause = "estop" if result.error == "estop" else "motion_execution_failed"
        return Failed(cause, f"{what}: {result.status} ({result.error}) {result.message}".strip(),
                      {"goal_id": result.goal_id, "error": result.error})
    return None


def move_joints(ctx: SkillContext, goal: dict[str, float], cancel: threading.Event, what: str,
                allowed: tuple[Any, ...] = (), fix_start_rad: float = 0.0) -> Failed | None:
    """Plan a collision-free joint path from the measured state to ``goal``, time it, execute it.

    Args:
        goal: target positions of arm joints [rad]; both arms move synchronised when it names both.
        allowed: collision regions where the hands may touch (grasping).
        fix_start_rad: when the start is in collision (a hand just let go of the object next to the
            other hand), step out of it by at most this much first (the planner's start fix).
    """
    import dataclasses

    from skills.motion.planner import PlannerParams, plan_motion

    kin = kinematics(ctx)
    start = start_state(ctx)
    q_goal = {**start, **goal}
    if max(abs(goal[j] - start[j]) for j in goal) < 1e-3:
        return None
    groups = tuple(g for g in ("left_arm", "right_arm") if any(j in goal for j in ctx.robot.groups[g]))
    params = ctx.tree.skill_params("motion", PlannerParams)
    if fix_start_rad > 0:
        params = dataclasses.replace(params, fix_start_rad=fix_start_rad)
    result = plan_motion(kin.collision, start, q_goal, groups, params, allowed=allowed,
                         rng=np.random.default_rng(int(ctx.rng.integers(1 << 30))))
    if not result.found:
        return Failed("motion_plan_failed", f"{what}: {result.reason}", {"seconds": result.seconds})
    if cancel.is_set():
        return Failed("motion_execution_failed", f"{what}: cancelled")
    return _time_and_execute(ctx, result.path, result.joint_names, cancel, what)


def _time_and_execute(ctx: SkillContext, path: np.ndarray, joints: tuple[str, ...], cancel: threading.Event,
                      what: str) -> Failed | None:
    from skills.motion.timing import time_path

    timed = time_path(path, joints, ctx.robot.limits)
    if not timed.found:
        return Failed("motion_plan_failed", f"{what}: timing failed: {timed.reason}")
    return execute(ctx, timed.trajectory, cancel, what)


def move_linear(ctx: SkillContext, arm: str, T_world_goal: np.ndarray, cancel: threading.Event, what: str,
                frame: str | None = None, steps: int = 10, allowed: tuple[Any, ...] = (),
                check_collisions: bool = False) -> Failed | None:
    """Move ``arm``'s tool frame along the straight line to ``T_world_goal`` (IK per step, timed).

    Args:
        allowed: contact regions (used when ``check_collisions``).
        check_collisions: check every edge at 1 cm against the collision model.
    """
    from skills.motion.cartesian import linear_approach

    kin = kinematics(ctx)
    start = start_state(ctx)
    result = linear_approach(kin.model, arm, start, T_world_goal, steps=steps, frame=frame,
                             collision=kin.collision if check_collisions else None, allowed=allowed)
    if not result.found:
        return Failed("ik_failed", f"{what}: {result.reason}")
    return _time_and_execute(ctx, result.path, result.joint_names, cancel, what)


def command_hand(ctx: SkillContext, side: str, positions: dict[str, float], efforts: dict[str, float]) -> Any:
    """Drive a hand and wait until its fingers settled; returns the driver's HandResult."""
    return ctx.client.hand(side, positions, efforts)
