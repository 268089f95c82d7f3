"""Remote monitoring of a running tree over zenoh (DESIGN.md §5): ``bt/snapshot`` and ``bt/events``.

``bt/snapshot`` is an advanced publisher with a cache of one sample, so a monitor that joins
late gets the last snapshot at once; it is published when any node's status or feedback
changes, and at least once a second. ``bt/events`` carries status changes and failure records.
Both are JSON. Publishing never blocks or breaks the tick loop (the runner swallows hook errors).
"""

from __future__ import annotations

import json
import time
from typing import Any

import py_trees
import zenoh
import zenoh.ext

from core.failures import FailureRecord, jsonable
from skills.base import keys

SNAPSHOT_PERIOD_S = 1.0


def _bb(key: str) -> Any:
    try:
        return py_trees.blackboard.Blackboard.get(f"/{key}")
    except KeyError:
        return None


class TreeLayout:
    """The static part of a snapshot, computed once per tree: nodes in depth-first order, their ids
    (positions in that order), names, types and child ids. trees/ build static trees; a publisher
    rebuilds its layout when the tree's root object changes."""

    def __init__(self, root: py_trees.behaviour.Behaviour) -> None:
        self.root = root
        self.nodes = list(root.iterate())
        ids = {id(n): i for i, n in enumerate(self.nodes)}
        self.static = [{"id": i, "name": n.name, "type": type(n).__name__, "children": [ids[id(c)] for c in n.children]}
                       for i, n in enumerate(self.nodes)]
        self.root_id = ids[id(root)]


def tree_snapshot(tree: py_trees.trees.BehaviourTree, layout: TreeLayout | None = None) -> dict[str, Any]:
    """Every node (id, name, type, status, feedback, child ids), the running tip, a blackboard summary."""
    if layout is None or layout.root is not tree.root:
        layout = TreeLayout(tree.root)
    nodes = [{**static, "status": n.status.value, "feedback": str(n.feedback_message)}
             for static, n in zip(layout.static, layout.nodes, strict=True)]
    tip = tree.root.tip()
    failure = _bb(keys.FAILURE)
    # node fields are plain str/int already; only blackboard values may hold numpy numbers
    return {
        "stamp": time.time(),
        "tick": tree.count,
        "root": layout.root_id,
        "tip": tip.name if tip is not None else None,
        "nodes": nodes,
        "blackboard": jsonable({"stages": _bb(keys.STAGES) or {}, "components": _bb(keys.TIMINGS) or {},
                                "coverage": _bb(keys.COVERAGE) or {}, "params": _bb(keys.PARAMS) or {}}),
        "failure": failure.to_json() if isinstance(failure, FailureRecord) else None,
    }


class TreePublisher:
    """Tick hook publishing snapshots and events of the tree on the executive's session.

    Per tick it compares every node's (status, feedback) with the last tick's; only a change, a new
    failure record or a second without a snapshot builds and publishes one (``regrasp bench monitor``
    measures the cost).

    Args:
        session: the executive's zenoh session (``RobotClient.session``).
        snapshot_key, events_key: ``rbt/<robot>/bt/snapshot`` and ``.../bt/events``.
    """

    def __init__(self, session: zenoh.Session, snapshot_key: str, events_key: str) -> None:
        self._snapshot = zenoh.ext.declare_advanced_publisher(session, snapshot_key,
                                                              cache=zenoh.ext.CacheConfig(max_samples=1))
        self._events = session.declare_publisher(events_key)
        self._layout: TreeLayout | None = None
        self._last: list[tuple[str, str] | None] = []
        self._last_t = 0.0
        self._seen_failures = 0

    def on_tick(self, tree: py_trees.trees.BehaviourTree) -> None:
        layout = self._layout
        if layout is None or layout.root is not tree.root:
            layout = self._layout = TreeLayout(tree.root)
            self._last = [None] * len(layout.nodes)
        changes = []
        for i, n in enumerate(layout.nodes):
            state = (n.status.value, str(n.feedback_message))
            if self._last[i] != state:
                changes.append({"node": n.name, "status": state[0], "feedback": state[1]})
                self._last[i] = state
        failures = _bb(keys.FAILURES) or []
        new_failures = [f.to_json() for f in failures[self._seen_failures:] if isinstance(f, FailureRecord)]
        self._seen_failures = len(failures)
        now = time.monotonic()
        if changes or new_failures:
            self._events.put(json.dumps({"stamp": time.time(), "changes": changes, "failures": new_failures}))
        if changes or new_failures or now - self._last_t >= SNAPSHOT_PERIOD_S:
            self._snapshot.put(json.dumps(tree_snapshot(tree, layout)))
            self._last_t = now

    def close(self) -> None:
        for publisher in (self._snapshot, self._events):
            try:
                publisher.undeclare()
            except Exception:  # the session may already be closing
                pass
