"""``regrasp bench planning`` times the three planning components on a paper scene and reports
median / p90 against the issue's targets, and measures the carry from the view pose to h*; bad flags
are one line and exit 2."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
COMPONENTS = ("supportive_grasp_sampling", "handover_pose_computation", "observation_pose_computation")


def _bench(*args: str, timeout: float = 240.0) -> subprocess.CompletedProcess[str]:
    return subprocess.run([sys.executable, "-m", "executive.cli", "bench", "planning", *args], cwd=ROOT,
                          capture_output=True, text=True, timeout=timeout)


@pytest.mark.slow
def test_bench_planning_times_every_component_of_one_scene(tmp_path: Path) -> None:
    out = _bench("--category", "watering_can", "--instance", "dark_green", "--yaws", "0", "--seed", "0",
                 "--json", str(tmp_path / "p.json"))
    assert out.returncode == 0, out.stderr
    report = json.loads((tmp_path / "p.json").read_text())
    (scene,) = report["categories"]["watering_can"]["scenes"]
    assert scene["instance"] == "dark_green" and scene["prepared"]
    (row,) = scene["runs"]
    sampled = row["supportive_grasp_sampling"]
    assert sampled["found"] and sampled["grasps"] >= 2 and sampled["grasps"] % 2 == 0  # doubled by 180 deg
    view = row["observation_pose_computation"]
    assert view["found"] and view["candidates_tried"] >= 1 and view["ik_solves"] >= 1
    for c in COMPONENTS:
        assert 0.0 < row[c]["seconds"] < 5.0 and row[c]["cpu_s"] > 0.0
        o = report["overall"][c]
        assert o["seconds"]["n"] == 1 and o["seconds"]["median"] == o["seconds"]["p90"]
        assert o["seconds"]["median"] == pytest.approx(row[c]["seconds"], abs=1e-4)  # both are rounded
        assert o["median_met"] == (o["seconds"]["median"] <= o["target_s"])
    carry = row["carry_motion"]  # view pose -> h*, the held object's travel along the planned path
    if "skipped" not in carry:
        assert carry["direct_m"] > 0.0 and carry["joint_straight_travel_m"] >= carry["direct_m"] - 1e-6
        if carry["found"]:
            assert carry["method"] in ("straight", "rrt_connect")
            assert carry["object_travel_m"] >= carry["direct_m"] - 1e-6  # no path is shorter than the direct line
            assert carry["gripper_turn_deg"] >= carry["direct_turn_deg"] - 1e-6  # nor turns less than directly
        line = carry["line"]  # the left arm alone along the straight line and the shortest turn
        if line["found"]:
            assert line["object_travel_m"] >= carry["direct_m"] - 1e-6
            assert line["gripper_turn_deg"] == pytest.approx(carry["direct_turn_deg"], rel=0.05, abs=0.5)
        else:
            assert line["reason"]
        c = report["carry_motion"]
        assert c["of"] == 1 and c["planned"] == int(carry["found"]) and c["line"]["free"] == int(line["found"])


@pytest.mark.parametrize("args", [["--repeat", "0"], ["--category", "teapot"], ["--instance", "purple"]])
def test_bench_planning_rejects_bad_flags(args: list[str]) -> None:
    out = _bench(*args, timeout=60.0)
    assert out.returncode == 2, out.stderr
    assert len(out.stderr.strip().splitlines()) == 1 and "Traceback" not in out.stderr
