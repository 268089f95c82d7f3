"""The command line of DESIGN.md §7: bad input is one line on stderr and exit 2; a missing driver
is a task failure (exit 1, cause driver_lost) within 10 s."""

from __future__ import annotations

import json
import subprocess
import sys
import time
from pathlib import Path

import pytest

from executive.commands.demo import free_port

ROOT = Path(__file__).resolve().parents[2]


def regrasp(*args: str, timeout: float = 60.0) -> subprocess.CompletedProcess[str]:
    return subprocess.run([sys.executable, "-m", "executive.cli", *args], cwd=ROOT, capture_output=True, text=True,
                          timeout=timeout)


@pytest.mark.parametrize("args", [
    ["nonsense"],
    ["run", "--category", "teapot"],
    ["run", "--port", "99999"],
    ["run", "--connect", "127.0.0.1:7447"],
    ["run", "--tree", "juggle"],
    ["demo", "--yaw", "sideways"],
    ["demo", "--instance", "/no/such/folder"],
    ["tree", "--render", "tree.txt"],
    ["run", "--inject", "meteor_strike"],
])
def test_bad_input_is_one_line_and_exit_2(args: list[str], tmp_path: Path) -> None:
    out = regrasp(*args)
    assert out.returncode == 2, out.stderr
    lines = [line for line in out.stderr.splitlines() if line.strip()]
    assert len(lines) == 1, out.stderr
    assert "Traceback" not in out.stderr


def test_tree_renders_offline(tmp_path: Path) -> None:
    out = regrasp("tree", "--render", str(tmp_path / "tree.png"), "--json", str(tmp_path / "tree.json"))
    assert out.returncode == 0, out.stderr
    assert (tmp_path / "tree.png").stat().st_size > 10_000
    names = {n["name"] for n in json.loads((tmp_path / "tree.json").read_text())["nodes"]}
    for leaf in ("Perceive", "Register", "Sample", "PlanHandover", "SupportiveGrasp", "Observe", "Refine", "Handover",
                 "Recapture", "MoreCameras", "OtherViewPose", "ReplanOnMiss", "DirectPlan"):
        assert leaf in names


def test_missing_driver_is_driver_lost_within_10_s(tmp_path: Path) -> None:
    port = free_port()
    t0 = time.monotonic()
    out = regrasp("run", "--port", str(port), "--json", str(tmp_path / "r.json"), "--record-dir", "", timeout=30)
    elapsed = time.monotonic() - t0
    assert out.returncode == 1, out.stderr
    result = json.loads((tmp_path / "r.json").read_text())
    assert result["outcome"] == "failure" and result["failure"]["cause"] == "driver_lost"
    assert elapsed < 10.0


ABANDONED = """
import threading, time
from executive import cli
threading.Thread(target=time.sleep, args=({sleep},), daemon=False).start()  # a skill computation left running
cli.main = lambda argv=None: 1
cli.entry()
"""


@pytest.mark.parametrize("sleep_s", [0.5, 60.0])
def test_the_command_exits_with_its_code_without_waiting_for_abandoned_work(sleep_s: float) -> None:
    t0 = time.monotonic()
    out = subprocess.run([sys.executable, "-c", ABANDONED.format(sleep=sleep_s)], cwd=ROOT, capture_output=True,
                         text=True, timeout=30)
    assert out.returncode == 1, out.stderr[-2000:]
    assert time.monotonic() - t0 < 20.0  # not the 60 s the abandoned thread would take
