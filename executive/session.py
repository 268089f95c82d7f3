"""One run of a task tree against a live driver: connect, run, evaluate, report.

Shared by ``regrasp run``, ``regrasp demo`` and the benchmarks. Only the ground-truth
evaluation after the tree has ended touches ``sim/evaluate``; nothing of it feeds the tree.
"""

from __future__ import annotations

import time
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
from py_trees.common import Status

from core.failures import FailureRecord, jsonable
from core.robot_config import RobotConfig, load_robot_config
from core.tree_config import TreeConfig
from drivers.clock import LOCKSTEP
from executive.config import load_tree_config
from executive.progress import Progress
from executive.record import RunRecorder
from executive.runner import Runner
from skills.base import keys
from skills.base.context import SkillContext


@dataclass
class RunOptions:
    """What a run needs besides the driver.

    Attributes:
        connect: zenoh endpoint of the driver's router, e.g. ``tcp/127.0.0.1:7447``.
        category: object category to regrasp.
        tree: task tree name.
        seed: seed of every random choice.
        record_dir: parent folder of the run record (None: no record).
        evaluate: ask the stand-in for the ground-truth evaluation after the tree ends.
        quiet: no progress on the terminal.
        injector: fault injection (executive.faults.FaultInjector) or None.
        tree_config: tree config override (default ``config/trees/<tree>.yaml``).
        extra: ``hooks`` (more tick hooks), ``leaves`` (stage -> leaf factory, for cheaper leaves in the fault
            trials; missing stages get the real ones).
        credentials: drivers.access.Credentials of a secure router (``regrasp sim --secure``), or None.
    """

    connect: str
    category: str = "spray_bottle"
    tree: str = "regrasp"
    seed: int = 0
    record_dir: str | None = "runs"
    evaluate: bool = True
    quiet: bool = False
    injector: Any = None
    tree_config: TreeConfig | None = None
    extra: dict[str, Any] = field(default_factory=dict)
    credentials: Any = None


def complete_components(components: dict[str, float]) -> dict[str, float]:
    """The paper's Table II components (0 when a component did not run) plus their sum."""
    out = {name: float(components.get(name, 0.0)) for name in keys.COMPONENTS}
    out["complete_pipeline"] = float(sum(out.values()))
    return out


def run_result(status: Status, failure: FailureRecord | None, stages: dict[str, Any],
               components: dict[str, float], evaluation: dict[str, Any] | None,
               metrics: dict[str, Any]) -> dict[str, Any]:
    """The run result JSON of DESIGN.md §7."""
    ok = status == Status.SUCCESS
    functional = bool(evaluation.get("functional_success")) if evaluation else None
    grasp = bool(evaluation.get("grasp_success")) if evaluation else None
    return jsonable({
        "outcome": "success" if ok else "failure",
        "functional_success": functional,
        "grasp_success": grasp,
        "failure": failure.to_json() if (failure is not None and not ok) else None,
        "stages": {k: {"seconds": round(float(v.get("seconds", 0.0)), 4), "attempts": int(v.get("attempts", 0))}
                   for k, v in stages.items()},
        "components": {k: round(v, 4) for k, v in complete_components(components).items()},
        "metrics": metrics,
    })


def single_threaded_numerics() -> None:
    """open3d's parallel loops (ICP, clustering) sum in whatever order their threads finish: one thread makes
    a cloud give the same pose each run (the lockstep clock's promise)."""
    import open3d as o3d

    o3d.utility.set_max_threads(1)


def run_task(options: RunOptions, robot: RobotConfig | None = None) -> dict[str, Any]:
    """Connect to the driver, run the task tree to its end, and return the run result dict."""
    from core.objects.category import load_category
    from drivers.client import RobotClient
    from drivers.errors import DriverError
    from trees.regrasp import create_regrasp_tree

    robot = robot or load_robot_config()
    category = load_category(options.category)
    tree_cfg = (options.tree_config or load_tree_config(tree=options.tree)).for_category(category.name)
    recorder = RunRecorder(options.record_dir, options.seed) if options.record_dir else None
    progress = Progress(quiet=options.quiet)
    t0 = time.perf_counter()
    evaluation: dict[str, Any] | None = None
    client = RobotClient(robot, connect=options.connect, wait_driver_s=5.0, credentials=options.credentials)
    try:
        client.open()
        clock = client.clock()
    except DriverError as e:
        client.close()
        record = FailureRecord("driver_lost", "connect", 1, str(e))
        result = run_result(Status.FAILURE, record, {}, {}, None, {"wall_s": round(time.perf_counter() - t0, 3)})
        progress.finish(result)
        return result
    if clock == LOCKSTEP:
        single_threaded_numerics()
    # lockstep: one worker thread, so every job meets the same per-thread models (obstacles, held object) each run
    pool = ThreadPoolExecutor(max_workers=1 if clock == LOCKSTEP else tree_cfg.workers, thread_name_prefix="skill")
    try:
        client.declare_executive_alive()
        if recorder is not None:
            recorder.event("clock", clock=clock)
        context = SkillContext(client=client, pool=pool, robot=robot, category=category, tree=tree_cfg,
                               rng=np.random.default_rng(options.seed), injector=options.injector,
                               recorder=recorder, deterministic=clock == LOCKSTEP)
        root = create_regrasp_tree(tree_cfg, leaves=options.extra.get("leaves"))
        hooks = [progress.on_tick]
        if recorder is not None:
            hooks.append(recorder.on_tick)
        hooks.extend(options.extra.get("hooks", []))
        from executive.monitor import TreePublisher

        try:
            publisher: TreePublisher | None = TreePublisher(client.session, client.keys.bt_snapshot,
                                                            client.keys.bt_events)
        except Exception as e:  # monitoring is a convenience: the task runs without it
            progress.console.print(f"[yellow]remote monitoring off: {e}[/yellow]")
            publisher = None
        if publisher is not None:
            hooks.append(publisher.on_tick)
        runner = Runner(root, context, tree_cfg, on_tick=hooks)
        runner.setup()
        client.add_lost_callback(lambda: runner.request_halt(
            FailureRecord("driver_lost", "guard", 1, "driver liveliness token lost")))
        outcome = runner.run()
        if publisher is not None:
            publisher.close()
        if options.evaluate and client.driver_alive:
            try:
                evaluation = client.evaluate()
            except DriverError:
                evaluation = None
    finally:
        # with the driver lost a leaf's computation may still run in its worker (numpy cannot be interrupted):
        # its result is not wanted and the run ends now (cli.entry does not wait for it at exit either)
        pool.shutdown(wait=client.driver_alive, cancel_futures=True)
        client.close()  # opened above: release the executive token and the session

    metrics: dict[str, Any] = {"wall_s": round(time.perf_counter() - t0, 3), "clock": clock, "ticks": outcome.ticks,
                               "coverage": outcome.coverage,
                               "failures": [f.to_json() for f in outcome.failures]}
    if options.injector is not None:
        metrics["injected"] = list(options.injector.log)
    if evaluation is not None:
        metrics["evaluation"] = evaluation
    result = run_result(outcome.status, outcome.failure, outcome.stages, outcome.components, evaluation, metrics)
    if recorder is not None:
        recorder.write_json("result.json", result)
        recorder.event("result", outcome=result["outcome"])
        try:
            from executive.summary import write_summary

            write_summary(recorder.dir / "summary.png")
        except Exception as e:  # the picture is a convenience: never fail the run on it
            recorder.event("summary_failed", error=str(e))
        recorder.close()
        result["record"] = str(Path(recorder.dir))
    progress.finish(result)
    return result
