"""Helpers of the execution skills that need no driver."""

from __future__ import annotations

import numpy as np
import pytest

from executive.blackboard.actions import scaled_limits
from skills.kinematics.robot_config import load_robot_config
from skills.motion.timing import time_path


def test_carrying_speed_scales_the_limits_and_slows_the_motion() -> None:
    limits = dict(load_robot_config().limits)
    half = scaled_limits(limits, 0.5)
    j = "left_arm_joint1"
    assert half[j].velocity == pytest.approx(0.5 * limits[j].velocity)
    assert half[j].acceleration == pytest.approx(0.25 * limits[j].acceleration)
    assert half[j].jerk == pytest.approx(0.125 * limits[j].jerk)
    assert (half[j].lower, half[j].upper) == (limits[j].lower, limits[j].upper)
    assert scaled_limits(limits, 1.0) == limits
    names = tuple(f"left_arm_joint{i}" for i in range(1, 8))
    path = np.array([np.zeros(7), np.full(7, 0.8)])
    full, slow = time_path(path, names, limits), time_path(path, names, half)
    assert full.found and slow.found
    assert slow.trajectory.times_s[-1] > 1.5 * full.trajectory.times_s[-1]
    with pytest.raises(ValueError):
        scaled_limits(limits, 0.0)
