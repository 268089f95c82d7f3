"""The object instance folder format of DESIGN.md §4 (pure: yaml, numpy, trimesh).

An instance folder holds ``mesh.obj`` (or ``.stl``/``.ply``; metres, category frame) and
``instance.yaml`` with ``category``, ``mesh``, ``mass_kg``, ``functional_point`` and
``functional_axis``. Optional keys: ``name``, ``color_rgba``, ``split`` (train/validation/test, or
canonical for a category's canonical copy), ``params`` (generator parameters), ``source`` (how it was
made) and ``provenance`` (a derived instance, such as the canonical copy: the instances it was chosen
from, :mod:`core.objects.provenance`).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import yaml

from core.errors import ConfigError, InstanceError
from core.loader import check_keys, read_yaml
from core.objects.provenance import Provenance, parse_provenance

CATEGORIES = ("spray_bottle", "watering_can")
MESH_SUFFIXES = (".obj", ".stl", ".ply")
_REQUIRED = {"category", "mesh", "mass_kg", "functional_point", "functional_axis"}
_OPTIONAL = {"name", "color_rgba", "split", "params", "source", "provenance"}


@dataclass(frozen=True)
class Instance:
    """One object instance. Points and axes in the category (object) frame [m]."""

    folder: Path
    name: str
    category: str
    mesh_path: Path
    mass_kg: float
    functional_point: np.ndarray  # (3,)
    functional_axis: np.ndarray  # (3,) unit
    color_rgba: tuple[float, float, float, float] = (0.8, 0.8, 0.8, 1.0)
    split: str = "user"
    params: dict[str, Any] = field(default_factory=dict)
    provenance: Provenance | None = None  # a derived instance's record (the canonical copy)

    def load_mesh(self) -> Any:
        """The mesh as one ``trimesh.Trimesh`` (pieces concatenated); validated finite, non-empty."""
        return load_mesh_file(self.mesh_path)


def load_mesh_file(path: Path) -> Any:
    """Load any triangle soup as one trimesh.Trimesh; raise InstanceError when it is unusable."""
    import trimesh

    if not path.is_file():
        raise InstanceError(f"mesh file not found: {path}")
    try:
        loaded = trimesh.load(str(path), force="mesh", process=False)
    except Exception as e:  # trimesh raises many types on bad files
        raise InstanceError(f"cannot read mesh {path}: {e}") from e
    if not isinstance(loaded, trimesh.Trimesh) or len(loaded.faces) == 0 or len(loaded.vertices) == 0:
        raise InstanceError(f"mesh {path} is empty (no triangles)")
    vertices = np.asarray(loaded.vertices, dtype=float)
    if not np.all(np.isfinite(vertices)):
        raise InstanceError(f"mesh {path} has non-finite (NaN/inf) vertices")
    extent = vertices.max(axis=0) - vertices.min(axis=0)
    if float(extent.max()) <= 1e-6:
        raise InstanceError(f"mesh {path} is degenerate (all vertices at one point)")
    return loaded


def _vec3(folder: Path, key: str, value: Any) -> np.ndarray:
    try:
        arr = np.asarray(value, dtype=float).reshape(3)
    except (TypeError, ValueError) as e:
        raise InstanceError(f"{folder}/instance.yaml: {key} must be three numbers, got {value!r}") from e
    if not np.all(np.isfinite(arr)):
        raise InstanceError(f"{folder}/instance.yaml: {key} has non-finite values {value!r}")
    return arr


def load_instance(folder: str | Path, check_mesh: bool = True) -> Instance:
    """Read and validate an instance folder.

    Args:
        folder: the instance folder.
        check_mesh: also load the mesh and check it is non-empty and finite.

    Raises:
        InstanceError: one line naming the problem (missing folder/mesh, malformed YAML,
            unknown category, empty or NaN mesh, bad numbers).
    """
    folder = Path(folder)
    yml = folder / "instance.yaml"
    if not folder.is_dir():
        raise InstanceError(f"instance folder not found: {folder}")
    if not yml.is_file():
        raise InstanceError(f"{folder}: missing instance.yaml")
    data = read_yaml(yml, "instance", InstanceError)
    data = check_keys(str(yml), data, _REQUIRED, _OPTIONAL, InstanceError)
    category = str(data["category"])
    if category not in CATEGORIES:
        raise InstanceError(f"{yml}: unknown category {category!r}; valid categories: {', '.join(CATEGORIES)}")
    mesh_path = folder / str(data["mesh"])
    if mesh_path.suffix.lower() not in MESH_SUFFIXES:
        raise InstanceError(f"{yml}: mesh must be one of {MESH_SUFFIXES}, got {mesh_path.name!r}")
    if not mesh_path.is_file():
        raise InstanceError(f"{folder}: mesh file {mesh_path.name!r} not found")
    try:
        mass = float(data["mass_kg"])
    except (TypeError, ValueError) as e:
        raise InstanceError(f"{yml}: mass_kg must be a number, got {data['mass_kg']!r}") from e
    if not np.isfinite(mass) or mass <= 0:
        raise InstanceError(f"{yml}: mass_kg must be positive, got {mass}")
    axis = _vec3(folder, "functional_axis", data["functional_axis"])
    norm = float(np.linalg.norm(axis))
    if norm < 1e-9:
        raise InstanceError(f"{yml}: functional_axis must be non-zero")
    provenance = None
    if data.get("provenance") is not None:
        try:
            provenance = parse_provenance(f"{yml}: provenance", data["provenance"])
        except ConfigError as e:
            raise InstanceError(str(e)) from e
    color = tuple(float(c) for c in data.get("color_rgba", (0.8, 0.8, 0.8, 1.0)))
    if len(color) != 4:
        raise InstanceError(f"{yml}: color_rgba must be four numbers")
    inst = Instance(
        folder=folder,
        name=str(data.get("name", folder.name)),
        category=category,
        mesh_path=mesh_path,
        mass_kg=mass,
        functional_point=_vec3(folder, "functional_point", data["functional_point"]),
        functional_axis=axis / norm,
        color_rgba=color,
        split=str(data.get("split", "user")),
        params=dict(data.get("params") or {}),
        provenance=provenance,
    )
    if check_mesh:
        inst.load_mesh()
    return inst


def write_instance(folder: str | Path, mesh: Any, category: str, mass_kg: float,
                   functional_point: np.ndarray, functional_axis: np.ndarray, **extra: Any) -> Path:
    """Write ``mesh.obj`` and ``instance.yaml`` into ``folder`` (created); returns the folder."""
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    mesh.export(str(folder / "mesh.obj"))
    data: dict[str, Any] = {
        "category": category,
        "mesh": "mesh.obj",
        "mass_kg": float(mass_kg),
        "functional_point": [round(float(v), 6) for v in functional_point],
        "functional_axis": [round(float(v), 6) for v in functional_axis],
    }
    for k, v in extra.items():
        if k not in _OPTIONAL:
            raise ValueError(f"unknown instance key {k!r}; valid: {sorted(_OPTIONAL)}")
        data[k] = v
    (folder / "instance.yaml").write_text(yaml.safe_dump(data, sort_keys=False))
    return folder
