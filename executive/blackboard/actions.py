"""Robot actions shared by the execution leaves: plan (OMPL) + time (ruckig) + execute (driver).

Every function runs in a leaf's worker thread and returns ``None`` on success or a
:class:`~executive.blackboard.skill.Failed` with the cause; ``cancel`` is polled between steps
(a halted leaf cancels the running goal, and the driver holds the arms).
"""

from __future__ import annotations

import threading
import time
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np

from executive.blackboard.context import SkillContext
from executive.blackboard.skill import Failed
from skills.grasp.inhand import MIN_SEEN

_local = threading.local()


@dataclass
class Kinematics:
    """Per-thread robot model and collision model (pinocchio Data is not thread-safe)."""

    model: Any
    collision: Any
    points: np.ndarray | None = None  # the static points the collision model holds (kept: compared by identity)


SEE_THROUGH_M = 0.03  # a depth reading this far behind an expected surface point sees through it
HAND_EXCLUDE_M = 0.03  # depth points this close to a hand link frame are the hand, not the object
SELF_FILTER_PAD_M = 0.0  # and points inside a hand's collision sphere (they overshoot the links by ~1 cm)
LIMIT_SLACK_RAD = 1e-4  # measured or solved positions this close outside a limit are projected onto it
CARRY_STEP_M = 0.02  # the straight carry's IK steps: at most this far [m]
CARRY_STEP_DEG = 5.0  # and this much turn [deg] apart
HOLD_CONFIRM_S = 1.5  # robot time before the second look that confirms the right hand's hold [s]
CARRY_LIFTS_M = (0.0, 0.1, 0.2, 0.3)  # the straight carry's line, then bulging up this much at its middle [m]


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
    """Observed points as static obstacles (EDT rebuilt only when another array is given). The array itself is
    kept and compared by identity: an ``id`` alone could be reused by a new array once the old one is freed, and
    which obstacles a search sees would then depend on memory reuse."""
    if points_world is not kin.points:
        kin.collision.set_static_points(points_world)
        kin.points = points_world


def translation(xyz: Any) -> np.ndarray:
    """A pure translation (4, 4) by ``xyz`` (3,) [m] (right-multiply for an offset in a tool frame)."""
    T = np.eye(4)
    T[:3, 3] = np.asarray(xyz, dtype=float)
    return T


def transform_points(T: np.ndarray, points: np.ndarray) -> np.ndarray:
    """(N, 3) points moved by the pose ``T`` (4, 4): ``R p + t``."""
    return np.asarray(points) @ T[:3, :3].T + T[:3, 3]


def _hand_regions(ctx: SkillContext, q: dict[str, float], side: str) -> tuple[np.ndarray, np.ndarray]:
    """Centres (E, 3) and radii (E,) of the robot regions whose depth points are the hands, not the object:
    the neighbourhood of ``side``'s hand link frames, and both hands' collision spheres (the closed fingers
    sit where the object should be; the arms' spheres, up to 7 cm, are too coarse to filter with)."""
    from skills.grasp.inhand import HAND_LINKS

    kin = kinematics(ctx)
    hand = np.array([kin.model.fk(q, link)[:3, 3] for link in HAND_LINKS[side]])
    centres, radii = kin.collision.sphere_centers(kin.model.full_q(q))
    hands = np.isin(np.asarray(kin.collision.spheres.group), ("left_hand", "right_hand"))
    return (np.vstack([hand, centres[hands]]),
            np.concatenate([np.full(len(hand), HAND_EXCLUDE_M), radii[hands] + SELF_FILTER_PAD_M]))


def depth_without_hand(ctx: SkillContext, q: dict[str, float], frame: Any, side: str) -> np.ndarray:
    """A copy of ``frame.depth`` with the pixels of ``side``'s hand (inside its collision spheres, padded)
    set missing: the in-hand measurement at the handover pose must not fit the other hand."""
    from skills.grasp.inhand import outside_regions
    from skills.perceive.cloud import depth_to_world

    kin = kinematics(ctx)
    centres, radii = kin.collision.sphere_centers(kin.model.full_q(q))
    mine = np.asarray(kin.collision.spheres.group) == f"{side}_hand"
    depth = np.array(frame.depth, dtype=np.float32, copy=True)
    points, pixels = depth_to_world(depth, frame.K, frame.T_world_camera)
    hand = ~outside_regions(points, centres[mine], radii[mine] + SELF_FILTER_PAD_M)
    depth.reshape(-1)[pixels[hand]] = 0.0
    return depth


def _cloud(frame: Any, min_z_world: float) -> np.ndarray:
    from skills.grasp.inhand import depth_points_world

    cloud = depth_points_world(frame.depth, frame.K, frame.T_world_camera)
    return cloud[cloud[:, 2] > min_z_world]


def object_seen_in_hand(ctx: SkillContext, q: dict[str, float], side: str, frame: Any, registration: Any,
                        T_world_object: np.ndarray, tol_m: float, min_z_world: float = -np.inf) -> int:
    """Depth points of ``frame`` on the registered surface placed at ``T_world_object``, not counting
    the hands (:func:`_hand_regions`) nor points at or below ``min_z_world`` [m]."""
    from skills.grasp.inhand import surface_points_seen

    surface = transform_points(T_world_object, registration.mesh_in_object_frame().vertices)
    exclude, radius = _hand_regions(ctx, q, side)
    return surface_points_seen(_cloud(frame, min_z_world), surface, tol_m, exclude, radius)


@dataclass(frozen=True)
class ObjectEvidence:
    """What a depth frame says about the object at an expected pose.

    Attributes:
        seen: observed points on the expected surface (the object is there).
        seen_through: expected surface points the camera sees through (nothing is there).
        near_hand: observed points next to the hand that are not the hand (something held, perhaps
            turned in the grasp); counted only when the object is absent from its expected pose.
    """

    seen: int
    seen_through: int
    near_hand: int = 0

    @property
    def present(self) -> bool:
        return self.seen >= MIN_SEEN

    @property
    def absent(self) -> bool:
        """Not there, and the view was clear enough to tell (not merely hidden by the robot)."""
        return not self.present and self.seen_through >= MIN_SEEN

    @property
    def gone(self) -> bool:
        """Absent from its expected pose and nothing else next to the hand either: the hand lost it."""
        return self.absent and self.near_hand < MIN_SEEN

    def describe(self) -> str:
        return f"{self.seen_through} points behind it, {self.seen} on it, {self.near_hand} next to the hand"


def object_evidence(ctx: SkillContext, q: dict[str, float], side: str, frame: Any, registration: Any,
                    T_world_object: np.ndarray, tol_m: float, min_z_world: float = -np.inf) -> ObjectEvidence:
    """Points seen on the registered surface at ``T_world_object`` (as :func:`object_seen_in_hand`
    counts them), surface points seen through (the camera sees past where the object should be), and,
    when it is absent there, points that are not the hands within the object's bounding radius of
    ``side``'s tool frame (something held, perhaps turned in the grasp)."""
    from skills.grasp.inhand import outside_regions, surface_points_seen, surface_points_seen_through

    surface = transform_points(T_world_object, registration.mesh_in_object_frame().vertices)
    cloud = _cloud(frame, min_z_world)
    exclude, radius = _hand_regions(ctx, q, side)
    seen = surface_points_seen(cloud, surface, tol_m, exclude, radius)
    through = surface_points_seen_through(frame.depth, frame.K, frame.T_world_camera, surface, SEE_THROUGH_M)
    evidence = ObjectEvidence(seen, through)
    if evidence.absent:
        tool = kinematics(ctx).model.fk(q, ctx.robot.frames["left_ee" if side == "left" else "right_palm_center"])
        near = cloud[np.linalg.norm(cloud - tool[:3, 3], axis=1) < object_box(registration)[1]]
        evidence = ObjectEvidence(seen, through, int(outside_regions(near, exclude, radius).sum()))
    return evidence


def object_box(registration: Any) -> tuple[np.ndarray, float]:
    """Box centre (3,) of the registered mesh in its object frame and its bounding radius [m]."""
    v = np.asarray(registration.mesh_in_object_frame().vertices)
    center = 0.5 * (v.min(axis=0) + v.max(axis=0))
    return center, float(np.linalg.norm(v - center, axis=1).max())


def held_spheres(registration: Any, T_ee_object: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """:func:`object_spheres` of an object held at ``T_ee_object`` (4, 4) in the left gripper, as
    ``CollisionModel.set_held_object`` takes them: (radii (K,), centres (K, 3) in ``left_ee``)."""
    centres, radii = object_spheres(registration)
    return radii, transform_points(T_ee_object, centres)


def object_spheres(registration: Any, k: int = 4) -> tuple[np.ndarray, np.ndarray]:
    """K spheres covering the registered mesh, in its object frame: the vertices cut into K slabs along
    their principal axis, each slab's box centre and bounding radius. Returns (centres (K, 3), radii (K,))."""
    v = np.asarray(registration.mesh_in_object_frame().vertices, dtype=float)
    mean = v.mean(axis=0)
    axis = np.linalg.svd(v - mean, full_matrices=False)[2][0]
    s = (v - mean) @ axis
    edges = np.linspace(s.min(), s.max(), k + 1)
    centres, radii = [], []
    for i in range(k):
        part = v[(s >= edges[i]) & (s <= edges[i + 1])]
        if len(part) == 0:
            continue
        c = 0.5 * (part.min(axis=0) + part.max(axis=0))
        centres.append(c)
        radii.append(float(np.linalg.norm(part - c, axis=1).max()) + 1e-3)
    return np.array(centres), np.array(radii)


def collision_free_ik(kin: Kinematics, arm: str, T_world_tool: np.ndarray, q_ref: np.ndarray, q_full: Any,
                      tries: int, rng: np.random.Generator, q_check: Any = None,
                      allowed: tuple[Any, ...] = ()) -> Any | None:
    """An IK solution of ``arm`` for ``T_world_tool`` that is collision-free: the one nearest ``q_ref`` first,
    then from ``tries - 1`` random references within the joint limits.

    Args:
        q_full: the full configuration the IK holds the other joints at.
        q_check: the full configuration the solution replaces ``arm`` in for the collision check (``q_full``
            when None; e.g. the other arm at its goal).
        allowed: contact regions the check allows.

    Returns:
        The IK result (``.q`` the arm's joints), or None when no try gave a collision-free solution.
    """
    idx = kin.model.group_indices(arm)
    base = q_full if q_check is None else q_check
    for k in range(tries):
        ref = q_ref if k == 0 else rng.uniform(kin.model.lower[idx], kin.model.upper[idx])
        r = kin.model.ik(arm, T_world_tool, q_ref=ref, q_full=q_full)
        if r.found and kin.collision.is_free(kin.model.with_arm(base, arm, r.q), allowed):
            return r
    return None


def record_estimate(ctx: SkillContext, stage: str, **poses: Any) -> None:
    """Write what a skill believes (poses as 4x4 lists, points) to the run record as an ``estimate`` event,
    stamped with the robot time: comparing a run with the stand-in's ground truth starts from these."""
    if ctx.recorder is None:
        return
    try:
        robot_t = float(ctx.client.joint_state().stamp_s)
    except Exception:  # noqa: BLE001 - a record line never fails a skill
        robot_t = None
    ctx.recorder.event("estimate", stage=stage, robot_t=robot_t,
                       **{k: np.round(np.asarray(v, dtype=float), 5).tolist() for k, v in poses.items()})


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

    A held object turns in the gripper when the gripper turns more than it must: planned joint-space paths
    between the view pose and the handover pose turned the left gripper 275 deg median for a 100 deg change of
    orientation (traced runs), and the object's turn grew with it.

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
        # numeric IK that tracks the line from the last solution can stall near a joint limit (a lift's last
        # step at 0.0 mm / 0.13 deg ended three runs): the closed-form line, its elbow free, before giving up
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


def squeeze_left(ctx: SkillContext) -> Any:
    """Close the left gripper again (its closed preset, its preset efforts) and judge the fingers anew: after a
    stall they keep their last targets, so where they stand cannot tell whether the object has slipped out;
    closed again, they stop short only on something between them. Returns the ``HoldCheck``."""
    from skills.grasp.inhand import fingers_hold

    robot = ctx.robot
    open_q, closed_q = robot.hand_preset("left", "open"), robot.hand_preset("left", "closed")
    reply = command_hand(ctx, "left", closed_q, robot.hand_preset("left", "max_effort_nm"))
    return fingers_hold(reply.state.as_dict(), open_q, closed_q, reply.stalled)


def wait_robot_time(ctx: SkillContext, seconds: float, wall_timeout_s: float = 3.0) -> None:
    """Return once ``seconds`` of robot time have passed (joint-state stamps), or after ``wall_timeout_s``.

    Under the lockstep clock robot time passes only while the robot does something, so the arms hold where
    they stand for ``seconds`` (a goal that keeps the measured positions)."""
    if ctx.deterministic:
        from drivers.types import TrajectoryData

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


def verify_right_hold(ctx: SkillContext, registration: Any, T_palm_object: np.ndarray, tol_m: float,
                      image: str = "handover_done") -> tuple[Failed | None, str]:
    """Is the object in the right hand (the other hand is away)? ``object_dropped`` unless it is.

    The fingers keep their stall positions when what stopped them goes (the object slipped out, or they
    had closed on the other hand), so the hand squeezes again: fingers that stop short now hold the object,
    the only thing left between them, unless the camera sees through where ``T_palm_object`` (the object in
    the palm frame) puts it (fingers can also stop on each other). Fingers that close fully may still wrap a
    thin handle: then the camera must see the object there. The grasp's hold joints (the spray bottle's
    thumb) closing fully mean the hand holds nothing, whatever else the camera sees there.

    Returns:
        (failure or None, feedback for a hold).
    """
    from skills.grasp.inhand import fingers_hold

    grasp, robot = ctx.category.grasp, ctx.robot
    regrip = command_hand(ctx, "right", grasp.closed_map(), grasp.effort_map())
    after = fingers_hold(regrip.state.as_dict(), grasp.open_map(), grasp.closed_map(), regrip.stalled)
    q = measured_q(ctx)
    T_world_palm = kinematics(ctx).model.fk(q, robot.frames["right_palm_center"])
    frame = ctx.client.capture(robot.camera.name)
    if ctx.recorder is not None:
        ctx.recorder.save_image(image, frame.rgb, frame.depth)
    T_world_expected, above_z = T_world_palm @ T_palm_object, robot.table.top_z + 0.01
    seen = object_evidence(ctx, q, "right", frame, registration, T_world_expected, tol_m, above_z)

    def look_again() -> ObjectEvidence:
        wait_robot_time(ctx, HOLD_CONFIRM_S)
        again = ctx.client.capture(robot.camera.name)
        if ctx.recorder is not None:
            ctx.recorder.save_image(f"{image}_again", again.rgb, again.depth)
        return object_evidence(ctx, measured_q(ctx), "right", again, registration, T_world_expected, tol_m, above_z)

    return right_hold_verdict(after, grasp.hold_joints, seen, look_again)


def right_hold_verdict(after: Any, hold_joints: tuple[str, ...], seen: ObjectEvidence,
                       look_again: Callable[[], ObjectEvidence]) -> tuple[Failed | None, str]:
    """The decision of :func:`verify_right_hold` from the re-squeezed fingers (a ``HoldCheck``), the grasp's
    hold joints and the camera's evidence; ``look_again`` waits ``HOLD_CONFIRM_S`` of robot time and looks once
    more. Every hold is confirmed by that second look: an object that was in the hand at the first look can be
    sliding out of it (two false successes on record: the object seen in the hand, the fingers stopped short on
    it or closed fully around a handle, and on the floor when the stand-in judged the run)."""
    view = f"{seen.seen} points seen" if seen.present else "not seen where expected"
    loose = after.loose(hold_joints)
    if loose:  # the thumb closed fully: nothing is between it and the fingers, whatever the camera sees there (a
        # bottle fallen upright right below the hand, the right wrist: two false successes in traced runs)
        return Failed("object_dropped", f"the right hand lost the object: {', '.join(loose)} closed on nothing "
                      f"({after.reason}; {seen.describe()})", {"closure": after.closure, "points": seen.seen,
                                                              "seen_through": seen.seen_through}), ""
    if after.held and not seen.gone:
        again = look_again()
        if not again.gone:
            return None, (f"functional grasp held ({after.reason}; {view}; "
                          f"{again.seen} points seen {HOLD_CONFIRM_S:g} s later)")
        return Failed("object_dropped", f"the right hand lost the object: {after.reason}, {view} at first, "
                      f"{HOLD_CONFIRM_S:g} s later gone ({again.describe()})",
                      {"closure": after.closure, "points": again.seen, "seen_through": again.seen_through}), ""
    if seen.present:  # fingers that closed fully may wrap a thin handle (a category without hold joints): the weaker
        # evidence, so it must be seen there again (not merely not gone)
        again = look_again()
        if again.present:
            return None, (f"functional grasp held (the fingers wrap it fully; {view}, {again.seen} "
                          f"{HOLD_CONFIRM_S:g} s later)")
        return Failed("object_dropped", f"the right hand lost the object: {after.reason}; the camera saw it in the "
                      f"hand ({seen.seen} points), {HOLD_CONFIRM_S:g} s later no longer ({again.describe()})",
                      {"closure": after.closure, "points": again.seen, "seen_through": again.seen_through}), ""
    return Failed("object_dropped", f"the right hand lost the object: {after.reason}, and the camera does "
                  f"not see it in the hand ({seen.describe()})",
                  {"closure": after.closure, "points": seen.seen, "seen_through": seen.seen_through}), ""
