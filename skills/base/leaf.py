"""The base of every regrasp leaf: work runs in a worker pool, ``update()`` only polls.

Lifecycle (py_trees):
- ``__init__``: no I/O.
- ``setup(context=...)``: receives the :class:`SkillContext` (driver client, worker pool,
  models, configs, rng).
- ``initialise()``: reads its inputs from the blackboard (tick thread) and submits
  ``work(inputs, cancel)`` to the pool.
- ``update()``: RUNNING while the work runs; then writes outputs or a failure record.
- ``terminate(INVALID)``: sets the cancel event (the work stops motions it started).

``work`` returns :class:`Done` or :class:`Failed`; driver errors become their causes (a lost driver
``driver_lost``, a silent or garbling one ``driver_timeout``, e-stop ``estop``, a refused goal
``motion_execution_failed``); an unexpected exception becomes an ``internal_error`` failure record,
never a crash.
"""

from __future__ import annotations

import threading
import time
import traceback
from concurrent.futures import Future
from dataclasses import dataclass, field
from typing import Any

import py_trees
from py_trees.common import Access, Status

from core.failures import Cause, FailureRecord
from drivers.errors import DecodeError, DriverLost, DriverTimeout, EStopActive, GoalRejected
from skills.base import keys
from skills.base.context import SkillContext


@dataclass(frozen=True)
class Done:
    """Successful work: blackboard writes and the paper component timings it measured [s]."""

    outputs: dict[str, Any] = field(default_factory=dict)
    components: dict[str, float] = field(default_factory=dict)
    feedback: str = ""


@dataclass(frozen=True)
class Failed:
    """Expected failure: a cause of DESIGN.md §6 with a message and evidence."""

    cause: Cause
    message: str
    evidence: dict[str, Any] = field(default_factory=dict)
    components: dict[str, float] = field(default_factory=dict)


Outcome = Done | Failed


class SkillBehaviour(py_trees.behaviour.Behaviour):
    """A leaf whose work runs off the tick thread.

    Subclasses set ``STAGE`` and ``READS``/``WRITES`` (blackboard keys) and implement
    :meth:`work`; they may override :meth:`gather` to read extra inputs on the tick thread.
    """

    STAGE = "skill"
    READS: tuple[str, ...] = ()
    WRITES: tuple[str, ...] = ()

    def __init__(self, name: str | None = None) -> None:
        super().__init__(name=name or type(self).__name__)
        self.bb = self.attach_blackboard_client(name=self.name)
        for key in set(self.READS) | {keys.PARAMS, keys.STAGES}:
            self.bb.register_key(key=key, access=Access.READ)
        for key in set(self.WRITES) | {keys.FAILURE, keys.FAILURES, keys.TIMINGS, keys.STAGES}:
            self.bb.register_key(key=key, access=Access.WRITE)
        self.context: SkillContext | None = None
        self._future: Future[Outcome] | None = None
        self._cancel = threading.Event()
        self._t0 = 0.0

    # -- lifecycle -------------------------------------------------------------------------
    def setup(self, **kwargs: Any) -> None:
        context = kwargs.get("context")
        if context is None:
            raise RuntimeError(f"{self.name}: setup() needs context=SkillContext(...)")
        self.context = context

    def initialise(self) -> None:
        assert self.context is not None, f"{self.name}: setup() was not called"
        self._cancel = threading.Event()
        self._t0 = time.perf_counter()
        try:
            inputs = self.gather()
        except Exception as e:  # a missing input is a tree bug: report it, never crash
            self._future = Future()
            self._future.set_exception(e)
            return
        self.feedback_message = "running"
        self._future = self.context.pool.submit(self._run, inputs, self._cancel)

    def _run(self, inputs: dict[str, Any], cancel: threading.Event) -> Outcome:
        assert self.context is not None
        fault = self.context.injector.skill_fault(self.STAGE) if self.context.injector else None
        if fault is not None:
            return fault
        try:
            return self.work(inputs, cancel)
        except DriverLost as e:
            return Failed("driver_lost", str(e))
        except DriverTimeout as e:
            return Failed("driver_timeout", str(e))
        except EStopActive as e:
            return Failed("estop", str(e))
        except GoalRejected as e:
            return Failed("motion_execution_failed", f"driver rejected the goal: {e}")
        except DecodeError as e:  # garbled twice in a row (the client asks idempotent queries again)
            return Failed("driver_timeout", f"no valid reply from the driver: {e}")

    def update(self) -> Status:
        assert self._future is not None
        if not self._future.done():
            return Status.RUNNING
        seconds = time.perf_counter() - self._t0
        try:
            outcome = self._future.result()
        except Exception as e:
            outcome = Failed("internal_error", f"{type(e).__name__}: {e}",
                             {"traceback": traceback.format_exc(limit=6)})
        self._record_stage(seconds, outcome.components)
        if isinstance(outcome, Done):
            for key, value in outcome.outputs.items():
                self.bb.set(key, value, overwrite=True)
            self.feedback_message = outcome.feedback or "done"  # its seconds are in the stage timings
            return Status.SUCCESS
        self.fail(outcome.cause, outcome.message, outcome.evidence)
        return Status.FAILURE

    def terminate(self, new_status: Status) -> None:
        if new_status == Status.INVALID and self._future is not None and not self._future.done():
            self._cancel.set()
            self.feedback_message = "halted"

    # -- for subclasses ----------------------------------------------------------------------
    def gather(self) -> dict[str, Any]:
        """Read inputs from the blackboard on the tick thread (default: every READS key)."""
        return {key: self.bb.get(key) for key in self.READS}

    def work(self, inputs: dict[str, Any], cancel: threading.Event) -> Outcome:
        """The skill's work, run in the pool. Must poll ``cancel`` between long steps."""
        raise NotImplementedError

    def attempt(self) -> int:
        stages = self.bb.get(keys.STAGES) or {}
        return int(stages.get(self.STAGE, {}).get("attempts", 1))

    def fail(self, cause: Cause, message: str, evidence: dict[str, Any] | None = None) -> None:
        record = FailureRecord(cause=cause, stage=self.STAGE, attempt=self.attempt(), message=message,
                               evidence=evidence or {})
        self.bb.set(keys.FAILURE, record, overwrite=True)
        history = list(self.bb.get(keys.FAILURES) or [])
        history.append(record)
        self.bb.set(keys.FAILURES, history, overwrite=True)
        self.feedback_message = f"{cause}: {message}"

    def _record_stage(self, seconds: float, components: dict[str, float]) -> None:
        stages = dict(self.bb.get(keys.STAGES) or {})
        entry = dict(stages.get(self.STAGE, {"seconds": 0.0, "attempts": 0}))
        entry["seconds"] = float(entry["seconds"]) + seconds
        entry["attempts"] = int(entry["attempts"]) + 1
        stages[self.STAGE] = entry
        self.bb.set(keys.STAGES, stages, overwrite=True)
        if components:
            timings = dict(self.bb.get(keys.TIMINGS) or {})
            for name, value in components.items():
                timings[name] = float(timings.get(name, 0.0)) + float(value)
            self.bb.set(keys.TIMINGS, timings, overwrite=True)
