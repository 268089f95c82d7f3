"""End to end over zenoh: the stand-in in a child process, the tree in another (slow)."""

from __future__ import annotations

import json
import signal
import subprocess
import sys
import time
from pathlib import Path
from typing import Any

import pytest

from executive.commands.demo import free_port, start_stand_in, stop_stand_in, wait_listening
from executive.record import run_events, without_wall_times
from executive.session import complete_components

ROOT = Path(__file__).resolve().parents[2]
RESULT_KEYS = {"outcome", "functional_success", "grasp_success", "failure", "stages", "components", "metrics"}


def _demo(tmp_path: Path, name: str, seed: int) -> tuple[subprocess.CompletedProcess[str], dict[str, Any]]:
    out = subprocess.run([sys.executable, "-m", "executive.cli", "demo", "--seed", str(seed), "--quiet",
                          "--clock", "lockstep", "--json", str(tmp_path / f"{name}.json"),
                          "--record-dir", str(tmp_path / name)],
                         cwd=ROOT, capture_output=True, text=True, timeout=600)
    assert out.returncode in (0, 1), out.stderr[-2000:]
    return out, json.loads((tmp_path / f"{name}.json").read_text())


@pytest.mark.slow
def test_demo_runs_the_regrasp_tree_against_the_stand_in_and_lockstep_repeats_it_event_for_event(
        tmp_path: Path) -> None:
    out, result = _demo(tmp_path, "a", 2)
    assert result["metrics"]["clock"] == "lockstep"
    assert RESULT_KEYS <= set(result)
    assert set(result["components"]) == set(complete_components({}))
    assert result["components"]["complete_pipeline"] == pytest.approx(
        sum(v for k, v in result["components"].items() if k != "complete_pipeline"), abs=1e-3)
    for stage in ("prepare", "capture", "perceive", "register"):
        assert result["stages"][stage]["attempts"] >= 1
    assert isinstance(result["functional_success"], bool) and isinstance(result["grasp_success"], bool)
    assert (out.returncode == 0) == (result["outcome"] == "success")
    if result["outcome"] == "failure":
        assert result["failure"]["cause"]
    record = Path(result["record"])
    assert (record / "events.jsonl").stat().st_size > 0 and (record / "summary.png").is_file()
    assert list((record / "images").glob("scene_*_rgb.png"))
    events = [json.loads(line) for line in (record / "events.jsonl").read_text().splitlines()]
    handed = [e for e in events if e.get("kind") == "status" and e.get("node") == "Handover"
              and e.get("status") == "SUCCESS"]
    for done in handed:  # the hold was checked with the object lifted (or the feedback says why it was not)
        assert "not lifted" in done["feedback"] or any(
            e.get("kind") == "motion" and e.get("what") == "right hand lifts the object" for e in events), done
    _, again = _demo(tmp_path, "b", 2)  # the same seed under lockstep: the same run, compute times aside
    assert run_events(Path(again["record"]) / "events.jsonl") == run_events(record / "events.jsonl")
    assert without_wall_times([again["outcome"], again["failure"], again["functional_success"]]) == \
        without_wall_times([result["outcome"], result["failure"], result["functional_success"]])


@pytest.mark.slow
def test_killing_the_stand_in_mid_run_ends_the_run_within_2_s(tmp_path: Path) -> None:
    port = free_port()
    sim = start_stand_in("spray_bottle", "white", 0.0, 3, port, gui=False)
    try:
        assert wait_listening(sim, port, 120.0) is None
        run = subprocess.Popen([sys.executable, "-m", "executive.cli", "run", "--port", str(port), "--quiet",
                                "--json", str(tmp_path / "r.json"), "--record-dir", ""], cwd=ROOT,
                               stderr=subprocess.PIPE, text=True)
        time.sleep(6.0)  # the tree is running (perceiving or moving)
        assert run.poll() is None, "the run ended before the stand-in was killed"
        sim.send_signal(signal.SIGKILL)
        t_kill = time.monotonic()
        run.wait(timeout=30)
        elapsed = time.monotonic() - t_kill
    finally:
        stop_stand_in(sim)
    assert run.returncode == 1
    result = json.loads((tmp_path / "r.json").read_text())
    assert result["failure"]["cause"] == "driver_lost"
    assert elapsed <= 2.0, f"the run took {elapsed:.2f} s to end after the driver died"
