"""One fault trial: the regrasp tree against a fresh driver process with one fault injected, classified.

Shared by ``regrasp bench faults`` and ``tests/executive/test_driver_faults.py``. Two setups:

- ``kinematic``: the driver serves :class:`drivers.kinematic_backend.KinematicBackend` (no physics, a
  camera that sees the bare table) in a spawned process. The tree is the real regrasp tree
  (``trees/regrasp.py``: its guard, retries and fallback) over the real ``RobotClient`` and driver,
  with the real ``Prepare`` (hands open, OMPL + ruckig motion home) and ``Capture`` leaves; ``grasp``,
  ``observe`` and ``handover`` are cheap leaves that plan (OMPL), time (ruckig) and execute fixed arm
  motions and hand commands over the wire; ``perceive`` and ``refine`` only check that their frame
  holds valid depth (what the real leaves fail on when it does not); ``register``, ``sample`` and
  ``plan_handover`` succeed at once, and ``direct_plan`` fails with ``ik_failed`` (there is no object),
  so every run falls back to the handover branch. Skill faults act in their stub stages through the
  same injector hook as in the real leaves.
- ``stand-in``: the PyBullet stand-in (``sim.backend:SimBackend``, DIRECT) with a held-out object in a
  spawned process, and the real leaves from ``prepare`` to ``refine``; ``handover`` is not run (it
  succeeds at once): these trials judge the faults that disturb the supportive grasp.

A trial is ``recovered`` (the tree succeeded after the fault fired), a ``clean_failure`` (FAILURE with
a typed cause of DESIGN.md §6), ``unhandled`` (``internal_error``, no end before the deadline, or an
exception out of the run), or ``not_fired`` (the run ended before the fault's trigger came).
"""

from __future__ import annotations

import _thread
import dataclasses
import functools
import tempfile
import threading
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from drivers.clock import LOCKSTEP
from executive.fault_leaves import KINEMATIC, STAND_IN, trial_leaves
from executive.faults import REGISTRY, FaultInjector

SETUPS = (KINEMATIC, STAND_IN)
SETUP_TEXT = {
    KINEMATIC: "driver process serving the kinematic backend (no physics; its camera sees the bare table); the "
               "real regrasp tree, RobotClient, DriverServer, Prepare and Capture; grasp/observe/handover are "
               "cheap leaves that plan (OMPL), time (ruckig) and execute fixed motions and hand commands over "
               "zenoh; perceive/refine check their frame has valid depth; register/sample/plan_handover stubs "
               "succeed at once (skill faults act there); direct_plan fails (no object)",
    STAND_IN: "driver process serving the PyBullet stand-in (DIRECT) with the held-out object; the real leaves "
              "from prepare to refine (perception, registration, grasp sampling, Algorithm 1, the supportive "
              "friction grasp, view pose, in-hand ICP); handover not run (succeeds at once)",
}


# --- one trial ----------------------------------------------------------------------------------
@dataclass
class TrialResult:
    """What one trial showed (JSON-able via :meth:`to_json`)."""

    fault: str
    seed: int
    setup: str
    verdict: str  # recovered | clean_failure | unhandled | not_fired
    cause: str | None
    coverage: dict[str, int]
    fired: list[dict[str, Any]]
    wall_s: float
    message: str = ""
    result: dict[str, Any] = field(default_factory=dict)
    ended_after_fault_s: float | None = None  # wall time from the first driver-side firing to the tree's end
    driver_exit: int | None = None  # the driver process's exit code when it had ended before the trial's end


    def to_json(self) -> dict[str, Any]:
        return {"fault": self.fault, "seed": self.seed, "setup": self.setup, "verdict": self.verdict,
                "cause": self.cause, "coverage": self.coverage, "fired": self.fired, "wall_s": round(self.wall_s, 2),
                "driver_exit": self.driver_exit,
                "ended_after_fault_s": None if self.ended_after_fault_s is None else round(self.ended_after_fault_s, 3),
                "message": self.message}


def default_setup(fault: str) -> str:
    """The setup a fault needs: the object-level faults need the stand-in's physics."""
    return STAND_IN if fault in ("object_displaced_on_grasp", "grasp_slip") else KINEMATIC


def run_trial(spec: str | None, seed: int, setup: str | None = None, deadline_s: float = 240.0,
              category: str = "spray_bottle", instance: str = "white", yaw_deg: float = 0.0,
              clock: str = LOCKSTEP) -> TrialResult:
    """Run the tree once against a fresh driver process with the fault ``spec`` (None: no fault).

    Runs on the calling process's main thread (py_trees' setup and the deadline's watchdog need it).

    Args:
        spec: ``NAME[@stage][:probability]``.
        seed: the run's seed: tree, skills, driver faults and scene.
        setup: ``kinematic`` or ``stand-in`` (default: :func:`default_setup`).
        deadline_s: a run not ended by then [s, wall] is ``unhandled`` (hang).
        clock: the driver's clock (drivers/clock.py; default lockstep).
    """
    from drivers.faults import read_log
    from drivers.serve import KINEMATIC as KINEMATIC_BACKEND
    from drivers.serve import ServerProcess, ServeSpec
    from drivers.server_params import ServerParams
    from drivers.zconfig import loopback
    from executive.commands.demo import free_port
    from executive.config import load_tree_config
    from executive.session import RunOptions, run_task

    name = spec.partition(":")[0].partition("@")[0] if spec else "none"
    setup = setup or default_setup(name)
    if setup not in SETUPS:
        raise ValueError(f"unknown setup {setup!r}; valid setups: {', '.join(SETUPS)}")
    injector = FaultInjector.from_specs([spec] if spec else [], seed=seed)
    t0 = time.perf_counter()
    with tempfile.TemporaryDirectory(prefix="fault-trial-") as tmp:
        log_path = str(Path(tmp) / "faults.jsonl")
        port = free_port()
        if setup == KINEMATIC:
            serve = ServeSpec(backend=KINEMATIC_BACKEND, port=port, params=ServerParams(clock=clock),
                              faults=tuple(injector.driver_specs()), fault_seed=seed, fault_log=log_path)
        else:
            from sim.world import TIMESTEP_S

            serve = ServeSpec(backend="sim.backend:SimBackend", backend_kwargs={"seed": seed}, port=port,
                              params=ServerParams(dt_s=TIMESTEP_S, clock=clock),
                              scene={"category": category, "instance": instance, "yaw_deg": yaw_deg, "seed": seed},
                              faults=tuple(injector.driver_specs()), fault_seed=seed, fault_log=log_path)
        tree_cfg = dataclasses.replace(load_tree_config(), timeout_s=deadline_s - 15.0)
        options = RunOptions(connect=loopback(port), category=category, seed=seed, record_dir=None, evaluate=False,
                             quiet=True, injector=injector, tree_config=tree_cfg,
                             extra={"leaves": trial_leaves(setup)})
        box: dict[str, Any] = {}
        options.extra["hooks"] = [functools.partial(_note_end, box=box)]
        server = ServerProcess(serve).start(timeout_s=120.0)
        try:
            hung = _run_with_deadline(lambda: run_task(options), box, deadline_s)
            box["driver_exit"] = None if server.process.is_alive() else server.process.exitcode
        finally:
            server.stop()
        fired = [*read_log(log_path), *injector.log]
    trial = classify(name, seed, setup, box, hung, fired, time.perf_counter() - t0, deadline_s)
    trial.driver_exit = box.get("driver_exit")
    first = min((float(str(f["wall_s"])) for f in fired if "wall_s" in f), default=None)
    if first is not None and "ended_at" in box:
        trial.ended_after_fault_s = box["ended_at"] - first
    return trial


def _note_end(tree: Any, box: dict[str, Any]) -> None:
    """Tick hook: the wall time [s, epoch] the root first ended at (or was halted: INVALID)."""
    from py_trees.common import Status

    if "ended_at" not in box and tree.root.status != Status.RUNNING:
        box["ended_at"] = time.time()


def _run_with_deadline(run: Callable[[], dict[str, Any]], box: dict[str, Any], deadline_s: float) -> bool:
    """``box["result"] = run()`` on this thread (py_trees' setup needs the main thread); True if it hung.

    A watchdog interrupts the run (KeyboardInterrupt) once ``deadline_s`` [s, wall] passed.
    """
    done = threading.Event()
    expired = threading.Event()

    def watchdog() -> None:
        if not done.wait(deadline_s):
            expired.set()
            _thread.interrupt_main()

    threading.Thread(target=watchdog, name="trial-watchdog", daemon=True).start()
    try:
        box["result"] = run()
    except KeyboardInterrupt:
        if not expired.is_set():
            raise
    except Exception as e:  # classified as unhandled
        box["error"] = f"{type(e).__name__}: {e}"
    finally:
        done.set()
    return expired.is_set()


def classify(fault: str, seed: int, setup: str, box: dict[str, Any], hung: bool, fired: list[dict[str, Any]],
             wall_s: float, deadline_s: float) -> TrialResult:
    """The verdict of one trial (see the module docstring)."""
    result: dict[str, Any] = box.get("result") or {}
    coverage = dict((result.get("metrics") or {}).get("coverage") or {})
    failure = result.get("failure") or {}
    cause = failure.get("cause")
    if hung:
        return TrialResult(fault, seed, setup, "unhandled", None, coverage, fired, wall_s,
                           f"the run did not end within {deadline_s:g} s")
    if "error" in box:
        return TrialResult(fault, seed, setup, "unhandled", None, coverage, fired, wall_s, box["error"], result)
    if cause == "internal_error":
        return TrialResult(fault, seed, setup, "unhandled", cause, coverage, fired, wall_s,
                           str(failure.get("message", "")), result)
    if fault != "none" and not fired:
        return TrialResult(fault, seed, setup, "not_fired", cause, coverage, fired, wall_s,
                           "the run ended before the fault's trigger came", result)
    if result.get("outcome") == "success":
        return TrialResult(fault, seed, setup, "recovered", None, coverage, fired, wall_s, "", result)
    return TrialResult(fault, seed, setup, "clean_failure", cause, coverage, fired, wall_s,
                       str(failure.get("message", "")), result)


def expected_causes(fault: str) -> tuple[str, ...]:
    """The causes the registry says the tree answers ``fault`` with."""
    return REGISTRY[fault].causes
