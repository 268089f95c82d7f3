"""Rigid transforms T_j of Algorithm 1 and how they act on the pair of hand poses.

A sample is a world-frame translation ``t`` and a rotation ``R`` (axis-angle with world
axes). Applied to the pair (q, f) with midpoint ``m = (q^t + f^t) / 2``: translate both by
``t``, then rotate both about the translated midpoint ``m + t``. As one 4x4 transform of the
world this is ``T_j = Trans(m + t) Rot(R) Trans(-m)``, so ``q' = T_j q`` and ``f' = T_j f`` and
the hands keep their relative pose (``inv(q') f' = inv(q) f``); the object moves by ``T_j`` too.
"""

from __future__ import annotations

import numpy as np


def axis_angle_matrix(axis: np.ndarray, angle_rad: float) -> np.ndarray:
    """Rotation matrix (3, 3) of ``angle_rad`` about the unit ``axis`` (3,) (Rodrigues)."""
    return axis_angle_matrices(np.asarray(axis, dtype=float)[None], np.array([angle_rad], dtype=float))[0]


def axis_angle_matrices(axes: np.ndarray, angles_rad: np.ndarray) -> np.ndarray:
    """Rotation matrices (n, 3, 3) of ``angles_rad`` (n,) about the axes (n, 3) (Rodrigues, normalised here)."""
    k = axes / np.linalg.norm(axes, axis=1, keepdims=True)
    K = np.zeros((len(k), 3, 3))
    K[:, 0, 1], K[:, 0, 2], K[:, 1, 2] = -k[:, 2], k[:, 1], -k[:, 0]
    K[:, 1, 0], K[:, 2, 0], K[:, 2, 1] = k[:, 2], -k[:, 1], k[:, 0]
    a = np.asarray(angles_rad, dtype=float)[:, None, None]
    return np.eye(3) + np.sin(a) * K + (1.0 - np.cos(a)) * (K @ K)


def transforms_about_midpoint(m_world: np.ndarray, t_world: np.ndarray, R_world: np.ndarray) -> np.ndarray:
    """``T_j`` (n, 4, 4): translate by ``t_world`` (n, 3) then rotate by ``R_world`` (n, 3, 3) about
    the translated midpoint ``m_world + t_world`` (``m_world`` (3,))."""
    T = np.zeros((len(R_world), 4, 4))
    T[:, :3, :3] = R_world
    T[:, :3, 3] = m_world + t_world - R_world @ m_world
    T[:, 3, 3] = 1.0
    return T


def upright_rotations(rng: np.random.Generator, n: int, z_object_world: np.ndarray, tolerance_rad: float,
                      facing: tuple[np.ndarray, np.ndarray, float, float] | None = None) -> np.ndarray:
    """``n`` rotations (n, 3, 3) that turn the object's z axis (3,) to within ``tolerance_rad`` of
    world z, with a uniform yaw about world z.

    Args:
        facing: ``(v_world, target_world, spread_rad, fraction)``: that fraction of the rotations
            take the yaw that turns the horizontal part of ``v_world`` (e.g. the right palm's normal)
            toward ``target_world``, plus a uniform offset within ``spread_rad``; the rest stay uniform.
    """
    z = z_object_world / np.linalg.norm(z_object_world)
    up = np.array([0.0, 0.0, 1.0])
    axis = np.cross(z, up)
    if np.linalg.norm(axis) < 1e-9:  # already upright (or upside down: turn about world x)
        align = np.eye(3) if z[2] > 0 else axis_angle_matrix(np.array([1.0, 0.0, 0.0]), np.pi)
    else:
        align = axis_angle_matrix(axis, float(np.arccos(np.clip(z @ up, -1.0, 1.0))))
    n_facing, yaw_facing, spread = 0, 0.0, 0.0
    if facing is not None:
        v, target, spread, fraction = facing
        v = align @ np.asarray(v, dtype=float)
        target = np.asarray(target, dtype=float)
        if np.hypot(v[0], v[1]) > 1e-6 and np.hypot(target[0], target[1]) > 1e-6:
            n_facing = int(round(n * float(np.clip(fraction, 0.0, 1.0))))
            yaw_facing = float(np.arctan2(target[1], target[0]) - np.arctan2(v[1], v[0]))
    # per rotation, in this order: the tilt's axis direction, the tilt, the yaw (uniform draws, as rng.uniform)
    u = rng.random((n, 3))
    phi = 2.0 * np.pi * u[:, 0]
    tilt = axis_angle_matrices(np.stack([np.cos(phi), np.sin(phi), np.zeros(n)], axis=1), tolerance_rad * u[:, 1])
    psi = -np.pi + 2.0 * np.pi * u[:, 2]
    psi[:n_facing] = yaw_facing + (-spread + (spread - -spread) * u[:n_facing, 2])
    yaw = axis_angle_matrices(np.tile(up, (n, 1)), psi)
    return tilt @ yaw @ align


def sample_transforms(rng: np.random.Generator, n: int, m_world: np.ndarray, box_min: np.ndarray,
                      box_max: np.ndarray, max_angle_rad: float, rotations: np.ndarray | None = None) -> np.ndarray:
    """``n`` transforms (n, 4, 4) whose translation brings the midpoint into the box.

    Args:
        rng: random generator.
        n: number of samples.
        m_world: (3,) midpoint of the two hand positions before the transform [m].
        box_min, box_max: (3,) corners of the target box of the midpoint, world [m].
        max_angle_rad: rotation angles uniform in [0, max_angle_rad], axes uniform on S^2.
        rotations: (n, 3, 3) rotations to use instead (e.g. :func:`upright_rotations`).
    """
    targets = rng.uniform(box_min, box_max, size=(n, 3))
    axes = rng.normal(size=(n, 3))
    angles = rng.uniform(0.0, max_angle_rad, size=n)
    R = axis_angle_matrices(axes, angles) if rotations is None else np.asarray(rotations, dtype=float)
    return transforms_about_midpoint(m_world, targets - m_world, R)


def sample_local_transforms(rng: np.random.Generator, n: int, m_world: np.ndarray, max_translation_m: float,
                            max_angle_rad: float) -> np.ndarray:
    """Identity, then ``n`` transforms near it (n + 1, 4, 4): translations uniform in a cube of
    half side ``max_translation_m``, rotations up to ``max_angle_rad`` about the midpoint."""
    out = np.empty((n + 1, 4, 4))
    out[0] = np.eye(4)
    t = rng.uniform(-max_translation_m, max_translation_m, size=(n, 3))
    axes = rng.normal(size=(n, 3))
    angles = rng.uniform(0.0, max_angle_rad, size=n)
    out[1:] = transforms_about_midpoint(m_world, t, axis_angle_matrices(axes, angles))
    return out
