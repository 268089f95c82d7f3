"""Which side finger of the supportive gripper closed on nothing (the side re-grasp's trigger)."""

from __future__ import annotations

import pytest

from core.errors import InvalidInput
from core.robot_config import load_robot_config
from skills.grasp.inhand import fingers_hold, gripper_side_fingers, missing_side_finger, side_fingers
from skills.grasp.params import SupportiveGraspParams
from skills.kinematics.model import RobotModel

OPEN = {"a1": -0.3, "a2": 0.0, "b1": -0.3, "b2": 0.0, "c1": -0.3, "c2": 0.0}
CLOSED = {"a1": 1.0, "a2": 0.3, "b1": 1.0, "b2": 0.3, "c1": 1.0, "c2": 0.3}
SIDES = {"b1": 0.032, "c1": -0.032}


def test_side_fingers_are_the_base_joints_off_the_closing_line():
    assert side_fingers({"a1": 0.0, "b1": 0.032, "c1": -0.032}) == SIDES
    assert side_fingers({"a1": 0.004, "b1": 0.006}, min_offset_m=0.005) == {"b1": 0.006}


def test_the_robots_gripper_has_side_fingers_either_side_of_finger_a():
    """As the leaf finds them: base joints of the left hand, offsets along left_ee's y axis by FK."""
    model = RobotModel.from_config(load_robot_config())
    sides = gripper_side_fingers(model, model.full_q(None))
    assert sorted(sides) == ["left_finger_b_joint1", "left_finger_c_joint1"]
    assert sides["left_finger_b_joint1"] == pytest.approx(0.032, abs=1e-6)
    assert sides["left_finger_c_joint1"] == pytest.approx(-0.032, abs=1e-6)


def test_the_one_side_finger_that_closed_on_nothing_is_named_by_its_offset():
    # A and B stopped on the object, C closed fully
    hold = fingers_hold({**OPEN, "a1": 0.1, "a2": 0.1, "b1": 0.1, "b2": 0.1, "c1": 1.0, "c2": 0.3}, OPEN, CLOSED)
    assert hold.held
    assert missing_side_finger(hold, SIDES) == -0.032
    hold = fingers_hold({**OPEN, "a1": 0.1, "a2": 0.1, "b1": 1.0, "b2": 0.3, "c1": 0.1, "c2": 0.1}, OPEN, CLOSED)
    assert missing_side_finger(hold, SIDES) == 0.032
    # all three on it, or none: nothing to shift
    hold = fingers_hold({**OPEN, "a1": 0.1, "a2": 0.1, "b1": 0.1, "b2": 0.1, "c1": 0.1, "c2": 0.1}, OPEN, CLOSED)
    assert missing_side_finger(hold, SIDES) == 0.0
    hold = fingers_hold(CLOSED, OPEN, CLOSED)
    assert not hold.held and missing_side_finger(hold, SIDES) == 0.0


def test_side_regrasp_settings_are_validated():
    assert SupportiveGraspParams().side_regrasp_m == 0.0
    with pytest.raises(InvalidInput):
        SupportiveGraspParams(side_regrasp_m=-0.01)
    with pytest.raises(InvalidInput):
        SupportiveGraspParams(side_regrasp_tries=-1)
    assert SupportiveGraspParams(side_regrasp_categories=["spray_bottle"]).side_regrasp_categories == ("spray_bottle",)
    with pytest.raises(InvalidInput, match="category names"):
        SupportiveGraspParams(side_regrasp_categories="spray_bottle")
