"""Per-thread robot and collision models of the leaves, the observed obstacles, the held object's spheres,
and collision-free IK over them.
"""

from __future__ import annotations

import threading
from dataclasses import dataclass
from typing import Any

import numpy as np

from core.geometry import transform_points
from skills.base.context import SkillContext
from skills.kinematics.ik import solve_ik

_local = threading.local()


@dataclass
class Kinematics:
    """Per-thread robot model and collision model (pinocchio Data is not thread-safe)."""

    model: Any
    collision: Any
    points: np.ndarray | None = None  # the static points the collision model holds (kept: compared by identity)


def kinematics(ctx: SkillContext) -> Kinematics:
    """This thread's RobotModel and CollisionModel for ``ctx.robot``."""
    from skills.kinematics.collision import CollisionModel
    from skills.kinematics.model import RobotModel

    kin = getattr(_local, "kin", None)
    if kin is None or kin.model.cfg is not ctx.robot:
        model = RobotModel.from_config(ctx.robot)
        kin = Kinematics(model, CollisionModel(model))
        _local.kin = kin
    return kin


def set_obstacles(kin: Kinematics, points_world: np.ndarray | None) -> None:
    """Observed points as static obstacles (EDT rebuilt only when another array is given). The array itself is
    kept and compared by identity: an ``id`` alone could be reused by a new array once the old one is freed, and
    which obstacles a search sees would then depend on memory reuse."""
    if points_world is not kin.points:
        kin.collision.set_static_points(points_world)
        kin.points = points_world


def object_box(registration: Any) -> tuple[np.ndarray, float]:
    """Box centre (3,) of the registered mesh in its object frame and its bounding radius [m]."""
    v = np.asarray(registration.mesh_in_object_frame().vertices)
    center = 0.5 * (v.min(axis=0) + v.max(axis=0))
    return center, float(np.linalg.norm(v - center, axis=1).max())


def held_spheres(registration: Any, T_ee_object: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """:func:`object_spheres` of an object held at ``T_ee_object`` (4, 4) in the left gripper, as
    ``CollisionModel.set_held_object`` takes them: (radii (K,), centres (K, 3) in ``left_ee``)."""
    centres, radii = object_spheres(registration)
    return radii, transform_points(T_ee_object, centres)


def object_spheres(registration: Any, k: int = 4) -> tuple[np.ndarray, np.ndarray]:
    """K spheres covering the registered mesh, in its object frame: the vertices cut into K slabs along
    their principal axis, each slab's box centre and bounding radius. Returns (centres (K, 3), radii (K,))."""
    v = np.asarray(registration.mesh_in_object_frame().vertices, dtype=float)
    mean = v.mean(axis=0)
    axis = np.linalg.svd(v - mean, full_matrices=False)[2][0]
    s = (v - mean) @ axis
    edges = np.linspace(s.min(), s.max(), k + 1)
    centres, radii = [], []
    for i in range(k):
        part = v[(s >= edges[i]) & (s <= edges[i + 1])]
        if len(part) == 0:
            continue
        c = 0.5 * (part.min(axis=0) + part.max(axis=0))
        centres.append(c)
        radii.append(float(np.linalg.norm(part - c, axis=1).max()) + 1e-3)
    return np.array(centres), np.array(radii)


def collision_free_ik(kin: Kinematics, arm: str, T_world_tool: np.ndarray, q_ref: np.ndarray, q_full: Any,
                      tries: int, rng: np.random.Generator, q_check: Any = None,
                      allowed: tuple[Any, ...] = ()) -> Any | None:
    """An IK solution of ``arm`` for ``T_world_tool`` that is collision-free: the one nearest ``q_ref`` first,
    then from ``tries - 1`` random references within the joint limits.

    Args:
        q_full: the full configuration the IK holds the other joints at.
        q_check: the full configuration the solution replaces ``arm`` in for the collision check (``q_full``
            when None; e.g. the other arm at its goal).
        allowed: contact regions the check allows.

    Returns:
        The IK result (``.q`` the arm's joints), or None when no try gave a collision-free solution.
    """
    idx = kin.model.group_indices(arm)
    base = q_full if q_check is None else q_check
    for k in range(tries):
        ref = q_ref if k == 0 else rng.uniform(kin.model.lower[idx], kin.model.upper[idx])
        r = solve_ik(kin.model, arm, T_world_tool, q_ref=ref, q_full=q_full)
        if r.found and kin.collision.is_free(kin.model.with_arm(base, arm, r.q), allowed):
            return r
    return None
