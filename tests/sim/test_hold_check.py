"""The supportive-hold check: a scripted grasp and lift in the stand-in, the fingers on the object and its creep."""

from __future__ import annotations

import json

import pytest

from executive.tools.hold_check import hold_check, main


@pytest.mark.slow
def test_a_grasp_on_the_body_holds_with_all_three_fingers_and_a_bad_flag_exits_2(
        capsys: pytest.CaptureFixture[str]) -> None:
    records = hold_check("spray_bottle", "white", -0.04, 2, 0.03)  # 4 cm from the middle toward the bottom
    assert [r["t_s"] for r in records] == [0, 1, 2]
    assert all(r["fingers"] == "ABC" and r["lifted"] for r in records)
    assert set(records[-1]["normal_force_n"]) >= {"left_finger_a_distal", "left_finger_b_distal",
                                                  "left_finger_c_distal"}
    assert all(f > 0.0 for f in records[-1]["normal_force_n"].values())
    assert records[0]["turn_deg"] == 0.0 and records[-1]["turn_deg"] < 1.0  # a three-finger hold does not creep
    assert main(["--seconds", "-1"]) == 2
    assert main(["--instance", "no_such_instance", "--seconds", "0"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 2 and all(line.startswith("hold_check: ") for line in err)
    json.dumps(records)  # the records are plain JSON


@pytest.mark.slow
def test_a_side_finger_whose_contact_moved_away_closes_on_and_the_side_regrasp_adds_the_missing_one() -> None:
    # 4 cm toward the bottle's head, finger C first meets the bottle and is pushed off it as A and B centre it:
    # kept where it stalled it presses on nothing (A and B alone hold it); released, it closes on to the bottle
    frozen = hold_check("spray_bottle", "white", 0.04, 0, 0.03, release_lag_rad=0.0)
    released = hold_check("spray_bottle", "white", 0.04, 0, 0.03)
    assert frozen[0]["fingers"] == "AB" and released[0]["fingers"] == "ABC"
    # 6 cm out, finger B lies past the bottle's end and closes on nothing; 15 mm back along the body all three hold
    records = hold_check("spray_bottle", "white", 0.06, 1, 0.03, side_regrasp_m=0.015)
    assert records[0]["side_regrasp"] == {"loose_y_m": pytest.approx(0.032, abs=1e-6), "shift_m": -0.015,
                                          "loose_y_after_m": 0.0}
    assert all(r["fingers"] == "ABC" and r["lifted"] for r in records)
    assert records[-1]["turn_deg"] < 1.0
