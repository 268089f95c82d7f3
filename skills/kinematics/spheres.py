"""Sphere approximation of the robot's URDF collision geometry (pinocchio GeometryModel).

Every sphere set *contains* its primitive (conservative): a cylinder of radius r and length
l becomes a chain of n = ceil(l / r) + 1 spheres along its axis with radius
sqrt(r^2 + (s/2)^2), s the spacing; a box becomes a grid of cells no larger than
``cell_m`` per side, one sphere per cell of radius half the cell diagonal; a sphere is itself.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from core.errors import ConfigError

BODY = "body"


@dataclass(frozen=True)
class GeomInfo:
    """One URDF collision primitive.

    Attributes:
        name: geometry name (``<link>_<k>``); link: URDF link name.
        group: ``left_arm``, ``left_hand``, ``right_arm``, ``right_hand`` or ``body`` (fixed).
        joint_id: parent joint in the full pinocchio model (0 = fixed to the world).
        kind: ``box``, ``cylinder`` or ``sphere``.
        size: box full sizes (3,), cylinder (radius, length), sphere (radius,) [m].
        T_joint_geom: (4, 4) pose of the primitive in its parent joint frame.
        chain_index: 0 mount, 1..7 arm links, 8 hand (for the same-side adjacency rule).
    """

    name: str
    link: str
    group: str
    joint_id: int
    kind: str
    size: tuple[float, ...]
    T_joint_geom: np.ndarray
    chain_index: int


def _group_of(link: str) -> tuple[str, int]:
    for side in ("left", "right"):
        if link.startswith(f"{side}_arm_link"):
            return f"{side}_arm", int(link.removeprefix(f"{side}_arm_link"))
        if link.startswith((f"{side}_gripper", f"{side}_finger", f"{side}_hand", f"{side}_thumb",
                            f"{side}_index", f"{side}_middle", f"{side}_ring", f"{side}_little")):
            return f"{side}_hand", 8
    return BODY, 0


def load_geometry(model: pin.Model, urdf_path: str) -> list[GeomInfo]:
    """Collision primitives of the URDF, classified by group.

    Raises:
        ConfigError: a collision geometry is not a box, cylinder or sphere.
    """
    gmodel = pin.buildGeomFromUrdf(model, urdf_path, pin.GeometryType.COLLISION)
    out = []
    for go in gmodel.geometryObjects:
        g = go.geometry
        kind = type(g).__name__.lower()
        if kind == "box":
            size: tuple[float, ...] = tuple(float(v) * 2.0 for v in g.halfSide)
        elif kind == "cylinder":
            size = (float(g.radius), 2.0 * float(g.halfLength))
        elif kind == "sphere":
            size = (float(g.radius),)
        else:
            raise ConfigError(f"collision geometry {go.name} is a {kind}; only box, cylinder and sphere are supported")
        link = model.frames[go.parentFrame].name
        group, idx = _group_of(link)
        if go.parentJoint == 0:
            group = BODY
        out.append(GeomInfo(go.name, link, group, int(go.parentJoint), kind, size,
                            np.array(go.placement.homogeneous), idx))
    return out


def primitive_spheres(kind: str, size: tuple[float, ...], cell_m: float = 0.03) -> tuple[np.ndarray, np.ndarray]:
    """Spheres containing one primitive, in the primitive's frame.

    Args:
        kind: ``box``, ``cylinder`` (axis z, centred) or ``sphere``.
        size: as in :class:`GeomInfo`.
        cell_m: largest box cell edge [m].

    Returns:
        centers (K, 3) [m] and radii (K,) [m].
    """
    if kind == "sphere":
        return np.zeros((1, 3)), np.array([size[0]])
    if kind == "cylinder":
        r, length = size
        n = max(1, math.ceil(length / r)) + 1
        z = np.linspace(-length / 2, length / 2, n)
        s = length / (n - 1)
        centers = np.stack([np.zeros(n), np.zeros(n), z], axis=1)
        return centers, np.full(n, math.sqrt(r * r + (s / 2) ** 2))
    ext = np.array(size)
    counts = np.maximum(1, np.ceil(ext / cell_m - 1e-9)).astype(int)
    d = ext / counts
    axes = [(np.arange(k) + 0.5) * dk - e / 2 for k, dk, e in zip(counts, d, ext, strict=True)]
    grid = np.stack(np.meshgrid(*axes, indexing="ij"), axis=-1).reshape(-1, 3)
    return grid, np.full(len(grid), 0.5 * float(np.linalg.norm(d)))


@dataclass(frozen=True)
class SphereSet:
    """All spheres of the moving links.

    Attributes:
        joint_id: (K,) parent joint per sphere (full pinocchio model).
        local: (K, 3) centre in the parent joint frame [m].
        radius: (K,) [m].
        geom: (K,) index into the geometry list.
        group: (K,) group name per sphere.
    """

    joint_id: np.ndarray
    local: np.ndarray
    radius: np.ndarray
    geom: np.ndarray
    group: np.ndarray


def build_spheres(geoms: list[GeomInfo], cell_m: float = 0.03) -> SphereSet:
    """Spheres of every moving (non-body) primitive, expressed in their parent joint frames."""
    jid, loc, rad, gi, grp = [], [], [], [], []
    for k, g in enumerate(geoms):
        if g.group == BODY:
            continue
        c, r = primitive_spheres(g.kind, g.size, cell_m)
        c = c @ g.T_joint_geom[:3, :3].T + g.T_joint_geom[:3, 3]
        jid += [g.joint_id] * len(r)
        loc.append(c)
        rad.append(r)
        gi += [k] * len(r)
        grp += [g.group] * len(r)
    return SphereSet(np.array(jid), np.concatenate(loc), np.concatenate(rad), np.array(gi), np.array(grp))
