"""``regrasp bench monitor`` runs end to end with a tiny tick count and reports sane figures."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

from executive.config import load_tree_config
from trees.regrasp import create_regrasp_tree

ROOT = Path(__file__).resolve().parents[2]


def test_bench_monitor_reports_positive_costs_and_the_monitor_received_every_snapshot(tmp_path: Path) -> None:
    ticks = 8
    out = subprocess.run([sys.executable, "-m", "executive.cli", "bench", "monitor", "--ticks", str(ticks),
                          "--rate-hz", "0", "--json", str(tmp_path / "m.json")], cwd=ROOT, capture_output=True,
                         text=True, timeout=180)
    assert out.returncode == 0, out.stderr
    result = json.loads((tmp_path / "m.json").read_text())
    for key in ("tick_ms_without_p50", "tick_ms_with_p50", "monitor_cost_ms_p50", "monitor_cost_ms_p95"):
        assert 0.0 < result[key] < 1000.0, (key, result[key])
    assert result["monitor_cost_ms_p95"] >= result["monitor_cost_ms_p50"]
    assert result["nodes"] == sum(1 for _ in create_regrasp_tree(load_tree_config()).iterate())
    assert result["details"]["tip"] == "Prepare"
    received = result["details"]["received_by_monitor"]
    # every hooked tick of the change regime publishes one snapshot and one event, plus the first snapshot
    assert received["snapshot"] >= ticks + 1 and received["events"] >= ticks and received["bytes"] > 1000


def test_bench_monitor_rejects_a_bad_tick_count() -> None:
    out = subprocess.run([sys.executable, "-m", "executive.cli", "bench", "monitor", "--ticks", "0"], cwd=ROOT,
                         capture_output=True, text=True, timeout=60)
    assert out.returncode == 2 and len(out.stderr.strip().splitlines()) == 1
