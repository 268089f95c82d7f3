"""Pose maths on 4x4 homogeneous transforms ``T_a_b`` (DESIGN.md §3): numpy only.
"""

from __future__ import annotations

from typing import Any

import numpy as np


def translation(xyz: Any) -> np.ndarray:
    """A pure translation (4, 4) by ``xyz`` (3,) [m] (right-multiply for an offset in a tool frame)."""
    T = np.eye(4)
    T[:3, 3] = np.asarray(xyz, dtype=float)
    return T


def transform_points(T: np.ndarray, points: np.ndarray) -> np.ndarray:
    """(N, 3) points moved by the pose ``T`` (4, 4): ``R p + t``."""
    return np.asarray(points) @ T[:3, :3].T + T[:3, 3]


def translated(T: np.ndarray, dxyz_world: tuple[float, float, float]) -> np.ndarray:
    out = T.copy()
    out[:3, 3] += np.asarray(dxyz_world)
    return out
