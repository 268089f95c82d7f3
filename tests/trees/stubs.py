"""Stub leaves for tree tests: each run takes one tick RUNNING, then the next scripted outcome."""

from __future__ import annotations

from collections.abc import Callable

import py_trees
from py_trees.common import Access, Status

from core.failures import FailureRecord
from skills.base import keys
from trees.regrasp import STAGES


class Scripted(py_trees.behaviour.Behaviour):
    """Succeeds, or fails with the scripted cause; records every run in ``log``."""

    def __init__(self, stage: str, script: list[str], log: list[str], halted: list[str]) -> None:
        super().__init__(name=stage)
        self.stage, self.script, self.log, self.halted = stage, script, log, halted
        self.bb = self.attach_blackboard_client(name=stage)
        for key in (keys.FAILURE, keys.FAILURES):
            self.bb.register_key(key=key, access=Access.WRITE)
        self.bb.register_key(key=keys.PARAMS, access=Access.READ)
        self.ticks = 0
        self.params_seen: list[dict] = []

    def initialise(self) -> None:
        self.ticks = 0
        self.log.append(self.stage)
        self.params_seen.append(dict(self.bb.get(keys.PARAMS) or {}))

    def update(self) -> Status:
        self.ticks += 1
        if self.ticks == 1:
            return Status.RUNNING
        outcome = self.script.pop(0) if self.script else "SUCCESS"
        if outcome == "SUCCESS":
            return Status.SUCCESS
        record = FailureRecord(cause=outcome, stage=self.stage, message="scripted")
        self.bb.set(keys.FAILURE, record, overwrite=True)
        self.bb.set(keys.FAILURES, [*(self.bb.get(keys.FAILURES) or []), record], overwrite=True)
        return Status.FAILURE

    def terminate(self, new_status: Status) -> None:
        if new_status == Status.INVALID and self.status == Status.RUNNING:
            self.halted.append(self.stage)


def stub_leaves(scripts: dict[str, list[str]]) -> tuple[dict[str, Callable[[], Scripted]], list[str], list[str],
                                                         dict[str, Scripted]]:
    """Factories for every stage, the shared run log, the halted log, and the built leaves by stage."""
    log: list[str] = []
    halted: list[str] = []
    built: dict[str, Scripted] = {}

    def factory(stage: str) -> Callable[[], Scripted]:
        def make() -> Scripted:
            built[stage] = Scripted(stage, list(scripts.get(stage, [])), log, halted)
            return built[stage]

        return make

    return {s: factory(s) for s in STAGES}, log, halted, built
