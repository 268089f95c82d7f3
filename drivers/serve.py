"""Run a :class:`DriverServer` in this process until a signal, or in a ``spawn``-ed child process.

The backend is named by an import path (``"sim.backend:SimBackend"``) so that this module never
imports a backend room; it is built as ``factory(config, **backend_kwargs)``.
"""

from __future__ import annotations

import importlib
import multiprocessing as mp
import os
import signal
import sys
import threading
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from multiprocessing.synchronize import Event as MpEvent
from pathlib import Path
from typing import Any

from core.robot_config import load_robot_config
from drivers.errors import DriverError
from drivers.faults import DriverFaults
from drivers.server import DriverServer
from drivers.server_params import ServerParams
from drivers.zconfig import DEFAULT_PORT

KINEMATIC = "drivers.kinematic_backend:KinematicBackend"


@dataclass(frozen=True)
class ServeSpec:
    """What to serve: backend factory path and kwargs, endpoint, parameters, scene to load first.

    scene: ``{category, instance, yaw_deg, seed}`` passed to ``backend.reset_scene`` at start when the
    backend has it; None leaves the backend's own start-up scene.
    switch_interval_s: the serving process's GIL switch interval [s] (Python's default is 5 ms).
    faults: injected driver/stand-in faults ``NAME[@trigger][:probability]`` (drivers/faults.py), seeded
    by ``fault_seed``; each firing is appended to ``fault_log`` (a JSON-lines file) when given.
    """

    backend: str = KINEMATIC
    backend_kwargs: dict[str, Any] = field(default_factory=dict)
    port: int = DEFAULT_PORT
    listen: str | None = None
    params: ServerParams = field(default_factory=ServerParams)
    scene: dict[str, Any] | None = None
    robot_yaml: str | None = None
    switch_interval_s: float = 5e-4
    faults: tuple[str, ...] = ()
    fault_seed: int = 0
    fault_log: str | None = None


def load_factory(path: str) -> Callable[..., Any]:
    """The callable at ``"module:attr"``; raises DriverError naming the path otherwise."""
    module, _, attr = path.partition(":")
    try:
        factory: Callable[..., Any] = getattr(importlib.import_module(module), attr)
        return factory
    except (ImportError, AttributeError, ValueError) as e:
        raise DriverError(f"cannot load backend {path!r} (expected 'module:callable'): {e}") from e


def build_server(spec: ServeSpec) -> DriverServer:
    """Construct the backend, reset its scene if asked, and wrap it (not started)."""
    config = load_robot_config(Path(spec.robot_yaml) if spec.robot_yaml else None)
    backend = load_factory(spec.backend)(config, **spec.backend_kwargs)
    if spec.scene is not None and callable(getattr(backend, "reset_scene", None)):
        backend.reset_scene(dict(spec.scene))
    faults = DriverFaults(spec.faults, spec.fault_seed, spec.fault_log) if spec.faults else None
    return DriverServer(backend, config, spec.port, listen=spec.listen, params=spec.params, faults=faults)


def serve_until_signal(spec: ServeSpec, ready: MpEvent | None = None,
                       on_ready: Callable[[], None] | None = None) -> None:
    """Serve until SIGINT/SIGTERM, then close cleanly (the entry of a spawned server process too).

    Args:
        spec: what to serve.
        ready: set once the driver serves (its token is declared).
        on_ready: called once the driver serves.
    """
    # a driver process: hand the GIL from the stepping thread to query handlers within 0.5 ms
    sys.setswitchinterval(spec.switch_interval_s)
    stop = threading.Event()
    for sig in (signal.SIGINT, signal.SIGTERM):
        signal.signal(sig, lambda *_: stop.set())
    server = build_server(spec)
    try:
        server.start()
        if ready is not None:
            ready.set()
        if on_ready is not None:
            on_ready()
        while not stop.wait(0.2):
            pass
    finally:
        server.close()
        close = getattr(server.backend, "close", None)
        if callable(close):
            close()


class ServerProcess:
    """A driver in a ``spawn``-ed child process (DESIGN.md §5: never ``fork`` a zenoh holder)."""

    def __init__(self, spec: ServeSpec) -> None:
        ctx = mp.get_context("spawn")
        self._ready = ctx.Event()
        self.spec = spec
        self.process = ctx.Process(target=serve_until_signal, args=(spec, self._ready), daemon=True,
                                   name=f"driver:{spec.port}")

    def start(self, timeout_s: float = 60.0) -> ServerProcess:
        """Start the child and wait until the driver serves; raises DriverError if it does not."""
        self.process.start()
        deadline = time.monotonic() + timeout_s
        while not self._ready.wait(0.1) and self.process.is_alive() and time.monotonic() < deadline:
            pass
        if not self._ready.is_set():
            died = not self.process.is_alive()
            self.stop()
            why = f"exited with code {self.process.exitcode}" if died else f"not ready within {timeout_s} s"
            raise DriverError(f"driver process on port {self.spec.port} {why} before serving")
        return self

    @property
    def pid(self) -> int:
        assert self.process.pid is not None
        return self.process.pid

    def stop(self, timeout_s: float = 5.0) -> int | None:
        """SIGTERM, wait, SIGKILL if needed; returns the exit code."""
        if self.process.is_alive():
            os.kill(self.pid, signal.SIGCONT)  # a frozen driver (SIGSTOP) must run to handle SIGTERM
            self.process.terminate()
            self.process.join(timeout_s)
        if self.process.is_alive():
            self.process.kill()
            self.process.join(timeout_s)
        return self.process.exitcode

    def __enter__(self) -> ServerProcess:
        return self.start()

    def __exit__(self, *exc: object) -> None:
        self.stop()
