"""ruckig timing: limits never exceeded, goal reached, straight segments, synchronised arms."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from core.errors import InvalidInput
from core.robot_config import load_robot_config
from core.trajectory import TrajectoryData
from skills.motion.timing import TimingParams, TimingResult, time_along, time_path

CFG = load_robot_config()
LEFT = CFG.groups["left_arm"]
BOTH = CFG.groups["left_arm"] + CFG.groups["right_arm"]
TOL = 1e-3  # relative tolerance on the limits (sampling of ruckig's analytic profiles)


def _limits(names: tuple[str, ...]) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    lim = [CFG.limits[j] for j in names]
    return (np.array([x.velocity for x in lim]), np.array([x.acceleration for x in lim]),
            np.array([x.lower for x in lim]), np.array([x.upper for x in lim]))


def _within_limits(res: TimingResult, names: tuple[str, ...]) -> TrajectoryData:
    """The found trajectory, its times increasing and its velocities, accelerations and jerks within the limits."""
    vmax, amax, _, _ = _limits(names)
    assert res.found, res.reason
    tr = res.trajectory
    assert tr is not None and tr.velocities is not None and tr.accelerations is not None
    assert np.all(np.diff(tr.times_s) > 0)
    assert np.all(np.abs(tr.velocities) <= vmax * (1 + TOL) + 1e-6)
    assert np.all(np.abs(tr.accelerations) <= amax * (1 + TOL) + 1e-6)
    jerk = np.diff(tr.accelerations, axis=0) / np.diff(tr.times_s)[:, None]  # mean jerk per interval
    assert np.all(np.abs(jerk) <= np.array([CFG.limits[j].jerk for j in names]) * (1 + TOL) + 1e-6)
    return tr


@settings(max_examples=40, deadline=None, derandomize=True)
@given(st.integers(0, 2**31 - 1), st.integers(2, 5), st.booleans(), st.booleans())
def test_timed_trajectory_respects_limits_and_reaches_the_goal(seed: int, n: int, both: bool, blend: bool) -> None:
    names = BOTH if both else LEFT
    _, _, lo, hi = _limits(names)
    rng = np.random.default_rng(seed)
    path = rng.uniform(lo * 0.8, hi * 0.8, (n, len(names)))
    res = time_path(path, names, CFG.limits, TimingParams(blend=blend))
    tr = _within_limits(res, names)
    np.testing.assert_allclose(tr.positions[0], path[0], atol=1e-9)
    np.testing.assert_allclose(tr.positions[-1], path[-1], atol=1e-9)
    assert np.all(tr.positions >= lo - 1e-6) or blend  # zero-velocity segments stay inside the hull
    assert tr.duration_s == pytest.approx(res.segment_durations_s.sum())


def test_zero_velocity_segments_stay_on_the_straight_line() -> None:
    rng = np.random.default_rng(4)
    _, _, lo, hi = _limits(BOTH)
    path = rng.uniform(lo * 0.5, hi * 0.5, (3, 14))
    res = time_path(path, BOTH, CFG.limits)
    tr = res.trajectory
    assert tr is not None
    t1 = res.segment_durations_s[0]
    for t, p in zip(tr.times_s, tr.positions, strict=True):
        a, b = (path[0], path[1]) if t <= t1 else (path[1], path[2])
        s = np.dot(p - a, b - a) / np.dot(b - a, b - a)
        np.testing.assert_allclose(p, a + s * (b - a), atol=1e-6)  # phase synchronisation


def test_both_arms_start_and_stop_together() -> None:
    path = np.zeros((2, 14))
    path[1, 0] = 1.5  # a long left-arm motion
    path[1, 7] = 0.1  # a short right-arm motion
    res = time_path(path, BOTH, CFG.limits, TimingParams(rate_hz=200.0))
    tr = res.trajectory
    assert tr is not None and tr.velocities is not None
    moving = np.abs(tr.velocities[1:-1]) > 1e-9
    assert moving[:, 0].all() and moving[:, 7].all()  # both move during the whole motion
    assert tr.positions[-2, 7] < 0.1 and tr.positions[-2, 0] < 1.5


def test_limits_scale_and_bad_input() -> None:
    path = np.array([np.zeros(7), np.full(7, 0.5)])
    slow = time_path(path, LEFT, CFG.limits, TimingParams(velocity_scale=0.5))
    fast = time_path(path, LEFT, CFG.limits)
    assert slow.trajectory is not None and fast.trajectory is not None
    assert slow.trajectory.duration_s > fast.trajectory.duration_s
    assert np.abs(slow.trajectory.velocities).max() <= 0.75 * (1 + TOL)
    with pytest.raises(InvalidInput, match="outside the joint position limits"):
        time_path(np.array([np.zeros(7), np.full(7, 9.0)]), LEFT, CFG.limits)
    with pytest.raises(InvalidInput, match="no limits"):
        time_path(path, ("nope",) * 7, CFG.limits)
    with pytest.raises(InvalidInput):
        TimingParams(velocity_scale=0.0)


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_a_dense_path_timed_along_it_passes_its_waypoints_within_the_limits(seed: int) -> None:
    _, _, lo, hi = _limits(LEFT)
    rng = np.random.default_rng(seed)
    a, b = rng.uniform(lo * 0.5, hi * 0.5, (2, 7))
    s = np.linspace(0.0, 1.0, 25)[:, None]
    path = a + s * (b - a) + 0.05 * np.sin(np.pi * s) * rng.normal(0.0, 1.0, 7)  # a gently bent dense line
    tr = _within_limits(time_along(path, LEFT, CFG.limits), LEFT)
    np.testing.assert_allclose(tr.positions[0], path[0], atol=1e-9)
    np.testing.assert_allclose(tr.positions[-1], path[-1], atol=1e-9)
    np.testing.assert_allclose(tr.velocities[0], 0.0, atol=1e-9)
    # it passes through every waypoint (within a sample's motion) and never stops on the way
    step = np.max(np.abs(tr.velocities), axis=0) / 100.0
    for p in path:
        assert np.min(np.max(np.abs(tr.positions - p) / (step + 1e-9), axis=1)) <= 1.0 + 1e-6
    speed = np.linalg.norm(tr.velocities, axis=1)
    middle = (tr.times_s > 0.2 * tr.times_s[-1]) & (tr.times_s < 0.8 * tr.times_s[-1])
    assert speed[middle].min() > 0.3 * speed.max()
    # faster than stopping at every waypoint
    assert tr.duration_s < 0.5 * time_path(path, LEFT, CFG.limits).trajectory.duration_s
    dv = np.diff(tr.positions, axis=0) / np.diff(tr.times_s)[:, None]  # the velocities are those of the positions
    np.testing.assert_allclose(dv, 0.5 * (tr.velocities[1:] + tr.velocities[:-1]), atol=1e-3)
