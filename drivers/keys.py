"""Key expressions of the wire protocol (DESIGN.md §5); all live under ``rbt/<robot>/``."""

from __future__ import annotations

from dataclasses import dataclass

HAND_SIDES = ("left", "right")
CAPTURE_PARTS = ("rgb", "depth", "info", "pose")


@dataclass(frozen=True)
class Keys:
    """Every key of one robot, e.g. ``Keys("dualarm").goal == "rbt/dualarm/motion/goal"``."""

    robot: str

    def __post_init__(self) -> None:
        if not self.robot or any(c in self.robot for c in "/*$?#"):
            raise ValueError(f"robot name {self.robot!r} must be a non-empty key chunk without / * $ ? #")

    @property
    def prefix(self) -> str:
        return f"rbt/{self.robot}"

    @property
    def joints(self) -> str:
        return f"{self.prefix}/state/joints"

    @property
    def goal(self) -> str:
        return f"{self.prefix}/motion/goal"

    @property
    def result(self) -> str:
        return f"{self.prefix}/motion/result"

    @property
    def cancel(self) -> str:
        return f"{self.prefix}/motion/cancel"

    def hand(self, side: str) -> str:
        if side not in HAND_SIDES:
            raise ValueError(f"hand side {side!r}; valid sides: {', '.join(HAND_SIDES)}")
        return f"{self.prefix}/hand/{side}/command"

    def capture(self, camera: str) -> str:
        return f"{self.prefix}/camera/{camera}/capture"

    def camera_part(self, camera: str, part: str) -> str:
        if part not in CAPTURE_PARTS:
            raise ValueError(f"capture part {part!r}; valid parts: {', '.join(CAPTURE_PARTS)}")
        return f"{self.prefix}/camera/{camera}/{part}"

    @property
    def estop(self) -> str:
        return f"{self.prefix}/safety/estop"

    @property
    def reset(self) -> str:
        return f"{self.prefix}/safety/reset"

    @property
    def safety_state(self) -> str:
        return f"{self.prefix}/safety/state"

    @property
    def alive_driver(self) -> str:
        return f"{self.prefix}/alive/driver"

    @property
    def alive_executive(self) -> str:
        return f"{self.prefix}/alive/executive"

    @property
    def sim_reset(self) -> str:
        return f"{self.prefix}/sim/reset"

    @property
    def sim_evaluate(self) -> str:
        return f"{self.prefix}/sim/evaluate"

    @property
    def bt_snapshot(self) -> str:
        return f"{self.prefix}/bt/snapshot"

    @property
    def bt_events(self) -> str:
        return f"{self.prefix}/bt/events"
