"""The URDF means the same robot to PyBullet and pinocchio: joints, limits and forward kinematics."""

from __future__ import annotations

from collections.abc import Iterator

import numpy as np
import pinocchio as pin
import pybullet as pb
import pytest

from sim.world import SimWorld

FRAMES = ("left_ee", "right_palm_center", "right_index_tip", "head_camera_optical")


@pytest.fixture(scope="module")
def world() -> Iterator[SimWorld]:
    with SimWorld() as w:
        yield w


def _pb_joints(w: SimWorld) -> list[tuple[str, float, float]]:
    out = []
    for i in range(pb.getNumJoints(w.robot.body, physicsClientId=w.client)):
        info = pb.getJointInfo(w.robot.body, i, physicsClientId=w.client)
        if info[2] != pb.JOINT_FIXED:
            out.append((info[1].decode(), float(info[8]), float(info[9])))
    return out


def test_pybullet_and_pinocchio_have_the_same_joints_order_and_limits(world: SimWorld) -> None:
    cfg = world.config
    model = pin.buildModelFromUrdf(str(cfg.urdf_path))
    pin_names = list(model.names)[1:]
    pb_joints = _pb_joints(world)
    assert sorted(pin_names) == sorted(n for n, _, _ in pb_joints) == sorted(cfg.joint_names)
    pb_names = [n for n, _, _ in pb_joints]
    # along every serial chain (an arm, a finger) the joint order agrees; the hands are trees, whose
    # branches pinocchio and PyBullet may list in different orders
    for chain in {n.rsplit("_joint", 1)[0] for n in cfg.joint_names}:
        expected = [n for n in cfg.joint_names if n.rsplit("_joint", 1)[0] == chain]
        assert [n for n in pin_names if n in expected] == [n for n in pb_names if n in expected] == expected
    for name, lower, upper in pb_joints:
        j = model.getJointId(name)
        q_idx = model.joints[j].idx_q
        assert model.lowerPositionLimit[q_idx] == pytest.approx(lower, abs=1e-9)
        assert model.upperPositionLimit[q_idx] == pytest.approx(upper, abs=1e-9)
        assert cfg.limits[name].lower == pytest.approx(lower) and cfg.limits[name].upper == pytest.approx(upper)


def test_forward_kinematics_agree_within_1mm_at_random_configurations(world: SimWorld) -> None:
    cfg = world.config
    model = pin.buildModelFromUrdf(str(cfg.urdf_path))
    data = model.createData()
    rng = np.random.default_rng(7)
    worst = 0.0
    for _ in range(20):
        q_named = {n: float(rng.uniform(cfg.limits[n].lower, cfg.limits[n].upper)) for n in cfg.joint_names}
        world.robot.reset(q_named)
        q = pin.neutral(model)
        for n, v in q_named.items():
            q[model.joints[model.getJointId(n)].idx_q] = v
        pin.framesForwardKinematics(model, data, q)
        for frame in FRAMES:
            T_pin = data.oMf[model.getFrameId(frame)].homogeneous
            T_pb = world.robot.link_pose(frame)
            worst = max(worst, float(np.linalg.norm(T_pin[:3, 3] - T_pb[:3, 3])))
            assert np.linalg.norm(T_pin[:3, 3] - T_pb[:3, 3]) < 1e-3, frame
            assert np.abs(T_pin[:3, :3] - T_pb[:3, :3]).max() < 1e-3, frame
    assert worst < 1e-3
