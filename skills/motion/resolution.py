"""Joint-space check resolution that bounds Cartesian motion, and edge validation.

A point of the robot at distance at most ``r_i`` from joint i's axis moves by at most
``sum_i r_i |dq_i| <= ||r||_2 ||dq||_2`` for a joint step dq (first order; exact bound for
a straight joint-space segment integrated along it). ``r_i`` is bounded from the kinematic
chain independent of the configuration: the chain length from joint i to the last arm joint
plus the farthest sphere surface carried below it (and the held object's sphere). A joint
step of ``step_m / ||r||_2`` [rad, L2] therefore moves no robot point by more than step_m.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from skills.kinematics.collision import AllowedContact, CollisionModel


def lever_arms(cm: CollisionModel, arm: str, held_extent_m: float = 0.0) -> np.ndarray:
    """Upper bounds (7,) [m] of the distance of any point moved by each joint of ``arm``.

    Args:
        cm: collision model (its spheres define the robot surface).
        arm: ``left`` or ``right``.
        held_extent_m: distance from the last joint to the far side of a held object [m]; the
            sphere set with :meth:`CollisionModel.set_held_object` is included automatically.
    """
    robot = cm.robot
    model = robot.model
    names = robot.arm_joint_names(arm)
    ids = [model.getJointId(j) for j in names]
    # segment lengths between consecutive joint origins (fixed: joint placements)
    seg = [float(np.linalg.norm(model.jointPlacements[ids[k + 1]].translation)) for k in range(6)]
    last = ids[-1]
    below: list[float] = []
    for jid, loc, rad in zip(cm.spheres.joint_id, cm.spheres.local, cm.spheres.radius, strict=True):
        # distance from the last arm joint's origin to the sphere surface, via its own chain
        d, j = float(np.linalg.norm(loc)) + float(rad), int(jid)
        while j != last and j > 0:
            d += float(np.linalg.norm(model.jointPlacements[j].translation))
            j = model.parents[j]
        if j == last:
            below.append(d)
    held = cm.held_object
    if arm == "left" and held is not None:  # the held sphere rides on the left tool frame
        T_last_ee = robot.T_last_frame(robot.home, "left", robot.default_frame("left"))
        held_extent_m = max(held_extent_m, float(np.linalg.norm(T_last_ee[:3, :3] @ held[1] + T_last_ee[:3, 3]))
                            + held[0])
    tail = max(below + [held_extent_m])
    r = np.zeros(7)
    for i in range(7):
        r[i] = sum(seg[i:]) + tail
    return r


def joint_resolution(cm: CollisionModel, arms: Sequence[str], step_m: float, held_extent_m: float = 0.0) -> float:
    """Largest joint-space L2 step [rad] that moves no point of ``arms`` by more than step_m [m]."""
    norms = [float(np.linalg.norm(lever_arms(cm, a, held_extent_m))) for a in arms]
    return step_m / max(norms)


def edge_free(cm: CollisionModel, q_full: np.ndarray, idx: np.ndarray, a: np.ndarray, b: np.ndarray,
              resolution_rad: float, allowed: Sequence[AllowedContact] = ()) -> tuple[bool, str]:
    """Check the straight joint-space segment a -> b (subset ``idx`` of the full configuration).

    Checks both ends and interior states at most ``resolution_rad`` apart (L2), coarse-to-fine
    (bisection order) so collisions are found early.

    Returns:
        (free, reason).
    """
    n = max(1, math.ceil(float(np.linalg.norm(b - a)) / resolution_rad))
    order = _bisection_order(n)
    q = q_full.copy()
    for k in order:
        q[idx] = a + (b - a) * (k / n)
        res = cm.check(q, allowed)
        if not res.free:
            return False, f"at {k}/{n}: {res.reason}"
    return True, ""


def _bisection_order(n: int) -> list[int]:
    """Indices 0..n: the ends first, then multiples of ever smaller powers of two."""
    out = [0, n]
    seen = {0, n}
    stride = 1 << max(0, (n - 1).bit_length())
    while stride >= 1:
        for i in range(stride, n, stride):
            if i not in seen:
                seen.add(i)
                out.append(i)
        stride //= 2
    return out
