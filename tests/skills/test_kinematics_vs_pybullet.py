"""The pinocchio model agrees with the PyBullet stand-in loading the same URDF (tests only)."""

from __future__ import annotations

import numpy as np
import pybullet as pb
import pytest

from core.robot_config import load_robot_config
from skills.kinematics.ik import solve_ik
from skills.kinematics.model import RobotModel

CFG = load_robot_config()
MODEL = RobotModel.from_config(CFG)
FRAMES = ("left_ee", "right_palm_center", "right_index_tip", "head_camera_optical", "left_arm_link4")


def _load_robot(cid: int) -> tuple[int, dict[str, int], dict[str, int]]:
    """The URDF in PyBullet client ``cid``: its body, joint indices by joint name and by child link name."""
    body = pb.loadURDF(str(CFG.urdf_path), useFixedBase=True, physicsClientId=cid)
    joints = {pb.getJointInfo(body, i, physicsClientId=cid)[1].decode(): i
              for i in range(pb.getNumJoints(body, physicsClientId=cid))}
    links = {pb.getJointInfo(body, i, physicsClientId=cid)[12].decode(): i for i in joints.values()}
    return body, joints, links


def test_fk_matches_pybullet_link_frames() -> None:
    cid = pb.connect(pb.DIRECT)
    try:
        body, joints, links = _load_robot(cid)
        rng = np.random.default_rng(11)
        for _ in range(5):
            q = rng.uniform(MODEL.lower, MODEL.upper)
            for name, value in zip(MODEL.joint_names, q, strict=True):
                pb.resetJointState(body, joints[name], float(value), physicsClientId=cid)
            poses = MODEL.fk_many(q, FRAMES)
            for frame in FRAMES:
                st = pb.getLinkState(body, links[frame], computeForwardKinematics=True, physicsClientId=cid)
                R = np.array(pb.getMatrixFromQuaternion(st[5])).reshape(3, 3)
                np.testing.assert_allclose(poses[frame][:3, 3], st[4], atol=1e-6)
                np.testing.assert_allclose(poses[frame][:3, :3], R, atol=1e-6)
    finally:
        pb.disconnect(cid)


def test_free_configurations_are_free_in_pybullet() -> None:
    """Conservativeness: what the collision model calls free touches neither the table nor the
    other arm in PyBullet's exact geometry (same URDF primitives)."""
    from skills.kinematics.collision import CollisionModel

    cm = CollisionModel(MODEL)
    cid = pb.connect(pb.DIRECT)
    try:
        body, joints, links = _load_robot(cid)
        half = [s / 2 for s in CFG.table.size_xyz]
        table = pb.createMultiBody(0, pb.createCollisionShape(pb.GEOM_BOX, halfExtents=half, physicsClientId=cid),
                                   basePosition=CFG.table.center_xyz, physicsClientId=cid)
        side = {i: link.split("_")[0] for link, i in links.items()}

        def left_right_penetration(q: np.ndarray) -> float:
            for name, value in zip(MODEL.joint_names, q, strict=True):
                pb.resetJointState(body, joints[name], float(value), physicsClientId=cid)
            pb.performCollisionDetection(physicsClientId=cid)
            d = [p[8] for p in pb.getClosestPoints(body, body, 0.0, physicsClientId=cid)
                 if {side.get(p[3], ""), side.get(p[4], "")} == {"left", "right"}]
            return min(d, default=0.0)

        # the query is not vacuous: both hands at one point do interpenetrate in PyBullet
        T_l, T_r = np.eye(4), np.eye(4)
        T_l[:3, :3] = np.diag([1.0, -1.0, -1.0])
        T_r[:3, :3] = np.array([[0.0, 0.0, 1.0], [0.0, -1.0, 0.0], [1.0, 0.0, 0.0]])
        T_l[:3, 3] = T_r[:3, 3] = [0.45, 0.0, 1.0]
        q_hit = MODEL.with_arm(MODEL.with_arm(MODEL.home, "left", solve_ik(MODEL, "left", T_l).q), "right",
                               solve_ik(MODEL, "right", T_r).q)
        assert not cm.is_free(q_hit) and left_right_penetration(q_hit) < -0.01
        rng = np.random.default_rng(12)
        checked = 0
        for _ in range(400):
            q = rng.uniform(MODEL.lower, MODEL.upper)
            if not cm.is_free(q):
                continue
            checked += 1
            for name, value in zip(MODEL.joint_names, q, strict=True):
                pb.resetJointState(body, joints[name], float(value), physicsClientId=cid)
            pb.performCollisionDetection(physicsClientId=cid)
            near_table = pb.getClosestPoints(body, table, 0.0, physicsClientId=cid)
            assert not [p for p in near_table if p[8] < -1e-4]
            assert left_right_penetration(q) >= -1e-4
        assert checked >= 50
    finally:
        pb.disconnect(cid)


def test_the_gripper_preshape_opens_the_pads_to_the_width_in_pybullet() -> None:
    """``gripper_preshape`` by pinocchio's FK and the pad thickness; PyBullet's ray tests from the tool frame's
    origin along its x axis find the pads' inner faces that far out (within the pads' tilt)."""
    from skills.grasp.preshape import gripper_preshape
    from skills.sample.params import SampleParams

    open_q, closed_q = CFG.hand_preset("left", "open"), CFG.hand_preset("left", "closed")
    thickness = SampleParams().finger_thickness_m
    cid = pb.connect(pb.DIRECT)
    try:
        body, joints, links = _load_robot(cid)
        widths = (0.06, 0.09, 0.12, 0.15)
        previous = None
        for width in widths:
            q = gripper_preshape(MODEL, MODEL.full_q(None), open_q, closed_q, width, thickness)
            for name, value in zip(MODEL.joint_names, MODEL.full_q(q), strict=True):
                pb.resetJointState(body, joints[name], float(value), physicsClientId=cid)
            st = pb.getLinkState(body, links[CFG.frames["left_ee"]], computeForwardKinematics=True,
                                 physicsClientId=cid)
            o, R = np.array(st[4]), np.array(pb.getMatrixFromQuaternion(st[5])).reshape(3, 3)
            for sign, finger in ((-1.0, "left_finger_a_distal"), (1.0, "left_finger_b_distal")):
                y = 0.0 if finger.endswith("a_distal") else 0.032
                start = o + R @ np.array([0.0, y, 0.0])
                hit = pb.rayTest(start.tolist(), (start + R @ np.array([sign * 0.2, 0.0, 0.0])).tolist(),
                                 physicsClientId=cid)[0]
                assert hit[0] == body and hit[1] == links[finger], (width, finger)
                assert float(np.linalg.norm(np.array(hit[3]) - start)) == pytest.approx(width / 2, abs=0.002)
            base = q["left_finger_a_joint1"]
            assert open_q["left_finger_a_joint1"] <= base <= closed_q["left_finger_a_joint1"]
            assert previous is None or base < previous  # wider: more open
            previous = base
        # wider than the open preset: the preset
        assert gripper_preshape(MODEL, MODEL.full_q(None), open_q, closed_q, 0.3, thickness) == open_q
    finally:
        pb.disconnect(cid)
