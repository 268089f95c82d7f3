"""Time a joint path with ruckig (free version: state-to-state problems only, no cloud calls).

Each waypoint-to-waypoint segment is one ruckig problem over *all* joints of the path, so the
joints (one arm or both arms, 14 DoF) start and stop together. With the default zero
intermediate velocities the segments use phase synchronisation: every joint's profile is a
scaled copy of the others', so the timed motion stays exactly on the straight joint-space
segments that the planner checked for collisions. ``blend=True`` passes through waypoints
with non-zero velocities (faster; time synchronisation, the motion then deviates from the
checked segments between waypoints: re-check ``trajectory.positions`` with the
collision model if that matters).
"""

from __future__ import annotations

import time
from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import numpy as np
from ruckig import InputParameter, Result, Ruckig, Synchronization, Trajectory

from core.errors import InvalidInput
from core.loader import check_ranges
from core.robot_config import JointLimit
from core.trajectory import TrajectoryData


@dataclass(frozen=True)
class TimingParams:
    """Parameters of :func:`time_path`.

    Attributes:
        rate_hz: sampling rate of the output [Hz].
        velocity_scale / acceleration_scale / jerk_scale: fractions (0, 1] of the config limits.
        blend: pass through intermediate waypoints with non-zero velocity (see module doc).
        blend_fraction: fraction (0, 1] of the slower neighbouring segment speed used when blending.
    """

    rate_hz: float = 100.0
    velocity_scale: float = 1.0
    acceleration_scale: float = 1.0
    jerk_scale: float = 1.0
    blend: bool = False
    blend_fraction: float = 0.5

    def __post_init__(self) -> None:
        check_ranges(self, share=("velocity_scale", "acceleration_scale", "jerk_scale", "blend_fraction"),
                     positive=("rate_hz",))


@dataclass(frozen=True)
class TimingResult:
    """A timed trajectory.

    Attributes:
        found: ruckig solved every segment.
        trajectory: the sampled trajectory (None when not found).
        reason: empty on success.
        seconds: compute wall time [s].
        segment_durations_s: (N-1,) duration of each segment [s] (0 for repeated waypoints).
    """

    found: bool
    trajectory: TrajectoryData | None
    reason: str
    seconds: float
    segment_durations_s: np.ndarray


def _limits(joint_names: Sequence[str], limits: Mapping[str, JointLimit], p: TimingParams
            ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    missing = [j for j in joint_names if j not in limits]
    if missing:
        raise InvalidInput(f"no limits for joints {missing}; valid joints: {', '.join(limits)}")
    lim = [limits[j] for j in joint_names]
    return (np.array([x.velocity for x in lim]) * p.velocity_scale,
            np.array([x.acceleration for x in lim]) * p.acceleration_scale,
            np.array([x.jerk for x in lim]) * p.jerk_scale,
            np.array([x.lower for x in lim]), np.array([x.upper for x in lim]))


def _checked(path: np.ndarray, joint_names: Sequence[str], limits: Mapping[str, JointLimit], params: TimingParams
             ) -> tuple[np.ndarray, tuple[str, ...], tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray]]:
    """The path as a float array, the joint names and their limits; InvalidInput for a malformed path,
    unknown joints or waypoints outside the position limits."""
    path = np.asarray(path, dtype=float)
    names = tuple(joint_names)
    if path.ndim != 2 or path.shape[0] < 1 or path.shape[1] != len(names) or not np.all(np.isfinite(path)):
        raise InvalidInput(f"path must be a finite (N>=1, {len(names)}) array, got shape {path.shape}")
    lim = _limits(names, limits, params)
    if np.any(path < lim[3] - 1e-9) or np.any(path > lim[4] + 1e-9):
        raise InvalidInput("path has waypoints outside the joint position limits")
    return path, names, lim


def _blend_velocities(path: np.ndarray, durations: np.ndarray, vmax: np.ndarray, fraction: float) -> np.ndarray:
    """Per-waypoint velocities (N, J) [rad/s]: zero at the ends and where a joint reverses."""
    v = np.zeros_like(path)
    for k in range(1, len(path) - 1):
        d0, d1 = path[k] - path[k - 1], path[k + 1] - path[k]
        if durations[k - 1] <= 0 or durations[k] <= 0:
            continue
        same = np.sign(d0) == np.sign(d1)
        speed = np.minimum(np.abs(d0) / durations[k - 1], np.abs(d1) / durations[k]) * fraction
        v[k] = np.where(same, np.sign(d1) * np.minimum(speed, vmax), 0.0)
    return v


def _solve_segments(path: np.ndarray, vel: np.ndarray, vmax: np.ndarray, amax: np.ndarray,
                    jmax: np.ndarray, sync: Synchronization) -> list[Trajectory | None] | str:
    J = path.shape[1]
    otg = Ruckig(J)
    out: list[Trajectory | None] = []
    for k in range(len(path) - 1):
        if np.allclose(path[k], path[k + 1], atol=1e-12) and not vel[k].any() and not vel[k + 1].any():
            out.append(None)
            continue
        inp = InputParameter(J)
        inp.current_position = path[k].tolist()
        inp.current_velocity = vel[k].tolist()
        inp.current_acceleration = [0.0] * J
        inp.target_position = path[k + 1].tolist()
        inp.target_velocity = vel[k + 1].tolist()
        inp.target_acceleration = [0.0] * J
        inp.max_velocity = vmax.tolist()
        inp.max_acceleration = amax.tolist()
        inp.max_jerk = jmax.tolist()
        inp.synchronization = sync
        traj = Trajectory(J)
        try:
            res = otg.calculate(inp, traj)
        except RuntimeError as e:  # ruckig raises on invalid input
            return f"ruckig failed on segment {k}: {e}"
        if res not in (Result.Working, Result.Finished):
            return f"ruckig failed on segment {k}: {res}"
        out.append(traj)
    return out


def time_path(path: np.ndarray, joint_names: Sequence[str], limits: Mapping[str, JointLimit],
              params: TimingParams | None = None) -> TimingResult:
    """Time a piecewise-linear joint path under velocity, acceleration and jerk limits.

    Args:
        path: (N, J) waypoints [rad], N >= 1, over ``joint_names``.
        joint_names: the J joints (e.g. one arm, or both arms for a synchronised motion).
        limits: per-joint limits (``RobotConfig.limits``).
        params: timing parameters.

    Returns:
        TimingResult whose trajectory starts at ``path[0]`` at rest and ends at ``path[-1]``
        at rest, sampled at ``rate_hz`` plus the exact final time.

    Raises:
        InvalidInput: malformed path, unknown joints, or waypoints outside the position limits.
    """
    t0 = time.perf_counter()
    params = params or TimingParams()
    path, names, (vmax, amax, jmax, lo, hi) = _checked(path, joint_names, limits, params)
    if len(path) == 1:
        path = np.vstack([path, path])
    zero = np.zeros_like(path)
    segs = _solve_segments(path, zero, vmax, amax, jmax, Synchronization.Phase)
    if isinstance(segs, str):
        return TimingResult(False, None, segs, time.perf_counter() - t0, np.zeros(len(path) - 1))
    if params.blend and len(path) > 2:
        dur = np.array([s.duration if s is not None else 0.0 for s in segs])
        vel = _blend_velocities(path, dur, vmax, params.blend_fraction)
        blended = _solve_segments(path, vel, vmax, amax, jmax, Synchronization.Time)
        if not isinstance(blended, str):
            segs = blended
    dur = np.array([s.duration if s is not None else 0.0 for s in segs])
    traj = sample_segments(segs, path, names, params.rate_hz)
    return TimingResult(True, traj, "", time.perf_counter() - t0, dur)


def sample_segments(segs: Sequence[Trajectory | None], path: np.ndarray, names: tuple[str, ...],
                    rate_hz: float) -> TrajectoryData:
    """Sample consecutive ruckig segments at ``rate_hz`` into one TrajectoryData (exact end time)."""
    dur = np.array([s.duration if s is not None else 0.0 for s in segs])
    starts = np.concatenate([[0.0], np.cumsum(dur)])
    total = float(starts[-1])
    times = np.arange(0.0, total, 1.0 / rate_hz)
    if total - (times[-1] if len(times) else -1.0) > 1e-9:
        times = np.append(times, total)
    if len(times) == 1:  # zero-length motion: hold for one sample
        times = np.array([0.0, 1.0 / rate_hz])
    J = path.shape[1]
    pos, vel, acc = np.empty((len(times), J)), np.zeros((len(times), J)), np.zeros((len(times), J))
    k = 0
    for i, t in enumerate(times):
        while k < len(segs) - 1 and t > starts[k + 1]:
            k += 1
        s = segs[k]
        if s is None:
            pos[i] = path[k]
            continue
        p, v, a = s.at_time(min(max(t - starts[k], 0.0), s.duration))
        pos[i], vel[i], acc[i] = p, v, a
    pos[-1], vel[-1], acc[-1] = path[-1], 0.0, 0.0
    return TrajectoryData(names, times, pos, vel, acc)


def time_along(path: np.ndarray, joint_names: Sequence[str], limits: Mapping[str, JointLimit],
               params: TimingParams | None = None, samples: int = 400) -> TimingResult:
    """Time a dense path (a Cartesian line's IK steps) as one motion along it, without stopping at its waypoints.

    The joints follow a cubic spline through the waypoints, parametrised by the joint-space distance s, and one
    jerk-limited ruckig profile drives s from 0 to its end at rest: ``q(t) = spline(s(t))``. The profile's own
    limits keep every joint within its velocity and acceleration limits (``q' s_dot`` and
    ``q'' s_dot^2 + q' s_ddot``) and its jerk term ``q' s_dddot`` within half the joint's; ``velocity_scale``
    and the other scales apply as in :func:`time_path`. Between waypoints the spline leaves the piecewise-linear
    path by less than a step (check the result against the collision model where that matters).

    Returns:
        TimingResult (``segment_durations_s`` has the one duration).

    Raises:
        InvalidInput: malformed path, unknown joints, or waypoints outside the position limits.
    """
    from scipy.interpolate import CubicSpline

    t0 = time.perf_counter()
    params = params or TimingParams()
    path, names, (vmax, amax, jmax, lo, hi) = _checked(path, joint_names, limits, params)
    keep = np.concatenate([[True], np.linalg.norm(np.diff(path, axis=0), axis=1) > 1e-9])
    path = path[keep]
    if len(path) < 3:  # nothing to pass through: one straight segment
        return time_path(path, names, limits, params)
    s = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(path, axis=0), axis=1))])
    spline = CubicSpline(s, path, bc_type="natural")
    grid = np.linspace(0.0, s[-1], samples)
    d1 = np.max(np.abs(spline(grid, 1)), axis=0) + 1e-12
    d2 = np.max(np.abs(spline(grid, 2)), axis=0)
    v_s = float(np.min(vmax / d1))
    # leave half the acceleration for the path's own acceleration: q'' v_s^2 <= amax / 2
    with np.errstate(divide="ignore"):
        v_s = min(v_s, float(np.min(np.sqrt(0.5 * amax / np.maximum(d2, 1e-12)))))
    a_s = float(np.min((amax - d2 * v_s ** 2) / d1))
    j_s = float(np.min(0.5 * jmax / d1))
    otg = Ruckig(1)
    inp = InputParameter(1)
    inp.current_position, inp.current_velocity, inp.current_acceleration = [0.0], [0.0], [0.0]
    inp.target_position, inp.target_velocity, inp.target_acceleration = [float(s[-1])], [0.0], [0.0]
    inp.max_velocity, inp.max_acceleration, inp.max_jerk = [v_s], [a_s], [j_s]
    traj = Trajectory(1)
    res = otg.calculate(inp, traj)
    if res not in (Result.Working, Result.Finished):
        return TimingResult(False, None, f"ruckig failed on the path profile: {res}", time.perf_counter() - t0,
                            np.zeros(1))
    total = float(traj.duration)
    times = np.arange(0.0, total, 1.0 / params.rate_hz)
    if total - times[-1] > 1e-9:
        times = np.append(times, total)
    prof = np.array([traj.at_time(float(t)) for t in times])[:, :, 0]  # (N, 3): s, s_dot, s_ddot
    sp = np.clip(prof[:, 0], 0.0, s[-1])
    pos = np.clip(spline(sp), lo, hi)
    vel = spline(sp, 1) * prof[:, 1:2]
    acc = spline(sp, 2) * prof[:, 1:2] ** 2 + spline(sp, 1) * prof[:, 2:3]
    pos[-1], vel[-1], acc[-1] = path[-1], 0.0, 0.0
    return TimingResult(True, TrajectoryData(names, times, pos, vel, acc), "", time.perf_counter() - t0,
                        np.array([total]))
