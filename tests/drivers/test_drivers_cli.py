"""``regrasp sim`` serves until SIGINT and exits 0; ``regrasp bench`` dispatches and rejects bad names."""

from __future__ import annotations

import json
import signal
import subprocess
import sys
from pathlib import Path

import pytest
from driver_harness import free_port

from core.robot_config import load_robot_config
from drivers.client import RobotClient
from drivers.zconfig import loopback
from executive.cli import main

ROOT = Path(__file__).resolve().parents[2]


@pytest.mark.slow
def test_regrasp_sim_serves_the_scene_until_sigint_and_exits_cleanly() -> None:
    port = free_port()
    proc = subprocess.Popen([sys.executable, "-m", "executive.cli", "sim", "--port", str(port), "--seed", "3"],
                            cwd=ROOT, stderr=subprocess.PIPE, text=True)
    try:
        with RobotClient(load_robot_config(), loopback(port), wait_driver_s=90.0) as client:
            assert len(client.joint_state(timeout_s=5.0).names) == len(load_robot_config().joint_names)
            ev = client.evaluate()
            assert ev["category"] == "spray_bottle" and ev["instance"] == "white"
        proc.send_signal(signal.SIGINT)
        _, err = proc.communicate(timeout=20)
        assert proc.returncode == 0, err
        assert "serving on tcp/127.0.0.1:" in err
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait()


def test_regrasp_sim_rejects_a_bad_port_with_exit_2(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["sim", "--port", "70000"]) == 2
    assert "port" in capsys.readouterr().err


def test_regrasp_bench_without_a_known_name_exits_2(capsys: pytest.CaptureFixture[str]) -> None:
    with pytest.raises(SystemExit) as e:
        main(["bench", "no_such_bench"])
    assert e.value.code == 2
    assert "driver" in capsys.readouterr().err  # the message lists the valid benchmarks


@pytest.mark.slow
def test_bench_driver_writes_the_design_keys(tmp_path: Path) -> None:
    out = tmp_path / "bench.json"
    assert main(["bench", "driver", "--goals", "20", "--captures", "3", "--state-s", "0.5",
                 "--loss-trials", "1", "--json", str(out)]) == 0
    data = json.loads(out.read_text())
    assert set(data) >= {"goal_roundtrip_ms_p50", "capture_ms_p50", "state_rate_hz", "driver_loss_detect_ms"}
    assert set(data["driver_loss_detect_ms"]) == {"crash", "freeze"}
    assert 0 < data["goal_roundtrip_ms_p50"] < 100 and data["state_rate_hz"] > 0
    assert data["driver_loss_detect_ms"]["crash"] < 500 and data["driver_loss_detect_ms"]["freeze"] < 1500
