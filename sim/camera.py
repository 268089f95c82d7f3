"""The head RGB-D camera: one TinyRenderer pass gives registered colour and depth.

The view is taken at the pose of the ``head_camera_optical`` link (z forward, x right,
y down). The OpenGL projection is built from the pinhole K of ``CameraConfig.intrinsics()``
so that a world point projects to the same pixel through K as in the rendered image. The
z-buffer is linearised to metric depth along the optical z, then the Kinect v2 noise model
of :mod:`sim.depth_noise` is applied.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pybullet as pb

from core.robot_config import CameraConfig
from sim.depth_noise import KinectNoiseParams, apply_kinect_noise

# optical frame (x right, y down, z forward) -> OpenGL camera frame (x right, y up, z backward)
_T_GL_OPTICAL = np.diag([1.0, -1.0, -1.0, 1.0])


def projection_from_K(K: np.ndarray, width: int, height: int, near_m: float, far_m: float) -> np.ndarray:
    """OpenGL projection matrix (4x4, row-major) matching pinhole ``K`` for a width x height image.

    Pixel centres are at integer coordinates as in K; the half-pixel offsets match how
    TinyRenderer samples its raster (verified by reprojecting rendered markers).
    """
    fx, fy, cx, cy = K[0, 0], K[1, 1], K[0, 2], K[1, 2]
    P = np.zeros((4, 4))
    P[0, 0] = 2.0 * fx / width
    P[0, 2] = 1.0 - 2.0 * cx / width
    P[1, 1] = 2.0 * fy / height
    P[1, 2] = 2.0 * (cy + 1.0) / height - 1.0
    P[2, 2] = -(far_m + near_m) / (far_m - near_m)
    P[2, 3] = -2.0 * far_m * near_m / (far_m - near_m)
    P[3, 2] = -1.0
    return P


def linearize_depth(zbuffer: np.ndarray, near_m: float, far_m: float) -> np.ndarray:
    """Metric depth along the optical axis [m] from an OpenGL z-buffer in [0, 1]; 0 where empty."""
    z = far_m * near_m / (far_m - (far_m - near_m) * zbuffer.astype(np.float64))
    z[zbuffer >= 1.0 - 1e-7] = 0.0
    return z


@dataclass(frozen=True)
class RenderResult:
    """rgb (H, W, 3) uint8; depth_true and depth (H, W) float32 [m]; segmentation (H, W) body ids."""

    rgb: np.ndarray
    depth_true: np.ndarray
    depth: np.ndarray
    segmentation: np.ndarray
    K: np.ndarray
    T_world_camera: np.ndarray


class HeadCamera:
    """Renders the configured camera at a given optical-frame pose."""

    def __init__(self, client: int, config: CameraConfig, noise: KinectNoiseParams | None = None) -> None:
        self.client = client
        self.config = config
        self.K = np.asarray(config.intrinsics(), dtype=float)
        self.noise = noise if noise is not None else KinectNoiseParams(near_m=max(config.near_m, 0.5),
                                                                        far_m=config.far_m)
        self.P = projection_from_K(self.K, config.width, config.height, config.near_m, config.far_m)

    def render(self, T_world_camera: np.ndarray, rng: np.random.Generator | None) -> RenderResult:
        """Render at ``T_world_camera`` (optical frame in world); ``rng=None`` gives noiseless depth."""
        T_gl_world = _T_GL_OPTICAL @ np.linalg.inv(T_world_camera)  # world -> GL camera
        view = T_gl_world.T.reshape(-1).tolist()  # PyBullet takes column-major matrices
        proj = self.P.T.reshape(-1).tolist()
        w, h = self.config.width, self.config.height
        _, _, rgba, zbuf, seg = pb.getCameraImage(w, h, viewMatrix=view, projectionMatrix=proj,
                                                  renderer=pb.ER_TINY_RENDERER, shadow=0,
                                                  lightDirection=[0.4, 0.2, 1.0],
                                                  physicsClientId=self.client)
        rgb = np.asarray(rgba, dtype=np.uint8).reshape(h, w, 4)[:, :, :3].copy()
        depth_true = linearize_depth(np.asarray(zbuf, dtype=np.float64).reshape(h, w),
                                     self.config.near_m, self.config.far_m).astype(np.float32)
        depth = depth_true if rng is None else apply_kinect_noise(depth_true, self.K, rng, self.noise)
        return RenderResult(rgb, depth_true, depth, np.asarray(seg).reshape(h, w), self.K, T_world_camera.copy())
