"""Bookkeeping of motion goals on the driver side: one active goal, finished goals kept for results.

Times are robot time [s]. A goal ends ``succeeded``, or ``aborted`` with an error code:
``cancelled``, ``preempted``, ``estop``, ``deadline``, ``executive_lost``, ``tracking``.
"""

from __future__ import annotations

import threading
import uuid
from collections import OrderedDict
from dataclasses import dataclass, replace
from typing import Any

ACTIVE, SUCCEEDED, ABORTED = "active", "succeeded", "aborted"
ERROR_CODES = ("cancelled", "preempted", "estop", "deadline", "executive_lost", "tracking", "unknown_goal")


@dataclass(frozen=True)
class Goal:
    """One accepted trajectory: ``start_s`` robot time it began, ``deadline_s`` when it is held."""

    goal_id: str
    joint_names: tuple[str, ...]
    start_s: float
    duration_s: float
    deadline_s: float
    status: str = ACTIVE
    error: str = ""
    message: str = ""
    end_s: float | None = None
    tracking_error_max: float | None = None

    def as_json(self) -> dict[str, Any]:
        return {"goal_id": self.goal_id, "status": self.status, "error": self.error, "message": self.message,
                "start_s": self.start_s, "end_s": self.end_s, "duration_s": self.duration_s,
                "tracking_error_max": self.tracking_error_max}


class GoalBook:
    """The active goal and the last ``keep`` finished ones (not thread-safe: the server's lock guards it)."""

    def __init__(self, keep: int = 256) -> None:
        self._goals: OrderedDict[str, Goal] = OrderedDict()
        self._keep = keep
        self._done: dict[str, threading.Event] = {}
        self.active_id: str | None = None

    def new(self, joint_names: tuple[str, ...], start_s: float, duration_s: float, margin_s: float) -> Goal:
        """Register a goal (the caller already preempted any active one)."""
        goal = Goal(uuid.uuid4().hex[:16], joint_names, start_s, duration_s, start_s + duration_s + margin_s)
        self._goals[goal.goal_id] = goal
        self._done[goal.goal_id] = threading.Event()
        self.active_id = goal.goal_id
        while len(self._goals) > self._keep:
            old, _ = self._goals.popitem(last=False)
            self._done.pop(old, None)
        return goal

    def done_event(self, goal_id: str) -> threading.Event | None:
        """Set once the goal has ended (wait on it without the server lock); None if unknown."""
        return self._done.get(goal_id)

    def get(self, goal_id: str) -> Goal | None:
        return self._goals.get(goal_id)

    @property
    def active(self) -> Goal | None:
        return None if self.active_id is None else self._goals.get(self.active_id)

    def finish(self, now_s: float, status: str, error: str = "", message: str = "",
               tracking_error_max: float | None = None, signal: bool = True) -> Goal | None:
        """End the active goal, if any, and return it; ``signal=False`` leaves its done event to the caller."""
        goal = self.active
        if goal is None:
            return None
        done = replace(goal, status=status, error=error, message=message, end_s=now_s,
                       tracking_error_max=tracking_error_max)
        self._goals[goal.goal_id] = done
        self.active_id = None
        if signal:
            self._done[goal.goal_id].set()
        return done
