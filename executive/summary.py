"""The run record's PNG summary: the camera image with the object's points, the registered mesh
over the cloud, the supportive grasp candidates, and the handover pose."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
import py_trees

from skills.base import keys


def _bb(key: str) -> Any:
    try:
        return py_trees.blackboard.Blackboard.get(f"/{key}")
    except KeyError:
        return None


def _project(points_world: np.ndarray, K: np.ndarray, T_world_camera: np.ndarray) -> np.ndarray:
    T_camera_world = np.linalg.inv(T_world_camera)
    p = points_world @ T_camera_world[:3, :3].T + T_camera_world[:3, 3]
    p = p[p[:, 2] > 1e-3]
    uv = p @ K.T
    return uv[:, :2] / uv[:, 2:3]


def _axes(ax: Any, T: np.ndarray, length: float = 0.05, alpha: float = 1.0) -> None:
    for i, color in enumerate(("r", "g", "b")):
        end = T[:3, 3] + length * T[:3, i]
        ax.plot([T[0, 3], end[0]], [T[1, 3], end[1]], [T[2, 3], end[2]], color=color, alpha=alpha)


def write_summary(path: str | Path) -> Path:
    """Draw the summary of the blackboard's current content into ``path`` (PNG)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    frame = _bb(keys.FRAME)
    observation = _bb(keys.OBSERVATION)
    registration = _bb(keys.REGISTRATION)
    grasps = _bb(keys.GRASPS)
    plan = _bb(keys.PLAN)
    fig = plt.figure(figsize=(14, 10))
    ax = fig.add_subplot(2, 2, 1)
    ax.set_title("camera image and the object's points")
    if frame is not None:
        ax.imshow(frame.rgb)
        if observation is not None and len(getattr(observation, "points_world", ())):
            uv = _project(observation.points_world[::5], frame.K, frame.T_world_camera)
            ax.scatter(uv[:, 0], uv[:, 1], s=1, c="lime")
    ax.axis("off")
    ax = fig.add_subplot(2, 2, 2, projection="3d")
    ax.set_title("registered mesh (blue) over the cloud (red)")
    if observation is not None and len(getattr(observation, "points_world", ())):
        p = observation.points_world[::3]
        ax.scatter(p[:, 0], p[:, 1], p[:, 2], s=1, c="red")
    mesh = getattr(registration, "deformed_mesh", None)
    surface = np.asarray(mesh.sample(1500)) if mesh is not None else np.zeros((0, 3))
    if len(surface):
        ax.scatter(surface[:, 0], surface[:, 1], surface[:, 2], s=1, c="blue", alpha=0.5)
    ax = fig.add_subplot(2, 2, 3, projection="3d")
    ax.set_title("supportive grasp candidates")
    if len(surface):
        ax.scatter(surface[:, 0], surface[:, 1], surface[:, 2], s=1, c="grey", alpha=0.3)
    for g in getattr(grasps, "grasps", ())[:40]:
        T = getattr(g, "T_world_grasp", None)
        if T is not None:
            _axes(ax, T, 0.03)
    ax = fig.add_subplot(2, 2, 4, projection="3d")
    ax.set_title("handover pose: q* (left) and f* (right)")
    if plan is not None and getattr(plan, "found", False):
        _axes(ax, plan.q_star, 0.06)
        _axes(ax, plan.f_star, 0.06)
        ax.scatter(*plan.q_star[:3, 3], c="orange", s=30)
        ax.scatter(*plan.f_star[:3, 3], c="blue", s=30)
    fig.tight_layout()
    out = Path(path)
    fig.savefig(out, dpi=80)
    plt.close(fig)
    return out
