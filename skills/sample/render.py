"""Virtual top cameras and a small numpy z-buffer rasteriser for depth, mask and face ids.

The camera is a pinhole in the optical convention (z forward, x right, y down). Pixel
(u, v) = (column, row); depth is the camera-frame z [m] of the visible surface.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from core.errors import InvalidInput


@dataclass(frozen=True)
class VirtualCamera:
    """Pinhole camera. ``T_world_camera`` (4, 4) optical frame; intrinsics in pixels."""

    T_world_camera: np.ndarray
    fx: float
    fy: float
    cx: float
    cy: float
    width: int
    height: int

    def project(self, p_camera: np.ndarray) -> np.ndarray:
        """(N, 3) camera-frame points -> (N, 2) pixel coordinates (u, v)."""
        z = p_camera[:, 2]
        return np.stack([self.fx * p_camera[:, 0] / z + self.cx, self.fy * p_camera[:, 1] / z + self.cy], axis=1)

    def backproject(self, uv: np.ndarray, depth: np.ndarray) -> np.ndarray:
        """(N, 2) pixels and (N,) depths [m] -> (N, 3) camera-frame points [m]."""
        x = (uv[:, 0] - self.cx) / self.fx * depth
        y = (uv[:, 1] - self.cy) / self.fy * depth
        return np.stack([x, y, depth], axis=1)


@dataclass(frozen=True)
class DepthRender:
    """A rendered view: ``depth`` (H, W) [m] (0 where empty), ``mask`` (H, W) bool,
    ``face_id`` (H, W) int (-1 where empty)."""

    camera: VirtualCamera
    depth: np.ndarray
    mask: np.ndarray
    face_id: np.ndarray


def look_at(eye_world: np.ndarray, target_world: np.ndarray, x_hint_world: np.ndarray) -> np.ndarray:
    """Optical camera pose at ``eye_world`` with z toward ``target_world`` and x close to the hint."""
    z = target_world - eye_world
    z = z / np.linalg.norm(z)
    x = x_hint_world - np.dot(x_hint_world, z) * z
    if np.linalg.norm(x) < 1e-6:
        x = np.array([0.0, 1.0, 0.0]) - z[1] * z
    x = x / np.linalg.norm(x)
    T = np.eye(4)
    T[:3, 0], T[:3, 1], T[:3, 2], T[:3, 3] = x, np.cross(z, x), z, eye_world
    return T


def virtual_cameras(vertices_world: np.ndarray, n_cameras: int, distance_m: float, tilt_deg: float,
                    size_px: int) -> list[VirtualCamera]:
    """Cameras looking at the centre of the vertices' bounding box.

    The first is straight above (looking down world -z); the others are tilted by ``tilt_deg``
    at evenly spaced azimuths. The focal length of each is chosen so the object fills ~90 %
    of the image.
    """
    lo, hi = vertices_world.min(axis=0), vertices_world.max(axis=0)
    center = 0.5 * (lo + hi)
    radius = 0.5 * float(np.linalg.norm(hi - lo))
    distance_m = max(distance_m, 1.5 * radius + 0.05)
    cams = []
    for k in range(n_cameras):
        if k == 0:
            direction = np.array([0.0, 0.0, 1.0])
        else:
            az = 2.0 * math.pi * (k - 1) / (n_cameras - 1)
            t = math.radians(tilt_deg)
            direction = np.array([math.sin(t) * math.cos(az), math.sin(t) * math.sin(az), math.cos(t)])
        T = look_at(center + distance_m * direction, center, np.array([1.0, 0.0, 0.0]))
        p_cam = (vertices_world - T[:3, 3]) @ T[:3, :3]
        if np.any(p_cam[:, 2] <= 1e-3):
            raise InvalidInput("object too large for the virtual camera distance")
        spread = float(np.max(np.abs(p_cam[:, :2] / p_cam[:, 2:3])))
        f = 0.45 * size_px / max(spread, 1e-6)
        c = (size_px - 1) / 2.0
        cams.append(VirtualCamera(T, f, f, c, c, size_px, size_px))
    return cams


def render_depth(vertices_world: np.ndarray, faces: np.ndarray, camera: VirtualCamera) -> DepthRender:
    """Rasterise triangles into depth, mask and face-id images (nearest surface wins).

    Args:
        vertices_world: (V, 3) vertices [m], world frame.
        faces: (F, 3) vertex indices.
        camera: the virtual camera.
    """
    W, H = camera.width, camera.height
    T = camera.T_world_camera
    p_cam = (vertices_world - T[:3, 3]) @ T[:3, :3]  # (V, 3)
    uv = camera.project(p_cam)
    inv_z = 1.0 / p_cam[:, 2]
    tri_uv = uv[faces]  # (F, 3, 2)
    tri_iz = inv_z[faces]  # (F, 3)
    u0 = np.clip(np.ceil(tri_uv[:, :, 0].min(axis=1)), 0, W - 1).astype(int)
    u1 = np.clip(np.floor(tri_uv[:, :, 0].max(axis=1)), -1, W - 1).astype(int)
    v0 = np.clip(np.ceil(tri_uv[:, :, 1].min(axis=1)), 0, H - 1).astype(int)
    v1 = np.clip(np.floor(tri_uv[:, :, 1].max(axis=1)), -1, H - 1).astype(int)
    nu = np.maximum(u1 - u0 + 1, 0)
    nv = np.maximum(v1 - v0 + 1, 0)
    counts = nu * nv
    depth = np.zeros((H, W))
    face_id = np.full((H, W), -1, dtype=int)
    total = int(counts.sum())
    if total == 0:
        return DepthRender(camera, depth, np.zeros((H, W), bool), face_id)
    fid = np.repeat(np.arange(len(faces)), counts)
    local = np.arange(total) - np.repeat(np.cumsum(counts) - counts, counts)
    pu = u0[fid] + local % nu[fid]
    pv = v0[fid] + local // nu[fid]
    a, b, c = tri_uv[fid, 0], tri_uv[fid, 1], tri_uv[fid, 2]  # (N, 2) each
    area = (b[:, 0] - a[:, 0]) * (c[:, 1] - a[:, 1]) - (b[:, 1] - a[:, 1]) * (c[:, 0] - a[:, 0])
    ok = np.abs(area) > 1e-12
    safe = np.where(ok, area, 1.0)
    w1 = ((pu - a[:, 0]) * (c[:, 1] - a[:, 1]) - (pv - a[:, 1]) * (c[:, 0] - a[:, 0])) / safe
    w2 = ((b[:, 0] - a[:, 0]) * (pv - a[:, 1]) - (b[:, 1] - a[:, 1]) * (pu - a[:, 0])) / safe
    w0 = 1.0 - w1 - w2
    eps = -1e-9
    inside = ok & (w0 >= eps) & (w1 >= eps) & (w2 >= eps)
    iz = w0 * tri_iz[fid, 0] + w1 * tri_iz[fid, 1] + w2 * tri_iz[fid, 2]
    inside &= iz > 0
    pix = (pv * W + pu)[inside]
    z = 1.0 / iz[inside]
    f_in = fid[inside]
    order = np.lexsort((z, pix))  # by pixel, then nearest first
    pix, z, f_in = pix[order], z[order], f_in[order]
    first = np.ones(len(pix), bool)
    first[1:] = pix[1:] != pix[:-1]
    depth.reshape(-1)[pix[first]] = z[first]
    face_id.reshape(-1)[pix[first]] = f_in[first]
    return DepthRender(camera, depth, face_id >= 0, face_id)
