"""Where the supportive gripper puts a held object back: the grasp pose, raised to clear the table."""

from __future__ import annotations

import numpy as np
import pytest
import trimesh
from scipy.spatial.transform import Rotation

from core.errors import InvalidInput
from skills.grasp.place import put_down_pose

TABLE_Z = 0.75


def _pose(rotvec: list[float], xyz: list[float]) -> np.ndarray:
    T = np.eye(4)
    T[:3, :3] = Rotation.from_rotvec(rotvec).as_matrix()
    T[:3, 3] = xyz
    return T


def test_an_object_that_did_not_move_goes_back_as_it_lay() -> None:
    box = trimesh.creation.box(extents=[0.06, 0.2, 0.05])  # object frame at the box centre
    T_world_object = _pose([0.0, 0.0, 0.4], [0.5, 0.1, TABLE_Z + 0.025])  # lying on the table
    T_world_grasp = _pose([np.pi, 0.0, 0.0], [0.5, 0.13, TABLE_Z + 0.03])  # pointing down, across it
    T_ee_object = np.linalg.inv(T_world_grasp) @ T_world_object
    T = put_down_pose(T_world_grasp, T_ee_object, np.asarray(box.vertices), TABLE_Z, 0.02)
    np.testing.assert_allclose(T[:3, :3], T_world_grasp[:3, :3])
    np.testing.assert_allclose(T[:3, 3], T_world_grasp[:3, 3] + [0.0, 0.0, 0.02], atol=1e-9)


def test_an_object_turned_in_the_gripper_is_not_pressed_into_the_table() -> None:
    box = trimesh.creation.box(extents=[0.06, 0.2, 0.05])
    T_world_grasp = _pose([np.pi, 0.0, 0.0], [0.5, 0.1, TABLE_Z + 0.03])
    # the box hangs turned 40 deg about the gripper's closing axis: its far end reaches lower
    T_ee_object = _pose([np.radians(40.0), 0.0, 0.0], [0.0, 0.0, 0.0])
    T = put_down_pose(T_world_grasp, T_ee_object, np.asarray(box.vertices), TABLE_Z, 0.02)
    lowest = (np.asarray(box.vertices) @ (T @ T_ee_object)[:3, :3].T + (T @ T_ee_object)[:3, 3])[:, 2].min()
    assert lowest == pytest.approx(TABLE_Z + 0.02)
    assert T[2, 3] > T_world_grasp[2, 3] + 0.02  # raised by more than the clearance
    np.testing.assert_allclose(T[:2, 3], T_world_grasp[:2, 3])


def test_an_object_whose_pose_in_the_gripper_is_lost_clears_the_table_however_it_hangs() -> None:
    box = trimesh.creation.box(extents=[0.06, 0.2, 0.05])
    T_world_grasp = _pose([np.pi, 0.0, 0.0], [0.5, 0.1, TABLE_Z + 0.03])
    T_ee_object = _pose([0.0, 0.0, 0.0], [0.0, 0.07, 0.0])  # held near one end
    T = put_down_pose(T_world_grasp, T_ee_object, np.asarray(box.vertices), TABLE_Z, 0.02, pose_known=False)
    reach = np.linalg.norm(np.asarray(box.vertices) + [0.0, 0.07, 0.0], axis=1).max()  # the far end: 0.17 m
    assert T[2, 3] == pytest.approx(TABLE_Z + 0.02 + reach)
    for rotvec in ([np.pi / 2, 0.0, 0.0], [0.0, np.pi / 2, 0.0], [1.0, -0.5, 0.3]):  # however it turned about the tool
        T_hanging = T @ _pose(rotvec, [0.0, 0.0, 0.0]) @ T_ee_object
        lowest = (np.asarray(box.vertices) @ T_hanging[:3, :3].T + T_hanging[:3, 3])[:, 2].min()
        assert lowest >= TABLE_Z + 0.02 - 1e-9
    known = put_down_pose(T_world_grasp, T_ee_object, np.asarray(box.vertices), TABLE_Z, 0.02)
    assert known[2, 3] < T[2, 3]  # the estimate, lying flat, would go lower


def test_bad_input_raises() -> None:
    with pytest.raises(InvalidInput):
        put_down_pose(np.eye(3), np.eye(4), np.zeros((3, 3)), TABLE_Z, 0.02)
    with pytest.raises(InvalidInput):
        put_down_pose(np.eye(4), np.eye(4), np.zeros((0, 3)), TABLE_Z, 0.02)
    with pytest.raises(InvalidInput):
        put_down_pose(np.eye(4), np.eye(4), np.zeros((3, 3)), TABLE_Z, -0.01)
