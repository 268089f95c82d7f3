"""Kinect v2 depth noise (pure numpy), seeded by a ``numpy.random.Generator``.

Model (per pixel, z = true depth along the optical axis [m], theta = angle between the
surface normal and the viewing ray):
- axial: sigma_z = (1.5 - 0.5 z + 0.3 z^2) mm + ``incidence_mm`` * theta^2 / (pi/2 - theta)^2 mm,
  so it grows without bound as the surface turns edge-on;
- lateral: the depth is looked up at a pixel offset drawn from N(0, ``lateral_px``^2) per
  axis (rounded), which smears depth edges sideways;
- missing (0): where theta > ``max_incidence_deg`` (grazing) and at depth discontinuities
  (a neighbour differs by more than ``edge_jump_m``), plus outside [near, far].
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class KinectNoiseParams:
    """Noise settings (see module docstring); units as in the names."""

    lateral_px: float = 1.6
    incidence_mm: float = 0.2
    max_incidence_deg: float = 80.0
    edge_jump_m: float = 0.05
    near_m: float = 0.5
    far_m: float = 4.5

    def __post_init__(self) -> None:
        if self.lateral_px < 0 or self.incidence_mm < 0:
            raise ValueError("lateral_px and incidence_mm must be >= 0")
        if not 0.0 < self.max_incidence_deg <= 90.0:
            raise ValueError(f"max_incidence_deg must be in (0, 90], got {self.max_incidence_deg}")


def axial_sigma_m(z_m: np.ndarray, theta_rad: np.ndarray, params: KinectNoiseParams) -> np.ndarray:
    """Axial standard deviation [m] at depth ``z_m`` [m] and incidence ``theta_rad`` [rad]."""
    base_mm = 1.5 - 0.5 * z_m + 0.3 * z_m**2
    theta = np.clip(theta_rad, 0.0, np.pi / 2 - 1e-3)
    angle_mm = params.incidence_mm * theta**2 / (np.pi / 2 - theta) ** 2
    return (base_mm + angle_mm) * 1e-3


def incidence_angles(depth_m: np.ndarray, K: np.ndarray) -> np.ndarray:
    """Angle between the surface normal and the viewing ray per pixel [rad] from a depth map.

    Normals come from the cross product of the back-projected points' image gradients;
    pixels without valid neighbours get pi/2.
    """
    h, w = depth_m.shape
    z = depth_m.astype(np.float32)
    x = (np.arange(w, dtype=np.float32)[None, :] - np.float32(K[0, 2])) * z / np.float32(K[0, 0])
    y = (np.arange(h, dtype=np.float32)[:, None] - np.float32(K[1, 2])) * z / np.float32(K[1, 1])
    # central differences of the back-projected points along u (a) and v (b); (H, W) each
    ax, ay, az = (np.zeros_like(z) for _ in range(3))
    bx, by, bz = (np.zeros_like(z) for _ in range(3))
    for src, du, dv in ((x, ax, bx), (y, ay, by), (z, az, bz)):
        du[:, 1:-1] = src[:, 2:] - src[:, :-2]
        dv[1:-1, :] = src[2:, :] - src[:-2, :]
    nx, ny, nz = ay * bz - az * by, az * bx - ax * bz, ax * by - ay * bx
    norm_n = np.sqrt(nx * nx + ny * ny + nz * nz)
    norm_p = np.sqrt(x * x + y * y + z * z)
    cosang = np.abs(nx * x + ny * y + nz * z) / np.maximum(norm_n * norm_p, np.float32(1e-12))
    theta = np.arccos(np.clip(cosang, 0.0, 1.0))
    theta[(norm_n < 1e-12) | (z <= 0)] = np.pi / 2
    return theta


def depth_edges(depth_m: np.ndarray, jump_m: float) -> np.ndarray:
    """Boolean (H, W): a 4-neighbour's depth differs by more than ``jump_m`` [m]."""
    edge = np.zeros(depth_m.shape, dtype=bool)
    dx = np.abs(np.diff(depth_m, axis=1)) > jump_m
    dy = np.abs(np.diff(depth_m, axis=0)) > jump_m
    edge[:, 1:] |= dx
    edge[:, :-1] |= dx
    edge[1:, :] |= dy
    edge[:-1, :] |= dy
    return edge


def apply_kinect_noise(depth_m: np.ndarray, K: np.ndarray, rng: np.random.Generator,
                       params: KinectNoiseParams | None = None) -> np.ndarray:
    """Noisy copy of a true depth map ``depth_m`` (H, W) [m]; 0 marks missing depth.

    Args:
        depth_m: ideal depth along the optical z [m]; 0 = no surface.
        K: 3x3 intrinsics of the image.
        rng: the noise source (same seed, same noise).
        params: noise settings.
    """
    params = params if params is not None else KinectNoiseParams()
    h, w = depth_m.shape
    theta = incidence_angles(depth_m, K)
    # lateral: look each pixel up at a jittered location
    off = np.rint(rng.normal(0.0, params.lateral_px, size=(2, h, w))).astype(np.int64)
    rows = np.clip(np.arange(h)[:, None] + off[0], 0, h - 1)
    cols = np.clip(np.arange(w)[None, :] + off[1], 0, w - 1)
    z = depth_m[rows, cols].astype(np.float64)
    th = theta[rows, cols]
    noisy = z + rng.standard_normal((h, w)) * axial_sigma_m(z, th, params)
    missing = (z <= 0) | (th > np.radians(params.max_incidence_deg)) | depth_edges(depth_m, params.edge_jump_m)[
        rows, cols] | (z < params.near_m) | (z > params.far_m)
    noisy[missing] = 0.0
    return noisy.astype(np.float32)
