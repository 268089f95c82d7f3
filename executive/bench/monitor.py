"""``regrasp bench monitor``: what remote monitoring (executive/monitor.py) costs the tick loop.

The real regrasp tree (``trees/regrasp.py`` with its real skill leaves, set up like a run) is
ticked without a driver: the leaves submit their work to a pool that never runs it, so the leaf
that starts stays RUNNING and polls, which is how a run spends nearly all of its ticks. Ticks
alternate between plain ticks and ticks followed by the :class:`TreePublisher` hook, paced at the
tree's ``tick_hz`` like the runner. The hook publishes on the executive's client session to a
zenoh router on loopback; the router and a monitor session subscribed the way ``regrasp watch``
is run in a spawned child process (as on a robot, where they are other processes), so every
snapshot is built, encoded and sent, and the monitor's callbacks do not share this GIL.

Two regimes:
- ``change`` (the figures): the running leaf's feedback changes before every tick, so every
  hooked tick builds and publishes a snapshot and an event (the worst case: a run publishes
  only when a status or feedback changes, and once a second);
- ``steady`` (in ``details``): nothing changes; the hook compares node states only.

``monitor_cost_ms`` is the hook's own time; ``tick_ms_with`` is tick + hook, ``tick_ms_without``
a plain tick.
"""

from __future__ import annotations

import argparse
import statistics
import threading
import time
from collections.abc import Callable
from concurrent.futures import Executor, Future
from typing import Any, cast

import numpy as np

from core.errors import InvalidInput
from executive.bench import emit

HELP = "per-tick cost of publishing the tree (bt/snapshot, bt/events) over zenoh on loopback"
TARGET_MS = 2.0


class ParkedPool(Executor):
    """Accepts the leaves' work and never runs it: every future stays pending (no driver needed)."""

    def submit(self, fn: Callable[..., Any], /, *args: Any, **kwargs: Any) -> Future[Any]:
        return Future()


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--ticks", type=int, default=400,
                        help="ticks per regime and variant (with / without the hook; default 400)")
    parser.add_argument("--rate-hz", type=float, default=None,
                        help="tick rate [Hz] (default: the tree's tick_hz; 0 = back to back)")
    parser.add_argument("--category", default="spray_bottle", help="object category of the tree's setup")


def build_tree(category: str, seed: int) -> Any:
    """The regrasp tree set up like a run, on a blackboard of its own, with no driver and a parked pool."""
    from core.objects.category import load_category
    from core.robot_config import load_robot_config
    from drivers.client import RobotClient
    from executive.config import load_tree_config
    from executive.runner import Runner
    from skills.base.context import SkillContext
    from trees.regrasp import create_regrasp_tree

    cfg = load_tree_config().for_category(category)
    no_driver = cast(RobotClient, None)  # the parked pool never runs a leaf's work, so nothing calls the driver
    context = SkillContext(client=no_driver, pool=ParkedPool(), robot=load_robot_config(),
                           category=load_category(category), tree=cfg, rng=np.random.default_rng(seed))
    runner = Runner(create_regrasp_tree(cfg), context, cfg)
    runner.setup()
    return runner.tree, cfg


def serve_monitor(where: str, snapshot_key: str, events_key: str, ready: Any, stop: Any, counts: Any) -> None:
    """Child process: the router on ``where`` and a monitor counting what it receives (sent to ``counts``)."""
    import zenoh
    import zenoh.ext

    from drivers.zconfig import client_config, open_session, router_config

    received = {"snapshot": 0, "events": 0, "bytes": 0}
    lock = threading.Lock()

    def count(kind: str) -> Callable[[zenoh.Sample], None]:
        def on_sample(sample: zenoh.Sample) -> None:
            with lock:
                received[kind] += 1
                if kind == "snapshot":
                    received["bytes"] = len(sample.payload.to_bytes())
        return on_sample

    with open_session(router_config(where), "bench router") as _router, \
            open_session(client_config(where), "bench monitor") as monitor:
        snap_sub = zenoh.ext.declare_advanced_subscriber(
            monitor, snapshot_key, count("snapshot"),
            history=zenoh.ext.HistoryConfig(detect_late_publishers=True, max_samples=1))
        events_sub = monitor.declare_subscriber(events_key, count("events"))
        ready.set()
        stop.wait(600.0)
        time.sleep(0.3)  # the last samples arrive
        events_sub.undeclare()
        snap_sub.undeclare()
    with lock:
        counts.put(dict(received))


def _pct(ms: list[float], q: float) -> float:
    return round(float(np.percentile(ms, q)), 4)


def measure(tree: Any, publisher: Any, ticks: int, period_s: float, change: bool) -> dict[str, list[float]]:
    """Alternate plain and hooked ticks ``ticks`` times each; wall ms of each part."""
    without: list[float] = []
    with_hook: list[float] = []
    hook: list[float] = []
    for i in range(2 * ticks):
        start = time.perf_counter()
        if change:
            tip = tree.root.tip()
            if tip is not None:
                tip.feedback_message = f"running, tick {i}"
        t0 = time.perf_counter()
        tree.tick()
        t1 = time.perf_counter()
        if i % 2:
            publisher.on_tick(tree)
            t2 = time.perf_counter()
            with_hook.append((t2 - t0) * 1e3)
            hook.append((t2 - t1) * 1e3)
        else:
            without.append((t1 - t0) * 1e3)
        if period_s > 0:
            time.sleep(max(0.0, period_s - (time.perf_counter() - start)))
    return {"without": without, "with": with_hook, "hook": hook}


def run_bench(ticks: int, rate_hz: float | None, category: str, seed: int) -> dict[str, Any]:
    """The benchmark's result dict (see the module docstring)."""
    import multiprocessing as mp

    import py_trees
    from py_trees.common import Status

    from core.robot_config import load_robot_config
    from drivers.keys import Keys
    from drivers.zconfig import client_config, loopback, open_session
    from executive.bench.driver import free_port
    from executive.monitor import TreePublisher

    tree, cfg = build_tree(category, seed)
    tree.tick()  # the first tick starts the first leaf
    if tree.root.status != Status.RUNNING:
        raise RuntimeError(f"the regrasp tree without a driver ended at once ({tree.root.status})")
    nodes = sum(1 for _ in tree.root.iterate())
    period_s = 0.0 if rate_hz == 0 else 1.0 / (rate_hz or cfg.tick_hz)
    keys = Keys(load_robot_config().name)
    where = loopback(free_port())
    ctx = mp.get_context("spawn")  # never fork a process that holds zenoh sessions
    ready, stop, counts = ctx.Event(), ctx.Event(), ctx.Queue()
    child = ctx.Process(target=serve_monitor, args=(where, keys.bt_snapshot, keys.bt_events, ready, stop, counts),
                        daemon=True, name="bench-monitor")
    child.start()
    results: dict[str, dict[str, list[float]]] = {}
    try:
        if not ready.wait(60.0):
            raise RuntimeError("the bench router and monitor did not start within 60 s")
        with open_session(client_config(where), "bench executive") as executive:
            publisher = TreePublisher(executive, keys.bt_snapshot, keys.bt_events)
            try:
                time.sleep(0.5)  # the monitor's subscriptions reach the executive's session
                publisher.on_tick(tree)  # first snapshot (every node is new)
                for regime in ("steady", "change"):
                    results[regime] = measure(tree, publisher, ticks, period_s, change=regime == "change")
            finally:
                publisher.close()
        stop.set()
        received = counts.get(timeout=30.0)
    finally:
        stop.set()
        child.join(10.0)
        if child.is_alive():
            child.kill()
            child.join(5.0)
    tip = tree.root.tip()
    tree.root.stop(Status.INVALID)
    py_trees.blackboard.Blackboard.clear()
    change = results["change"]
    out: dict[str, Any] = {
        "tick_ms_without_p50": round(statistics.median(change["without"]), 4),
        "tick_ms_with_p50": round(statistics.median(change["with"]), 4),
        "monitor_cost_ms_p50": round(statistics.median(change["hook"]), 4),
        "monitor_cost_ms_p95": _pct(change["hook"], 95),
        "nodes": nodes,
        "details": {
            "regime": "change: every hooked tick publishes a snapshot and an event",
            "ticks_per_variant": ticks, "rate_hz": 0.0 if period_s == 0 else round(1.0 / period_s, 3),
            "tip": tip.name if tip is not None else None,
            "monitor_cost_ms_max": round(max(change["hook"]), 4),
            "tick_ms_without_p95": _pct(change["without"], 95), "tick_ms_with_p95": _pct(change["with"], 95),
            "steady": {"tick_ms_without_p50": round(statistics.median(results["steady"]["without"]), 4),
                       "tick_ms_with_p50": round(statistics.median(results["steady"]["with"]), 4),
                       "monitor_cost_ms_p50": round(statistics.median(results["steady"]["hook"]), 4),
                       "monitor_cost_ms_p95": _pct(results["steady"]["hook"], 95)},
            "received_by_monitor": dict(received),
            "target_ms": TARGET_MS,
        },
    }
    out["details"]["meets_target"] = out["monitor_cost_ms_p95"] <= TARGET_MS
    return out


def run(args: argparse.Namespace) -> int:
    from core.objects.instance import CATEGORIES

    if args.ticks < 1:
        raise InvalidInput(f"--ticks must be >= 1, got {args.ticks}")
    if args.rate_hz is not None and not args.rate_hz >= 0:
        raise InvalidInput(f"--rate-hz must be >= 0, got {args.rate_hz}")
    if args.category not in CATEGORIES:
        raise InvalidInput(f"unknown category {args.category!r}; valid categories: {', '.join(CATEGORIES)}")
    result = run_bench(args.ticks, args.rate_hz, args.category, int(getattr(args, "seed", 0)))
    emit(result, getattr(args, "json", None))
    return 0
