"""In-hand evidence from a depth frame: points on the registered surface at an expected pose, points
seen through it, points next to a hand that are not the hand; the hands' own pixels filtered out.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from core.geometry import transform_points
from skills.base.context import SkillContext
from skills.grasp.inhand import MIN_SEEN
from skills.robot.models import kinematics, object_box

SEE_THROUGH_M = 0.03  # a depth reading this far behind an expected surface point sees through it
HAND_EXCLUDE_M = 0.03  # depth points this close to a hand link frame are the hand, not the object
SELF_FILTER_PAD_M = 0.0  # and points inside a hand's collision sphere (they overshoot the links by ~1 cm)


def _hand_regions(ctx: SkillContext, q: dict[str, float], side: str) -> tuple[np.ndarray, np.ndarray]:
    """Centres (E, 3) and radii (E,) of the robot regions whose depth points are the hands, not the object:
    the neighbourhood of ``side``'s hand link frames, and both hands' collision spheres (the closed fingers
    sit where the object should be; the arms' spheres, up to 7 cm, are too coarse to filter with)."""
    from skills.grasp.inhand import HAND_LINKS

    kin = kinematics(ctx)
    hand = np.array([kin.model.fk(q, link)[:3, 3] for link in HAND_LINKS[side]])
    centres, radii = kin.collision.sphere_centers(kin.model.full_q(q))
    hands = np.isin(np.asarray(kin.collision.spheres.group), ("left_hand", "right_hand"))
    return (np.vstack([hand, centres[hands]]),
            np.concatenate([np.full(len(hand), HAND_EXCLUDE_M), radii[hands] + SELF_FILTER_PAD_M]))


def depth_without_hand(ctx: SkillContext, q: dict[str, float], frame: Any, side: str) -> np.ndarray:
    """A copy of ``frame.depth`` with the pixels of ``side``'s hand (inside its collision spheres, padded)
    set missing: the in-hand measurement at the handover pose must not fit the other hand."""
    from skills.grasp.inhand import outside_regions
    from skills.perceive.cloud import depth_to_world

    kin = kinematics(ctx)
    centres, radii = kin.collision.sphere_centers(kin.model.full_q(q))
    mine = np.asarray(kin.collision.spheres.group) == f"{side}_hand"
    depth = np.array(frame.depth, dtype=np.float32, copy=True)
    points, pixels = depth_to_world(depth, frame.K, frame.T_world_camera)
    hand = ~outside_regions(points, centres[mine], radii[mine] + SELF_FILTER_PAD_M)
    depth.reshape(-1)[pixels[hand]] = 0.0
    return depth


def _cloud(frame: Any, min_z_world: float) -> np.ndarray:
    from skills.grasp.inhand import depth_points_world

    cloud = depth_points_world(frame.depth, frame.K, frame.T_world_camera)
    return cloud[cloud[:, 2] > min_z_world]


def object_seen_in_hand(ctx: SkillContext, q: dict[str, float], side: str, frame: Any, registration: Any,
                        T_world_object: np.ndarray, tol_m: float, min_z_world: float = -np.inf) -> int:
    """Depth points of ``frame`` on the registered surface placed at ``T_world_object``, not counting
    the hands (:func:`_hand_regions`) nor points at or below ``min_z_world`` [m]."""
    from skills.grasp.inhand import surface_points_seen

    surface = transform_points(T_world_object, registration.mesh_in_object_frame().vertices)
    exclude, radius = _hand_regions(ctx, q, side)
    return surface_points_seen(_cloud(frame, min_z_world), surface, tol_m, exclude, radius)


@dataclass(frozen=True)
class ObjectEvidence:
    """What a depth frame says about the object at an expected pose.

    Attributes:
        seen: observed points on the expected surface (the object is there).
        seen_through: expected surface points the camera sees through (nothing is there).
        near_hand: observed points next to the hand that are not the hand (something held, perhaps
            turned in the grasp); counted only when the object is absent from its expected pose.
    """

    seen: int
    seen_through: int
    near_hand: int = 0

    @property
    def present(self) -> bool:
        return self.seen >= MIN_SEEN

    @property
    def absent(self) -> bool:
        """Not there, and the view was clear enough to tell (not merely hidden by the robot)."""
        return not self.present and self.seen_through >= MIN_SEEN

    @property
    def gone(self) -> bool:
        """Absent from its expected pose and nothing else next to the hand either: the hand lost it."""
        return self.absent and self.near_hand < MIN_SEEN

    def describe(self) -> str:
        return f"{self.seen_through} points behind it, {self.seen} on it, {self.near_hand} next to the hand"


def object_evidence(ctx: SkillContext, q: dict[str, float], side: str, frame: Any, registration: Any,
                    T_world_object: np.ndarray, tol_m: float, min_z_world: float = -np.inf) -> ObjectEvidence:
    """Points seen on the registered surface at ``T_world_object`` (as :func:`object_seen_in_hand`
    counts them), surface points seen through (the camera sees past where the object should be), and,
    when it is absent there, points that are not the hands within the object's bounding radius of
    ``side``'s tool frame (something held, perhaps turned in the grasp)."""
    from skills.grasp.inhand import outside_regions, surface_points_seen, surface_points_seen_through

    surface = transform_points(T_world_object, registration.mesh_in_object_frame().vertices)
    cloud = _cloud(frame, min_z_world)
    exclude, radius = _hand_regions(ctx, q, side)
    seen = surface_points_seen(cloud, surface, tol_m, exclude, radius)
    through = surface_points_seen_through(frame.depth, frame.K, frame.T_world_camera, surface, SEE_THROUGH_M)
    evidence = ObjectEvidence(seen, through)
    if evidence.absent:
        tool = kinematics(ctx).model.fk(q, ctx.robot.frames["left_ee" if side == "left" else "right_palm_center"])
        near = cloud[np.linalg.norm(cloud - tool[:3, 3], axis=1) < object_box(registration)[1]]
        evidence = ObjectEvidence(seen, through, int(outside_regions(near, exclude, radius).sum()))
    return evidence
