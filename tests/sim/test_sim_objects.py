"""Instance folders load into PyBullet: any triangle soup, cached decomposition, one-line errors."""

from __future__ import annotations

from collections.abc import Iterator
from pathlib import Path

import numpy as np
import pybullet as pb
import pytest
import trimesh

from core.errors import InstanceError
from core.objects.instance import write_instance
from sim.backend import SimBackend
from sim.object_loader import load_object


@pytest.fixture(scope="module")
def backend() -> Iterator[SimBackend]:
    with SimBackend(seed=0) as b:
        yield b


@pytest.fixture(autouse=True)
def _private_cache(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setenv("REGRASP_CACHE", str(tmp_path / "cache"))


def _open_box(extents: list[float], centre: list[float], drop_faces: int) -> trimesh.Trimesh:
    box = trimesh.creation.box(extents=extents)
    box.apply_translation(centre)
    return trimesh.Trimesh(box.vertices, box.faces[drop_faces:], process=False)  # holes: not watertight


def _soup_instance(folder: Path) -> Path:
    """Three intersecting, open boxes: a bottle-like body, a neck and a head, as one triangle soup."""
    parts = [_open_box([0.07, 0.05, 0.16], [0.0, 0.0, 0.08], 2),
             _open_box([0.03, 0.03, 0.08], [0.0, 0.0, 0.18], 1),
             _open_box([0.09, 0.035, 0.035], [0.02, 0.0, 0.22], 2)]
    soup = trimesh.Trimesh(*trimesh.util.append_faces([p.vertices for p in parts], [p.faces for p in parts]),
                           process=False)
    assert not soup.is_watertight and len(soup.split(only_watertight=False)) == 3
    return write_instance(folder, soup, "spray_bottle", 0.25, np.array([0.05, 0.0, 0.2]), np.array([1.0, 0, 0]))


def test_multi_piece_non_watertight_instance_comes_to_rest_on_the_table(backend: SimBackend, tmp_path: Path) -> None:
    folder = _soup_instance(tmp_path / "soup")
    info = backend.reset_scene({"category": "spray_bottle", "instance": str(folder), "yaw_deg": 20.0, "seed": 4})
    assert info["collision_parts"] >= 2 and not info["cache_hit"]
    backend.step(1.0)
    obj = backend.object
    assert obj is not None
    v, w = pb.getBaseVelocity(obj.body, physicsClientId=backend.world.client)
    assert np.linalg.norm(v) < 0.01 and np.linalg.norm(w) < 0.1
    contacts = backend.contacts()
    assert contacts["table"] and not (contacts["left_hand"] or contacts["right_hand"])
    aabb_min, _ = pb.getAABB(obj.body, physicsClientId=backend.world.client)
    assert aabb_min[2] == pytest.approx(backend.config.table.top_z, abs=0.01)
    T = obj.pose(backend.world.client)
    assert abs(T[2, 2]) < 0.3  # still lying on its side: body axis near horizontal
    # the second load of the same mesh reads the cached decomposition
    again = backend.reset_scene({"category": "spray_bottle", "instance": str(folder), "yaw_deg": 0.0, "seed": 4})
    assert again["cache_hit"] and again["collision_parts"] == info["collision_parts"]


def test_scene_seed_gives_reproducible_placement(backend: SimBackend, tmp_path: Path) -> None:
    folder = _soup_instance(tmp_path / "soup")
    a = backend.reset_scene({"category": "spray_bottle", "instance": str(folder), "yaw_deg": 0.0, "seed": 9})
    b = backend.reset_scene({"category": "spray_bottle", "instance": str(folder), "yaw_deg": 0.0, "seed": 9})
    c = backend.reset_scene({"category": "spray_bottle", "instance": str(folder), "yaw_deg": 0.0, "seed": 10})
    assert np.allclose(a["T_world_object"], b["T_world_object"], atol=1e-6)
    assert not np.allclose(a["T_world_object"], c["T_world_object"], atol=1e-4)


def _broken(tmp_path: Path, kind: str) -> Path:
    folder = tmp_path / kind
    cube = trimesh.creation.box(extents=[0.05, 0.05, 0.1])
    write_instance(folder, cube, "spray_bottle", 0.2, np.zeros(3), np.array([1.0, 0, 0]))
    yml = folder / "instance.yaml"
    if kind == "missing_mesh":
        (folder / "mesh.obj").unlink()
    elif kind == "malformed_yaml":
        yml.write_text("category: spray_bottle\nmesh: [mesh.obj\n")
    elif kind == "empty_mesh":
        (folder / "mesh.obj").write_text("# nothing here\n")
    elif kind == "nan_mesh":
        (folder / "mesh.obj").write_text("v nan 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n")
    elif kind == "unknown_category":
        yml.write_text(yml.read_text().replace("spray_bottle", "teapot"))
    return folder


@pytest.mark.parametrize(("kind", "words"), [
    ("missing_mesh", "not found"), ("malformed_yaml", "malformed YAML"), ("empty_mesh", "empty"),
    ("nan_mesh", "non-finite"), ("unknown_category", "unknown category"),
])
def test_broken_instance_gives_one_line_error_naming_the_problem(backend: SimBackend, tmp_path: Path,
                                                                kind: str, words: str) -> None:
    folder = _broken(tmp_path, kind)
    with pytest.raises(InstanceError) as info:
        load_object(backend.world.client, folder)
    message = str(info.value)
    assert words in message and "\n" not in message
    with pytest.raises(InstanceError):
        backend.reset_scene({"category": "spray_bottle", "instance": str(folder), "seed": 0})


def test_concave_piece_is_decomposed_and_the_second_load_hits_the_cache(tmp_path: Path) -> None:
    from sim.collision_cache import convex_parts

    ring = trimesh.creation.annulus(r_min=0.03, r_max=0.045, height=0.02)  # concave: its hull fills the hole
    path = tmp_path / "ring.obj"
    ring.export(str(path))
    first = convex_parts(path, ring)
    second = convex_parts(path, ring)
    assert first.parts >= 4 and not first.cached
    assert second.cached and second.path == first.path and second.parts == first.parts
