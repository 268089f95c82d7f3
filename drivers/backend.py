"""The backend API that :class:`drivers.server.DriverServer` wraps.

A backend is the robot side: the PyBullet stand-in (``sim.backend.SimBackend``) or, later,
real hardware. The server calls it from one thread at a time (it holds a lock), so a
backend need not be thread-safe. Time is robot time; ``step`` advances it.

Optional (duck-typed, not part of the Protocol): ``scene_at_rest() -> bool``; while it returns
False the server steps as fast as possible even with no trajectory or hand command (e.g. a
dropped object still rolling); ``object_at_rest() -> bool``, which ends the lockstep clock's settle after a
command early (drivers/clock.py); and ``close()``, called when a served process ends.
"""

from __future__ import annotations

from typing import Any, Protocol

from core.robot_config import JointLimit
from core.trajectory import TrajectoryData
from drivers.types import HandResult, JointStateData, RgbdFrame


class Backend(Protocol):
    """What a robot (real or simulated) must offer the driver server."""

    def joint_names(self) -> tuple[str, ...]:
        """Every actuated joint (arms and hands)."""
        ...

    def joint_limits(self) -> dict[str, JointLimit]:
        """Position/velocity/acceleration/jerk limits per joint, enforced on every goal."""
        ...

    def time_s(self) -> float:
        """Current robot time [s]."""
        ...

    def step(self, dt_s: float) -> None:
        """Advance robot time by ``dt_s`` [s], tracking the active trajectory and hand commands."""
        ...

    def joint_state(self) -> JointStateData:
        """Measured state of every joint at the current robot time."""
        ...

    def start_trajectory(self, trajectory: TrajectoryData) -> None:
        """Begin tracking ``trajectory`` from the current robot time (replaces any active one)."""
        ...

    def trajectory_done(self) -> bool:
        """True when no trajectory is active (finished, held or none started)."""
        ...

    def tracking_error(self) -> dict[str, float]:
        """|commanded - measured| per joint of the last trajectory [rad] (for success checks)."""
        ...

    def hold(self) -> None:
        """Stop any trajectory now and hold the current positions (e-stop, cancel, deadline)."""
        ...

    def command_hand(self, side: str, positions: dict[str, float], max_efforts: dict[str, float]) -> None:
        """Drive hand joints of ``side`` ('left'|'right') toward ``positions`` under ``max_efforts`` [N m]."""
        ...

    def hand_settled(self, side: str) -> HandResult | None:
        """The hand's final state once its fingers stopped moving (reached or stalled), else None."""
        ...

    def capture(self, camera: str) -> RgbdFrame:
        """Render/grab one registered RGB-D frame of ``camera``."""
        ...

    def reset_scene(self, spec: dict[str, Any]) -> dict[str, Any]:
        """Sim only: reset the scene ``{category, instance, yaw_deg, seed}``; returns what was loaded."""
        ...

    def evaluate(self) -> dict[str, Any]:
        """Sim only: ground-truth evaluation of DESIGN.md §4 (never fed to the pipeline)."""
        ...
