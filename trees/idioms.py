"""Cause-driven retry and guard decorators for task trees (py_trees idioms).

``RetryOnCause`` re-runs its child after a FAILURE whose failure record's cause is one it
handles, at most ``max_attempts`` times in all; every other cause passes straight up, so
fallbacks are chosen by cause. ``Guard`` halts its child the tick a condition reports a
failure (driver lost, e-stop) and fails with that record. ``Fallback`` is a selector that counts in
the coverage table every time it falls back to a later child.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable
from typing import Any

import py_trees
from py_trees.common import Access, Status

from core.failures import CAUSES, FailureRecord
from skills.base import keys


def _writer(behaviour: py_trees.behaviour.Behaviour, extra: Iterable[str] = ()) -> Any:
    bb = behaviour.attach_blackboard_client(name=behaviour.name)
    for key in (keys.FAILURE, keys.FAILURES, keys.COVERAGE, keys.PARAMS, *extra):
        bb.register_key(key=key, access=Access.WRITE)
    return bb


class RetryOnCause(py_trees.decorators.Decorator):
    """Retry the child on failures with one of ``causes``; at most ``max_attempts`` runs in all.

    Args:
        name: branch name (also its name in the coverage table).
        child: the subtree to retry.
        causes: failure causes this branch handles; ``cause@stage`` handles a cause only from that stage.
        max_attempts: total runs of the child (>= 1).
        on_retry: called with the params dict before each retry; returns the updated dict
            (e.g. more virtual cameras, the next view pose).
    """

    def __init__(self, name: str, child: py_trees.behaviour.Behaviour, causes: Iterable[str],
                 max_attempts: int, on_retry: Callable[[dict[str, Any]], dict[str, Any]] | None = None) -> None:
        super().__init__(name=name, child=child)
        self.causes = frozenset(causes)
        unknown = {c.split("@", 1)[0] for c in self.causes} - set(CAUSES)
        if unknown:
            raise ValueError(f"unknown causes {sorted(unknown)}; valid causes: {', '.join(CAUSES)}")
        if max_attempts < 1:
            raise ValueError(f"max_attempts must be >= 1, got {max_attempts}")
        self.max_attempts = max_attempts
        self.on_retry = on_retry
        self.attempt = 1
        self.bb = _writer(self)

    def initialise(self) -> None:
        self.attempt = 1

    def update(self) -> Status:
        status = self.decorated.status
        if status != Status.FAILURE:
            return status
        failure: FailureRecord | None = self.bb.get(keys.FAILURE) if self.bb.exists(keys.FAILURE) else None
        if failure is None or not ({failure.cause, f"{failure.cause}@{failure.stage}"} & self.causes):
            return Status.FAILURE
        if self.attempt >= self.max_attempts:
            self.feedback_message = f"{failure.cause}: gave up after {self.attempt} attempts"
            return Status.FAILURE
        self.attempt += 1
        coverage = dict(self.bb.get(keys.COVERAGE) or {}) if self.bb.exists(keys.COVERAGE) else {}
        coverage[self.name] = int(coverage.get(self.name, 0)) + 1
        self.bb.set(keys.COVERAGE, coverage, overwrite=True)
        if self.on_retry is not None:
            params = dict(self.bb.get(keys.PARAMS) or {}) if self.bb.exists(keys.PARAMS) else {}
            self.bb.set(keys.PARAMS, self.on_retry(params), overwrite=True)
        self.feedback_message = f"retry {self.attempt}/{self.max_attempts} after {failure.cause}"
        self.decorated.stop(Status.INVALID)
        return Status.RUNNING


class Guard(py_trees.decorators.Decorator):
    """Run the child while ``check()`` returns None; halt it and fail when it returns a record.

    ``check`` gets the guard's setup kwargs' ``context`` (or None) and returns a FailureRecord
    (e.g. ``driver_lost``, ``estop``) or None. Halting stops the child with INVALID, whose
    leaves cancel their motions.
    """

    def __init__(self, name: str, child: py_trees.behaviour.Behaviour,
                 check: Callable[[Any], FailureRecord | None]) -> None:
        super().__init__(name=name, child=child)
        self.check = check
        self.context: Any = None
        self.bb = _writer(self)

    def setup(self, **kwargs: Any) -> None:
        self.context = kwargs.get("context")

    def tick(self) -> Any:
        record = self.check(self.context)
        if record is not None:
            self.decorated.stop(Status.INVALID)
            self.bb.set(keys.FAILURE, record, overwrite=True)
            history = list(self.bb.get(keys.FAILURES) or []) if self.bb.exists(keys.FAILURES) else []
            history.append(record)
            self.bb.set(keys.FAILURES, history, overwrite=True)
            self.feedback_message = f"{record.cause}: {record.message}"
            self.stop(Status.FAILURE)
            self.status = Status.FAILURE
            yield self
            return
        yield from super().tick()

    def update(self) -> Status:
        return self.decorated.status


class Fallback(py_trees.composites.Selector):
    """A selector with memory that counts ``coverage[name]`` each time it moves on to a later child.

    Args:
        name: branch name (also its name in the coverage table).
        children: the alternatives, tried in order until one does not fail.
    """

    def __init__(self, name: str, children: list[py_trees.behaviour.Behaviour]) -> None:
        super().__init__(name=name, memory=True, children=children)
        self.bb = _writer(self)

    def tick(self) -> Any:
        start = self.children.index(self.current_child) if (self.status == Status.RUNNING
                                                             and self.current_child in self.children) else 0
        for node in super().tick():
            if node is self:  # count before yielding: a parent may drop this generator right after
                end = self.children.index(self.current_child) if self.current_child in self.children else start
                if end > start:
                    coverage = dict(self.bb.get(keys.COVERAGE) or {}) if self.bb.exists(keys.COVERAGE) else {}
                    coverage[self.name] = int(coverage.get(self.name, 0)) + end - start
                    self.bb.set(keys.COVERAGE, coverage, overwrite=True)
            yield node
