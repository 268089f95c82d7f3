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


def test_loosened_opens_each_finger_by_the_amount_but_not_past_open():
    from skills.handover.behaviour import loosened

    open_q = {"a1": -0.3, "a2": 0.0, "t": 0.0}
    closed_q = {"a1": 1.0, "a2": 0.3, "t": 0.0}
    q = {"a1": 0.4, "a2": 0.1, "t": 0.0, "arm": 1.2}
    got = loosened(q, open_q, closed_q, 0.15)
    assert got == pytest.approx({"a1": 0.25, "a2": 0.0, "t": 0.0})  # a2 stops at its open value; t does not move
    # closing toward lower values: loosening goes up
    assert loosened({"b": -0.5}, {"b": 0.0}, {"b": -1.0}, 0.2) == pytest.approx({"b": -0.3})
