"""The supportive grasp's camera check after the lift, and when it closes the fingers again."""

from __future__ import annotations

from skills.grasp.evidence import ObjectEvidence
from skills.grasp.holding import lift_verdict
from skills.grasp.inhand import HoldCheck

HELD = HoldCheck(True, "3 fingers stopped short (closure 0.62)", ("a", "b", "c"), 0.62)
EMPTY = HoldCheck(False, "fingers closed on nothing (closure 1.00, 0 short)", (), 1.0)


class Calls:
    def __init__(self, on_table: int, squeeze: HoldCheck) -> None:
        self.n_on_table, self.hold, self.log = on_table, squeeze, []

    def on_table(self) -> int:
        self.log.append("on_table")
        return self.n_on_table

    def squeeze(self) -> HoldCheck:
        self.log.append("squeeze")
        return self.hold


def test_an_object_seen_in_the_gripper_is_held_without_closing_again() -> None:
    calls = Calls(0, EMPTY)
    assert lift_verdict(ObjectEvidence(seen=400, seen_through=3), calls.on_table, calls.squeeze) == (None, None)
    assert calls.log == []


def test_an_object_still_on_the_table_is_missed_without_closing_again() -> None:
    calls = Calls(250, HELD)
    failure, squeezed = lift_verdict(ObjectEvidence(seen=2, seen_through=150), calls.on_table, calls.squeeze)
    assert failure is not None and failure.cause == "grasp_missed" and "still where it lay" in failure.message
    assert failure.evidence["points_on_table"] == 250 and squeezed is None and calls.log == ["on_table"]


def test_an_object_hidden_by_the_gripper_keeps_the_fingers_verdict() -> None:
    calls = Calls(0, EMPTY)
    hidden = ObjectEvidence(seen=3, seen_through=4)  # neither seen nor seen through: the view was blocked
    assert lift_verdict(hidden, calls.on_table, calls.squeeze) == (None, None)
    turned = ObjectEvidence(seen=2, seen_through=120, near_hand=300)  # beside where it should be: turned
    assert lift_verdict(turned, calls.on_table, calls.squeeze) == (None, None)
    assert calls.log == ["on_table", "on_table"]


def test_seen_through_the_fingers_close_again_and_tell_held_from_gone() -> None:
    gone = ObjectEvidence(seen=1, seen_through=107, near_hand=1)
    calls = Calls(0, HELD)  # turned in the grasp and hidden under the gripper: the fingers stop on it again
    failure, squeezed = lift_verdict(gone, calls.on_table, calls.squeeze)
    assert failure is None and squeezed == HELD and calls.log == ["on_table", "squeeze"]
    calls = Calls(0, EMPTY)  # slipped out: closed again, the fingers meet nothing
    failure, squeezed = lift_verdict(gone, calls.on_table, calls.squeeze)
    assert failure is not None and failure.cause == "grasp_missed" and "close on nothing" in failure.message
    assert failure.evidence == {"points": 1, "seen_through": 107, "closure": 1.0} and squeezed == EMPTY
