"""A scripted pinch lifts a cylinder with the left gripper; a scripted handover leaves it in the right hand.

Fixed poses are allowed here only (DESIGN.md issue 2): the grasp poses come from the cylinder's
simulated pose and a damped-least-squares IK on the PyBullet model, and the arms move along
smooth joint-space trajectories through the backend API. Grasps are friction grasps only.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
import trimesh

from core.objects.instance import write_instance
from core.trajectory import TrajectoryData
from sim.backend import SimBackend
from sim.scripted_ik import solve_arm_ik

# gripper pointing down, closing across the cylinder (world y at yaw 0), fingers B/C spread along its axis
R_LEFT_DOWN = np.column_stack([[0.0, 1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, -1.0]])
# the right hand comes from the -y side with the same axes: palm normal across the cylinder (facing it),
# fingers down (they hook under it), thumb turned across above it before the approach (clear of the
# left gripper), then pressing down
RADIUS_M = 0.025  # a bottle-neck-sized cylinder: the right hand's fingers wrap it
LEFT_GRASP_OFFSET_X = -0.05  # grasp the cylinder off-centre, leaving room for the right hand
LEFT_GRASP_DZ = 0.012  # tool frame above the axis so the open fingertips clear the table
RIGHT_GRASP_OFFSET_X = 0.07
RIGHT_GRASP_OFFSET_Z = 0.0  # palm centre level with the axis: finger bases below it, thumb above


def _T(p: np.ndarray | list[float], R: np.ndarray) -> np.ndarray:
    T = np.eye(4)
    T[:3, :3] = R
    T[:3, 3] = p
    return T


def _axis_frames(T_world_object: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Tool rotations (left gripper, right palm) like R_LEFT_DOWN, aligned with the cylinder axis (object z)."""
    a = T_world_object[:3, 2].copy()
    a[2] = 0.0
    a /= np.linalg.norm(a)
    if a[0] < 0:  # keep the axis pointing away from the robot
        a = -a
    across = np.cross([0.0, 0.0, 1.0], a)
    down = np.array([0.0, 0.0, -1.0])
    return np.column_stack([across, a, down]), np.column_stack([across, a, down])


def _move(b: SimBackend, q_goal: dict[str, float], duration_s: float) -> None:
    names = tuple(q_goal)
    q0 = b.robot.targets()[[b.robot.index_of(n) for n in names]]
    q1 = np.array([q_goal[n] for n in names])
    s = np.linspace(0.0, 1.0, 21)
    blend = 3 * s**2 - 2 * s**3  # smooth start and stop
    b.start_trajectory(TrajectoryData(names, s * duration_s + 1e-3, q0 + blend[:, None] * (q1 - q0)))
    while not b.trajectory_done():
        b.step(0.05)
    b.step(0.2)


def _hand(b: SimBackend, side: str, positions: dict[str, float], efforts: dict[str, float]) -> None:
    b.command_hand(side, positions, efforts)
    for _ in range(200):
        b.step(0.02)
        if b.hand_settled(side) is not None:
            return
    raise AssertionError(f"{side} hand never settled")


def _ik(b: SimBackend, arm: str, link: str, T: np.ndarray, seeds: list[dict[str, float]]) -> dict[str, float]:
    q_now = b.joint_state().as_dict()
    best: tuple[float, dict[str, float]] | None = None
    for seed in seeds:
        res = solve_arm_ik(b.robot, arm, link, T, q_seed=seed)
        if res.found:
            cost = sum((res.q[n] - q_now[n]) ** 2 for n in res.q)
            if best is None or cost < best[0]:
                best = (cost, res.q)
    assert best is not None, f"no IK for {link} at {T[:3, 3]}"
    return best[1]


@pytest.fixture(scope="module")
def cylinder(tmp_path_factory: pytest.TempPathFactory) -> Path:
    mesh = trimesh.creation.cylinder(radius=RADIUS_M, height=0.24, sections=32)
    return write_instance(tmp_path_factory.mktemp("cyl") / "cylinder", mesh, "spray_bottle", 0.2,
                          np.zeros(3), np.array([1.0, 0.0, 0.0]))


@pytest.mark.slow
def test_pinch_lifts_cylinder_then_handover_leaves_it_in_right_hand(cylinder: Path) -> None:
    rng = np.random.default_rng(0)  # IK seeds, the same for every scene
    with SimBackend(seed=3) as b:
        b.reset_scene({"category": "spray_bottle", "instance": str(cylinder), "yaw_deg": 0.0, "seed": 3})
        T_obj = b.object.pose(b.world.client)  # type: ignore[union-attr]
        c = T_obj[:3, 3]
        R_left, _ = _axis_frames(T_obj)
        a = R_left[:, 1]
        lq = {n: b.config.home[n] for n in b.config.groups["left_arm"]}
        p_grasp = c + LEFT_GRASP_OFFSET_X * a
        pre = _ik(b, "left_arm", "left_ee", _T(p_grasp + [0, 0, 0.12], R_left), [lq])
        grasp = _ik(b, "left_arm", "left_ee", _T(p_grasp + [0, 0, LEFT_GRASP_DZ], R_left), [pre])
        z0 = T_obj[2, 3]  # resting on the table
        _move(b, pre, 1.5)
        _move(b, grasp, 1.0)
        close = {n: (1.0 if n.endswith("joint1") else 0.0) for n in b.config.groups["left_hand"]}  # straight pads
        effort = {n: (5.0 if n.endswith("joint1") else 2.0) for n in b.config.groups["left_hand"]}
        _hand(b, "left", close, effort)
        T_lift = _T(p_grasp + [0, 0, LEFT_GRASP_DZ + 0.10], R_left)
        lift = _ik(b, "left_arm", "left_ee", T_lift, [grasp])
        _move(b, lift, 1.5)
        b.step(2.0)
        z_hold = b.object.pose(b.world.client)[2, 3]  # type: ignore[union-attr]
        contacts = b.contacts()
        assert z_hold - z0 >= 0.095, f"lifted only {z_hold - z0:.3f} m"
        assert contacts["left_hand"] and not contacts["table"]

        # handover: present the cylinder, right hand hooks it from the side, left opens and retreats
        ho = _ik(b, "left_arm", "left_ee", _T([0.50, -0.05, 1.0], R_LEFT_DOWN), [lift])
        _move(b, ho, 1.5)
        T_obj = b.object.pose(b.world.client)  # type: ignore[union-attr]
        c = T_obj[:3, 3]
        _, R_right = _axis_frames(T_obj)
        a, across = R_right[:, 1], R_right[:, 0]
        seeds = [{f"right_arm_joint{i + 1}": float(v) for i, v in enumerate(rng.uniform(-2, 2, 7))}
                 for _ in range(12)]
        p_palm = c + RIGHT_GRASP_OFFSET_X * a + [0.0, 0.0, RIGHT_GRASP_OFFSET_Z]
        rpre = _ik(b, "right_arm", "right_palm_center", _T(p_palm - 0.10 * across, R_right), seeds)
        rgrasp = _ik(b, "right_arm", "right_palm_center", _T(p_palm - (RADIUS_M + 0.007) * across, R_right), [rpre])
        _move(b, rpre, 2.0)
        _hand(b, "right", {"right_thumb_joint0": 1.3}, {"right_thumb_joint0": 3.0})
        _move(b, rgrasp, 1.0)
        rhand = b.config.groups["right_hand"]
        wrap = {n: (1.45 if n.endswith("joint1") else 1.2) for n in rhand if "thumb" not in n}
        _hand(b, "right", wrap, {n: 3.0 for n in wrap})
        _hand(b, "right", {"right_thumb_joint1": 1.4, "right_thumb_joint2": 0.8},
              {"right_thumb_joint1": 3.0, "right_thumb_joint2": 2.0})
        _hand(b, "left", {n: (-0.35 if n.endswith("joint1") else -0.5) for n in b.config.groups["left_hand"]},
              {n: 4.0 for n in b.config.groups["left_hand"]})
        up = _ik(b, "left_arm", "left_ee", _T([0.50, -0.05, 1.12], R_LEFT_DOWN), [ho])
        _move(b, up, 1.0)
        result = b.evaluate()
        assert result["grasp_success"], result["contacts_after_hold"]
        assert result["contacts_after_hold"]["right_hand"]
        assert not result["contacts_after_hold"]["left_hand"] and not result["on_table"]
