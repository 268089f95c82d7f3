"""The supportive-hold check: a scripted grasp and lift in the stand-in, the fingers on the object and its creep."""

from __future__ import annotations

import json

import pytest

from sim.hold_check import hold_check, main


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
