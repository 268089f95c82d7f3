"""A pure-kinematics :class:`drivers.backend.Backend`: the hardware mock of the driver tests and bench.

Joints follow trajectories exactly (linear, or cubic Hermite when velocities are given); hand
joints move toward their targets at the velocity limit and settle on arrival. The camera sees
only the table plane ``z = table.top_z``: its depth is ray-cast analytically, so the frame is
exact and can be cached ("rendering excluded" in ``bench driver``). No physics, no pybullet.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from core.robot_config import JointLimit, RobotConfig
from core.trajectory import TrajectoryData
from drivers.types import HandResult, JointStateData, RgbdFrame


def look_at(eye: np.ndarray, target: np.ndarray) -> np.ndarray:
    """T_world_camera (4, 4) of an optical frame at ``eye`` [m] whose z looks at ``target``, y down."""
    z = target - eye
    z = z / np.linalg.norm(z)
    x = np.cross(z, np.array([0.0, 0.0, 1.0]))
    x = x / np.linalg.norm(x)
    y = np.cross(z, x)
    T = np.eye(4)
    T[:3, :3] = np.column_stack([x, y, z])
    T[:3, 3] = eye
    return T


def sample_trajectory(traj: TrajectoryData, t_s: float) -> np.ndarray:
    """Commanded positions (J,) at ``t_s`` [s] from the trajectory start (held after its end)."""
    t, q = traj.times_s, traj.positions
    if t_s <= t[0]:
        return q[0].copy()
    if t_s >= t[-1]:
        return q[-1].copy()
    i = int(np.searchsorted(t, t_s, side="right")) - 1
    h = t[i + 1] - t[i]
    s = (t_s - t[i]) / h
    if traj.velocities is None:
        return (1.0 - s) * q[i] + s * q[i + 1]
    v = traj.velocities
    h00, h10, h01, h11 = 2 * s**3 - 3 * s**2 + 1, s**3 - 2 * s**2 + s, -2 * s**3 + 3 * s**2, s**3 - s**2
    return h00 * q[i] + h10 * h * v[i] + h01 * q[i + 1] + h11 * h * v[i + 1]


class KinematicBackend:
    """Perfect-tracking robot with an analytic table camera (see module docstring)."""

    def __init__(self, config: RobotConfig, T_world_camera: np.ndarray | None = None,
                 cache_frames: bool = True) -> None:
        self.config = config
        self._names = config.joint_names
        self._index = {n: i for i, n in enumerate(self._names)}
        self._q = np.array([config.home[n] for n in self._names])
        self._v = np.zeros(len(self._names))
        self._t = 0.0
        self._traj: TrajectoryData | None = None
        self._traj_idx: np.ndarray = np.zeros(0, int)
        self._traj_t0 = 0.0
        self._last_cmd: dict[str, float] = {}
        self._hands: dict[str, dict[str, float]] = {}
        self._settled: dict[str, HandResult | None] = {"left": None, "right": None}
        table = config.table
        self.T_world_camera = (T_world_camera if T_world_camera is not None else
                               look_at(np.array([0.1, 0.0, 1.45]), np.array([table.center_xyz[0], 0.0, table.top_z])))
        self._cache_frames = cache_frames
        self._frame_cache: tuple[np.ndarray, np.ndarray] | None = None
        self.scene: dict[str, Any] = {}

    def joint_names(self) -> tuple[str, ...]:
        return self._names

    def joint_limits(self) -> dict[str, JointLimit]:
        return dict(self.config.limits)

    def time_s(self) -> float:
        return self._t

    def step(self, dt_s: float) -> None:
        """Advance ``dt_s`` [s]: sample the trajectory, move hand joints at their velocity limit."""
        q_prev = self._q.copy()
        self._t += dt_s
        if self._traj is not None:
            q_cmd = sample_trajectory(self._traj, self._t - self._traj_t0)
            self._q[self._traj_idx] = q_cmd
            self._last_cmd = dict(zip(self._traj.joint_names, q_cmd, strict=True))
            if self._t - self._traj_t0 >= self._traj.duration_s:
                self._traj = None
        for side, targets in list(self._hands.items()):
            done = True
            for n, target in targets.items():
                i = self._index[n]
                dq = target - self._q[i]
                vmax = self.config.limits[n].velocity * dt_s
                self._q[i] += float(np.clip(dq, -vmax, vmax))
                done &= abs(target - self._q[i]) < 1e-9
            if done:
                del self._hands[side]
                self._settled[side] = HandResult(self._hand_state(side), (), True)
        self._v = (self._q - q_prev) / dt_s if dt_s > 0 else np.zeros_like(self._q)

    def _hand_state(self, side: str) -> JointStateData:
        names = self.config.groups[f"{side}_hand"]
        idx = [self._index[n] for n in names]
        return JointStateData(names, self._q[idx].copy(), self._v[idx].copy(), np.zeros(len(idx)), self._t)

    def joint_state(self) -> JointStateData:
        return JointStateData(self._names, self._q.copy(), self._v.copy(), np.zeros(len(self._names)), self._t)

    def start_trajectory(self, trajectory: TrajectoryData) -> None:
        self._traj = trajectory
        self._traj_idx = np.array([self._index[n] for n in trajectory.joint_names])
        self._traj_t0 = self._t

    def trajectory_done(self) -> bool:
        return self._traj is None

    def tracking_error(self) -> dict[str, float]:
        return {n: abs(v - float(self._q[self._index[n]])) for n, v in self._last_cmd.items()}

    def hold(self) -> None:
        self._traj = None
        self._last_cmd = {n: float(self._q[self._index[n]]) for n in self._last_cmd}

    def command_hand(self, side: str, positions: dict[str, float], max_efforts: dict[str, float]) -> None:
        self._settled[side] = None
        self._hands[side] = dict(positions)

    def hand_settled(self, side: str) -> HandResult | None:
        return self._settled.get(side)

    def _render(self) -> tuple[np.ndarray, np.ndarray]:
        cam = self.config.camera
        K = cam.intrinsics()
        u, v = np.meshgrid(np.arange(cam.width, dtype=np.float64), np.arange(cam.height, dtype=np.float64))
        rays_c = np.stack([(u - K[0, 2]) / K[0, 0], (v - K[1, 2]) / K[1, 1], np.ones_like(u)], axis=-1)  # (H, W, 3)
        R, o = self.T_world_camera[:3, :3], self.T_world_camera[:3, 3]
        rays_w_z = rays_c @ R[2, :]  # world z component of each ray per unit optical depth
        with np.errstate(divide="ignore", invalid="ignore"):
            depth = (self.config.table.top_z - o[2]) / rays_w_z
        depth[(depth < cam.near_m) | (depth > cam.far_m) | ~np.isfinite(depth)] = 0.0
        shade = np.clip(255.0 * (1.0 - depth / cam.far_m), 0, 255).astype(np.uint8)
        rgb = np.stack([shade, shade // 2, 255 - shade], axis=-1)
        return rgb, depth.astype(np.float32)

    def capture(self, camera: str) -> RgbdFrame:
        if camera != self.config.camera.name:
            raise ValueError(f"unknown camera {camera!r}; valid cameras: {self.config.camera.name}")
        if self._frame_cache is None or not self._cache_frames:
            self._frame_cache = self._render()
        rgb, depth = self._frame_cache
        return RgbdFrame(rgb, depth, self.config.camera.intrinsics(), self.T_world_camera.copy(), self._t, camera)

    def reset_scene(self, spec: dict[str, Any]) -> dict[str, Any]:
        self.scene = dict(spec)
        return {"loaded": self.scene, "backend": "kinematic"}

    def evaluate(self) -> dict[str, Any]:
        return {"backend": "kinematic", "functional_success": False, "grasp_success": False,
                "reason": "the kinematic backend has no object"}
