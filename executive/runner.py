"""The tick loop: ticks a tree at a fixed rate, halts it safely, and collects the run result.

Heavy work runs in the context's worker pool (the leaves submit it), so a tick stays short.
Halting stops the tree with INVALID (leaves cancel their motions) and asks the driver to
hold the arms. An unexpected exception in a tick becomes an ``internal_error`` record.
"""

from __future__ import annotations

import time
import traceback
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import Any

import py_trees
from py_trees.common import Status

from core.failures import FailureRecord
from core.tree_config import TreeConfig
from skills.base import keys
from skills.base.context import SkillContext

TickHook = Callable[[py_trees.trees.BehaviourTree], None]


@dataclass
class RunOutcome:
    """What a finished run leaves: the root status, the last failure record and the timings."""

    status: Status
    failure: FailureRecord | None
    stages: dict[str, dict[str, float]]
    components: dict[str, float]
    coverage: dict[str, int]
    ticks: int
    wall_s: float
    failures: list[FailureRecord] = field(default_factory=list)


def reset_blackboard(cfg: TreeConfig) -> None:
    """Fresh blackboard for a run: empty results, initial knobs."""
    py_trees.blackboard.Blackboard.clear()
    storage = py_trees.blackboard.Blackboard
    for key in keys.ALL_KEYS:
        storage.set(f"/{key}", None)
    storage.set(f"/{keys.FAILURES}", [])
    storage.set(f"/{keys.TIMINGS}", {})
    storage.set(f"/{keys.STAGES}", {})
    storage.set(f"/{keys.COVERAGE}", {})
    storage.set(f"/{keys.PARAMS}", {"n_cameras": cfg.n_cameras, "view_index": 0})


def _get(key: str) -> Any:
    try:
        return py_trees.blackboard.Blackboard.get(f"/{key}")
    except KeyError:
        return None


class Runner:
    """Ticks ``root`` at ``cfg.tick_hz`` until it ends, the timeout passes, or it is halted.

    Args:
        root: the task tree.
        context: shared resources handed to every leaf's ``setup``.
        cfg: tree configuration (tick rate, timeout).
        on_tick: hooks called after every tick (monitoring, run record).
    """

    def __init__(self, root: py_trees.behaviour.Behaviour, context: SkillContext, cfg: TreeConfig,
                 on_tick: Sequence[TickHook] | None = None) -> None:
        self.tree = py_trees.trees.BehaviourTree(root)
        self.context = context
        self.cfg = cfg
        self.on_tick = list(on_tick or [])
        self._halt_reason: FailureRecord | None = None

    def setup(self, timeout_s: float = 30.0) -> None:
        reset_blackboard(self.cfg)
        self.tree.setup(timeout=timeout_s, context=self.context)

    def request_halt(self, record: FailureRecord) -> None:
        """Ask the loop to halt at its next tick (thread-safe: sets a field)."""
        self._halt_reason = record

    def halt(self) -> None:
        """Stop every running node (their motions are cancelled) and hold the arms."""
        self.tree.root.stop(Status.INVALID)
        client = self.context.client
        if client is not None:
            try:
                client.cancel()
            except Exception:  # the driver may be gone: nothing more to do
                pass

    def run(self) -> RunOutcome:
        period = 1.0 / self.cfg.tick_hz
        t0 = time.perf_counter()
        ticks = 0
        status = Status.RUNNING
        while True:
            tick_start = time.perf_counter()
            if self._halt_reason is not None:
                self._fail_with(self._halt_reason)
                status = Status.FAILURE
                break
            try:
                self.tree.tick()
                status = self.tree.root.status
            except Exception as e:
                self._fail_with(FailureRecord("internal_error", "executive", 1, f"{type(e).__name__}: {e}",
                                              {"traceback": traceback.format_exc(limit=8)}))
                status = Status.FAILURE
                break
            ticks += 1
            for hook in self.on_tick:
                try:
                    hook(self.tree)
                except Exception:  # a broken monitor must not stop the robot's task
                    pass
            if status in (Status.SUCCESS, Status.FAILURE):
                break
            if time.perf_counter() - t0 > self.cfg.timeout_s:
                self._fail_with(FailureRecord("internal_error", "executive", 1,
                                              f"run exceeded timeout_s={self.cfg.timeout_s}"))
                status = Status.FAILURE
                break
            time.sleep(max(0.0, period - (time.perf_counter() - tick_start)))
        for hook in self.on_tick:
            try:
                hook(self.tree)
            except Exception:
                pass
        return RunOutcome(
            status=status,
            failure=_get(keys.FAILURE) if status != Status.SUCCESS else None,
            stages=dict(_get(keys.STAGES) or {}),
            components=dict(_get(keys.TIMINGS) or {}),
            coverage=dict(_get(keys.COVERAGE) or {}),
            ticks=ticks,
            wall_s=time.perf_counter() - t0,
            failures=list(_get(keys.FAILURES) or []),
        )

    def _fail_with(self, record: FailureRecord) -> None:
        self.halt()
        py_trees.blackboard.Blackboard.set(f"/{keys.FAILURE}", record)
        history = list(_get(keys.FAILURES) or [])
        history.append(record)
        py_trees.blackboard.Blackboard.set(f"/{keys.FAILURES}", history)
