"""Helpers of the execution skills that need no driver."""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import numpy as np
import pytest

from core.robot_config import load_robot_config
from skills.kinematics.ik import solve_ik
from skills.motion.timing import time_path
from skills.robot.motion import scaled_limits


def test_carrying_speed_scales_the_limits_and_slows_the_motion() -> None:
    limits = dict(load_robot_config().limits)
    half = scaled_limits(limits, 0.5)
    j = "left_arm_joint1"
    assert half[j].velocity == pytest.approx(0.5 * limits[j].velocity)
    assert half[j].acceleration == pytest.approx(0.25 * limits[j].acceleration)
    assert half[j].jerk == pytest.approx(0.125 * limits[j].jerk)
    assert (half[j].lower, half[j].upper) == (limits[j].lower, limits[j].upper)
    assert scaled_limits(limits, 1.0) == limits
    names = tuple(f"left_arm_joint{i}" for i in range(1, 8))
    path = np.array([np.zeros(7), np.full(7, 0.8)])
    full, slow = time_path(path, names, limits), time_path(path, names, half)
    assert full.found and slow.found
    assert slow.trajectory.times_s[-1] > 1.5 * full.trajectory.times_s[-1]
    with pytest.raises(ValueError):
        scaled_limits(limits, 0.0)


def _down(p: list[float]) -> np.ndarray:
    T = np.eye(4)
    T[:3, :3] = np.diag([1.0, -1.0, -1.0])
    T[:3, 3] = p
    return T


def _turned(angle_rad: float, axis: int, p: list[float]) -> np.ndarray:
    c, s = np.cos(angle_rad), np.sin(angle_rad)
    R = np.eye(3)
    i, j = [k for k in range(3) if k != axis]
    R[i, i], R[i, j], R[j, i], R[j, j] = c, -s, s, c
    T = _down(p)
    T[:3, :3] = T[:3, :3] @ R
    return T


def test_the_straight_carry_turns_the_gripper_no_more_than_it_must() -> None:
    import pinocchio as pin

    from skills.kinematics.collision import CollisionModel
    from skills.kinematics.model import RobotModel
    from skills.motion.timing import time_along
    from skills.robot.models import Kinematics
    from skills.robot.motion import straight_carry

    cfg = load_robot_config()
    model = RobotModel.from_config(cfg)
    cm = CollisionModel(model)
    cm.set_held_object(0.06, np.array([0.0, 0.0, 0.05]))
    kin = Kinematics(model, cm)
    a = solve_ik(model, "left", _down([0.5, 0.2, 1.0]))
    b = solve_ik(model, "left", _turned(np.radians(-80.0), 0, [0.45, 0.15, 1.1]), q_ref=a.q)
    assert a.found and b.found
    q_a = model.with_arm(model.home, "left", a.q)
    start = dict(zip(model.joint_names, q_a.tolist(), strict=True))
    line = straight_carry(kin, start, "left", b.q)
    assert line.found, line.reason
    ee = model.default_frame("left")
    T_goal = model.fk(model.with_arm(q_a, "left", b.q), ee)
    poses = [model.fk(model.with_arm(q_a, "left", q), ee) for q in line.path]
    np.testing.assert_allclose(poses[-1][:3, 3], T_goal[:3, 3], atol=1e-3)  # the same tool pose as q_goal
    turn = sum(np.linalg.norm(pin.log3(A[:3, :3].T @ B[:3, :3])) for A, B in zip(poses[:-1], poses[1:], strict=True))
    direct = np.linalg.norm(pin.log3(poses[0][:3, :3].T @ poses[-1][:3, :3]))
    assert np.degrees(direct) == pytest.approx(80.0, abs=1.0)
    assert turn < 1.02 * direct  # the shortest rotation, no detour
    travel = sum(np.linalg.norm(B[:3, 3] - A[:3, 3]) for A, B in zip(poses[:-1], poses[1:], strict=True))
    assert travel < 1.02 * np.linalg.norm(poses[-1][:3, 3] - poses[0][:3, 3])
    steps = len(line.path) - 1
    assert np.degrees(direct) / steps <= 5.0 + 1e-3  # CARRY_STEP_DEG
    assert all(cm.is_free(model.with_arm(q_a, "left", q)) for q in line.path)
    # timed as one motion along it, not stopping at each step: faster than stopping, and close to the checked line
    limits = scaled_limits(dict(cfg.limits), 0.5)
    stops = time_path(line.path, line.joint_names, limits)
    along = time_along(line.path, line.joint_names, limits)
    assert along.found and stops.found
    assert along.trajectory.times_s[-1] < 0.5 * stops.trajectory.times_s[-1]
    gap = [np.min(np.linalg.norm(line.path - p, axis=1)) for p in along.trajectory.positions]
    assert max(gap) <= np.max(np.linalg.norm(np.diff(line.path, axis=0), axis=1))  # never a step off the line
    # a line through an obstacle is not taken (the caller plans a joint path instead)
    mid = 0.5 * (poses[0][:3, 3] + poses[-1][:3, 3])
    cm.set_static_points(mid + np.random.default_rng(0).normal(0.0, 0.01, (200, 3)))
    assert not straight_carry(kin, start, "left", b.q).found


def _hand(category: str, closure: float) -> Any:
    """The re-squeezed right hand of ``category``'s functional grasp with every finger ``closure`` of its travel."""
    from core.objects.category import load_category
    from skills.grasp.inhand import fingers_hold

    grasp = load_category(category).grasp
    open_q, closed_q = grasp.open_map(), grasp.closed_map()
    at = {j: open_q[j] + closure * (closed_q[j] - open_q[j]) for j in closed_q}
    return fingers_hold(at, open_q, closed_q, tuple(closed_q) if closure < 0.9 else ())


def test_the_right_hand_hold_is_confirmed_by_a_second_look() -> None:
    from skills.grasp.evidence import ObjectEvidence
    from skills.grasp.holding import right_hold_verdict

    wrapped = _hand("watering_can", 1.0)  # every finger at its closed target: a thin handle, or nothing
    seen, gone = ObjectEvidence(seen=140, seen_through=5), ObjectEvidence(seen=2, seen_through=380)
    looks: list[int] = []

    def again(evidence: ObjectEvidence) -> Callable[[], ObjectEvidence]:
        def look() -> ObjectEvidence:
            looks.append(1)
            return evidence
        return look

    failure, feedback = right_hold_verdict(wrapped, (), seen, again(seen))
    assert failure is None and "wrap it fully" in feedback and len(looks) == 1
    failure, _ = right_hold_verdict(wrapped, (), seen, again(gone))
    assert failure is not None and failure.cause == "object_dropped" and "no longer" in failure.message
    assert failure.evidence["points"] == 2 and len(looks) == 2
    # fingers that stopped short on it: held unless it is gone at the second look (hidden there is not gone)
    stopped = _hand("watering_can", 0.6)
    hidden = ObjectEvidence(seen=3, seen_through=4)
    failure, feedback = right_hold_verdict(stopped, (), seen, again(hidden))
    assert failure is None and "1.5 s later" in feedback and len(looks) == 3
    failure, _ = right_hold_verdict(stopped, (), seen, again(gone))
    assert failure is not None and failure.cause == "object_dropped" and "gone" in failure.message
    assert len(looks) == 4
    # nothing seen and the fingers closed fully: dropped at once
    failure, _ = right_hold_verdict(wrapped, (), gone, again(seen))
    assert failure is not None and failure.cause == "object_dropped" and len(looks) == 4
    # the spray bottle's thumb closed fully: dropped, whatever the camera sees
    failure, _ = right_hold_verdict(_hand("spray_bottle", 1.0), ("right_thumb_joint0",), seen, again(seen))
    assert failure is not None and "right_thumb_joint0 closed on nothing" in failure.message and len(looks) == 4
