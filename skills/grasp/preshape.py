"""The supportive gripper's preshape: the fingers opened only as wide as a grasp needs.

A pure algorithm module (numpy and the pinocchio robot model): the SupportiveGrasp leaf comes down with
these finger targets, and the handover planner checks the supportive grasp with the same fingers.
"""

from __future__ import annotations

from typing import Any

import numpy as np

PRESHAPE_BISECTIONS = 20  # halvings of a finger's travel when opening it to a given width


def gripper_preshape(model: Any, q_full: np.ndarray, open_q: dict[str, float], closed_q: dict[str, float],
                     open_width_m: float, pad_thickness_m: float, hand: str = "left_hand",
                     frame: str = "left_ee") -> dict[str, float]:
    """The hand opened only so far that the pads' inner faces lie ``open_width_m / 2`` from ``frame``'s z axis
    at its origin's depth (the grasp depth): each finger's base joint between its ``open_q`` and ``closed_q``
    values, the other joints at ``open_q`` (forward kinematics of the pad's axis, the child link of the base
    joint's child joint). A finger that cannot open that wide stays at ``open_q``.

    Args:
        model: the robot model. q_full: a full configuration (the arm's joints do not matter).
        open_q, closed_q: the hand's presets [rad]. open_width_m: the inner faces' distance [m].
        pad_thickness_m: the pads' thickness along the closing line [m].
    """
    pin_model = model.model
    joints = model.cfg.groups[hand]
    parent = {j: pin_model.names[pin_model.parents[pin_model.getJointId(j)]] for j in joints}
    bases = [j for j in joints if parent[j] not in joints]
    out = dict(open_q)
    q = model.full_q(q_full)
    for j, v in open_q.items():
        q[model.index[j]] = v
    T_inv = np.linalg.inv(model.fk(q, model.cfg.frames[frame]))

    def inner_face(base: str, tip_joint: str, value: float) -> float:
        q[model.index[base]] = value
        T = T_inv @ model.fk(q, tip_joint)
        o, d = T[:3, 3], T[:3, 2]  # the pad's axis in the tool frame
        if abs(d[2]) < 1e-6:
            return float("inf")
        x = o[0] - o[2] / d[2] * d[0]  # where it crosses the tool frame's xy plane
        return abs(x) - 0.5 * pad_thickness_m

    for base in bases:
        tips = [j for j in joints if parent[j] == base]
        if not tips or base not in closed_q:
            continue
        lo, hi = open_q[base], closed_q[base]  # inner face distance shrinks from lo to hi
        if inner_face(base, tips[0], lo) <= 0.5 * open_width_m:
            q[model.index[base]] = lo
            continue
        for _ in range(PRESHAPE_BISECTIONS):
            mid = 0.5 * (lo + hi)
            if inner_face(base, tips[0], mid) > 0.5 * open_width_m:
                lo = mid
            else:
                hi = mid
        out[base] = lo
        q[model.index[base]] = open_q[base]
    return out


class SupportivePreshape:
    """The left fingers a supportive grasp comes down with, as the SupportiveGrasp leaf drives them
    (``approach``): ``gripper_preshape`` of its ``open_width_m`` (the sampler checked that the fingers close
    from there onto the contacts); None where it has none (the open preset). Widths share one computation.

    Args:
        model: the robot model. open_q, closed_q: the left hand's presets [rad].
        pad_thickness_m: the pads' thickness along the closing line [m].
    """

    def __init__(self, model: Any, open_q: dict[str, float], closed_q: dict[str, float],
                 pad_thickness_m: float) -> None:
        self.model, self.open_q, self.closed_q = model, dict(open_q), dict(closed_q)
        self.pad_thickness_m = float(pad_thickness_m)
        self._q = model.full_q(None)
        self._cache: dict[float, dict[str, float]] = {}

    def _at(self, width_m: float | None) -> dict[str, float] | None:
        if width_m is None:
            return None
        key = round(float(width_m), 6)
        if key not in self._cache:
            self._cache[key] = gripper_preshape(self.model, self._q, self.open_q, self.closed_q, float(width_m),
                                                self.pad_thickness_m)
        return dict(self._cache[key])

    def approach(self, grasp: Any) -> dict[str, float] | None:
        return self._at(getattr(grasp, "open_width_m", None))
