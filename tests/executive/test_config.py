"""Tree config: YAML into frozen dataclasses; unknown keys are rejected with the valid ones."""

from __future__ import annotations

from pathlib import Path

import pytest

from core.errors import ConfigError
from core.tree_config import Attempts, TreeConfig
from executive.config import load_tree_config
from skills.perceive.params import PerceiveParams
from skills.sample.params import SampleParams


def test_the_shipped_config_loads() -> None:
    cfg = load_tree_config()
    assert cfg.attempts == Attempts(replan=3, perceive=3, planning=5, view=3)
    assert cfg.tick_hz > 0 and cfg.n_cameras >= 1


def test_unknown_top_level_key_names_the_valid_ones(tmp_path: Path) -> None:
    path = tmp_path / "t.yaml"
    path.write_text("tick_hz: 10\nticks_per_second: 5\n")
    with pytest.raises(ConfigError, match=r"unknown key\(s\) \['ticks_per_second'\]; valid keys: .*tick_hz"):
        load_tree_config(path)


def test_bad_attempt_bound_and_malformed_yaml(tmp_path: Path) -> None:
    path = tmp_path / "t.yaml"
    path.write_text("attempts: {perceive: 0}\n")
    with pytest.raises(ConfigError, match="Attempts.perceive must be an integer >= 1"):
        load_tree_config(path)
    path.write_text("tick_hz: [1,\n")
    with pytest.raises(ConfigError, match="malformed YAML"):
        load_tree_config(path)


def test_skill_overrides_are_checked_against_the_params_dataclass() -> None:
    cfg = TreeConfig(skills={"sample": {"mu": 0.8}, "perceive": {"voxel_mm": 4}})
    assert cfg.skill_params("sample", SampleParams, n_cameras=3).mu == 0.8
    with pytest.raises(ConfigError, match=r"skills.perceive: unknown key\(s\) \['voxel_mm'\]"):
        cfg.skill_params("perceive", PerceiveParams, category="spray_bottle", extent_min_m=(0.1, 0.05, 0.03),
                         extent_max_m=(0.3, 0.12, 0.1))


def test_category_overrides_layer_on_the_skill_overrides() -> None:
    cfg = TreeConfig(skills={"sample": {"mu": 0.8, "max_count": 30}},
                     categories={"watering_can": {"sample": {"mu": 0.5}, "grasp": {"side_regrasp_m": 0.0}}})
    can = cfg.for_category("watering_can")
    assert can.skills == {"sample": {"mu": 0.5, "max_count": 30}, "grasp": {"side_regrasp_m": 0.0}}
    assert can.skill_params("sample", SampleParams, n_cameras=3).mu == 0.5
    assert cfg.for_category("spray_bottle") is cfg  # no overrides: the config itself
    assert cfg.skills == {"sample": {"mu": 0.8, "max_count": 30}}  # the base is not touched


def test_the_shipped_category_overrides_build_their_params() -> None:
    cfg = load_tree_config()
    assert cfg.for_category("watering_can").skill_params("sample", SampleParams).side_finger_offset_m > 0.0
    assert cfg.for_category("spray_bottle").skill_params("sample", SampleParams).side_finger_offset_m == 0.0


@pytest.mark.parametrize(("yaml_text", "message"), [
    ("categories: {teapot: {sample: {mu: 0.5}}}\n", r"categories: unknown category \['teapot'\]; valid: spray_bottle"),
    ("categories: {watering_can: [sample]}\n", r"categories.watering_can: expected a mapping, got list"),
    ("categories: {watering_can: {sample: 3}}\n", r"categories.watering_can.sample: expected a mapping, got int"),
    ("skills: {sample: [1, 2]}\n", r"skills.sample: expected a mapping, got list"),
])
def test_malformed_overrides_are_config_errors(tmp_path: Path, yaml_text: str, message: str) -> None:
    path = tmp_path / "t.yaml"
    path.write_text(yaml_text)
    with pytest.raises(ConfigError, match=message):
        load_tree_config(path)


@pytest.mark.parametrize(("yaml_text", "message"), [
    ("skills: {sampel: {mu: 0.5}}\n", r"skills: unknown skill 'sampel'; valid skills: perceive, register"),
    ("skills: {sample: {muu: 0.5}}\n", r"skills.sample: unknown key\(s\) \['muu'\]; valid keys: .*'mu'"),
    ("categories: {watering_can: {register: {functional_wieght: 2}}}\n",
     r"categories.watering_can.register: unknown key\(s\) \['functional_wieght'\]"),
])
def test_skill_overrides_are_checked_at_load(tmp_path: Path, yaml_text: str, message: str) -> None:
    path = tmp_path / "t.yaml"
    path.write_text(yaml_text)
    with pytest.raises(ConfigError, match=message):
        load_tree_config(path)
