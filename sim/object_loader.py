"""Load an instance folder (DESIGN.md §4) into PyBullet as a free rigid body.

Collision = the cached convex decomposition of the mesh (any triangle soup works); visual =
the original mesh in the instance colour; mass from ``instance.yaml``, inertia from the
convex parts. PyBullet reports a body's pose at its centre of mass; :class:`SimObject`
converts to and from the object (category) frame.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pybullet as pb
import trimesh

from core.errors import InstanceError
from core.objects.instance import Instance, load_instance
from sim.collision_cache import DecompositionParams, convex_parts
from sim.robot import pose_matrix

OBJECT_LATERAL_FRICTION = 1.2
OBJECT_SPINNING_FRICTION = 0.003
OBJECT_ROLLING_FRICTION = 0.0002


@dataclass(frozen=True)
class SimObject:
    """A loaded instance. T_object_com: centre of mass in the object frame (4x4, m)."""

    body: int
    instance: Instance
    T_object_com: np.ndarray
    collision_parts: int
    cache_hit: bool

    def pose(self, client: int) -> np.ndarray:
        """T_world_object (4x4) of the object (category) frame."""
        pos, quat = pb.getBasePositionAndOrientation(self.body, physicsClientId=client)
        return pose_matrix(pos, quat) @ np.linalg.inv(self.T_object_com)

    def set_pose(self, client: int, T_world_object: np.ndarray) -> None:
        """Place the object (scene setup only: never used on a held object)."""
        T_world_com = T_world_object @ self.T_object_com
        quat = quat_from_matrix(T_world_com[:3, :3])
        pb.resetBasePositionAndOrientation(self.body, T_world_com[:3, 3].tolist(), quat, physicsClientId=client)
        pb.resetBaseVelocity(self.body, [0.0, 0.0, 0.0], [0.0, 0.0, 0.0], physicsClientId=client)


def quat_from_matrix(R: np.ndarray) -> list[float]:
    """Quaternion [x, y, z, w] of a rotation matrix."""
    from scipy.spatial.transform import Rotation

    return [float(v) for v in Rotation.from_matrix(R).as_quat()]


def _parts_from_obj(path: Path) -> list[trimesh.Trimesh]:
    parts: list[trimesh.Trimesh] = []
    verts: list[list[float]] = []
    faces: list[list[int]] = []
    base = 1
    for line in path.read_text().splitlines() + ["o end"]:
        if line.startswith("o "):
            if faces:
                v = np.asarray(verts)
                parts.append(trimesh.Trimesh(v, np.asarray(faces) - base, process=False))
                base += len(verts)
            verts, faces = [], []
        elif line.startswith("v "):
            verts.append([float(x) for x in line.split()[1:4]])
        elif line.startswith("f "):
            faces.append([int(x.split("/")[0]) for x in line.split()[1:4]])
    return parts


def load_object(client: int, instance: Instance | str | Path, T_world_object: np.ndarray | None = None,
                params: DecompositionParams | None = None) -> SimObject:
    """Create the rigid body of ``instance`` (an Instance or an instance folder).

    Args:
        client: PyBullet client id.
        instance: the instance, or its folder.
        T_world_object: initial pose of the object frame (default: identity).
        params: convex decomposition settings.

    Raises:
        InstanceError: broken folder (missing mesh, malformed YAML, empty/NaN mesh, unknown category).
    """
    inst = instance if isinstance(instance, Instance) else load_instance(instance)
    mesh = inst.load_mesh()
    collision = convex_parts(inst.mesh_path, mesh, params)
    hulls = [p.convex_hull for p in _parts_from_obj(collision.path)]
    volumes = np.array([max(float(h.volume), 1e-12) for h in hulls])
    centres = np.array([h.center_mass if h.volume > 1e-12 else h.vertices.mean(axis=0) for h in hulls])
    com = (volumes[:, None] * centres).sum(axis=0) / volumes.sum()
    if not np.all(np.isfinite(com)):
        raise InstanceError(f"{inst.mesh_path}: cannot compute a centre of mass")
    T_object_com = np.eye(4)
    T_object_com[:3, 3] = com
    # shapes are given relative to the centre of mass (the body's link frame)
    # PyBullet makes one convex hull per object ('o' block) of the cached OBJ
    col = pb.createCollisionShape(pb.GEOM_MESH, fileName=str(collision.path),
                                  collisionFramePosition=(-com).tolist(), physicsClientId=client)
    if col < 0:
        raise InstanceError(f"{inst.mesh_path}: PyBullet rejected the collision geometry")
    vis_mesh = mesh.copy()
    vis_mesh.vertices = np.asarray(mesh.vertices) - com
    vis = pb.createVisualShape(pb.GEOM_MESH, vertices=np.asarray(vis_mesh.vertices).tolist(),
                               indices=np.asarray(vis_mesh.faces).reshape(-1).tolist(),
                               normals=np.asarray(vis_mesh.vertex_normals).tolist(),
                               rgbaColor=list(inst.color_rgba), physicsClientId=client)
    body = pb.createMultiBody(baseMass=inst.mass_kg, baseCollisionShapeIndex=col, baseVisualShapeIndex=vis,
                              physicsClientId=client)
    pb.changeDynamics(body, -1, lateralFriction=OBJECT_LATERAL_FRICTION,
                      spinningFriction=OBJECT_SPINNING_FRICTION, rollingFriction=OBJECT_ROLLING_FRICTION,
                      frictionAnchor=True, linearDamping=0.04, angularDamping=0.04, physicsClientId=client)
    obj = SimObject(int(body), inst, T_object_com, collision.parts, collision.cached)
    obj.set_pose(client, T_world_object if T_world_object is not None else np.eye(4))
    return obj
