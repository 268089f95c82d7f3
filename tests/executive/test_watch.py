"""Remote monitoring: while `regrasp run` goes on against `regrasp sim`, `regrasp watch --once`
from a third process gets the live tree (slow)."""

from __future__ import annotations

import json
import subprocess
import sys
import time
from pathlib import Path

import pytest

from executive.commands.demo import free_port, start_stand_in, stop_stand_in, wait_listening

ROOT = Path(__file__).resolve().parents[2]
LEAVES = {"Prepare", "Capture", "Perceive", "Register", "DirectPlan", "DirectExecute", "Sample", "PlanHandover",
          "SupportiveGrasp", "Observe", "Refine", "Handover"}


@pytest.mark.slow
def test_watch_once_gets_the_live_tree_from_a_third_process(tmp_path: Path) -> None:
    port = free_port()
    sim = start_stand_in("spray_bottle", "white", 0.0, 1, port, gui=False)
    run = None
    try:
        assert wait_listening(sim, port, 120.0) is None
        run = subprocess.Popen([sys.executable, "-m", "executive.cli", "run", "--port", str(port), "--quiet",
                                "--record-dir", ""], cwd=ROOT, stderr=subprocess.DEVNULL)
        time.sleep(3.0)
        out = subprocess.run([sys.executable, "-m", "executive.cli", "watch", "--port", str(port), "--once",
                              "--json", str(tmp_path / "snap.json"), "--timeout", "20"], cwd=ROOT,
                             capture_output=True, text=True, timeout=60)
        assert out.returncode == 0, out.stderr
        snap = json.loads((tmp_path / "snap.json").read_text())
        names = {n["name"] for n in snap["nodes"]}
        assert LEAVES <= names
        assert any(n["status"] == "RUNNING" for n in snap["nodes"])
        by_id = {n["id"]: n for n in snap["nodes"]}
        assert by_id[snap["root"]]["name"] == "DriverGuard"
        assert all(c in by_id for n in snap["nodes"] for c in n["children"])
    finally:
        if run is not None:
            run.kill()
            run.wait()
        stop_stand_in(sim)


def test_watch_without_a_robot_says_so_and_exits_1() -> None:
    port = free_port()
    out = subprocess.run([sys.executable, "-m", "executive.cli", "watch", "--port", str(port), "--once",
                          "--timeout", "1"], cwd=ROOT, capture_output=True, text=True, timeout=60)
    assert out.returncode == 1
    assert "no robot router reachable" in out.stderr and "Traceback" not in out.stderr
    assert len(out.stderr.strip().splitlines()) == 1
