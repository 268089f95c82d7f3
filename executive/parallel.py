"""The trial pool of the benchmarks: run trial specs in this process, in N spawned processes, or on Ray.

A benchmark describes each trial by a picklable, frozen spec and gives a *worker factory*: a picklable
callable (a module-level class, or a ``functools.partial`` of one) that builds a :class:`TrialWorker`.
A worker holds what several trials share (``bench paper``: one stand-in on its own loopback port,
started once and reset per trial) and runs one spec at a time with ``run(spec)``; ``close()`` frees
it. Three ways to run the same specs:

- ``workers == 1`` and no Ray: one worker in this process, the specs in order (a serial run);
- ``workers > 1``: N local processes started with ``spawn`` (never ``fork``: the workers hold zenoh
  sessions, DESIGN.md §5), each with its own worker, pulling specs from one queue;
- ``ray``: N Ray actors (``ray.remote``), each with its own worker. Actors rather than plain tasks
  because a worker keeps its stand-in across trials (a task would start one per trial) and is closed
  when the run ends (a stand-in started from a task would outlive its killed Ray worker).

Results are returned in the order of the specs, whatever order they completed in, so that a trial's
result can depend only on its spec and the report does not depend on how it was run. Trials run on the
worker's main thread (py_trees' setup and the fault trials' watchdog need it: a Ray actor without
concurrency runs its methods there too).

:class:`TrialBar` is the run's progress on stderr: trials done of all, successes so far, the ETA.

On a Ray cluster every node needs this checkout with its ``.venv`` (``make install`` installs the
``cluster`` extra) and its Ray started from that venv: ``.venv/bin/ray start --head --port 6379`` on
one node, ``.venv/bin/ray start --address HEAD:6379`` on the others; then ``regrasp bench paper --ray
auto`` (or ``--ray HEAD:6379``) on a node of the cluster. Each actor takes one CPU of Ray's count (its
stand-in is a second process, mostly idle under the lockstep clock while the executive computes). A spec
carries its instance folder relative to the repository root, so each node resolves it in its own
checkout; run records (``--record-dir``) are written on the node that ran the trial.
"""

from __future__ import annotations

import argparse
import importlib.util
import multiprocessing as mp
import queue
import signal
import sys
import traceback
from collections.abc import Callable, Sequence
from types import TracebackType
from typing import Any, NamedTuple, Protocol

from core.errors import InvalidInput, RegraspError
from drivers.clock import CLOCKS, LOCKSTEP

CLUSTER_EXTRA = "pip install -e '.[cluster]'"
RESULT_POLL_S = 0.5  # how often the pool looks at its processes while waiting for a result [s, wall]


class TrialWorker(Protocol):
    """Runs one trial spec at a time; holds what consecutive trials share."""

    def run(self, spec: Any) -> Any: ...

    def close(self) -> None: ...


WorkerFactory = Callable[[], TrialWorker]
OnResult = Callable[[int, Any, Any], None]  # (index of the spec, spec, result), in completion order


class PoolRun(NamedTuple):
    """What :func:`run_trials` gives back."""

    results: list[Any]  # results[i] is the result of specs[i]
    workers: int  # processes or Ray actors that ran the trials (1: this process)


class PoolError(RegraspError):
    """A worker failed outside its trials' results (it raised, or its process or actor died)."""


def add_pool_arguments(parser: argparse.ArgumentParser) -> None:
    """``--workers``, ``--ray``, ``--clock``, ``--quiet``: shared by ``bench paper`` and ``bench faults``."""
    parser.add_argument("--workers", type=int, default=None, metavar="N",
                        help="run the trials in N local processes, each with its own stand-in or drivers (default 1); "
                             "with --ray the number of Ray actors (default: the cluster's CPUs)")
    parser.add_argument("--ray", default=None, metavar="ADDRESS",
                        help="run the trials as Ray actors: auto (a running cluster), local (a new local Ray), "
                             "HOST:PORT or ray://HOST:PORT; needs the 'cluster' extra")
    parser.add_argument("--clock", choices=CLOCKS, default=LOCKSTEP,
                        help="the stand-ins' clock (default lockstep: the same spec gives the same run)")
    parser.add_argument("--quiet", action="store_true", help="no progress bar: one line per trial only")


def check_workers(workers: int | None) -> None:
    """``--workers`` must be a positive integer (None: the default)."""
    if workers is not None and (isinstance(workers, bool) or not isinstance(workers, int) or workers < 1):
        raise InvalidInput(f"--workers must be an integer >= 1, got {workers!r}")


def check_ray(address: str | None) -> None:
    """``--ray`` needs an address and the ``cluster`` extra installed; bad input otherwise."""
    if address is None:
        return
    if not address.strip():
        raise InvalidInput("--ray needs an address: auto, local, HOST:PORT or ray://HOST:PORT")
    if importlib.util.find_spec("ray") is None:
        raise InvalidInput(f"--ray needs Ray, the 'cluster' extra: {CLUSTER_EXTRA}")


def run_trials(factory: WorkerFactory, specs: Sequence[Any], workers: int | None = 1, ray: str | None = None,
               on_result: OnResult | None = None) -> PoolRun:
    """Run every spec once; the results come back in the order of ``specs``.

    Args:
        factory: builds one worker (called in each worker process or actor; picklable for those).
        specs: the trials.
        workers: local processes (1: this process); with ``ray`` the number of actors (None: the cluster's CPUs).
        ray: None, or the address for ``ray.init`` (``auto``, ``local``, ``HOST:PORT``, ``ray://HOST:PORT``);
            an already initialised Ray is used as it is.
        on_result: called in this process as each trial completes.
    """
    check_workers(workers)
    check_ray(ray)
    if not specs:
        return PoolRun([], 0)
    if ray is not None:
        return _run_ray(factory, specs, workers, ray, on_result)
    n = min(workers or 1, len(specs))
    if n == 1:
        return PoolRun(_run_here(factory, specs, on_result), 1)
    return PoolRun(_run_processes(factory, specs, n, on_result), n)


def _run_here(factory: WorkerFactory, specs: Sequence[Any], on_result: OnResult | None) -> list[Any]:
    worker = factory()
    out = []
    try:
        for i, spec in enumerate(specs):
            result = worker.run(spec)
            out.append(result)
            if on_result is not None:
                on_result(i, spec, result)
    finally:
        worker.close()
    return out


# --- local processes --------------------------------------------------------------------------
def _process_main(factory: WorkerFactory, wid: int, tasks: Any, results: Any) -> None:
    """A worker process: build the worker, run specs from ``tasks`` until None, report on ``results``."""
    signal.signal(signal.SIGINT, signal.default_int_handler)
    try:
        worker = factory()
    except BaseException as e:  # reported, then the process ends
        results.put(("error", wid, None, f"{type(e).__name__}: {e}\n{traceback.format_exc()}"))
        return
    try:
        while True:
            item = tasks.get()
            if item is None:
                break
            i, spec = item
            results.put(("start", wid, i, None))
            try:
                results.put(("done", wid, i, worker.run(spec)))
            except Exception as e:
                results.put(("error", wid, i, f"{type(e).__name__}: {e}\n{traceback.format_exc()}"))
                break
    finally:
        worker.close()


def _run_processes(factory: WorkerFactory, specs: Sequence[Any], n: int, on_result: OnResult | None) -> list[Any]:
    ctx = mp.get_context("spawn")
    tasks, results = ctx.Queue(), ctx.Queue()
    for item in enumerate(specs):
        tasks.put(item)
    for _ in range(n):
        tasks.put(None)
    procs = [ctx.Process(target=_process_main, args=(factory, wid, tasks, results), name=f"trial-worker-{wid}")
             for wid in range(n)]
    out: dict[int, Any] = {}
    running: dict[int, int] = {}  # worker -> index of the spec it runs
    try:
        for p in procs:
            p.start()
        while len(out) < len(specs):
            try:
                kind, wid, i, payload = results.get(timeout=RESULT_POLL_S)
            except queue.Empty:
                dead = [wid for wid, p in enumerate(procs) if not p.is_alive() and wid in running]
                if dead:
                    wid = dead[0]
                    raise PoolError(f"worker process {wid} died (exit code {procs[wid].exitcode}) during trial "
                                    f"{specs[running[wid]]}") from None
                if not any(p.is_alive() for p in procs) and results.empty():
                    raise PoolError(f"the worker processes ended with {len(specs) - len(out)} trials not run "
                                    f"(exit codes {[p.exitcode for p in procs]})") from None
                continue
            if kind == "start":
                running[wid] = i
            elif kind == "done":
                running.pop(wid, None)
                out[i] = payload
                if on_result is not None:
                    on_result(i, specs[i], payload)
            else:
                what = f"trial {specs[i]}" if i is not None else "its start"
                raise PoolError(f"worker process {wid} failed in {what}: {payload}")
    finally:
        for p in procs:
            p.join(timeout=30.0 if len(out) == len(specs) else 0.0)
        for p in procs:
            if p.is_alive():
                p.terminate()  # SIGTERM: the worker's stand-in is stopped in its finally
                p.join(timeout=15.0)
            if p.is_alive():
                p.kill()
                p.join()
        tasks.close()
        results.close()
    return [out[i] for i in range(len(specs))]


# --- Ray --------------------------------------------------------------------------------------
class _RayWorker:
    """The body of a Ray actor: one worker, its specs run one at a time on the actor's main thread."""

    def __init__(self, factory: WorkerFactory) -> None:
        signal.signal(signal.SIGINT, signal.default_int_handler)
        self.worker = factory()

    def run(self, i: int, spec: Any) -> tuple[int, Any]:
        return i, self.worker.run(spec)

    def close(self) -> None:
        self.worker.close()


def _run_ray(factory: WorkerFactory, specs: Sequence[Any], workers: int | None, address: str,
             on_result: OnResult | None) -> PoolRun:
    import ray

    owned = not ray.is_initialized()
    if owned:
        ray.init(address=address)
    actors: list[Any] = []
    out: dict[int, Any] = {}
    n = 0
    try:
        n = workers or max(1, int(ray.cluster_resources().get("CPU", 1)))
        n = min(n, len(specs))
        actor_cls = ray.remote(num_cpus=1, max_restarts=0)(_RayWorker)
        actors = [actor_cls.remote(factory) for _ in range(n)]
        pending: dict[Any, Any] = {}  # object ref -> actor
        todo = list(enumerate(specs))[::-1]
        for actor in actors:
            if todo:
                i, spec = todo.pop()
                pending[actor.run.remote(i, spec)] = actor
        while pending:
            ready, _ = ray.wait(list(pending), num_returns=1)
            ref = ready[0]
            actor = pending.pop(ref)
            try:
                i, result = ray.get(ref)
            except Exception as e:  # ray.exceptions.RayTaskError / RayActorError
                raise PoolError(f"a Ray worker failed: {e}") from e
            out[i] = result
            if on_result is not None:
                on_result(i, specs[i], result)
            if todo:
                j, spec = todo.pop()
                pending[actor.run.remote(j, spec)] = actor
    finally:
        if actors:
            try:
                ray.get([a.close.remote() for a in actors], timeout=60.0)
            except Exception as e:  # an actor that died has nothing left to close
                sys.stderr.write(f"regrasp: closing the Ray workers: {type(e).__name__}: {e}\n")
            for a in actors:
                ray.kill(a)
        if owned:
            ray.shutdown()
    return PoolRun([out[i] for i in range(len(specs))], n)


# --- progress ---------------------------------------------------------------------------------
class TrialBar:
    """Trials done / total, successes so far and the ETA on stderr; each trial's line above it.

    With ``quiet`` or stderr not a terminal there is no bar: each trial's line goes to stdout as it is.

    Args:
        total: number of trials.
        success_label: what a success is called in the bar (``functional``, ``recovered``).
        quiet: no bar.
    """

    def __init__(self, total: int, success_label: str, quiet: bool = False) -> None:
        from rich.console import Console

        self.console = Console(stderr=True, highlight=False)
        self.total = total
        self.success_label = success_label
        self.successes = 0
        self.done = 0
        self.enabled = not quiet and self.console.is_terminal
        self._progress: Any = None
        self._task: Any = None

    def __enter__(self) -> TrialBar:
        if self.enabled:
            from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeRemainingColumn

            self._progress = Progress(TextColumn("trials"), BarColumn(), MofNCompleteColumn(),
                                      TextColumn("{task.fields[ok]} " + self.success_label), TextColumn("ETA"),
                                      TimeRemainingColumn(), console=self.console, redirect_stdout=False,
                                      redirect_stderr=False)
            self._progress.start()
            self._task = self._progress.add_task("trials", total=self.total, ok=0)
        return self

    def advance(self, line: str, success: bool) -> None:
        """One trial ended: print its line and move the bar."""
        self.done += 1
        self.successes += int(success)
        if self._progress is not None and sys.stdout.isatty():
            self._progress.console.print(line, markup=False)
        else:
            print(line, flush=True)
        if self._progress is not None:
            self._progress.update(self._task, advance=1, ok=self.successes)

    def __exit__(self, exc_type: type[BaseException] | None, exc: BaseException | None,
                 tb: TracebackType | None) -> None:
        if self._progress is not None:
            self._progress.stop()
