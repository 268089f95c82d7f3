"""load_category: strict keys, the canonical model, the functional grasp as 4x4 poses."""

from __future__ import annotations

import shutil
from pathlib import Path

import numpy as np
import pytest
import yaml

from core.errors import ConfigError, InvalidInput
from core.objects.category import load_category
from core.objects.instance import CATEGORIES
from core.robot_config import load_robot_config

ROOT = Path(__file__).resolve().parents[2] / "config" / "categories"


@pytest.mark.parametrize("category", CATEGORIES)
def test_category_loads_with_canonical_and_rigid_grasp(category: str) -> None:
    cat = load_category(category)
    canonical = cat.canonical()
    assert canonical.category == category and canonical.split == "canonical"
    train_copy = ROOT / category / "instances" / "train" / canonical.name
    assert (train_copy / "mesh.obj").read_bytes() == canonical.mesh_path.read_bytes()
    T = cat.T_object_palm()
    np.testing.assert_allclose(T[:3, :3] @ T[:3, :3].T, np.eye(3), atol=1e-6)
    assert np.linalg.det(T[:3, :3]) == pytest.approx(1.0, abs=1e-6)
    np.testing.assert_allclose(T[3], [0, 0, 0, 1])
    # the palm centre sits near the functional point (within a hand's reach)
    assert np.linalg.norm(T[:3, 3] - canonical.functional_point) < 0.12
    T_pre = cat.T_object_pregrasp()
    np.testing.assert_allclose(T_pre[:3, :3], T[:3, :3])
    assert np.linalg.norm(T_pre[:3, 3] - T[:3, 3]) == pytest.approx(np.linalg.norm(cat.grasp.pregrasp_offset_m))
    robot = load_robot_config()
    assert cat.grasp.joints == tuple(robot.groups["right_hand"])
    for j, q in {**cat.grasp.open_map(), **cat.grasp.closed_map()}.items():
        assert robot.limits[j].lower - 1e-9 <= q <= robot.limits[j].upper + 1e-9, j
    assert 0.0 < cat.gripper_width_min_m < cat.gripper_width_max_m <= 0.16
    assert np.all(cat.extent_min_m < cat.extent_max_m)
    assert len(cat.instance_folders("train")) > 0 and len(cat.instance_folders("test")) == 3
    assert len(cat.instance_folders("validation")) == 6


def test_unknown_category_lists_the_valid_ones() -> None:
    with pytest.raises(InvalidInput, match="valid categories: spray_bottle, watering_can"):
        load_category("teapot")


def test_unknown_split_lists_the_valid_ones() -> None:
    with pytest.raises(InvalidInput, match="valid splits: train, validation, test"):
        load_category("spray_bottle").instance_folders("val")


def _copy(tmp_path: Path, category: str) -> Path:
    shutil.copytree(ROOT / category / "canonical", tmp_path / category / "canonical")
    shutil.copy(ROOT / category / "category.yaml", tmp_path / category / "category.yaml")
    return tmp_path / category / "category.yaml"


def test_unknown_key_is_rejected_with_the_valid_keys(tmp_path: Path) -> None:
    path = _copy(tmp_path, "spray_bottle")
    data = yaml.safe_load(path.read_text())
    data["functional_grasp"]["colour"] = "red"
    path.write_text(yaml.safe_dump(data))
    with pytest.raises(ConfigError, match=r"unknown key\(s\) \['colour'\]; valid keys: \['closed'"):
        load_category("spray_bottle", root=tmp_path)


def test_bad_files_give_config_errors(tmp_path: Path) -> None:
    path = _copy(tmp_path, "watering_can")
    good = yaml.safe_load(path.read_text())
    path.write_text("category: [unclosed")
    with pytest.raises(ConfigError, match="malformed YAML"):
        load_category("watering_can", root=tmp_path)
    bad = dict(good, functional_grasp=dict(good["functional_grasp"], quat_xyzw=[0.0, 0.0, 0.0, 2.0]))
    path.write_text(yaml.safe_dump(bad))
    with pytest.raises(ConfigError, match="not a unit quaternion"):
        load_category("watering_can", root=tmp_path)
    bad = dict(good, functional_grasp=dict(good["functional_grasp"], closed=[0.1, 0.2]))
    path.write_text(yaml.safe_dump(bad))
    with pytest.raises(ConfigError, match="expected 11 numbers"):
        load_category("watering_can", root=tmp_path)
    bad = {k: v for k, v in good.items() if k != "perception"}
    path.write_text(yaml.safe_dump(bad))
    with pytest.raises(ConfigError, match=r"missing key\(s\) \['perception'\]"):
        load_category("watering_can", root=tmp_path)
    path.unlink()
    with pytest.raises(ConfigError, match="category config not found"):
        load_category("watering_can", root=tmp_path)


@pytest.mark.parametrize("category", CATEGORIES)
def test_functional_grasp_targets_lie_within_the_hand_joint_limits(category: str) -> None:
    """The driver rejects a hand goal outside the URDF limits (a searched grasp can ask a joint for a target just
    past its limit): the committed open and closed targets must lie inside them."""
    grasp = load_category(category).grasp
    limits = load_robot_config().limits
    for targets in (grasp.open_map(), grasp.closed_map()):
        for joint, q in targets.items():
            assert limits[joint].lower <= q <= limits[joint].upper, (joint, q)


def test_hold_joints_are_optional_and_must_be_grasp_joints(tmp_path: Path) -> None:
    assert load_category("spray_bottle").grasp.hold_joints == ("right_thumb_joint0",)  # the thumb on the handle
    path = _copy(tmp_path, "spray_bottle")
    good = yaml.safe_load(path.read_text())
    without = dict(good, functional_grasp={k: v for k, v in good["functional_grasp"].items() if k != "hold_joints"})
    path.write_text(yaml.safe_dump(without))
    assert load_category("spray_bottle", root=tmp_path).grasp.hold_joints == ()
    bad = dict(good, functional_grasp=dict(good["functional_grasp"], hold_joints=["left_finger_a_joint1"]))
    path.write_text(yaml.safe_dump(bad))
    with pytest.raises(ConfigError, match=r"hold_joints: \['left_finger_a_joint1'\] not among its joints"):
        load_category("spray_bottle", root=tmp_path)
