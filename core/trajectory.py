"""The one joint trajectory type: what motion timing produces, the driver protocol carries and a backend runs."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class TrajectoryData:
    """A joint trajectory over any subset of joints; all named joints move synchronised.

    times_s: (N,) strictly increasing, time from start of each point; positions: (N, J);
    velocities / accelerations: (N, J) or None (then the backend interpolates linearly).
    """

    joint_names: tuple[str, ...]
    times_s: np.ndarray
    positions: np.ndarray
    velocities: np.ndarray | None = None
    accelerations: np.ndarray | None = None

    @property
    def duration_s(self) -> float:
        return float(self.times_s[-1]) if len(self.times_s) else 0.0
