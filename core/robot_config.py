"""``config/robot.yaml`` loaded into frozen dataclasses (pure YAML, no pinocchio).

Position limits come from the URDF (single source of truth); velocity, acceleration and
jerk limits come from ``robot.yaml`` per joint group.
"""

from __future__ import annotations

import xml.etree.ElementTree as ET
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from core.errors import ConfigError
from core.loader import check_keys, read_yaml

CONFIG_DIR = Path(__file__).resolve().parents[1] / "config"
DEFAULT_ROBOT_YAML = CONFIG_DIR / "robot.yaml"
GROUPS = ("left_arm", "right_arm", "left_hand", "right_hand")
_TOP_KEYS = {"name", "urdf", "groups", "limits", "frames", "camera", "home", "table", "hands"}
_HAND_PRESETS = {"open", "closed", "max_effort_nm"}
_FRAME_KEYS = {"base", "left_ee", "right_ee", "right_index_tip", "right_palm_center",
               "left_flange", "right_flange", "camera"}
_CAMERA_KEYS = {"name", "width", "height", "hfov_deg", "vfov_deg", "near_m", "far_m"}
_LIMIT_KEYS = {"velocity", "acceleration", "jerk"}


@dataclass(frozen=True)
class JointLimit:
    """Limits of one joint. Units: rad, rad/s, rad/s^2, rad/s^3."""

    lower: float
    upper: float
    velocity: float
    acceleration: float
    jerk: float


@dataclass(frozen=True)
class CameraConfig:
    """Head RGB-D camera; depth is registered to colour. Angles in degrees, distances in m."""

    name: str
    width: int
    height: int
    hfov_deg: float
    vfov_deg: float
    near_m: float
    far_m: float

    def intrinsics(self) -> Any:
        """Pinhole matrix K (3x3) for the image size and field of view."""
        import numpy as np

        fx = (self.width / 2.0) / np.tan(np.radians(self.hfov_deg) / 2.0)
        fy = (self.height / 2.0) / np.tan(np.radians(self.vfov_deg) / 2.0)
        return np.array([[fx, 0.0, (self.width - 1) / 2.0], [0.0, fy, (self.height - 1) / 2.0],
                         [0.0, 0.0, 1.0]])


@dataclass(frozen=True)
class TableConfig:
    """Axis-aligned table box in the world frame [m]."""

    center_xyz: tuple[float, float, float]
    size_xyz: tuple[float, float, float]

    @property
    def top_z(self) -> float:
        return self.center_xyz[2] + self.size_xyz[2] / 2.0


@dataclass(frozen=True)
class RobotConfig:
    """Everything about the robot that the runtime and the stand-in must agree on."""

    name: str
    urdf_path: Path
    groups: dict[str, tuple[str, ...]]
    limits: dict[str, JointLimit]
    frames: dict[str, str]
    camera: CameraConfig
    home: dict[str, float]
    table: TableConfig
    hands: dict[str, dict[str, dict[str, float]]] = field(default_factory=dict)

    def hand_preset(self, side: str, preset: str) -> dict[str, float]:
        """Named hand configuration ``open``/``closed``/``max_effort_nm`` of ``side`` by joint name."""
        try:
            return dict(self.hands[side][preset])
        except KeyError as e:
            raise ConfigError(f"robot.yaml hands.{side}.{preset} is not defined") from e

    @property
    def joint_names(self) -> tuple[str, ...]:
        """All actuated joints, in group order left_arm, right_arm, left_hand, right_hand."""
        return tuple(j for g in GROUPS for j in self.groups[g])

    def group_of(self, joint: str) -> str:
        for g, joints in self.groups.items():
            if joint in joints:
                return g
        raise ConfigError(f"unknown joint {joint!r}; valid joints: {', '.join(self.joint_names)}")


def urdf_joint_limits(urdf_path: Path) -> dict[str, tuple[float, float, float]]:
    """Revolute/prismatic joints of a URDF: name -> (lower, upper, velocity)."""
    try:
        root = ET.parse(urdf_path).getroot()
    except (OSError, ET.ParseError) as e:
        raise ConfigError(f"cannot read URDF {urdf_path}: {e}") from e
    out: dict[str, tuple[float, float, float]] = {}
    for joint in root.iter("joint"):
        if joint.get("type") in ("revolute", "prismatic"):
            lim = joint.find("limit")
            if lim is None:
                raise ConfigError(f"URDF joint {joint.get('name')!r} has no <limit>")
            out[str(joint.get("name"))] = (float(lim.get("lower", 0)), float(lim.get("upper", 0)),
                                           float(lim.get("velocity", 0)))
    return out


def load_robot_config(path: str | Path | None = None) -> RobotConfig:
    """Load and validate ``robot.yaml``.

    Args:
        path: file to load; default ``config/robot.yaml`` of this checkout.

    Raises:
        ConfigError: missing file, malformed YAML, unknown/missing keys, joints absent from
            the URDF, or velocity limits looser than the URDF's.
    """
    path = Path(path) if path is not None else DEFAULT_ROBOT_YAML
    data = read_yaml(path, "robot config")
    check_keys(str(path), data, _TOP_KEYS - {"hands"}, {"hands"})
    check_keys("groups", data["groups"], set(GROUPS))
    check_keys("limits", data["limits"], set(GROUPS))
    check_keys("frames", data["frames"], _FRAME_KEYS)
    check_keys("camera", data["camera"], _CAMERA_KEYS)
    check_keys("home", data["home"], set(GROUPS))
    check_keys("table", data["table"], {"center_xyz", "size_xyz"})
    urdf_path = (path.parent / data["urdf"]).resolve()
    urdf = urdf_joint_limits(urdf_path)
    groups = {g: tuple(str(j) for j in data["groups"][g]) for g in GROUPS}
    limits: dict[str, JointLimit] = {}
    home: dict[str, float] = {}
    for g in GROUPS:
        check_keys(f"limits.{g}", data["limits"][g], _LIMIT_KEYS)
        lim = data["limits"][g]
        if len(data["home"][g]) != len(groups[g]):
            raise ConfigError(f"home.{g}: {len(data['home'][g])} values for {len(groups[g])} joints")
        for j, q0 in zip(groups[g], data["home"][g], strict=True):
            if j not in urdf:
                raise ConfigError(f"groups.{g}: joint {j!r} is not in {urdf_path.name}; "
                                  f"valid joints: {', '.join(sorted(urdf))}")
            lower, upper, vmax = urdf[j]
            if float(lim["velocity"]) > vmax + 1e-9:
                raise ConfigError(f"limits.{g}.velocity {lim['velocity']} exceeds the URDF limit {vmax} of {j}")
            if not lower <= float(q0) <= upper:
                raise ConfigError(f"home.{g}: {j} = {q0} outside [{lower}, {upper}]")
            limits[j] = JointLimit(lower, upper, float(lim["velocity"]), float(lim["acceleration"]),
                                   float(lim["jerk"]))
            home[j] = float(q0)
    hands: dict[str, dict[str, dict[str, float]]] = {}
    for side, presets in (data.get("hands") or {}).items():
        if side not in ("left", "right"):
            raise ConfigError(f"hands: unknown side {side!r}; valid sides: left, right")
        check_keys(f"hands.{side}", presets, set(), _HAND_PRESETS)
        joints = groups[f"{side}_hand"]
        hands[side] = {}
        for preset, values in presets.items():
            if len(values) != len(joints):
                raise ConfigError(f"hands.{side}.{preset}: {len(values)} values for {len(joints)} joints")
            hands[side][preset] = {j: float(v) for j, v in zip(joints, values, strict=True)}
    cam = data["camera"]
    table = data["table"]
    return RobotConfig(
        name=str(data["name"]),
        urdf_path=urdf_path,
        groups=groups,
        limits=limits,
        frames={k: str(v) for k, v in data["frames"].items()},
        camera=CameraConfig(str(cam["name"]), int(cam["width"]), int(cam["height"]), float(cam["hfov_deg"]),
                            float(cam["vfov_deg"]), float(cam["near_m"]), float(cam["far_m"])),
        home=home,
        table=TableConfig(tuple(float(v) for v in table["center_xyz"]),  # type: ignore[arg-type]
                          tuple(float(v) for v in table["size_xyz"])),  # type: ignore[arg-type]
        hands=hands,
    )
