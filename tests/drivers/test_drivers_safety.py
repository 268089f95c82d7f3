"""Driver-side goal validation (DESIGN.md §5): each bad goal is refused with a reason naming it."""

from __future__ import annotations

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from core.robot_config import load_robot_config
from core.trajectory import TrajectoryData
from drivers.safety import check_goal

CFG = load_robot_config()
ARM = CFG.groups["left_arm"]
HOME = dict(CFG.home)
Q0 = np.array([HOME[n] for n in ARM])


def _traj(t: list[float], q: np.ndarray, **kw: np.ndarray) -> TrajectoryData:
    return TrajectoryData(ARM, np.array(t), q, **kw)


def test_valid_goal_from_the_future_is_prefixed_with_the_current_position() -> None:
    check = check_goal(_traj([1.0], (Q0 + 0.1)[None]), CFG.limits, HOME)
    assert check.ok and check.trajectory is not None
    np.testing.assert_array_equal(check.trajectory.times_s, [0.0, 1.0])
    np.testing.assert_array_equal(check.trajectory.positions[0], Q0)


def test_unknown_joint_out_of_limit_nan_and_time_reversed_goals_are_rejected_with_reasons() -> None:
    lim = CFG.limits[ARM[1]]
    over = Q0.copy()
    over[1] = lim.upper + 0.05
    nan = Q0.copy()
    nan[2] = np.nan
    cases = {
        "unknown joint": check_goal(TrajectoryData(("elbow_of_nobody",), np.array([1.0]), np.zeros((1, 1))),
                                    CFG.limits, HOME),
        "outside": check_goal(_traj([5.0], over[None]), CFG.limits, HOME),
        "non-finite positions": check_goal(_traj([1.0], nan[None]), CFG.limits, HOME),
        "not strictly increasing": check_goal(_traj([1.0, 0.5], np.vstack([Q0, Q0])), CFG.limits, HOME),
        "non-finite times": check_goal(_traj([1.0, np.inf], np.vstack([Q0, Q0])), CFG.limits, HOME),
    }
    for needle, check in cases.items():
        assert not check.ok and needle in check.reason, (needle, check.reason)
    assert ARM[1] in cases["outside"].reason


def test_too_fast_goals_are_rejected_by_finite_differences_and_by_given_rates() -> None:
    vmax = CFG.limits[ARM[0]].velocity
    q1 = Q0.copy()
    q1[0] += 0.5
    fast = check_goal(_traj([0.5 / (vmax * 1.5)], q1[None]), CFG.limits, HOME)
    assert not fast.ok and "rad/s" in fast.reason and ARM[0] in fast.reason
    vel = np.zeros((2, 7))
    vel[1, 3] = 2 * CFG.limits[ARM[3]].velocity
    assert "velocity" in check_goal(_traj([0.0, 10.0], np.vstack([Q0, Q0]), velocities=vel), CFG.limits, HOME).reason
    acc = np.zeros((2, 7))
    acc[1, 4] = 2 * CFG.limits[ARM[4]].acceleration
    bad = check_goal(_traj([0.0, 10.0], np.vstack([Q0, Q0]), velocities=np.zeros((2, 7)), accelerations=acc),
                     CFG.limits, HOME)
    assert not bad.ok and "acceleration" in bad.reason


def test_a_first_point_far_from_the_current_position_at_t0_is_rejected() -> None:
    check = check_goal(_traj([0.0, 2.0], np.vstack([Q0 + 0.3, Q0 + 0.3])), CFG.limits, HOME)
    assert not check.ok and "from the current" in check.reason


@settings(max_examples=60, deadline=None)
@given(delta=st.floats(-0.5, 0.5), speed_ratio=st.floats(0.05, 3.0))
def test_a_single_segment_is_accepted_exactly_when_its_speed_is_under_the_limit(delta: float,
                                                                                speed_ratio: float) -> None:
    j = 0
    vmax = CFG.limits[ARM[j]].velocity
    if abs(delta) < 1e-6:
        return
    q1 = Q0.copy()
    q1[j] = np.clip(Q0[j] + delta, CFG.limits[ARM[j]].lower, CFG.limits[ARM[j]].upper)
    d = abs(q1[j] - Q0[j])
    if d < 1e-6:
        return
    duration = d / (speed_ratio * vmax)
    check = check_goal(_traj([duration], q1[None]), CFG.limits, HOME)
    assert check.ok == (speed_ratio <= 1.02 + 1e-9), (speed_ratio, check.reason)
