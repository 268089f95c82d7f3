"""``regrasp register`` end to end in the PyBullet stand-in (DIRECT): render, perceive, register, score."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from executive.cli import main

KEYS = {"category", "instance", "seconds", "functional_point_error_m", "chamfer_m"}


@pytest.mark.slow
def test_register_command_transfers_the_functional_point(tmp_path: Path) -> None:
    out = tmp_path / "register.json"
    rc = main(["register", "--category", "watering_can", "--instance", "light_green", "--yaw", "0",
               "--seed", "0", "--json", str(out)])
    result = json.loads(out.read_text())
    assert rc == 0, result.get("failure")
    assert KEYS <= set(result)
    assert result["category"] == "watering_can" and result["instance"] == "light_green"
    assert result["functional_point_error_m"] < 0.02  # measured 7.3 mm (watering-can tolerance is 25 mm)
    assert result["chamfer_m"] < 0.008  # measured 3.6 mm
    parts = result["components"]
    assert result["seconds"] == pytest.approx(parts["segmentation"] + parts["pose_estimation_icp"]
                                              + parts["mesh_registration"])


def test_register_command_rejects_bad_input(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["register", "--category", "spray_bottle", "--instance", str(tmp_path / "missing")]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "neither a folder nor a test or validation instance" in err[0]
    assert main(["register", "--category", "spray_bottle", "--instance", "white", "--yaw", "inf"]) == 2
