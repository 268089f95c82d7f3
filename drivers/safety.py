"""Driver-side goal validation (DESIGN.md §5): the last line of defence before the motors.

A goal is accepted only if every joint is known, every number finite, times strictly increase,
positions stay inside the limits and velocities/accelerations under them. Velocities that are not
given are estimated by finite differences of the positions (including the segment from the
current position when the first point lies in the future). The result is a value (``ok``,
the normalised trajectory, ``reason``); nothing here raises on bad goals.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np

from core.loader import check_ranges
from core.robot_config import JointLimit
from core.trajectory import TrajectoryData


@dataclass(frozen=True)
class SafetyParams:
    """Tolerances of the goal check.

    position_tol: slack on the position limits [rad] (numerical round-off of planners).
    rate_tol: relative slack on velocity/acceleration limits (0.02 = 2 %).
    start_tol: largest allowed |first point - current position| when the first point is at t = 0 [rad].
    max_duration_s: longest accepted goal [s].
    """

    position_tol: float = 1e-6
    rate_tol: float = 0.02
    start_tol: float = 0.1
    max_duration_s: float = 600.0

    def __post_init__(self) -> None:
        check_ranges(self, error=ValueError, non_negative=("position_tol", "rate_tol", "start_tol", "max_duration_s"))


@dataclass(frozen=True)
class GoalCheck:
    """Outcome of :func:`check_goal`: ``trajectory`` starts at t = 0 at the current position."""

    ok: bool
    trajectory: TrajectoryData | None
    reason: str = ""


_DEFAULT = SafetyParams()


def _reject(reason: str) -> GoalCheck:
    return GoalCheck(False, None, reason)


def finite_difference_velocities(times_s: np.ndarray, positions: np.ndarray) -> np.ndarray:
    """Segment velocities (N-1, J) [rad/s] of piecewise-linear motion through ``positions`` (N, J)."""
    return np.diff(positions, axis=0) / np.diff(times_s)[:, None]


def _worst(values: np.ndarray, limits: np.ndarray) -> tuple[int, int, float]:
    ratio = np.abs(values) / limits[None, :]
    i, j = np.unravel_index(int(np.argmax(ratio)), ratio.shape)
    return int(i), int(j), float(ratio[i, j])


class LimitTable:
    """Limits as arrays, indexed per joint tuple (cached: the same joint sets recur every goal)."""

    def __init__(self, limits: Mapping[str, JointLimit]) -> None:
        self.limits = dict(limits)
        self._cache: dict[tuple[str, ...], tuple[np.ndarray, ...]] = {}

    def arrays(self, names: tuple[str, ...]) -> tuple[np.ndarray, ...]:
        """(lower, upper, velocity, acceleration) arrays (J,) of ``names`` (all known)."""
        out = self._cache.get(names)
        if out is None:
            lim = [self.limits[n] for n in names]
            out = tuple(np.array([getattr(x, f) for x in lim]) for f in ("lower", "upper", "velocity", "acceleration"))
            if len(self._cache) < 1024:
                self._cache[names] = out
        return out


def check_goal(traj: TrajectoryData, limits: Mapping[str, JointLimit] | LimitTable, current: Mapping[str, float],
               params: SafetyParams | None = None) -> GoalCheck:
    """Validate ``traj`` against ``limits``; normalise it to start at t = 0 from ``current``.

    Args:
        traj: the goal as decoded from the wire.
        limits: joint -> limits of every joint the robot has (or a cached LimitTable of them).
        current: joint -> measured position [rad] now.
        params: tolerances; defaults when None.

    Returns:
        GoalCheck with ``ok`` False and a one-line ``reason`` naming the joint/point at fault.
    """
    p = params or _DEFAULT
    table = limits if isinstance(limits, LimitTable) else LimitTable(limits)
    known = table.limits
    names = tuple(traj.joint_names)
    if len(names) == 0:
        return _reject("trajectory names no joints")
    if len(set(names)) != len(names):
        dup = sorted({n for n in names if names.count(n) > 1})
        return _reject(f"duplicate joint names {dup}")
    unknown = [n for n in names if n not in known]
    if unknown:
        return _reject(f"unknown joint(s) {unknown}; valid joints: {', '.join(known)}")
    t = np.asarray(traj.times_s, np.float64)
    q = np.asarray(traj.positions, np.float64)
    if t.ndim != 1 or t.size == 0 or q.shape != (t.size, len(names)):
        return _reject(f"positions shape {q.shape} does not match {t.size} points x {len(names)} joints")
    arrays = {"times": t, "positions": q}
    for label, arr in (("velocities", traj.velocities), ("accelerations", traj.accelerations)):
        if arr is not None:
            arr = np.asarray(arr, np.float64)
            if arr.shape != q.shape:
                return _reject(f"{label} shape {arr.shape} differs from positions {q.shape}")
            arrays[label] = arr
    for label, arr in arrays.items():
        if not np.isfinite(arr).all():
            idx = np.argwhere(~np.isfinite(arr))[0]
            return _reject(f"non-finite {label} at point {int(idx[0])}")
    if t[0] < 0.0:
        return _reject(f"negative time_from_start {t[0]:.6g} s at point 0")
    dt = np.diff(t)
    if t.size > 1 and dt.min() <= 0.0:
        i = int(np.argmax(dt <= 0.0))
        return _reject(f"times not strictly increasing: point {i + 1} at {t[i + 1]:.6g} s "
                       f"after point {i} at {t[i]:.6g} s")
    if t[-1] > p.max_duration_s:
        return _reject(f"duration {t[-1]:.3g} s exceeds {p.max_duration_s:.3g} s")
    lo, hi, vlim, alim = table.arrays(names)
    out = (q < lo - p.position_tol) | (q > hi + p.position_tol)
    if out.any():
        i, j = (int(v) for v in np.argwhere(out)[0])
        return _reject(f"{names[j]} = {q[i, j]:.6g} rad at point {i} outside [{lo[j]:.6g}, {hi[j]:.6g}]")
    q_now = np.array([float(current.get(n, np.nan)) for n in names])
    vel, acc = arrays.get("velocities"), arrays.get("accelerations")
    if t[0] > 0.0:  # the driver moves from where the arm is to the first point
        t = np.concatenate([[0.0], t])
        q = np.vstack([q_now, q])
        vel = None if vel is None else np.vstack([np.zeros(len(names)), vel])
        acc = None if acc is None else np.vstack([np.zeros(len(names)), acc])
    else:
        dev = np.abs(q[0] - q_now)
        if np.nanmax(dev) > p.start_tol:
            j = int(np.nanargmax(dev))
            return _reject(f"first point of {names[j]} = {q[0, j]:.6g} rad is {dev[j]:.3g} rad from the "
                           f"current {q_now[j]:.6g} rad (max {p.start_tol:.3g} at t = 0)")
    vmax = vlim * (1.0 + p.rate_tol)
    amax = alim * (1.0 + p.rate_tol)
    if t.size > 1:
        v_fd = finite_difference_velocities(t, q)
        i, j, r = _worst(v_fd, vmax)
        if r > 1.0:
            return _reject(f"{names[j]} moves at {abs(v_fd[i, j]):.4g} rad/s between points {i} and {i + 1}, "
                           f"limit {vlim[j]:.4g}")
    if vel is not None:
        i, j, r = _worst(vel, vmax)
        if r > 1.0:
            return _reject(f"{names[j]} velocity {vel[i, j]:.4g} rad/s at point {i} over limit {vlim[j]:.4g}")
    if acc is not None:
        i, j, r = _worst(acc, amax)
        if r > 1.0:
            return _reject(f"{names[j]} acceleration {acc[i, j]:.4g} rad/s^2 at point {i} over limit {alim[j]:.4g}")
    return GoalCheck(True, TrajectoryData(names, t, q, vel, acc))
