"""Convex decomposition of any triangle soup, cached by mesh-file hash.

The stand-in never trusts an instance mesh to be watertight or in one piece. It splits the
soup into its connected pieces; a piece whose surface lies within ``convex_tol`` of its own
convex hull (a box with holes, a cylinder) is used as that hull, any other piece is
decomposed by CoACD (which needs no watertight input). The parts are stored as one
multi-part OBJ under the cache directory (``$REGRASP_CACHE/collision`` or
``<repo>/.cache/collision``), keyed by the SHA-256 of the mesh file and the settings, so a
second load reads the file instead.
"""

from __future__ import annotations

import hashlib
import os
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from core.errors import InstanceError

REPO_ROOT = Path(__file__).resolve().parents[1]


@dataclass(frozen=True)
class DecompositionParams:
    """CoACD settings: threshold = concavity tolerance (fraction of the bbox diagonal)."""

    threshold: float = 0.08
    max_convex_hull: int = 12
    preprocess_resolution: int = 30
    mcts_iterations: int = 60
    mcts_nodes: int = 10
    mcts_max_depth: int = 2
    resolution: int = 1000
    convex_tol: float = 0.03  # fraction of a piece's bbox diagonal
    seed: int = 0

    def __post_init__(self) -> None:
        if not 0.01 <= self.threshold <= 1.0:
            raise ValueError(f"threshold must be in [0.01, 1], got {self.threshold}")
        if not 0.0 <= self.convex_tol <= 0.2:
            raise ValueError(f"convex_tol must be in [0, 0.2], got {self.convex_tol}")

    def key(self) -> str:
        return (f"t{self.threshold}-h{self.max_convex_hull}-r{self.preprocess_resolution}-i{self.mcts_iterations}"
                f"-n{self.mcts_nodes}-d{self.mcts_max_depth}-v{self.resolution}-c{self.convex_tol}-s{self.seed}")


@dataclass(frozen=True)
class CollisionParts:
    """path: OBJ with one object per convex part (mesh frame, m); parts: count; cached: cache hit."""

    path: Path
    parts: int
    cached: bool


def cache_dir() -> Path:
    """Where decompositions are stored: ``$REGRASP_CACHE/collision`` or ``<repo>/.cache/collision``."""
    root = os.environ.get("REGRASP_CACHE")
    base = Path(root) if root else REPO_ROOT / ".cache"
    return base / "collision"


def file_digest(path: Path) -> str:
    """SHA-256 hex digest of a file's bytes."""
    return hashlib.sha256(path.read_bytes()).hexdigest()


def _write_parts(parts: list[tuple[np.ndarray, np.ndarray]], out: Path) -> None:
    lines: list[str] = []
    offset = 1
    for k, (v, f) in enumerate(parts):
        lines.append(f"o part{k}")
        lines.extend(f"v {x:.6f} {y:.6f} {z:.6f}" for x, y, z in v)
        lines.extend(f"f {a + offset} {b + offset} {c + offset}" for a, b, c in f)
        offset += len(v)
    tmp = out.with_suffix(".tmp")
    tmp.write_text("\n".join(lines) + "\n")
    tmp.replace(out)  # atomic, so a concurrent reader never sees half a file


def _count_parts(path: Path) -> int:
    return sum(1 for line in path.read_text().splitlines() if line.startswith("o "))


def _hull_or_none(piece: Any) -> Any:
    """Convex hull of a mesh piece, or None when it is flat or has too few points."""
    if len(piece.vertices) < 4:
        return None
    try:
        hull = piece.convex_hull
    except Exception:  # qhull raises on coplanar input
        return None
    return hull if float(hull.volume) > 1e-9 else None


def _is_nearly_convex(piece: Any, hull: Any, tol: float) -> bool:
    """Every surface point of ``piece`` lies within ``tol`` x its bbox diagonal of its hull's boundary."""
    diag = float(np.linalg.norm(piece.extents))
    samples = np.vstack([np.asarray(piece.vertices), piece.sample(400, seed=0)])  # (P, 3)
    normals = np.asarray(hull.face_normals)  # (F, 3), outward
    offsets = np.einsum("ij,ij->i", normals, np.asarray(hull.triangles_center))  # (F,)
    depth = offsets[None, :] - samples @ normals.T  # (P, F): >= 0 inside, distance to each facet plane
    return bool(np.max(np.min(depth, axis=1)) <= tol * diag)


def convex_parts(mesh_path: Path, mesh: Any, params: DecompositionParams | None = None) -> CollisionParts:
    """Convex parts of ``mesh`` (a trimesh.Trimesh loaded from ``mesh_path``), from cache if present.

    Raises:
        InstanceError: the decomposition produced no usable part.
    """
    import coacd

    params = params if params is not None else DecompositionParams()
    directory = cache_dir()
    directory.mkdir(parents=True, exist_ok=True)
    out = directory / f"{file_digest(mesh_path)}-{params.key()}.obj"
    if out.is_file():
        return CollisionParts(out, _count_parts(out), True)
    coacd.set_log_level("error")
    parts: list[tuple[np.ndarray, np.ndarray]] = []
    for piece in mesh.split(only_watertight=False):
        hull = _hull_or_none(piece)
        if hull is None:  # a flat or degenerate sliver: nothing to collide with
            continue
        if _is_nearly_convex(piece, hull, params.convex_tol):
            parts.append((np.asarray(hull.vertices, dtype=float), np.asarray(hull.faces, dtype=int)))
            continue
        cmesh = coacd.Mesh(np.asarray(piece.vertices, dtype=float), np.asarray(piece.faces, dtype=int))
        result = coacd.run_coacd(cmesh, threshold=params.threshold, max_convex_hull=params.max_convex_hull,
                                 preprocess_resolution=params.preprocess_resolution,
                                 mcts_iterations=params.mcts_iterations, mcts_nodes=params.mcts_nodes,
                                 mcts_max_depth=params.mcts_max_depth, resolution=params.resolution,
                                 seed=params.seed)
        parts.extend((np.asarray(v, dtype=float), np.asarray(f, dtype=int)) for v, f in result if len(f) >= 4)
    if not parts:
        raise InstanceError(f"convex decomposition of {mesh_path} produced no parts")
    _write_parts(parts, out)
    return CollisionParts(out, len(parts), False)
