"""Is the object in the gripper? Judged from finger positions/efforts and from a depth frame.

Pure numpy: used by the grasp, observe and handover leaves.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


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


def points_near(depth: np.ndarray, K: np.ndarray, T_world_camera: np.ndarray, center_world: np.ndarray,
                radius_m: float, exclude_center_world: np.ndarray | None = None,
                exclude_radius_m: float = 0.0, min_z_world: float = -np.inf) -> int:
    """Count depth points within ``radius_m`` of ``center_world`` (minus an excluded sphere).

    Args:
        depth: (H, W) [m]; 0/NaN missing. K: (3, 3). T_world_camera: (4, 4) optical frame.
        center_world: (3,) [m]. exclude_center_world: (3,) e.g. the gripper palm [m].
        min_z_world: only points above this height count (e.g. clear of the table) [m].
    """
    v, u = np.nonzero(np.isfinite(depth) & (depth > 0))
    z = depth[v, u].astype(float)
    x = (u - K[0, 2]) * z / K[0, 0]
    y = (v - K[1, 2]) * z / K[1, 1]
    p = np.stack([x, y, z], axis=1) @ T_world_camera[:3, :3].T + T_world_camera[:3, 3]
    near = (np.linalg.norm(p - center_world, axis=1) < radius_m) & (p[:, 2] > min_z_world)
    if exclude_center_world is not None and exclude_radius_m > 0:
        near &= np.linalg.norm(p - exclude_center_world, axis=1) > exclude_radius_m
    return int(near.sum())
