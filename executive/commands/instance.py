"""``regrasp instance import``: turn a user's mesh into an instance folder (DESIGN.md §4).

The mesh (OBJ/STL/PLY; any triangle soup: holes, several pieces) must already be aligned to
the category frame (spray bottle: z up the body, nozzle +x; watering can: z up, spout +x,
handle -x; origin at the centre of the bottom face). ``--scale`` converts its units to metres
(0.001 for millimetres). The functional point is given in the scaled frame and must lie on
the surface (within 1 cm); bad input gives one line on stderr and exit code 2.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path
from typing import Any

import numpy as np

from core.errors import InvalidInput
from core.objects.instance import CATEGORIES, MESH_SUFFIXES, load_instance, load_mesh_file, write_instance

NAME = "instance"
HELP = "object instances: `regrasp instance import MESH ...` makes an instance folder from a mesh"
MAX_POINT_OFF_SURFACE_M = 0.01
EXTENT_RANGE_M = (0.02, 1.5)  # a graspable household object, after scaling
DEFAULT_AXIS = {"spray_bottle": (1.0, 0.0, 0.0), "watering_can": (0.0, 0.0, 1.0)}
DEFAULT_MASS_KG = {"spray_bottle": 0.25, "watering_can": 0.3}


def add_arguments(parser: argparse.ArgumentParser) -> None:
    sub = parser.add_subparsers(dest="action", metavar="ACTION", parser_class=type(parser))
    p = sub.add_parser("import", help="make an instance folder from an OBJ/STL/PLY mesh",
                       description="make an instance folder from an OBJ/STL/PLY mesh in the category frame")
    p.add_argument("mesh", metavar="MESH", help="mesh file (.obj, .stl, .ply), aligned to the category frame")
    p.add_argument("--category", required=True, choices=list(CATEGORIES), help="object category")
    p.add_argument("--functional-point", required=True, nargs=3, type=float, metavar=("X", "Y", "Z"),
                   help="functional point in the object frame after scaling [m]: trigger front / handle middle")
    p.add_argument("--functional-axis", nargs=3, type=float, metavar=("X", "Y", "Z"), default=None,
                   help="spray: trigger pull direction reversed; can: along the handle "
                        "(default: +x for spray_bottle, +z for watering_can)")
    p.add_argument("--scale", type=float, default=1.0, help="multiply vertices by this to get metres (default 1)")
    p.add_argument("--mass", type=float, default=None, metavar="KG",
                   help="mass [kg] (default 0.25 spray_bottle, 0.3 watering_can)")
    p.add_argument("--out", required=True, metavar="DIR", help="instance folder to write")
    # --seed/--json belong to the command; accept them after the action too
    p.add_argument("--seed", type=int, default=argparse.SUPPRESS, help="unused: the import is deterministic")
    p.add_argument("--json", metavar="FILE", default=argparse.SUPPRESS, help="write the summary here")


def _finite_positive(name: str, value: float) -> float:
    if not np.isfinite(value) or value <= 0:
        raise InvalidInput(f"{name} must be a positive finite number, got {value}")
    return float(value)


def import_mesh(mesh_path: Path, category: str, functional_point: np.ndarray, functional_axis: np.ndarray | None,
                scale: float, mass_kg: float | None, out: Path) -> dict[str, Any]:
    """Validate, scale and write the instance folder; returns a summary (the JSON result).

    Raises:
        InvalidInput: unknown suffix, unreadable/empty/NaN mesh, bad scale/mass/axis, a size out of
            range (wrong units) or a functional point more than 1 cm off the surface.
    """
    from skills.objects.preprocess import surface_distance

    if mesh_path.suffix.lower() not in MESH_SUFFIXES:
        raise InvalidInput(f"{mesh_path}: unsupported mesh type {mesh_path.suffix!r}; use one of {MESH_SUFFIXES}")
    scale = _finite_positive("--scale", scale)
    mass = _finite_positive("--mass", DEFAULT_MASS_KG[category] if mass_kg is None else mass_kg)
    mesh = load_mesh_file(mesh_path)
    mesh.vertices = np.asarray(mesh.vertices, dtype=float) * scale
    mesh.merge_vertices()  # STL stores each triangle's corners apart; pieces are counted on shared vertices
    extent = float(np.max(mesh.extents))
    if not EXTENT_RANGE_M[0] <= extent <= EXTENT_RANGE_M[1]:
        raise InvalidInput(f"{mesh_path}: largest extent is {extent:.4g} m after --scale {scale:g}; expected "
                           f"{EXTENT_RANGE_M[0]}..{EXTENT_RANGE_M[1]} m (millimetres need --scale 0.001)")
    point = np.asarray(functional_point, dtype=float)
    if not np.all(np.isfinite(point)):
        raise InvalidInput(f"--functional-point must be finite, got {point.tolist()}")
    axis = np.asarray(DEFAULT_AXIS[category] if functional_axis is None else functional_axis, dtype=float)
    norm = float(np.linalg.norm(axis))
    if not np.isfinite(norm) or norm < 1e-9:
        raise InvalidInput(f"--functional-axis must be a finite non-zero vector, got {axis.tolist()}")
    off = float(surface_distance(mesh, point[None, :])[0])
    if off > MAX_POINT_OFF_SURFACE_M:
        raise InvalidInput(f"functional point {point.tolist()} is {off * 1000:.1f} mm off the mesh surface "
                           f"(at most {MAX_POINT_OFF_SURFACE_M * 1000:.0f} mm; give metres, after --scale)")
    write_instance(out, mesh, category, mass, point, axis / norm, name=out.name, split="user",
                   source=f"regrasp instance import {mesh_path.name} --scale {scale:g}")
    load_instance(out)  # read back what was written
    return {"folder": str(out), "category": category, "vertices": int(len(mesh.vertices)),
            "faces": int(len(mesh.faces)), "pieces": int(len(mesh.split(only_watertight=False))),
            "extents_m": [round(float(e), 6) for e in mesh.extents], "functional_point_off_surface_m": round(off, 6)}


def run(args: argparse.Namespace) -> int:
    if getattr(args, "action", None) != "import":
        raise InvalidInput("missing action; usage: regrasp instance import MESH --category C "
                           "--functional-point X Y Z --out DIR")
    result = import_mesh(Path(args.mesh), args.category, np.asarray(args.functional_point),
                         None if args.functional_axis is None else np.asarray(args.functional_axis),
                         args.scale, args.mass, Path(args.out))
    if args.json:
        Path(args.json).write_text(json.dumps(result, indent=2) + "\n")
    print(f"wrote {result['folder']}: {result['faces']} faces in {result['pieces']} piece(s), "
          f"functional point {result['functional_point_off_surface_m'] * 1000:.1f} mm from the surface")
    return 0
