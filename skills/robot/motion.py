"""Robot actions shared by the execution leaves: plan (OMPL) + time (ruckig) + execute (driver).

Every function runs in a leaf's worker thread and returns ``None`` on success or a
:class:`~skills.base.leaf.Failed` with the cause; ``cancel`` is polled between steps
(a halted leaf cancels the running goal, and the driver holds the arms).
"""

from __future__ import annotations

import threading
import time
from typing import Any

import numpy as np

from core.failures import Cause
from skills.base.context import SkillContext
from skills.base.leaf import Failed
from skills.robot.models import Kinematics, kinematics

LIMIT_SLACK_RAD = 1e-4  # measured or solved positions this close outside a limit are projected onto it
CARRY_STEP_M = 0.02  # the straight carry's IK steps: at most this far [m]
CARRY_STEP_DEG = 5.0  # and this much turn [deg] apart
CARRY_LIFTS_M = (0.0, 0.1, 0.2, 0.3)  # the straight carry's line, then bulging up this much at its middle [m]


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
        cause: Cause = "estop" if result.error == "estop" else "motion_execution_failed"
        return Failed(cause, f"{what}: {result.status} ({result.error}) {result.message}".strip(),
                      {"goal_id": result.goal_id, "error": result.error})
    return None


def move_joints(ctx: SkillContext, goal: dict[str, float], cancel: threading.Event, what: str,
                allowed: tuple[Any, ...] = (), fix_start_rad: float = 0.0, speed: float = 1.0) -> Failed | None:
    """Plan a collision-free joint path from the measured state to ``goal``, time it, execute it.

    Args:
        goal: target positions of arm joints [rad]; both arms move synchronised when it names both.
        allowed: collision regions where the hands may touch (grasping).
        fix_start_rad: when the start is in collision (a hand just let go of the object next to the
            other hand), step out of it by at most this much first (the planner's start fix).
        speed: fraction (0, 1] of the velocity limits (acceleration and jerk scale with its square and
            cube): carrying an object gently keeps it where the gripper holds it.
    """
    planned = plan_joints(ctx, goal, what, allowed=allowed, fix_start_rad=fix_start_rad)
    if planned is None or isinstance(planned, Failed):
        return planned
    if cancel.is_set():
        return Failed("motion_execution_failed", f"{what}: cancelled")
    return _time_and_execute(ctx, planned.path, planned.joint_names, cancel, what, speed)


def plan_joints(ctx: SkillContext, goal: dict[str, float], what: str, allowed: tuple[Any, ...] = (),
                fix_start_rad: float = 0.0, start: dict[str, float] | None = None) -> Any:
    """The collision-free joint path of :func:`move_joints` without moving: from ``start`` (default the
    measured state) to ``goal``. Returns the PlanResult, None when there is nothing to move, or a Failed."""
    import dataclasses

    from skills.motion.planner import PlannerParams, plan_motion

    kin = kinematics(ctx)
    start = start if start is not None else start_state(ctx)
    q_goal = {**start, **goal}
    if max(abs(goal[j] - start[j]) for j in goal) < 1e-3:
        return None
    groups = tuple(g for g in ("left_arm", "right_arm") if any(j in goal for j in ctx.robot.groups[g]))
    params = ctx.tree.skill_params("motion", PlannerParams)
    if fix_start_rad > 0:
        params = dataclasses.replace(params, fix_start_rad=fix_start_rad)
    result = plan_motion(kin.collision, start, q_goal, groups, params, allowed=allowed,
                         rng=np.random.default_rng(int(ctx.rng.integers(1 << 30))), deterministic=ctx.deterministic)
    if not result.found:  # deterministic: the record holds the search's work, not its (machine-dependent) seconds
        evidence = {"checks": result.checks} if ctx.deterministic else {"seconds": result.seconds}
        return Failed("motion_plan_failed", f"{what}: {result.reason}", evidence)
    return result


def scaled_limits(limits: dict[str, Any], speed: float) -> dict[str, Any]:
    """Joint limits with velocity x speed, acceleration x speed^2, jerk x speed^3 (positions unchanged)."""
    import dataclasses

    if not 0.0 < speed <= 1.0:
        raise ValueError(f"speed must lie in (0, 1], got {speed}")
    if speed == 1.0:
        return dict(limits)
    return {j: dataclasses.replace(lim, velocity=lim.velocity * speed, acceleration=lim.acceleration * speed ** 2,
                                   jerk=lim.jerk * speed ** 3) for j, lim in limits.items()}


def straight_carry(kin: Kinematics, start: dict[str, float], arm: str, q_goal_arm: np.ndarray,
                   allowed: tuple[Any, ...] = ()) -> Any:
    """The held object's carry from ``start`` to where ``q_goal_arm`` puts the tool, along the straight line and
    the shortest rotation (closed-form IK per step over the elbow swivels, every edge checked against the
    collision model, which holds the object: :func:`skills.motion.cartesian.swivel_line`), over lines that
    bulge up by ``CARRY_LIFTS_M`` in turn where the straight one is blocked.

    A held object turns in the gripper when the gripper turns more than it must: a planned joint-space path
    between the view pose and the handover pose can turn the left gripper far more than the rotation it needs,
    and the object's turn grows with it.

    Returns:
        The ``swivel_line`` PlanResult over the arm's joints (found=False where the line leaves the arm's reach
        or is blocked); its last configuration reaches the same tool pose as ``q_goal_arm`` but may differ from
        it (the elbow moves as the line needs, and q* came from another search).
    """
    import dataclasses
    import math

    from skills.motion.cartesian import swivel_line

    model = kin.model
    frame = model.default_frame(arm)
    q_start = model.full_q(start)
    T_a = model.fk(q_start, frame)
    T_b = model.fk(model.with_arm(q_start, arm, q_goal_arm), frame)
    angle = float(np.linalg.norm(_log3(T_a[:3, :3].T @ T_b[:3, :3])))
    line, seconds = None, 0.0
    for lift in CARRY_LIFTS_M:  # where the forearm would pass through the table, over a higher line
        steps = max(2, math.ceil(max((float(np.linalg.norm(T_b[:3, 3] - T_a[:3, 3])) + 2.0 * lift) / CARRY_STEP_M,
                                     math.degrees(angle) / CARRY_STEP_DEG)))
        line = swivel_line(model, arm, start, T_b, steps=steps, collision=kin.collision, allowed=allowed, lift_m=lift)
        seconds += line.seconds
        if line.found:
            break
    assert line is not None
    return dataclasses.replace(line, seconds=seconds)  # every line searched


def carry(ctx: SkillContext, arm: str, q_goal_arm: np.ndarray, cancel: threading.Event, what: str,
          allowed: tuple[Any, ...] = (), speed: float = 1.0) -> Failed | None:
    """Carry the held object to where ``q_goal_arm`` puts the tool: the :func:`straight_carry` timed through its
    steps without stopping at each, else (the line blocked or out of reach) the planned joint path."""
    line = straight_carry(kinematics(ctx), start_state(ctx), arm, q_goal_arm, allowed)
    record_line(ctx, what, line)
    if line.found:
        return execute_path(ctx, line, cancel, f"{what} (straight)", speed)
    return move_joints(ctx, arm_goal(ctx, arm, q_goal_arm), cancel, what, allowed=allowed, speed=speed)


def record_line(ctx: SkillContext, what: str, line: Any) -> None:
    """Write whether a :func:`straight_carry` (or a :func:`plan_joints` path) was found, and why not, to the run
    record."""
    if ctx.recorder is None:
        return
    if isinstance(line, Failed):
        ctx.recorder.event("straight_carry", what=what, found=False, reason=line.message)
    else:
        ctx.recorder.event("straight_carry", what=what, found=line.found, reason=line.reason,
                           steps=max(len(line.path) - 1, 0), seconds=round(line.seconds, 3))


def execute_path(ctx: SkillContext, line: Any, cancel: threading.Event, what: str, speed: float = 1.0,
                 along: bool = True) -> Failed | None:
    """Time a planned joint path and execute it: a dense one (a :func:`straight_carry`) as one motion along it
    (no stop at its waypoints), else (``along=False``, a :func:`plan_joints` path) stopping at each waypoint."""
    if cancel.is_set():
        return Failed("motion_execution_failed", f"{what}: cancelled")
    return _time_and_execute(ctx, line.path, line.joint_names, cancel, what, speed, along=along)


def _log3(R: np.ndarray) -> np.ndarray:
    import pinocchio as pin

    return np.asarray(pin.log3(R))


def _time_and_execute(ctx: SkillContext, path: np.ndarray, joints: tuple[str, ...], cancel: threading.Event,
                      what: str, speed: float = 1.0, along: bool = False) -> Failed | None:
    from skills.motion.timing import time_along, time_path

    lo = np.array([ctx.robot.limits[j].lower for j in joints])
    hi = np.array([ctx.robot.limits[j].upper for j in joints])
    over = np.maximum(lo - path, path - hi)
    k, j = np.unravel_index(int(np.argmax(over)), over.shape)
    if over[k, j] > LIMIT_SLACK_RAD:  # a planner or IK bug: report it as a typed failure with the evidence
        return Failed("motion_plan_failed", f"{what}: waypoint {k} has {joints[j]} {over[k, j]:.2g} rad outside "
                      "its position limits", {"joint": joints[j], "waypoint": int(k), "excess_rad": float(over[k, j])})
    timed = (time_along if along else time_path)(np.clip(path, lo, hi), joints,
                                                 scaled_limits(dict(ctx.robot.limits), speed))
    if not timed.found:
        return Failed("motion_plan_failed", f"{what}: timing failed: {timed.reason}")
    assert timed.trajectory is not None
    if ctx.recorder is not None:  # which motion each step took, and how long it was timed to take
        ctx.recorder.event("motion", what=what, waypoints=len(path), duration_s=round(timed.trajectory.duration_s, 3))
    return execute(ctx, timed.trajectory, cancel, what)


def move_linear(ctx: SkillContext, arm: str, T_world_goal: np.ndarray, cancel: threading.Event, what: str,
                frame: str | None = None, steps: int = 10, allowed: tuple[Any, ...] = (),
                check_collisions: bool = False) -> Failed | None:
    """Move ``arm``'s tool frame along the straight line to ``T_world_goal`` (IK per step, timed).

    Args:
        allowed: contact regions (used when ``check_collisions``).
        check_collisions: check every edge at 1 cm against the collision model.
    """
    from skills.motion.cartesian import linear_approach, swivel_line

    kin = kinematics(ctx)
    start = start_state(ctx)
    collision = kin.collision if check_collisions else None
    result = linear_approach(kin.model, arm, start, T_world_goal, steps=steps, frame=frame, collision=collision,
                             allowed=allowed)
    if not result.found and frame in (None, kin.model.default_frame(arm)):
        # numeric IK that tracks the line from the last solution can stall near a joint limit (even a lift's last
        # step, a fraction of a degree from the goal): the closed-form line, its elbow free, before giving up
        line = swivel_line(kin.model, arm, start, T_world_goal, steps=steps, collision=collision, allowed=allowed)
        if not line.found:
            return Failed("ik_failed", f"{what}: {result.reason}; with the elbow free: {line.reason}")
        result = line
    if not result.found:
        return Failed("ik_failed", f"{what}: {result.reason}")
    return _time_and_execute(ctx, result.path, result.joint_names, cancel, what)


def command_hand(ctx: SkillContext, side: str, positions: dict[str, float], efforts: dict[str, float]) -> Any:
    """Drive a hand and wait until its fingers settled; returns the driver's HandResult."""
    return ctx.client.hand(side, positions, efforts)


def wait_robot_time(ctx: SkillContext, seconds: float, wall_timeout_s: float = 3.0) -> None:
    """Return once ``seconds`` of robot time have passed (joint-state stamps), or after ``wall_timeout_s``.

    Under the lockstep clock robot time passes only while the robot does something, so the arms hold where
    they stand for ``seconds`` (a goal that keeps the measured positions)."""
    if ctx.deterministic:
        from core.trajectory import TrajectoryData

        state = ctx.client.joint_state()
        arms = [n for g in ("left_arm", "right_arm") for n in ctx.robot.groups[g]]
        q = state.as_dict()
        ctx.client.execute(TrajectoryData(tuple(arms), np.array([float(seconds)]),
                                          np.array([[q[n] for n in arms]]), None))
        return
    t_end = ctx.client.joint_state().stamp_s + seconds
    wall_end = time.monotonic() + wall_timeout_s
    while ctx.client.joint_state().stamp_s < t_end and time.monotonic() < wall_end:
        time.sleep(0.02)
