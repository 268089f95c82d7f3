"""Generators and splits: deterministic, exact annotations, disjoint train/validation/test parameters."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from core.objects.category import load_category
from core.objects.instance import CATEGORIES, load_instance
from sim.objects import spray_bottle, watering_can
from sim.objects.generate import generate_category
from sim.objects.splits import (
    MIN_NORMALISED_DISTANCE,
    N_TRAIN,
    N_VALIDATION,
    TEST_COLOURS,
    build_splits,
    normalised,
)
from skills.objects.preprocess import surface_distance

ROOT = Path(__file__).resolve().parents[2] / "config" / "categories"
GENERATORS = {"spray_bottle": spray_bottle, "watering_can": watering_can}


def _committed(category: str) -> list[Path]:
    return sorted((ROOT / category / "instances").glob("*/*"))


@pytest.mark.parametrize("category", CATEGORIES)
def test_generator_is_deterministic_for_a_seed(category: str) -> None:
    gen = GENERATORS[category]
    a = gen.build(gen.sample_params(np.random.default_rng(7)))
    b = gen.build(gen.sample_params(np.random.default_rng(7)))
    c = gen.build(gen.sample_params(np.random.default_rng(8)))
    np.testing.assert_array_equal(a.mesh.vertices, b.mesh.vertices)
    np.testing.assert_array_equal(a.mesh.faces, b.mesh.faces)
    np.testing.assert_array_equal(a.functional_point, b.functional_point)
    assert not np.array_equal(a.functional_point, c.functional_point)


@pytest.mark.parametrize("category", CATEGORIES)
def test_regenerated_folders_match_committed_bytes(category: str, tmp_path: Path) -> None:
    generate_category(category, tmp_path)
    for folder in _committed(category) + [ROOT / category / "canonical"]:
        rel = folder.relative_to(ROOT)
        for name in ("mesh.obj", "instance.yaml"):
            assert (tmp_path / rel / name).read_bytes() == (folder / name).read_bytes(), f"{rel}/{name} differs"


@pytest.mark.parametrize("category", CATEGORIES)
def test_random_instances_have_annotations_on_the_surface(category: str) -> None:
    gen = GENERATORS[category]
    rng = np.random.default_rng(42)
    for _ in range(25):
        obj = gen.build(gen.sample_params(rng))
        d = surface_distance(obj.mesh, obj.functional_point[None, :])[0]
        assert d <= 0.002, f"annotation {d * 1000:.2f} mm off the surface"
        assert 0.1 <= obj.mass_kg <= 0.4
        assert abs(np.linalg.norm(obj.functional_axis) - 1.0) < 1e-9
        assert len(obj.mesh.faces) < 5000


@pytest.mark.parametrize("category", CATEGORIES)
def test_committed_instances_load_and_fit_the_brief(category: str) -> None:
    folders = _committed(category)
    assert len([f for f in folders if f.parent.name == "train"]) == N_TRAIN[category]
    assert [f.name for f in folders if f.parent.name == "validation"] == [f"val_{k:02d}" for k in range(6)]
    assert sorted(f.name for f in folders if f.parent.name == "test") == sorted(TEST_COLOURS[category])
    for folder in folders:
        inst = load_instance(folder)
        mesh = inst.load_mesh()
        assert inst.category == category and inst.split == folder.parent.name
        assert surface_distance(mesh, inst.functional_point[None, :])[0] <= 0.002
        lo, hi = mesh.bounds
        assert abs(lo[2]) < 1e-6, "origin at the bottom face"
        assert abs((lo[1] + hi[1]) / 2.0) < 1e-3, "symmetric about the x-z plane"
        assert 0.12 <= hi[2] <= 0.315
        if category == "spray_bottle":
            assert inst.functional_point[0] > 0.02 and inst.functional_axis[0] > 0.9  # trigger on +x, pulled to -x
            assert mesh.extents[1] <= 0.10  # the body fits the supportive gripper
        else:
            assert hi[0] > 0.07 and lo[0] < -0.04  # spout on +x, handle on -x
    if category == "spray_bottle":
        white = load_instance(ROOT / category / "instances" / "test" / "white")
        assert min(white.color_rgba[:3]) > 0.85


@pytest.mark.parametrize("category", CATEGORIES)
def test_train_and_test_parameters_do_not_overlap(category: str) -> None:
    entries = build_splits(category)
    test = np.array([normalised(category, e.params) for e in entries if e.split == "test"])
    train = np.array([normalised(category, e.params) for e in entries if e.split == "train"])
    gaps = np.linalg.norm(train[:, None, :] - test[None, :, :], axis=2)
    assert gaps.min() >= MIN_NORMALISED_DISTANCE
    assert np.all((train >= 0.0) & (train <= 1.0)) and np.all((test >= 0.0) & (test <= 1.0))
    # and the committed files carry exactly these parameters
    for e in entries:
        assert load_instance(ROOT / category / "instances" / e.split / e.name, check_mesh=False).params \
            == e.params.as_dict()


@pytest.mark.parametrize("category", CATEGORIES)
def test_validation_parameters_are_apart_from_training_and_test(category: str) -> None:
    entries = build_splits(category)
    by_split = {s: np.array([normalised(category, e.params) for e in entries if e.split == s])
                for s in ("train", "validation", "test")}
    validation = by_split["validation"]
    assert len(validation) == N_VALIDATION[category] == 6
    for other in ("train", "test"):
        gaps = np.linalg.norm(validation[:, None, :] - by_split[other][None, :, :], axis=2)
        assert gaps.min() >= MIN_NORMALISED_DISTANCE, other
    assert np.all((validation >= 0.0) & (validation <= 1.0))
    if category == "watering_can":  # rear handles, like the held-out cans and the functional grasp
        assert not any(e.params.arch_handle for e in entries if e.split == "validation")
    folders = load_category(category).instance_folders("validation")
    assert [f.name for f in folders] == [e.name for e in entries if e.split == "validation"]
    for e in entries:
        if e.split == "validation":
            inst = load_instance(ROOT / category / "instances" / "validation" / e.name, check_mesh=False)
            assert inst.split == "validation" and inst.params == e.params.as_dict()


@pytest.mark.parametrize("category", CATEGORIES)
def test_adding_validation_left_the_training_and_test_draws_alone(category: str) -> None:
    """The validation draw comes last from its own seed: the training and test entries are those of the draw
    without it (the committed files of both are checked byte for byte above)."""
    entries = build_splits(category)
    assert [e.split for e in entries] == (["test"] * 3 + ["train"] * N_TRAIN[category]
                                          + ["validation"] * N_VALIDATION[category])
    train = [e for e in entries if e.split == "train"]
    assert train[0].name == "train_00" and train[-1].name == f"train_{N_TRAIN[category] - 1:02d}"
