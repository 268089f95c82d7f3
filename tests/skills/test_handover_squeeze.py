"""The Handover leaf's squeeze to the joint limits (the can's thin handle)."""

from __future__ import annotations

import pytest

from skills.handover.behaviour import HandoverLeafParams, squeeze_targets
from skills.kinematics.robot_config import load_robot_config
from skills.objects.category import load_category


@pytest.mark.parametrize("category", ["spray_bottle", "watering_can"])
def test_squeeze_targets_are_the_limits_in_each_joints_closing_direction(category):
    robot = load_robot_config()
    grasp = load_category(category).grasp
    open_q, closed_q = grasp.open_map(), grasp.closed_map()
    got = squeeze_targets(robot, grasp)
    assert sorted(got) == sorted(closed_q)
    for joint, target in closed_q.items():
        limit = robot.limits[joint]
        if target > open_q[joint]:
            assert got[joint] == limit.upper >= target
        elif target < open_q[joint]:
            assert got[joint] == limit.lower <= target
        else:
            assert got[joint] == target
    if category == "watering_can":  # its thumb's last joint does not move: it stays
        assert got["right_thumb_joint2"] == 0.0 == closed_q["right_thumb_joint2"]
        assert got["right_index_joint2"] == robot.limits["right_index_joint2"].upper == 1.6


def test_the_squeeze_to_limits_is_off_unless_configured():
    assert HandoverLeafParams().squeeze_to_limits is False
