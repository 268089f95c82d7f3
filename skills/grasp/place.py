"""Where the supportive gripper puts a held object back on the table (before a new attempt).

The object goes back the way it came: the gripper takes the pose of the supportive grasp that picked it, so an
object that did not move in the gripper lies as it lay; the height is set from the object's current estimate in
the gripper so that its lowest point stops ``clearance_m`` above the table (an object that turned in the gripper
is not pressed into the table; it drops the rest). When that estimate is lost (the camera saw the object gone from
where it should hang while the fingers still hold it), it may hang from the fingers in any way: its farthest point
from the tool frame then sets the height.
"""

from __future__ import annotations

import numpy as np

from core.errors import InvalidInput


def put_down_pose(T_world_grasp: np.ndarray, T_ee_object: np.ndarray, vertices_object: np.ndarray,
                  table_top_z: float, clearance_m: float, pose_known: bool = True) -> np.ndarray:
    """The gripper pose (4, 4) that puts the held object down.

    Args:
        T_world_grasp: (4, 4) the supportive grasp's gripper pose when it picked the object (``left_ee``).
        T_ee_object: (4, 4) the object in the gripper (the latest estimate).
        vertices_object: (N, 3) the registered mesh in the object frame [m].
        table_top_z: height of the table's surface [m].
        clearance_m: the object's lowest point ends this far above it [m].
        pose_known: False when ``T_ee_object`` is no longer trusted: the lowest point is then taken as the tool
            point's height less the distance of the object's farthest point from it (the object turned about
            its contacts keeps that distance).
    """
    T_world_grasp = np.asarray(T_world_grasp, dtype=float)
    T_ee_object = np.asarray(T_ee_object, dtype=float)
    v = np.asarray(vertices_object, dtype=float)
    if T_world_grasp.shape != (4, 4) or T_ee_object.shape != (4, 4) or v.ndim != 2 or v.shape[1] != 3 or not len(v):
        raise InvalidInput("put_down_pose: need two (4, 4) poses and (N, 3) vertices")
    if not clearance_m >= 0.0:
        raise InvalidInput(f"put_down_pose: clearance_m must be >= 0, got {clearance_m}")
    if pose_known:
        T_world_object = T_world_grasp @ T_ee_object
        lowest = float((v @ T_world_object[:3, :3].T + T_world_object[:3, 3])[:, 2].min())
    else:
        reach = float(np.linalg.norm(v @ T_ee_object[:3, :3].T + T_ee_object[:3, 3], axis=1).max())
        lowest = float(T_world_grasp[2, 3]) - reach
    T = T_world_grasp.copy()
    T[2, 3] += table_top_z + clearance_m - lowest
    return T
