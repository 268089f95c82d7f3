"""Sampling a :class:`drivers.types.TrajectoryData` at a time: cubic Hermite or linear.

With velocities the segment between two points is the cubic Hermite spline through both
positions and velocities; without, positions are interpolated linearly. Before the first
point the trajectory blends from the start state (the first point is at ``times_s[0]``,
usually 0); after the last point it holds the last position.
"""

from __future__ import annotations

import numpy as np

from core.trajectory import TrajectoryData


def sample(traj: TrajectoryData, t_s: float) -> tuple[np.ndarray, np.ndarray]:
    """Position (J,) [rad] and velocity (J,) [rad/s] of ``traj`` at ``t_s`` [s] from its start."""
    times = np.asarray(traj.times_s, dtype=float)
    pos = np.asarray(traj.positions, dtype=float)
    if t_s <= times[0]:
        return pos[0].copy(), np.zeros(pos.shape[1])
    if t_s >= times[-1]:
        return pos[-1].copy(), np.zeros(pos.shape[1])
    k = int(np.searchsorted(times, t_s, side="right")) - 1
    h = times[k + 1] - times[k]
    s = (t_s - times[k]) / h
    p0, p1 = pos[k], pos[k + 1]
    if traj.velocities is None:
        return p0 + s * (p1 - p0), (p1 - p0) / h
    vel = np.asarray(traj.velocities, dtype=float)
    v0, v1 = vel[k] * h, vel[k + 1] * h
    h00, h10, h01, h11 = 2 * s**3 - 3 * s**2 + 1, s**3 - 2 * s**2 + s, -2 * s**3 + 3 * s**2, s**3 - s**2
    d00, d10, d01, d11 = 6 * s**2 - 6 * s, 3 * s**2 - 4 * s + 1, -6 * s**2 + 6 * s, 3 * s**2 - 2 * s
    q = h00 * p0 + h10 * v0 + h01 * p1 + h11 * v1
    dq = (d00 * p0 + d10 * v0 + d01 * p1 + d11 * v1) / h
    return q, dq


def with_start(traj: TrajectoryData, q_start: np.ndarray) -> TrajectoryData:
    """``traj`` with a point at t=0 from ``q_start`` (J,) prepended when its first time is > 0."""
    if float(traj.times_s[0]) <= 0.0:
        return traj
    times = np.concatenate([[0.0], np.asarray(traj.times_s, dtype=float)])
    positions = np.vstack([q_start[None, :], np.asarray(traj.positions, dtype=float)])
    velocities = None
    if traj.velocities is not None:
        velocities = np.vstack([np.zeros((1, q_start.shape[0])), np.asarray(traj.velocities, dtype=float)])
    return TrajectoryData(traj.joint_names, times, positions, velocities)
