"""Plain data that crosses the driver boundary (numpy only, no zenoh).

Shared by the backend (robot side), the wire codec and the client (executive side).
Times are seconds of robot time; positions rad (or m for prismatic joints).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np


@dataclass(frozen=True)
class JointStateData:
    """Joint state of any subset of joints. Arrays are (J,)."""

    names: tuple[str, ...]
    position: np.ndarray
    velocity: np.ndarray
    effort: np.ndarray
    stamp_s: float

    def as_dict(self) -> dict[str, float]:
        return {n: float(p) for n, p in zip(self.names, self.position, strict=True)}




@dataclass(frozen=True)
class RgbdFrame:
    """One registered RGB-D capture.

    rgb: (H, W, 3) uint8; depth: (H, W) float32 in m along the optical z, 0 or NaN = missing;
    K: (3, 3) pinhole intrinsics; T_world_camera: (4, 4) optical frame (z forward, x right,
    y down) in the world; stamp_s: robot time of the capture (shared by all four parts).
    """

    rgb: np.ndarray
    depth: np.ndarray
    K: np.ndarray
    T_world_camera: np.ndarray
    stamp_s: float
    camera: str = "head"


@dataclass(frozen=True)
class HandResult:
    """Final state of a hand command: settled positions and efforts, and which joints stalled."""

    state: JointStateData
    stalled: tuple[str, ...] = field(default_factory=tuple)
    settled: bool = True
