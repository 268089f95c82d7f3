"""The handover report over ground-truth traces: closes on the held object, hand contacts, what followed."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from sim.trace_report import handover_closes, hold_summary, main, read_trace, summary, supportive_holds


def _pose(t: float, contacts: list[str], touch: list[str] | None = None, links: list[str] | None = None) -> dict:
    line = {"t": t, "contacts": contacts, "links": links or [], "tip_mm": 12.0}
    if touch is not None:
        line["hands_touch"] = touch
    return line


def _hand(t: float, side: str, mean: float, contacts: list[str]) -> dict:
    return {"t": t, "event": "hand", "side": side, "mean_position": mean, "state": _pose(t, contacts, [])}


def _write(path: Path, lines: list[dict]) -> Path:
    path.write_text("".join(json.dumps(x) + "\n" for x in lines))
    return path


def _handover(t0: float, touch: list[str], after_release: list[str], back_off: bool = False) -> list[dict]:
    """The left hand holds the object; the right hand opens, closes on it, then backs off or the left hand opens."""
    lines = [_hand(t0 - 1.0, "left", 0.65, ["left_hand"]), _hand(t0, "right", 0.03, ["left_hand"]),
             _hand(t0 + 1.0, "right", 1.19, ["left_hand"])]
    lines += [_pose(t0 + 1.0 + 0.1 * k, ["left_hand", "right_hand"], touch, ["right_index_distal"]) for k in range(15)]
    if back_off:
        return lines + [_hand(t0 + 3.0, "right", 0.03, ["left_hand", "right_hand"])]
    lines.append(_hand(t0 + 3.0, "left", -0.15, ["left_hand", "right_hand"]))
    return lines + [_pose(t0 + 3.0 + 0.5 * k, after_release) for k in range(1, 9)]


def test_report_classifies_each_close_on_the_held_object(tmp_path: Path) -> None:
    pair = "right_ring_distal/left_finger_b_distal"
    lines = [_hand(0.0, "left", 0.65, ["table"])]  # the supportive grasp closes
    lines += _handover(10.0, [pair], [], back_off=True)  # fingers on the left finger; the right hand backs off
    lines += _handover(20.0, [pair], ["table"])  # ... the left opens and the object falls
    lines += _handover(40.0, [], ["right_hand"])  # clear of the left hand; it hangs in the right hand
    lines += _handover(60.0, [pair], ["left_hand", "right_hand"])  # the open left fingers still touch it
    records = handover_closes(read_trace(_write(tmp_path / "t.jsonl", lines)))
    assert [r["outcome"] for r in records] == ["backed_off", "fell", "held", "unclear"]
    assert records[0]["hands_touch"] == [pair] and records[2]["hands_touch"] == []
    assert records[0]["right_links"] == ["right_index_distal"]
    s = summary(records)
    assert s["closes"] == 4 and s["touching"] == 3
    assert s["outcomes"]["touching"] == {"backed_off": 1, "fell": 1, "unclear": 1}
    assert s["outcomes"]["clear"] == {"held": 1} and s["pairs"] == {pair: 3}


def test_report_skips_closes_on_nothing_and_repeated_squeezes(tmp_path: Path) -> None:
    lines = [_hand(0.0, "right", 0.03, ["table"]), _hand(1.0, "right", 1.19, ["table"])]  # nothing in the left hand
    lines += _handover(10.0, [], ["right_hand"])
    lines.append(_hand(12.8, "right", 1.19, ["left_hand", "right_hand"]))  # a squeeze again: not a new close
    lines.sort(key=lambda x: x["t"])
    records = handover_closes(read_trace(_write(tmp_path / "t.jsonl", lines)))
    assert len(records) == 1 and records[0]["t"] == 11.0
    # a trace without hand contacts: counted apart
    old = [{k: v for k, v in x.items() if k != "hands_touch"} for x in _handover(10.0, [], ["right_hand"])]
    s = summary(handover_closes(read_trace(_write(tmp_path / "old.jsonl", old))))
    assert s["touching"] == 0 and s["outcomes"]["not_traced"] == {"held": 1}


def test_bad_trace_files_give_one_line_and_exit_2(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    bad = tmp_path / "bad.jsonl"
    bad.write_text('{"t": 0.0}\nnot json\n')
    assert main([str(bad)]) == 2
    assert main([str(tmp_path / "missing.jsonl")]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 2 and "bad.jsonl:2: not JSON" in err[0] and "no such trace file" in err[1]
    broken = _write(tmp_path / "broken.jsonl", [_hand(0.0, "left", 0.65, ["table"])] + [
        _pose(0.1 * k, ["left_hand"], [], ["left_finger_a_distal"]) | {"in_left_ee": {"p": [0, 0, 0]}}
        for k in range(1, 20)])  # a pose in the gripper without its rotation
    assert main([str(broken)]) == 2
    assert "broken.jsonl: a trace line lacks a field" in capsys.readouterr().err
    good = _write(tmp_path / "good.jsonl", _handover(0.0, [], ["right_hand"]))
    assert main([str(good)]) == 0
    out = [json.loads(x) for x in capsys.readouterr().out.splitlines()]
    assert out[-1]["summary"]["closes"] == 1 and out[0]["outcome"] == "held"


def _held(t: float, links: list[str], turn_deg: float) -> dict:
    """A pose line with the object turned ``turn_deg`` about the gripper's x from its first pose."""
    half = np.radians(turn_deg) / 2.0
    line = _pose(t, ["left_hand"], [], links)
    line["in_left_ee"] = {"p": [0.0, 0.0, 0.02], "q": [float(np.sin(half)), 0.0, 0.0, float(np.cos(half))]}
    return line


def test_holds_name_the_fingers_on_the_object_and_its_turn_in_the_gripper(tmp_path: Path) -> None:
    three = ["left_finger_a_distal", "left_finger_b_distal", "left_finger_c_distal"]
    two = ["left_finger_a_distal", "left_finger_c_proximal"]
    lines = [_hand(0.0, "left", 0.65, ["table"])]  # a firm three-finger hold, then the left hand opens
    lines += [_held(0.1 * k, three, 0.0) for k in range(1, 50)]
    lines.append(_hand(5.0, "left", -0.15, ["left_hand"]))
    lines.append(_hand(10.0, "left", 0.65, ["table"]))  # closes on nothing: no hold
    lines += [_pose(10.0 + 0.1 * k, ["table"]) | {"in_left_ee": {"p": [0, 0, 0.2], "q": [0, 0, 0, 1]}}
              for k in range(1, 20)]
    lines.append(_hand(12.0, "left", -0.15, ["table"]))
    lines.append(_hand(14.0, "left", 0.65, ["table"]))  # opens again before it settled (the side re-grasp): no hold,
    lines.append(_hand(14.5, "left", -0.15, ["table"]))  # though the open fingers still touch it
    lines += [_held(14.5 + 0.1 * k, two, 0.0) for k in range(1, 20)]
    lines.append(_hand(20.0, "left", 0.65, ["table"]))  # A and C only: it turns 40 deg, then C lets go of it
    lines += [_held(20.0 + 0.1 * k, two, max(0.0, 2.0 * (k - 10))) for k in range(1, 31)]
    lines += [_held(23.0 + 0.1 * k, ["left_finger_a_distal"], 40.0) for k in range(1, 10)]
    holds = supportive_holds(read_trace(_write(tmp_path / "t.jsonl", lines)))
    assert [(h["t"], h["fingers"]) for h in holds] == [(0.0, "ABC"), (20.0, "AC")]
    assert holds[0]["all_three_share"] == 1.0 and holds[0]["max_turn_deg"] == 0.0
    assert holds[0]["hold_s"] == pytest.approx(3.9)  # from the settled pose (1 s after the close) to the last line
    assert holds[1]["all_three_share"] == 0.0
    assert holds[1]["max_turn_deg"] == pytest.approx(40.0, abs=0.1) and holds[1]["end_turn_deg"] == pytest.approx(40.0)
    s = hold_summary(holds)
    assert s == {"all_three": {"holds": 1, "max_turn_deg_median": 0.0, "max_turn_deg_max": 0.0},
                 "fewer": {"holds": 1, "max_turn_deg_median": 40.0, "max_turn_deg_max": 40.0}}
