"""Test helpers for the perception, registration and refinement tests (and a test of them).

A depth renderer by ray casting (open3d's RaycastingScene, exact per pixel), a spray-bottle-like
test object with a known functional point, a table and floor, and camera poses. Other test
modules import these: ``from test_perceive_render import ...``.
"""

from __future__ import annotations

from typing import Any

import numpy as np
import trimesh
from scipy.spatial.transform import Rotation

TABLE_TOP_Z = 0.75
FUNCTIONAL_POINT = np.array([0.061, 0.0, 0.165])  # trigger front, object frame [m]


def spray_like_mesh() -> trimesh.Trimesh:
    """An asymmetric spray-bottle-like object in its category frame (z up, origin bottom, +x nozzle)."""
    body = trimesh.creation.cylinder(radius=0.035, height=0.18, sections=48)
    body.apply_translation([0.0, 0.0, 0.09])
    head = trimesh.creation.box(extents=[0.09, 0.04, 0.05])
    head.apply_translation([0.015, 0.0, 0.205])
    nozzle = trimesh.creation.cylinder(radius=0.008, height=0.03, sections=16)
    nozzle.apply_transform(trimesh.transformations.rotation_matrix(np.pi / 2, [0, 1, 0]))
    nozzle.apply_translation([0.07, 0.0, 0.215])
    trigger = trimesh.creation.box(extents=[0.012, 0.02, 0.05])
    trigger.apply_translation([0.055, 0.0, 0.165])
    return trimesh.util.concatenate([body, head, nozzle, trigger])


def pose(rotvec: Any = (0.0, 0.0, 0.0), t: Any = (0.0, 0.0, 0.0)) -> np.ndarray:
    """A 4x4 pose from a rotation vector [rad] and a translation [m]."""
    T = np.eye(4)
    T[:3, :3] = Rotation.from_rotvec(np.asarray(rotvec, dtype=float)).as_matrix()
    T[:3, 3] = t
    return T


def lying_pose(mesh: trimesh.Trimesh, yaw_deg: float, xy: Any = (0.6, 0.05)) -> np.ndarray:
    """T_world_object of ``mesh`` lying on its side on the table (object y up), turned by ``yaw_deg``."""
    R = Rotation.from_euler("z", yaw_deg, degrees=True) * Rotation.from_euler("x", 90.0, degrees=True)
    T = np.eye(4)
    T[:3, :3] = R.as_matrix()
    lowest = float(np.min(np.asarray(mesh.vertices) @ T[:3, :3].T, axis=0)[2])
    T[:3, 3] = [xy[0], xy[1], TABLE_TOP_Z - lowest]
    return T


def table_meshes(with_floor: bool = True) -> list[trimesh.Trimesh]:
    """The work table of config/robot.yaml (top at z = 0.75 m) and optionally a floor at z = 0."""
    table = trimesh.creation.box(extents=[0.6, 1.0, 0.75])
    table.apply_translation([0.62, 0.0, 0.375])
    out = [table]
    if with_floor:
        floor = trimesh.creation.box(extents=[6.0, 6.0, 0.02])
        floor.apply_translation([0.0, 0.0, -0.01])
        out.append(floor)
    return out


def intrinsics(width: int = 480, height: int = 270, hfov_deg: float = 84.1,
               vfov_deg: float = 53.8) -> np.ndarray:
    """Pinhole K for the head camera's field of view at a test resolution."""
    fx = (width / 2.0) / np.tan(np.radians(hfov_deg) / 2.0)
    fy = (height / 2.0) / np.tan(np.radians(vfov_deg) / 2.0)
    return np.array([[fx, 0.0, (width - 1) / 2.0], [0.0, fy, (height - 1) / 2.0], [0.0, 0.0, 1.0]])


def look_at(eye: Any, target: Any) -> np.ndarray:
    """T_world_camera of an optical camera (z forward, x right, y down) at ``eye`` looking at ``target``."""
    eye = np.asarray(eye, dtype=float)
    z = np.asarray(target, dtype=float) - eye
    z /= np.linalg.norm(z)
    x = np.cross(z, [0.0, 0.0, 1.0])
    x /= np.linalg.norm(x)
    y = np.cross(z, x)
    T = np.eye(4)
    T[:3, :3] = np.stack([x, y, z], axis=1)
    T[:3, 3] = eye
    return T


HEAD_CAMERA = look_at([0.05, 0.0, 1.45], [0.6, 0.0, 0.75])


def render_depth(meshes_world: list[trimesh.Trimesh], K: np.ndarray, T_world_camera: np.ndarray,
                 width: int, height: int, noise_m: float = 0.0,
                 rng: np.random.Generator | None = None) -> tuple[np.ndarray, np.ndarray]:
    """Ray-cast a depth image (optical z [m], 0 = no hit) and the index of the mesh hit (-1 none)."""
    import open3d as o3d

    scene = o3d.t.geometry.RaycastingScene()
    for m in meshes_world:
        scene.add_triangles(o3d.core.Tensor(np.asarray(m.vertices, dtype=np.float32)),
                            o3d.core.Tensor(np.asarray(m.faces, dtype=np.uint32)))
    u, v = np.meshgrid(np.arange(width), np.arange(height))
    d_cam = np.stack([(u - K[0, 2]) / K[0, 0], (v - K[1, 2]) / K[1, 1], np.ones_like(u, dtype=float)],
                     axis=-1)
    d_world = d_cam @ T_world_camera[:3, :3].T  # camera-z component stays 1, so t_hit = depth
    origins = np.broadcast_to(T_world_camera[:3, 3], d_world.shape)
    rays = np.concatenate([origins, d_world], axis=-1).astype(np.float32)
    ans = scene.cast_rays(o3d.core.Tensor(rays))
    t_hit = ans["t_hit"].numpy().astype(float)
    geometry = ans["geometry_ids"].numpy().astype(np.int64)
    hit = np.isfinite(t_hit)
    depth = np.where(hit, t_hit, 0.0)
    if noise_m > 0.0:
        gen = rng if rng is not None else np.random.default_rng(0)
        depth = np.where(hit, depth + gen.normal(0.0, noise_m, depth.shape), 0.0)
    geometry = np.where(hit, geometry, -1)
    return depth.astype(np.float32), geometry


def transformed(mesh: trimesh.Trimesh, T: np.ndarray) -> trimesh.Trimesh:
    """A copy of ``mesh`` moved by the 4x4 ``T``."""
    out = mesh.copy()
    out.apply_transform(T)
    return out


def test_renderer_sees_the_table_top_at_its_height() -> None:
    K = intrinsics()
    depth, geometry = render_depth(table_meshes(), K, HEAD_CAMERA, 480, 270)
    from skills.perceive.cloud import depth_to_world

    points, pixel_index = depth_to_world(depth, K, HEAD_CAMERA)
    on_table = geometry.reshape(-1)[pixel_index] == 0
    top = points[on_table & (points[:, 2] > 0.7) & (points[:, 0] > 0.33)]  # not the front face
    assert len(top) > 10000
    np.testing.assert_allclose(top[:, 2], TABLE_TOP_Z, atol=1e-4)
