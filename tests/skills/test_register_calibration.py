"""Functional point calibration: the learned correction of the scaled rigid fit's functional point."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from core.errors import ConfigError
from executive.cli import main
from executive.tools.functional_calibration import fit, leave_one_instance_out
from skills.register.calibration import FILE_NAME, FunctionalCalibration, load_calibration
from skills.register.scaled_rigid import scaled_rigid_warp
from skills.register.types import Registration


def _registration(scale: np.ndarray) -> Registration:
    T = np.eye(4)
    T[:3, :3] = np.array([[0.0, -1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0]])  # 90 deg about z
    T[:3, 3] = [0.5, 0.1, 0.8]
    warp = scaled_rigid_warp(T, scale)
    f0 = np.array([0.05, 0.0, 0.19])
    palm = np.eye(4)
    palm[:3, 3] = warp(f0) + T[:3, :3] @ np.array([-0.1, 0.0, 0.0])
    return Registration(found=True, deformed_mesh=None, T_world_object=T, scale=scale, warp=warp,
                        functional_point_world=warp(f0), T_world_palm_functional=palm, latent=None, score=0.9,
                        residual_m=0.002, cause=None, reason="fit")


def test_calibration_moves_the_functional_point_and_the_palm_together() -> None:
    scale = np.array([1.2, 1.0, 0.6])
    reg = _registration(scale)
    cal = FunctionalCalibration(np.array([0.0, 0.0, -0.01]), np.diag([-0.04, 0.0, 0.02]))
    out = cal.apply(reg)
    shift_object = np.array([0.0, 0.0, -0.01]) + np.diag([-0.04, 0.0, 0.02]) @ (scale - 1.0)  # (-8, 0, -18) mm
    np.testing.assert_allclose(out.functional_point_world - reg.functional_point_world,
                               reg.T_world_object[:3, :3] @ shift_object, atol=1e-12)
    np.testing.assert_allclose(out.T_world_palm_functional[:3, 3] - reg.T_world_palm_functional[:3, 3],
                               reg.T_world_object[:3, :3] @ shift_object, atol=1e-12)
    np.testing.assert_allclose(out.T_world_palm_functional[:3, :3], reg.T_world_palm_functional[:3, :3])
    assert "calibrated by 19.7 mm" in out.reason
    assert FunctionalCalibration(np.zeros(3), np.zeros((3, 3))).apply(reg) is reg


def test_fit_recovers_a_linear_residual_model_and_validation_prefers_it() -> None:
    rng = np.random.default_rng(0)
    offset, gain = np.array([0.002, -0.001, -0.012]), np.array([[-0.04, 0, 0], [0, 0.01, 0], [-0.02, 0, 0.01]])
    rows = []
    for k in range(12):
        s = rng.uniform(0.6, 1.3, 3)
        for _ in range(3):  # three views per instance, a little noise
            rows.append({"instance": f"train_{k:02d}", "scale": s,
                         "residual": offset + gain @ (s - 1.0) + rng.normal(0.0, 0.0005, 3)})
    o, g = fit(rows, "linear", 0.0)
    np.testing.assert_allclose(o, offset, atol=1e-3)
    np.testing.assert_allclose(g, gain, atol=5e-3)
    assert np.median(leave_one_instance_out(rows, "linear", 0.0)) < 0.002
    assert np.median(leave_one_instance_out(rows, "none", 0.0)) > 0.008


def test_bad_calibration_file_is_a_config_error(tmp_path: Path) -> None:
    assert load_calibration(tmp_path) is None  # a category without one
    (tmp_path / FILE_NAME).write_text("offset_m: [0, 0]\ngain_m: [[0, 0, 0], [0, 0, 0], [0, 0, 0]]\n")
    with pytest.raises(ConfigError, match="offset_m must be 3 numbers"):
        load_calibration(tmp_path)
    (tmp_path / FILE_NAME).write_text("offset_m: [0.2, 0, 0]\ngain_m: [[0, 0, 0], [0, 0, 0], [0, 0, 0]]\n")
    with pytest.raises(ConfigError, match="implausibly large"):
        load_calibration(tmp_path)


def test_committed_spray_calibration_brings_the_trigger_point_closer(tmp_path: Path) -> None:
    """The held-out white bottle: 16.7 mm from its trigger without the calibration, 4.9 mm with it."""
    import json

    cal = load_calibration(Path("config/categories/spray_bottle"))
    assert cal is not None and not cal.is_identity
    out = tmp_path / "r.json"
    assert main(["register", "--category", "spray_bottle", "--instance", "white", "--json", str(out)]) == 0
    result = json.loads(out.read_text())
    assert result["functional_point_error_m"] < 0.009, result["registration"]["reason"]
    assert "functional point calibrated" in result["registration"]["reason"]


def test_a_calibration_applies_only_to_the_registration_weight_it_was_fitted_for(tmp_path: Path) -> None:
    from executive.config import load_tree_config
    from skills.register.calibration import check_fitted_for
    from skills.register.params import ScaledRigidParams

    zeros = "gain_m: [[0, 0, 0], [0, 0, 0], [0, 0, 0]]\n"
    (tmp_path / FILE_NAME).write_text("offset_m: [0.001, 0, 0]\n" + zeros + "functional_weight: 20\n")
    cal = load_calibration(tmp_path)
    assert cal is not None and cal.functional_weight == 20.0
    check_fitted_for(cal, ScaledRigidParams(functional_weight=20.0), "here")
    with pytest.raises(ConfigError, match=r"here: .*fitted for the registration's functional_weight 20, the register "
                                          r"settings use 0; refit it"):
        check_fitted_for(cal, ScaledRigidParams(), "here")
    check_fitted_for(FunctionalCalibration(np.zeros(3), np.zeros((3, 3))), ScaledRigidParams(functional_weight=5.0),
                     "a zero calibration fits any registration")
    (tmp_path / FILE_NAME).write_text("offset_m: [0.001, 0, 0]\n" + zeros + "functional_weight: -1\n")
    with pytest.raises(ConfigError, match="functional_weight must be a number >= 0"):
        load_calibration(tmp_path)
    # the shipped calibrations were fitted for the shipped tree config; another weight is refused at load
    load_tree_config()
    tree = tmp_path / "t.yaml"
    tree.write_text("skills: {register: {functional_weight: 3.0}}\n")
    with pytest.raises(ConfigError, match="spray_bottle: the functional point calibration was fitted"):
        load_tree_config(tree)
