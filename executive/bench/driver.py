"""``regrasp bench driver``: wire-protocol latencies and liveliness detection (DESIGN.md §8).

Every figure is measured over real zenoh on loopback against a driver in a spawned process:
- goal_roundtrip_ms_p50: accept + result of a one-step trajectory (2 ms of robot time);
- capture_ms_p50: one 960x540 RGB-D capture, four parts, decoded into an RgbdFrame, with the
  backend's frame already rendered (the backend caches it), so rendering is excluded;
- state_rate_hz: joint-state messages per wall second received by a client while idle;
- driver_loss_detect_ms: SIGKILL / SIGSTOP of a fresh driver process to the client's DriverLost.
"""

from __future__ import annotations

import argparse
import os
import signal
import socket
import statistics
import threading
import time
from typing import Any

import numpy as np

from core.errors import InvalidInput
from core.robot_config import RobotConfig, load_robot_config
from core.trajectory import TrajectoryData
from drivers.client import RobotClient
from drivers.serve import KINEMATIC, ServerProcess, ServeSpec
from drivers.zconfig import loopback
from executive.bench import emit

HELP = "driver latencies: goal round trip, capture transport, joint-state rate, loss detection"
TARGETS = {"goal_roundtrip_ms_p50": 1.0, "capture_ms_p50": 10.0, "state_rate_hz": 50.0,
           "crash_ms": 500.0, "freeze_ms": 1500.0}
CACHED_SIM = "executive.bench.driver:cached_sim_backend"


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--backend", choices=("kinematic", "sim"), default="kinematic",
                        help="robot behind the driver: pure kinematics (default) or the PyBullet stand-in")
    parser.add_argument("--goals", type=int, default=200, help="goal round trips (default 200)")
    parser.add_argument("--captures", type=int, default=30, help="captures (default 30)")
    parser.add_argument("--state-s", type=float, default=2.0, help="seconds to count joint states (default 2)")
    parser.add_argument("--loss-trials", type=int, default=3, help="kill and freeze trials each (default 3)")


class _CachedCapture:
    """Wraps a backend so that ``capture`` renders once and then returns the cached frame."""

    def __init__(self, backend: Any) -> None:
        self._backend = backend
        self._frames: dict[str, Any] = {}

    def capture(self, camera: str) -> Any:
        if camera not in self._frames:
            self._frames[camera] = self._backend.capture(camera)
        return self._frames[camera]

    def __getattr__(self, name: str) -> Any:
        return getattr(self._backend, name)


def cached_sim_backend(config: RobotConfig, **kwargs: Any) -> Any:
    """The PyBullet stand-in with a cached camera frame (factory for the spawned driver)."""
    from sim.backend import SimBackend

    return _CachedCapture(SimBackend(config, **kwargs))


def free_port() -> int:
    """A free loopback TCP port chosen by the OS."""
    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as s:
        s.bind(("127.0.0.1", 0))
        return int(s.getsockname()[1])


def _spec(backend: str, port: int) -> ServeSpec:
    return ServeSpec(backend=KINEMATIC if backend == "kinematic" else CACHED_SIM, port=port)


def measure_goal_roundtrip(client: RobotClient, config: RobotConfig, n: int) -> list[float]:
    """Wall ms of send_goal + wait_result for ``n`` one-step trajectories of the left arm."""
    names = config.groups["left_arm"]
    out = []
    for i in range(n):
        q = client.joint_state().as_dict()
        q0 = np.array([q[j] for j in names])
        step = 1e-4 if i % 2 == 0 else -1e-4
        traj = TrajectoryData(names, np.array([0.002]), (q0 + step)[None, :])
        t0 = time.perf_counter()
        result = client.wait_result(client.send_goal(traj), 2.0)
        out.append((time.perf_counter() - t0) * 1e3)
        if not result.success:
            raise RuntimeError(f"bench goal failed: {result}")
    return out


def measure_capture(client: RobotClient, n: int) -> list[float]:
    client.capture()  # the backend renders (and caches) this one
    client.capture()
    out = []
    for _ in range(n):
        t0 = time.perf_counter()
        frame = client.capture()
        out.append((time.perf_counter() - t0) * 1e3)
        assert frame.rgb.shape[:2] == frame.depth.shape
    return out


def measure_state_rate(client: RobotClient, seconds: float) -> dict[str, float]:
    stamps: list[float] = []
    lock = threading.Lock()
    last = [client.joint_state().stamp_s]

    t_end = time.perf_counter() + seconds
    while time.perf_counter() < t_end:
        js = client.joint_state()
        with lock:
            if js.stamp_s != last[0]:
                stamps.append(js.stamp_s)
                last[0] = js.stamp_s
        time.sleep(0.0005)
    # the poll above may miss messages: count them with a dedicated subscriber too
    count = [0]
    assert client._session is not None  # bench-only: a raw subscriber on the same session
    sub = client._session.declare_subscriber(client.keys.joints, lambda s: count.__setitem__(0, count[0] + 1))
    t0 = time.perf_counter()
    time.sleep(seconds)
    wall = time.perf_counter() - t0
    sub.undeclare()
    robot_span = stamps[-1] - stamps[0] if len(stamps) > 1 else float("nan")
    return {"wall_hz": count[0] / wall, "robot_hz": (len(stamps) - 1) / robot_span if len(stamps) > 1 else 0.0}


def measure_loss(backend: str, config: RobotConfig, sig: signal.Signals, trials: int) -> list[float]:
    """ms from sending ``sig`` to a fresh driver until the client has seen it lost."""
    out = []
    for _ in range(trials):
        port = free_port()
        server = ServerProcess(_spec(backend, port)).start()
        try:
            with RobotClient(config, loopback(port)) as client:
                client.joint_state()
                t0 = time.monotonic()
                os.kill(server.pid, sig)
                if not client.wait_lost(5.0):
                    raise RuntimeError(f"driver loss after {sig.name} not seen within 5 s")
                assert client.driver_lost_at is not None
                out.append((client.driver_lost_at - t0) * 1e3)
                if sig == signal.SIGSTOP:
                    os.kill(server.pid, signal.SIGKILL)  # a session close with a frozen peer waits ~10 s
        finally:
            server.stop()
    return out


def _stats(ms: list[float]) -> dict[str, float]:
    return {"p50": round(statistics.median(ms), 4), "p90": round(float(np.percentile(ms, 90)), 4),
            "max": round(max(ms), 4), "n": len(ms)}


def run(args: argparse.Namespace) -> int:
    for flag in ("goals", "captures", "loss_trials"):
        if getattr(args, flag) < 1:
            raise InvalidInput(f"--{flag.replace('_', '-')} must be >= 1")
    config = load_robot_config()
    port = free_port()
    with ServerProcess(_spec(args.backend, port)) as server, RobotClient(config, loopback(port)) as client:
        client.joint_state()
        goal_ms = measure_goal_roundtrip(client, config, args.goals)
        capture_ms = measure_capture(client, args.captures)
        rate = measure_state_rate(client, args.state_s)
        del server
    crash_ms = measure_loss(args.backend, config, signal.SIGKILL, args.loss_trials)
    freeze_ms = measure_loss(args.backend, config, signal.SIGSTOP, args.loss_trials)
    result: dict[str, Any] = {
        "goal_roundtrip_ms_p50": round(statistics.median(goal_ms), 4),
        "capture_ms_p50": round(statistics.median(capture_ms), 4),
        "state_rate_hz": round(rate["wall_hz"], 2),
        "driver_loss_detect_ms": {"crash": round(max(crash_ms), 2), "freeze": round(max(freeze_ms), 2)},
        "details": {"backend": args.backend, "goal_roundtrip_ms": _stats(goal_ms), "capture_ms": _stats(capture_ms),
                    "state_rate_robot_hz": round(rate["robot_hz"], 2), "crash_ms": _stats(crash_ms),
                    "freeze_ms": _stats(freeze_ms), "targets": TARGETS,
                    "note": "driver_loss_detect_ms are the worst of the trials; capture excludes rendering"},
    }
    checks = {"goal_roundtrip_ms_p50": result["goal_roundtrip_ms_p50"] <= TARGETS["goal_roundtrip_ms_p50"],
              "capture_ms_p50": result["capture_ms_p50"] <= TARGETS["capture_ms_p50"],
              "state_rate_hz": result["state_rate_hz"] >= TARGETS["state_rate_hz"],
              "crash": max(crash_ms) <= TARGETS["crash_ms"], "freeze": max(freeze_ms) <= TARGETS["freeze_ms"]}
    result["details"]["meets_target"] = checks
    emit(result, getattr(args, "json", None))
    return 0
