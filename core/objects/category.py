"""Category configuration: canonical model, functional grasp, gripper widths, size prior.

``config/categories/<name>/category.yaml`` (runtime path: numpy, yaml, trimesh only)::

    category: spray_bottle
    canonical: canonical                # folder (relative to the category folder) of the canonical instance
    functional_grasp:
      frame: right_palm_center          # the right-hand frame the pose is given for
      xyz: [x, y, z]                    # T_object_palm translation [m], object frame
      quat_xyzw: [x, y, z, w]           # T_object_palm rotation
      pregrasp_offset_m: [x, y, z]      # pregrasp = T_object_palm @ translate(offset) (palm frame)
      joints: [11 right_hand joints]    # order of the two configurations below
      open: [...]                       # pregrasp finger positions [rad]
      closed: [...]                     # functional grasp finger targets [rad] (fingers stall on contact)
      max_effort_nm: [...]              # per joint
      hold_joints: [...]                # optional: joints that must stop short of ``closed`` for the grasp to hold
    demo_instance: white                # optional: the test instance ``regrasp demo`` shows without --instance
    supportive_gripper: {width_min_m: a, width_max_m: b}   # object widths the left gripper may close on
    success: {frame: right_index_tip, tolerance_m: 0.015}  # functional success: this robot frame that near f
    perception: {extent_min_m: [l, m, s], extent_max_m: [l, m, s]}  # sorted extents of the object [m]
    provenance: {command: ..., seed: ..., instances: [...], parts: {...}}  # optional: core.objects.provenance
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from core.errors import ConfigError, InvalidInput
from core.loader import check_keys, read_yaml
from core.objects.instance import CATEGORIES, Instance, load_instance
from core.objects.provenance import Provenance, parse_provenance
from core.objects.splits import SPLITS

CATEGORIES_ROOT = Path(__file__).resolve().parents[2] / "config" / "categories"
_TOP = {"category", "canonical", "functional_grasp", "supportive_gripper", "success", "perception"}
_TOP_OPTIONAL = {"provenance", "demo_instance"}
_GRASP = {"frame", "xyz", "quat_xyzw", "pregrasp_offset_m", "joints", "open", "closed", "max_effort_nm"}
_GRASP_OPTIONAL = {"hold_joints"}
_GRIPPER = {"width_min_m", "width_max_m"}
_PERCEPTION = {"extent_min_m", "extent_max_m"}
_SUCCESS = {"frame", "tolerance_m"}


@dataclass(frozen=True)
class FunctionalGrasp:
    """The right hand's functional grasp of the canonical model, in the object frame."""

    frame: str
    T_object_palm: np.ndarray  # (4, 4)
    pregrasp_offset_m: np.ndarray  # (3,) in the palm frame
    joints: tuple[str, ...]
    open_positions: np.ndarray  # (n,) [rad]
    closed_positions: np.ndarray  # (n,) [rad]
    max_effort_nm: np.ndarray  # (n,) [N m]
    hold_joints: tuple[str, ...] = ()  # must stop short of their closed targets (on the object) for a hold

    def T_object_pregrasp(self) -> np.ndarray:
        """The pregrasp pose of the palm frame in the object frame (4x4)."""
        T = np.eye(4)
        T[:3, 3] = self.pregrasp_offset_m
        return self.T_object_palm @ T

    def open_map(self) -> dict[str, float]:
        """Pregrasp finger positions by joint name [rad]."""
        return {j: float(v) for j, v in zip(self.joints, self.open_positions, strict=True)}

    def closed_map(self) -> dict[str, float]:
        """Closed finger targets by joint name [rad]."""
        return {j: float(v) for j, v in zip(self.joints, self.closed_positions, strict=True)}

    def effort_map(self) -> dict[str, float]:
        """Maximum finger efforts by joint name [N m]."""
        return {j: float(v) for j, v in zip(self.joints, self.max_effort_nm, strict=True)}


@dataclass(frozen=True)
class CategoryConfig:
    """One object category as loaded from ``category.yaml``."""

    name: str
    folder: Path
    canonical_folder: Path
    grasp: FunctionalGrasp
    gripper_width_min_m: float
    gripper_width_max_m: float
    extent_min_m: np.ndarray  # (3,) sorted descending
    extent_max_m: np.ndarray  # (3,) sorted descending
    success_frame: str  # the robot frame (a key of robot.yaml's frames) judged against the functional point
    success_tolerance_m: float  # functional success: that frame within this of the functional point [m]
    provenance: Provenance | None = None  # the instances the file was computed from
    demo_instance: str | None = None  # the test instance `regrasp demo|sim` shows without --instance

    def default_instance(self) -> str:
        """The instance ``regrasp demo`` and ``regrasp sim`` load without ``--instance``: ``demo_instance``, else
        the first test instance by name."""
        if self.demo_instance:
            return self.demo_instance
        tests = self.instance_folders("test")
        if not tests:
            raise ConfigError(f"{self.folder / 'category.yaml'}: no demo_instance and no test instances to show")
        return tests[0].name

    def canonical(self) -> Instance:
        """The canonical instance (mesh checked)."""
        return load_instance(self.canonical_folder)

    def T_object_palm(self) -> np.ndarray:
        """The functional grasp pose of ``right_palm_center`` in the object frame (4x4 copy)."""
        return self.grasp.T_object_palm.copy()

    def T_object_pregrasp(self) -> np.ndarray:
        """The functional pregrasp pose of ``right_palm_center`` in the object frame (4x4)."""
        return self.grasp.T_object_pregrasp()

    def instance_folders(self, split: str) -> list[Path]:
        """The committed instance folders of ``split`` (one of ``SPLITS``: train, validation, test), sorted by name."""
        if split not in SPLITS:
            raise InvalidInput(f"unknown split {split!r}; valid splits: {', '.join(SPLITS)}")
        root = self.folder / "instances" / split
        return sorted(p for p in root.iterdir() if p.is_dir()) if root.is_dir() else []


def pose_from_xyz_quat(xyz: np.ndarray, quat_xyzw: np.ndarray) -> np.ndarray:
    """4x4 pose from a translation [m] and a unit quaternion [x, y, z, w]."""
    x, y, z, w = np.asarray(quat_xyzw, dtype=float) / np.linalg.norm(quat_xyzw)
    T = np.eye(4)
    T[:3, :3] = [[1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
                 [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
                 [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)]]
    T[:3, 3] = xyz
    return T


def _array(where: str, value: Any, n: int) -> np.ndarray:
    try:
        arr = np.asarray(value, dtype=float).reshape(n)
    except (TypeError, ValueError) as e:
        raise ConfigError(f"{where}: expected {n} numbers, got {value!r}") from e
    if not np.all(np.isfinite(arr)):
        raise ConfigError(f"{where}: non-finite values {value!r}")
    return arr


def _grasp(where: str, data: Any) -> FunctionalGrasp:
    g = check_keys(where, data, _GRASP, _GRASP_OPTIONAL)
    joints = tuple(str(j) for j in g["joints"] or ())
    n = len(joints)
    if n == 0:
        raise ConfigError(f"{where}.joints: expected the right_hand joint names")
    hold = tuple(str(j) for j in g.get("hold_joints") or ())
    if set(hold) - set(joints):
        raise ConfigError(f"{where}.hold_joints: {sorted(set(hold) - set(joints))} not among its joints")
    quat = _array(f"{where}.quat_xyzw", g["quat_xyzw"], 4)
    if abs(float(np.linalg.norm(quat)) - 1.0) > 1e-3:
        raise ConfigError(f"{where}.quat_xyzw: not a unit quaternion (norm {np.linalg.norm(quat):.4f})")
    return FunctionalGrasp(
        frame=str(g["frame"]),
        T_object_palm=pose_from_xyz_quat(_array(f"{where}.xyz", g["xyz"], 3), quat),
        pregrasp_offset_m=_array(f"{where}.pregrasp_offset_m", g["pregrasp_offset_m"], 3),
        joints=joints,
        open_positions=_array(f"{where}.open", g["open"], n),
        closed_positions=_array(f"{where}.closed", g["closed"], n),
        max_effort_nm=_array(f"{where}.max_effort_nm", g["max_effort_nm"], n),
        hold_joints=hold,
    )


def load_category(name: str, root: str | Path | None = None) -> CategoryConfig:
    """Load ``<root>/<name>/category.yaml`` (root defaults to ``config/categories``).

    Raises:
        InvalidInput: unknown category name (the message lists the valid ones).
        ConfigError: missing or malformed file, unknown or missing keys, bad numbers.
    """
    if name not in CATEGORIES:
        raise InvalidInput(f"unknown category {name!r}; valid categories: {', '.join(CATEGORIES)}")
    folder = Path(root) / name if root is not None else CATEGORIES_ROOT / name
    path = folder / "category.yaml"
    if not path.is_file():
        raise ConfigError(f"category config not found: {path}")
    data = read_yaml(path, "category config")
    data = check_keys(str(path), data, _TOP, _TOP_OPTIONAL)
    if data["category"] != name:
        raise ConfigError(f"{path}: category is {data['category']!r}, expected {name!r}")
    gripper = check_keys(f"{path}: supportive_gripper", data["supportive_gripper"], _GRIPPER)
    perception = check_keys(f"{path}: perception", data["perception"], _PERCEPTION)
    w_min, w_max = float(gripper["width_min_m"]), float(gripper["width_max_m"])
    if not 0.0 <= w_min < w_max:
        raise ConfigError(f"{path}: supportive_gripper needs 0 <= width_min_m < width_max_m, got {w_min}, {w_max}")
    e_min = _array(f"{path}: perception.extent_min_m", perception["extent_min_m"], 3)
    e_max = _array(f"{path}: perception.extent_max_m", perception["extent_max_m"], 3)
    if np.any(e_min > e_max):
        raise ConfigError(f"{path}: perception.extent_min_m exceeds extent_max_m")
    success = check_keys(f"{path}: success", data["success"], _SUCCESS)
    try:
        tolerance = float(success["tolerance_m"])
    except (TypeError, ValueError):
        tolerance = float("nan")
    if not isinstance(success["frame"], str) or not success["frame"] or not tolerance > 0.0:
        raise ConfigError(f"{path}: success needs a robot frame name and tolerance_m > 0, got {success}")
    canonical = folder / str(data["canonical"])
    if not canonical.is_dir():
        raise ConfigError(f"{path}: canonical folder not found: {canonical}")
    return CategoryConfig(
        name=name, folder=folder, canonical_folder=canonical,
        grasp=_grasp(f"{path}: functional_grasp", data["functional_grasp"]),
        gripper_width_min_m=w_min, gripper_width_max_m=w_max, extent_min_m=e_min, extent_max_m=e_max,
        success_frame=success["frame"], success_tolerance_m=tolerance,
        demo_instance=str(data["demo_instance"]) if data.get("demo_instance") else None,
        provenance=(parse_provenance(f"{path}: provenance", data["provenance"])
                    if data.get("provenance") is not None else None),
    )
