"""Scene specs ``{category, instance, yaw_deg, seed}``: resolving the instance and the lying pose.

Placement convention (yaw_deg = 0, the paper's "bottle perpendicular to the robot torso"):
the object lies on its flank with its body axis (object z) along world +x, pointing away
from the robot, and object y pointing up (world +z), so object x (the spray nozzle / the
can's spout) points to world +y (the left arm's side). ``yaw_deg`` turns the object about
world z (positive = counter-clockwise seen from above). The object's bounding-box centre is
placed at ``PLACE_XY`` in front of the left arm, plus seeded noise, just above the table.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from core.errors import InvalidInput
from core.objects.instance import CATEGORIES

REPO_ROOT = Path(__file__).resolve().parents[1]
CATEGORIES_DIR = REPO_ROOT / "config" / "categories"
PLACE_XY = (0.50, 0.10)
PLACE_NOISE_M = 0.01
YAW_NOISE_DEG = 2.0
DROP_CLEARANCE_M = 0.003
_SPEC_KEYS = {"category", "instance", "yaw_deg", "seed"}


@dataclass(frozen=True)
class SceneSpec:
    """A validated scene: instance folder, yaw [deg], seed."""

    category: str
    instance_dir: Path
    yaw_deg: float
    seed: int


NAMED_SPLITS = ("test", "validation")  # the splits whose instances a scene may name (test names first)


def resolve_instance(category: str, instance: str | Path) -> Path:
    """The instance folder: a path to a folder, or the name of a test or validation instance of ``category``.

    Names resolve to ``config/categories/<category>/instances/{test,validation}/<name>/``.
    """
    path = Path(instance)
    if path.is_dir():
        return path
    known: list[str] = []
    for split in NAMED_SPLITS:
        folder = CATEGORIES_DIR / category / "instances" / split
        if (folder / str(instance)).is_dir():
            return folder / str(instance)
        known += sorted(p.name for p in folder.iterdir() if p.is_dir()) if folder.is_dir() else []
    raise InvalidInput(f"instance {str(instance)!r} is neither a folder nor a test or validation instance of "
                       f"{category!r}; known: {', '.join(known) or 'none'}")


def parse_spec(spec: dict[str, Any]) -> SceneSpec:
    """Validate a scene spec dict (unknown keys and bad values raise InvalidInput)."""
    if not isinstance(spec, dict):
        raise InvalidInput(f"scene spec must be a mapping with keys {sorted(_SPEC_KEYS)}")
    unknown = set(spec) - _SPEC_KEYS
    if unknown:
        raise InvalidInput(f"scene spec: unknown key(s) {sorted(unknown)}; valid keys: {sorted(_SPEC_KEYS)}")
    if "instance" not in spec:
        raise InvalidInput("scene spec: missing key 'instance'")
    category = str(spec.get("category", "spray_bottle"))
    if category not in CATEGORIES:
        raise InvalidInput(f"scene spec: unknown category {category!r}; valid categories: {', '.join(CATEGORIES)}")
    try:
        yaw = float(spec.get("yaw_deg", 0.0))
        seed = int(spec.get("seed", 0))
    except (TypeError, ValueError) as e:
        raise InvalidInput(f"scene spec: yaw_deg must be a number and seed an integer ({e})") from e
    if not np.isfinite(yaw):
        raise InvalidInput(f"scene spec: yaw_deg must be finite, got {yaw}")
    return SceneSpec(category, resolve_instance(category, spec["instance"]), yaw, seed)


def lying_pose(vertices_object: np.ndarray, yaw_deg: float, table_top_z: float,
               rng: np.random.Generator) -> np.ndarray:
    """T_world_object of an object lying on its flank (module docstring), bbox centre at PLACE_XY.

    Args:
        vertices_object: (N, 3) mesh vertices in the object frame [m].
        yaw_deg: yaw about world z [deg]; seeded noise of YAW_NOISE_DEG is added.
        table_top_z: table surface height [m].
        rng: placement noise source.
    """
    yaw = np.radians(yaw_deg + rng.normal(0.0, YAW_NOISE_DEG))
    # columns: object x, y, z in the world at yaw 0
    R_lie = np.array([[0.0, 0.0, 1.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]])
    c, s = np.cos(yaw), np.sin(yaw)
    R = np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]]) @ R_lie
    world = vertices_object @ R.T
    centre = 0.5 * (world.min(axis=0) + world.max(axis=0))
    xy = np.asarray(PLACE_XY) + rng.normal(0.0, PLACE_NOISE_M, size=2)
    T = np.eye(4)
    T[:3, :3] = R
    T[:3, 3] = [xy[0] - centre[0], xy[1] - centre[1], table_top_z + DROP_CLEARANCE_M - world[:, 2].min()]
    return T
