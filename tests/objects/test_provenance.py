"""Provenance of the derived artifacts (DESIGN.md §4): every artifact under config/categories/<c>/ records the
instances it was computed from, none of them a test instance; the size prior holds every validation instance."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
import yaml

from core.errors import ConfigError
from core.objects.category import load_category
from core.objects.instance import CATEGORIES, load_instance
from core.objects.provenance import Provenance, category_artifacts, parse_provenance, read_provenance
from sim.objects.category_files import GRASP_PROVENANCE, PRIOR_SPLITS, sorted_extents
from sim.objects.splits import TEST_COLOURS
from skills.register.calibration import load_calibration

ROOT = Path(__file__).resolve().parents[2] / "config" / "categories"


def _artifacts() -> list[tuple[str, Path]]:
    return [(c, p) for c in CATEGORIES for p in category_artifacts(ROOT / c)]


def held_out_names(category: str, root: Path = ROOT) -> set[str]:
    """Test instances of ``category`` by bare name and as ``test/<name>`` (the committed folders and the split's)."""
    names = set(TEST_COLOURS[category]) | {f.name for f in load_category(category, root).instance_folders("test")}
    return names | {f"test/{n}" for n in names}


def leaked(category: str, record: Provenance, root: Path = ROOT) -> list[str]:
    """The entries of ``record`` (and its parts) that name a test instance."""
    test = held_out_names(category, root)
    return sorted(n for n in record.all_instances() if n in test or n.split("/", 1)[-1] in test)


def test_every_category_has_its_derived_artifacts() -> None:
    names = {(c, p.name) for c, p in _artifacts()}
    for category in CATEGORIES:
        expected = {"category.yaml", "canonical", "functional_calibration.yaml"}
        assert {(category, name) for name in expected} <= names


@pytest.mark.parametrize(("category", "artifact"), _artifacts(), ids=lambda v: v if isinstance(v, str) else v.name)
def test_artifact_records_provenance_without_a_test_instance(category: str, artifact: Path) -> None:
    record = read_provenance(artifact)  # raises ConfigError: "no provenance" when the record is missing
    assert record.instances, f"{artifact}: provenance lists no instances"
    assert not leaked(category, record), f"{artifact} was computed from test instances {leaked(category, record)}"
    assert "test" not in record.splits()
    for name in record.all_instances():  # every entry names a committed, non-test instance folder
        split, folder = name.split("/")
        assert (ROOT / category / "instances" / split / folder / "instance.yaml").is_file(), f"{artifact}: {name}"


def test_an_artifact_without_provenance_fails_the_check(tmp_path: Path) -> None:
    path = tmp_path / "shape_space.npz"
    path.write_bytes(b"")
    with pytest.raises(ConfigError, match=r"no provenance \(expected a 'provenance:' block in .*shape_space.npz"
                                          r".provenance.yaml\)"):
        read_provenance(path)
    yml = tmp_path / "category.yaml"
    yml.write_text("category: spray_bottle\n")
    with pytest.raises(ConfigError, match="no provenance"):
        read_provenance(yml)
    (tmp_path / "shape_space.npz.provenance.yaml").write_text(yaml.safe_dump(
        {"provenance": {"command": "regrasp build shape-space", "seed": 0, "instances": ["train/train_00"]}}))
    assert read_provenance(path).instances == ("train/train_00",)
    assert [p.name for p in category_artifacts(tmp_path)] == ["category.yaml", "shape_space.npz"]


def test_a_test_instance_in_provenance_is_caught() -> None:
    record = parse_provenance("x", {"command": "c", "seed": None, "instances": ["train/train_00", "test/white"],
                                    "parts": {"p": {"command": "c", "seed": 1, "instances": ["test/white"]}}})
    assert leaked("spray_bottle", record) == ["test/white"]
    sneaky = Provenance("c", None, ("validation/pink",))  # a test name filed under another split
    assert leaked("spray_bottle", sneaky) == ["validation/pink"]


def test_malformed_provenance_is_rejected_with_the_valid_keys() -> None:
    with pytest.raises(ConfigError, match=r"unknown key\(s\) \['when'\]; valid keys: \['command', 'instances'"):
        parse_provenance("p", {"command": "c", "seed": 0, "instances": [], "when": "today"})
    with pytest.raises(ConfigError, match=r"missing key\(s\) \['seed'\]"):
        parse_provenance("p", {"command": "c", "instances": []})
    with pytest.raises(ConfigError, match="'white' is not '<split>/<name>'"):
        parse_provenance("p", {"command": "c", "seed": 0, "instances": ["white"]})
    with pytest.raises(ConfigError, match=r"must list every part's instances too; missing \['train/train_01'\]"):
        parse_provenance("p", {"command": "c", "seed": 0, "instances": ["train/train_00"],
                               "parts": {"a": {"command": "c", "seed": 0, "instances": ["train/train_01"]}}})


@pytest.mark.parametrize("category", CATEGORIES)
def test_loaders_accept_the_provenance_blocks(category: str) -> None:
    cat = load_category(category)
    assert cat.provenance is not None and set(cat.provenance.parts) >= {"canonical", "functional_grasp", "perception"}
    assert cat.provenance.parts["canonical"] == cat.canonical().provenance
    assert {k: cat.provenance.parts[k] for k in GRASP_PROVENANCE[category]} == GRASP_PROVENANCE[category]
    canonical = cat.canonical()
    assert canonical.provenance is not None and f"train/{canonical.name}" in canonical.provenance.instances
    calibration = load_calibration(cat.folder)
    assert calibration is not None and calibration.provenance is not None
    assert calibration.provenance.splits() == {"train"}
    assert load_instance(cat.instance_folders("train")[0]).provenance is None  # generated data, not derived


@pytest.mark.parametrize("category", CATEGORIES)
def test_size_prior_comes_from_training_and_holds_every_validation_instance(category: str) -> None:
    cat = load_category(category)
    assert cat.provenance is not None
    prior = cat.provenance.parts["perception"]
    assert prior.splits() == set(PRIOR_SPLITS) == {"train"}
    assert sorted(prior.instances) == sorted(f"train/{f.name}" for f in cat.instance_folders("train"))
    validation = cat.instance_folders("validation")
    assert len(validation) == 6
    for folder in validation:
        e = sorted_extents(folder)
        assert np.all(e >= cat.extent_min_m) and np.all(e <= cat.extent_max_m), \
            f"{folder.name}: extents {np.round(e, 4)} outside {cat.extent_min_m}..{cat.extent_max_m}"
