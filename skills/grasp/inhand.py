"""Is the object in the gripper? Judged from finger positions/efforts and from a depth frame.

Pure numpy: used by the grasp, observe and handover leaves.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

# links whose neighbourhood is the hand, not the object, in a depth frame
HAND_LINKS = {
    "left": ("left_gripper_palm", "left_finger_a_proximal", "left_finger_a_distal", "left_finger_b_proximal",
             "left_finger_b_distal", "left_finger_c_proximal", "left_finger_c_distal", "left_ee"),
    "right": ("right_hand_palm", "right_palm_center", "right_index_proximal", "right_index_distal", "right_index_tip",
              "right_middle_proximal", "right_middle_distal", "right_ring_proximal", "right_ring_distal",
              "right_little_proximal", "right_little_distal", "right_thumb_base", "right_thumb_proximal",
              "right_thumb_distal"),
}
MIN_SEEN = 100  # observed points on the expected object surface that confirm the object is there


@dataclass(frozen=True)
class HoldCheck:
    """Verdict of one check.

    Attributes:
        held: the evidence says the object is held.
        reason: one line.
        stalled: finger joints that stopped short of their closed targets.
        closure: mean fraction of the way to the closed targets reached by the proximal joints [0, 1].
    """

    held: bool
    reason: str
    stalled: tuple[str, ...]
    closure: float

    def loose(self, joints: tuple[str, ...]) -> list[str]:
        """Those of ``joints`` that did not stop short (closed on nothing), e.g. a grasp's hold joints."""
        return [j for j in joints if j not in self.stalled]


def fingers_hold(positions: dict[str, float], open_q: dict[str, float], closed_q: dict[str, float],
                 stalled: tuple[str, ...] = (), max_closure: float = 0.9, min_stalled: int = 2) -> HoldCheck:
    """Fingers that stall short of their closed targets hold something between them.

    Args:
        positions: measured finger positions [rad] after the close command settled.
        open_q / closed_q: the open and closed targets [rad] of the same joints.
        stalled: joints the driver reported as stalled on contact.
        max_closure: a finger that got further than this fraction of its travel closed on nothing.
        min_stalled: at least this many fingers must have stopped short.
    """
    fractions = []
    short = []
    for joint, q_closed in closed_q.items():
        travel = q_closed - open_q.get(joint, 0.0)
        if abs(travel) < 1e-6:
            continue
        f = (positions.get(joint, q_closed) - open_q.get(joint, 0.0)) / travel
        fractions.append(f)
        if f < max_closure:
            short.append(joint)
    closure = float(np.mean(fractions)) if fractions else 1.0
    blocked = sorted(set(short) | (set(stalled) & set(closed_q)))
    if len(short) >= min_stalled:
        return HoldCheck(True, f"{len(short)} fingers stopped short (closure {closure:.2f})", tuple(blocked), closure)
    return HoldCheck(False, f"fingers closed on nothing (closure {closure:.2f}, {len(short)} short)",
                     tuple(blocked), closure)


def side_fingers(joint_y_m: dict[str, float], min_offset_m: float = 0.005) -> dict[str, float]:
    """The gripper's side fingers: of its base joints (name -> offset along the gripper's y axis [m], e.g.
    from forward kinematics in the tool frame), those this far or farther off the closing line, with their
    offsets (finger A lies on the line; B and C either side of it)."""
    return {j: y for j, y in joint_y_m.items() if abs(y) >= min_offset_m}


def missing_side_finger(hold: HoldCheck, sides: dict[str, float]) -> float:
    """The y offset [m] of the one side finger that closed on nothing while the others stopped on the object,
    or 0.0 when both (or neither) stopped: held by finger A and one side finger, an object turns in the
    gripper about the line through the two contacts."""
    loose = [y for j, y in sides.items() if j not in hold.stalled]
    return loose[0] if hold.held and len(loose) == 1 and len(sides) > 1 else 0.0


def depth_points_world(depth: np.ndarray, K: np.ndarray, T_world_camera: np.ndarray, stride: int = 2) -> np.ndarray:
    """(N, 3) world points of the valid depth pixels (every ``stride``-th row and column) [m]."""
    d = depth[::stride, ::stride]
    v, u = np.nonzero(np.isfinite(d) & (d > 0))
    z = d[v, u].astype(float)
    u, v = u * stride, v * stride
    p = np.stack([(u - K[0, 2]) * z / K[0, 0], (v - K[1, 2]) * z / K[1, 1], z], axis=1)
    return p @ T_world_camera[:3, :3].T + T_world_camera[:3, 3]


def surface_points_seen(points_world: np.ndarray, surface_world: np.ndarray, tol_m: float,
                        exclude_world: np.ndarray | None = None, exclude_radius_m: float | np.ndarray = 0.0) -> int:
    """How many observed points lie within ``tol_m`` of the expected object surface.

    Args:
        points_world: (N, 3) observed points [m].
        surface_world: (M, 3) points sampled on the object's surface where it should be [m].
        tol_m: distance to the surface that counts as seeing it [m].
        exclude_world: (E, 3) centres of robot regions (hand frames, collision spheres) whose points do
            not count: the robot's own surface lies next to where the object should be [m].
        exclude_radius_m: radius of those regions, one for all or (E,) [m].
    """
    from scipy.spatial import cKDTree

    if len(points_world) == 0:
        return 0
    near = cKDTree(surface_world).query(points_world, k=1, distance_upper_bound=tol_m)[0] <= tol_m
    if exclude_world is not None and len(exclude_world) and near.any():
        idx = np.flatnonzero(near)
        near[idx] = outside_regions(points_world[idx], exclude_world, exclude_radius_m)
    return int(near.sum())


def outside_regions(points_world: np.ndarray, centres_world: np.ndarray, radius_m: float | np.ndarray) -> np.ndarray:
    """(N,) mask of the points outside every sphere (``centres_world`` (E, 3), ``radius_m`` one or (E,)) [m]."""
    points_world = np.asarray(points_world, dtype=float).reshape(-1, 3)
    centres = np.asarray(centres_world, dtype=float).reshape(-1, 3)
    if len(points_world) == 0 or len(centres) == 0:
        return np.ones(len(points_world), dtype=bool)
    radius = np.broadcast_to(np.asarray(radius_m, dtype=float), (len(centres),))
    d = np.linalg.norm(points_world[:, None, :] - centres[None, :, :], axis=2)
    return ~np.any(d <= radius[None, :], axis=1)


def surface_points_seen_through(depth: np.ndarray, K: np.ndarray, T_world_camera: np.ndarray,
                                surface_world: np.ndarray, behind_m: float) -> int:
    """How many expected surface points the camera sees *through*: at their pixel the measured depth
    lies more than ``behind_m`` behind them, so nothing is where they should be (free-space evidence
    that the object is absent; :func:`skills.perceive.cloud.count_seen_through`). Points hidden behind
    something nearer, off the image, closer than 5 cm to the camera or without a depth reading say
    nothing either way."""
    from skills.perceive.cloud import count_seen_through

    return count_seen_through(surface_world, depth, K, T_world_camera, behind_m, min_z_m=0.05)[1]


def gripper_side_fingers(model: Any, q_full: np.ndarray, hand: str = "left_hand",
                         frame: str = "left_ee") -> dict[str, float]:
    """The supportive gripper's side fingers: base joints of ``hand`` (children of an arm joint) off the
    closing line, with their offsets along ``frame``'s y axis [m] (forward kinematics at ``q_full``)."""
    joints = model.cfg.groups[hand]
    pin_model = model.model
    base = [j for j in joints if pin_model.names[pin_model.parents[pin_model.getJointId(j)]] not in joints]
    T_inv = np.linalg.inv(model.fk(q_full, model.cfg.frames[frame]))
    return side_fingers({j: float((T_inv @ model.fk(q_full, j))[1, 3]) for j in base})
