"""Parameters of :class:`drivers.server.DriverServer` (robot time unless a name says wall)."""

from __future__ import annotations

import math
from dataclasses import dataclass, field

from core.loader import check_ranges
from drivers.clock import FAST, check_clock
from drivers.safety import SafetyParams


@dataclass(frozen=True)
class ServerParams:
    """How the driver steps, publishes and guards the backend.

    dt_s: robot time per backend step [s] while something moves.
    idle_dt_s: robot time per step while nothing moves [s] (fewer wake-ups of an idle server).
    state_period_s: joint states are published every this much robot time [s] (0.01 = 100 Hz).
    idle_rtf: real-time factor while nothing moves (1.0 = real time, so an idle server sleeps).
    busy_rtf: real-time factor while a trajectory runs, a hand moves or the scene is not at rest;
        None = as fast as the backend steps.
    deadline_margin_s: a goal still running this long after its duration is held and aborted.
    hand_timeout_s: a hand command that has not settled after this long is answered unsettled.
    tracking_tol: largest |commanded - measured| [rad] at a goal's end for it to succeed.
    safety_period_s: wall period of the safety/state heartbeat [s].
    shm: send images through zenoh shared memory (falls back to plain bytes when unavailable).
    shm_pool_bytes: size of the shared-memory pool [bytes].
    clock: ``lockstep``, ``realtime`` or ``fast`` (drivers/clock.py). ``lockstep`` steps only while the robot
        has something to do and then for a bounded settle (``settle_max_s``), flat out (or at ``busy_rtf``), and
        holds robot time still otherwise; ``realtime`` steps at 1x wall clock throughout (``busy_rtf`` and
        ``idle_rtf`` are 1); ``fast`` steps at ``busy_rtf`` while something moves and at ``idle_rtf`` otherwise.
    settle_max_s: under ``lockstep``, robot time the scene is stepped after the last trajectory or hand command
        ended, until the backend's ``scene_at_rest()`` (when it has one) or this bound [s]; the goal's result and
        the hand's reply are sent once it is over.
    credentials_file: a ``user:password`` dictionary (drivers/access.py); set, the router admits only
        those users and applies ``config/zenoh/access_control.json5``; None = open router (default).
    """

    dt_s: float = 0.002
    idle_dt_s: float = 0.01
    state_period_s: float = 0.01
    idle_rtf: float = 1.0
    busy_rtf: float | None = None
    deadline_margin_s: float = 1.0
    hand_timeout_s: float = 5.0
    tracking_tol: float = 0.1
    safety_period_s: float = 0.5
    shm: bool = True
    shm_pool_bytes: int = 48 * 1024 * 1024
    safety: SafetyParams = field(default_factory=SafetyParams)
    credentials_file: str | None = None
    clock: str = FAST
    settle_max_s: float = 1.0

    def __post_init__(self) -> None:
        check_ranges(self, error=ValueError, positive=("dt_s", "idle_dt_s", "state_period_s", "idle_rtf",
                                                       "deadline_margin_s", "hand_timeout_s", "tracking_tol",
                                                       "safety_period_s"))
        if self.busy_rtf is not None and not (math.isfinite(self.busy_rtf) and self.busy_rtf > 0.0):
            raise ValueError(f"ServerParams.busy_rtf must be None or > 0, got {self.busy_rtf}")
        try:
            check_clock(self.clock)
        except ValueError as e:
            raise ValueError(f"ServerParams.clock: {e}") from None
        if not (math.isfinite(self.settle_max_s) and self.settle_max_s >= 0.0):
            raise ValueError(f"ServerParams.settle_max_s must be finite and >= 0, got {self.settle_max_s}")
        if self.shm_pool_bytes < 1 << 20:
            raise ValueError(f"ServerParams.shm_pool_bytes must be >= 1 MiB, got {self.shm_pool_bytes}")
