"""Shared helpers of the driver tests: free ports, spawned servers, small trajectories."""

from __future__ import annotations

import socket
import time
from collections.abc import Callable

import numpy as np

from core.robot_config import RobotConfig
from core.trajectory import TrajectoryData
from drivers.client import RobotClient
from drivers.types import JointStateData

SIM = "sim.backend:SimBackend"


def free_port() -> int:
    """A loopback TCP port that the OS says is free."""
    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as s:
        s.bind(("127.0.0.1", 0))
        return int(s.getsockname()[1])


def positions(state: JointStateData, names: tuple[str, ...]) -> np.ndarray:
    d = state.as_dict()
    return np.array([d[n] for n in names])


def toward_middle(config: RobotConfig, names: tuple[str, ...], q0: np.ndarray, delta: float) -> np.ndarray:
    """``q0`` moved by ``delta`` [rad] per joint toward the middle of its range."""
    mid = np.array([(config.limits[n].lower + config.limits[n].upper) / 2 for n in names])
    return q0 + delta * np.sign(mid - q0 + 1e-12)


def ramp(names: tuple[str, ...], q0: np.ndarray, q1: np.ndarray, duration_s: float, n: int = 20) -> TrajectoryData:
    """A smooth (cosine) trajectory from q0 to q1 with finite-difference-consistent velocities."""
    t = np.linspace(0.0, duration_s, n)
    s = 0.5 - 0.5 * np.cos(np.pi * t / duration_s)
    ds = 0.5 * np.pi / duration_s * np.sin(np.pi * t / duration_s)
    pos = q0[None, :] + s[:, None] * (q1 - q0)[None, :]
    vel = ds[:, None] * (q1 - q0)[None, :]
    return TrajectoryData(names, t, pos, vel)


def wait_for(predicate: Callable[[], bool], timeout_s: float, period_s: float = 0.005) -> bool:
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        if predicate():
            return True
        time.sleep(period_s)
    return predicate()


def settle(client: RobotClient, seconds: float = 0.3) -> JointStateData:
    time.sleep(seconds)
    return client.joint_state()
