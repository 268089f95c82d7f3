"""executive.tools.compare_bench: trial-by-trial equality of two bench paper results, timings aside."""

from __future__ import annotations

import copy
import json

from executive.tools.compare_bench import compare, main


def _result(messages: list[str]) -> dict:
    runs = [{"trial": k, "yaw_deg": 0.0, "seed": k, "outcome": "failure", "functional": False, "grasp": False,
             "cause": "handover_infeasible", "stage": "plan_handover", "message": m, "functional_distance_m": None,
             "wall_s": 10.0 + k} for k, m in enumerate(messages)]
    return {"categories": {"spray_bottle": {"instances": {"val_00": {"runs": runs}}}}}


def test_timings_aside_equal_results_compare_equal(tmp_path) -> None:
    a = _result(["no handover", "no handover"])
    b = copy.deepcopy(a)
    for r in b["categories"]["spray_bottle"]["instances"]["val_00"]["runs"]:
        r["wall_s"] += 5.0
    assert compare(a, b) == {"common": 2, "differ": [], "only_a": [], "only_b": []}
    (tmp_path / "a.json").write_text(json.dumps(a))
    (tmp_path / "b.json").write_text(json.dumps(b))
    assert main([str(tmp_path / "a.json"), str(tmp_path / "b.json")]) == 0


def test_a_different_message_or_a_missing_trial_is_a_difference(tmp_path) -> None:
    a, b = _result(["no handover", "no handover"]), _result(["no handover", "other"])
    assert compare(a, b)["differ"] == [("spray_bottle", "val_00", 0.0, 1)]
    assert compare(a, b, trial0=True)["differ"] == []
    assert compare(a, _result(["no handover"]))["only_a"] == [("spray_bottle", "val_00", 0.0, 1)]
    (tmp_path / "a.json").write_text(json.dumps(a))
    (tmp_path / "b.json").write_text(json.dumps(b))
    assert main([str(tmp_path / "a.json"), str(tmp_path / "b.json")]) == 1
    (tmp_path / "bad.json").write_text("{")
    assert main([str(tmp_path / "a.json"), str(tmp_path / "bad.json")]) == 2
