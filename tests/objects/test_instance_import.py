"""`regrasp instance import`: holes, pieces and millimetres work; unusable input is exit 2, one line."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
import trimesh

from core.objects.instance import load_instance
from executive.cli import main
from skills.objects.preprocess import surface_distance


def _bottle_soup() -> trimesh.Trimesh:
    """A crude spray bottle in metres: body cylinder, head box, trigger box (three pieces)."""
    body = trimesh.creation.cylinder(radius=0.035, height=0.18, sections=24)
    body.apply_translation((0.0, 0.0, 0.09))
    head = trimesh.creation.box(extents=(0.07, 0.03, 0.03))
    head.apply_translation((0.015, 0.0, 0.195))
    trigger = trimesh.creation.box(extents=(0.008, 0.015, 0.035))
    trigger.apply_translation((0.04, 0.0, 0.165))
    return trimesh.util.concatenate([body, head, trigger])


TRIGGER_FRONT = [0.044, 0.0, 0.165]


def _import(tmp_path: Path, mesh_file: Path, *extra: str, point: list[float] = TRIGGER_FRONT) -> int:
    return main(["instance", "import", str(mesh_file), "--category", "spray_bottle", "--functional-point",
                 *[str(v) for v in point], "--out", str(tmp_path / "out"), *extra])


def test_import_of_several_pieces_with_holes(tmp_path: Path) -> None:
    soup = _bottle_soup()
    holes = trimesh.Trimesh(soup.vertices, soup.faces[::2][: len(soup.faces) // 2 - 3], process=False)
    holes = trimesh.util.concatenate([holes, trimesh.Trimesh(soup.vertices, soup.faces[1::2], process=False)])
    holes = trimesh.Trimesh(holes.vertices, holes.faces[:-6], process=False)  # six triangles missing
    assert not holes.is_watertight
    path = tmp_path / "soup.ply"
    holes.export(str(path))
    assert _import(tmp_path, path, "--mass", "0.2", "--json", str(tmp_path / "r.json")) == 0
    inst = load_instance(tmp_path / "out")
    assert inst.mass_kg == 0.2 and inst.category == "spray_bottle" and inst.split == "user"
    np.testing.assert_allclose(inst.functional_point, TRIGGER_FRONT)
    np.testing.assert_allclose(inst.functional_axis, [1.0, 0.0, 0.0])
    assert len(inst.load_mesh().faces) == len(holes.faces)
    assert '"pieces": 3' in (tmp_path / "r.json").read_text()


def test_import_in_millimetres_with_scale(tmp_path: Path) -> None:
    soup = _bottle_soup()
    soup.apply_scale(1000.0)
    path = tmp_path / "bottle_mm.stl"
    soup.export(str(path))
    assert _import(tmp_path, path, "--scale", "0.001", "--functional-axis", "0", "0", "2") == 0
    inst = load_instance(tmp_path / "out")
    mesh = inst.load_mesh()
    np.testing.assert_allclose(mesh.extents, _bottle_soup().extents, atol=1e-6)
    assert surface_distance(mesh, inst.functional_point[None, :])[0] < 1e-4
    np.testing.assert_allclose(inst.functional_axis, [0.0, 0.0, 1.0])


def _assert_one_line_exit_2(capsys: pytest.CaptureFixture[str], code: int, needle: str) -> None:
    err = capsys.readouterr().err
    assert code == 2
    assert err.count("\n") == 1 and "Traceback" not in err, err
    assert needle in err, err


def test_empty_mesh_is_bad_input(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    path = tmp_path / "empty.obj"
    path.write_text("# nothing here\n")
    _assert_one_line_exit_2(capsys, _import(tmp_path, path), "empty")
    assert not (tmp_path / "out").exists()


def test_nan_mesh_is_bad_input(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    path = tmp_path / "nan.obj"
    path.write_text("v 0 0 0\nv 0.1 0 0\nv nan 0.1 0\nf 1 2 3\n")
    _assert_one_line_exit_2(capsys, _import(tmp_path, path), "non-finite")


def test_point_off_the_surface_is_bad_input(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    path = tmp_path / "soup.obj"
    _bottle_soup().export(str(path))
    _assert_one_line_exit_2(capsys, _import(tmp_path, path, point=[0.06, 0.0, 0.165]), "16.0 mm off the mesh surface")
    # millimetre coordinates without --scale are caught by the size check
    soup = _bottle_soup()
    soup.apply_scale(1000.0)
    soup.export(str(path))
    _assert_one_line_exit_2(capsys, _import(tmp_path, path), "--scale 0.001")


def test_unknown_suffix_and_bad_scale_are_bad_input(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    path = tmp_path / "bottle.dae"
    path.write_text("<collada/>")
    _assert_one_line_exit_2(capsys, _import(tmp_path, path), "unsupported mesh type")
    path = tmp_path / "soup.obj"
    _bottle_soup().export(str(path))
    _assert_one_line_exit_2(capsys, _import(tmp_path, path, "--scale", "-1"), "--scale must be a positive")
    _assert_one_line_exit_2(capsys, _import(tmp_path, path, "--functional-axis", "0", "0", "0"), "non-zero")
