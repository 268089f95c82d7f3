"""The executive side of the wire protocol (DESIGN.md §5): :class:`RobotClient`.

A zenoh client session connected to the driver's router. The client watches the driver's
liveliness token (``alive/driver``): when it disappears (process killed: at once; process frozen:
after the 1 s transport lease) ``driver_alive`` turns False, the registered callbacks run, and
every pending or later call fails with :class:`DriverLost`. A query with zero replies is a failure
(``DriverLost`` if the token is gone, else ``DriverTimeout``), never silence.
"""

from __future__ import annotations

import json
import logging
import threading
import time
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any, TypeVar

import numpy as np
import zenoh

from core.robot_config import RobotConfig
from core.trajectory import TrajectoryData
from drivers import codec
from drivers.access import Credentials
from drivers.clock import REALTIME
from drivers.codec_camera import decode_camera_info, decode_image, decode_transform
from drivers.errors import (
    ESTOP_PREFIX,
    DecodeError,
    DriverLost,
    DriverTimeout,
    EStopActive,
    GoalRejected,
    ZenohConfigError,
)
from drivers.keys import CAPTURE_PARTS, Keys
from drivers.types import HandResult, JointStateData, RgbdFrame
from drivers.zconfig import DEFAULT_PORT, client_config, loopback, open_session

log = logging.getLogger(__name__)
T = TypeVar("T")


@dataclass(frozen=True)
class ExecutionResult:
    """Outcome of :meth:`RobotClient.execute`.

    status: ``succeeded`` or ``aborted`` (driver verdict), ``driver_lost`` or ``driver_timeout``.
    error: the driver's error code (``cancelled``, ``preempted``, ``estop``, ``deadline``,
        ``executive_lost``, ``tracking``) or ``driver_lost``/``driver_timeout``; empty on success.
    """

    goal_id: str
    status: str
    error: str = ""
    message: str = ""
    duration_s: float = 0.0
    tracking_error_max: float | None = None

    @property
    def success(self) -> bool:
        return self.status == "succeeded"


class RobotClient:
    """Typed access to one driver (use as a context manager; it closes its session).

    Args:
        config: robot config; its name sets the key prefix.
        connect: the driver's router endpoint, default loopback port 7447.
        wait_driver_s: how long ``__enter__`` waits for the driver's token [s, wall].
        on_driver_lost: called once (from a zenoh thread) when the driver's token disappears.
        credentials: user and password for a secure router (``regrasp sim --secure``), or None.
    """

    def __init__(self, config: RobotConfig, connect: str = loopback(DEFAULT_PORT), *,
                 wait_driver_s: float = 5.0, on_driver_lost: Callable[[], None] | None = None,
                 credentials: Credentials | None = None) -> None:
        self.config = config
        self.connect = connect
        self.credentials = credentials
        self.keys = Keys(config.name)
        self._wait_driver_s = wait_driver_s
        self._lost_callbacks: list[Callable[[], None]] = [on_driver_lost] if on_driver_lost else []
        self._alive = threading.Event()
        self._lost = threading.Event()
        self._lost_at: float | None = None
        self._session: zenoh.Session | None = None
        self._decls: list[Any] = []
        self._exec_token: Any = None
        self._state_lock = threading.Lock()
        self._state: JointStateData | None = None
        self._state_event = threading.Event()
        self._safety_event = threading.Event()
        self._state_callbacks: list[Callable[[JointStateData], None]] = []
        self._safety: dict[str, Any] = {}
        self._goal_lock = threading.Lock()
        self._goal_id: str | None = None
        self._pending_lock = threading.Lock()
        self._pending: set[zenoh.CancellationToken] = set()

    # --- lifecycle ---------------------------------------------------------------------------
    def __enter__(self) -> RobotClient:
        self.open()
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    def open(self) -> None:
        """Connect and wait for the driver's liveliness token.

        Raises:
            DriverLost: no driver token within ``wait_driver_s``.
        """
        # a malformed endpoint raises ZenohConfigError here
        conf = client_config(self.connect, credentials=self.credentials)
        deadline = time.monotonic() + self._wait_driver_s
        while True:  # the driver's router may not listen yet: retry until wait_driver_s
            try:
                s = self._session = open_session(conf, f"client of {self.connect}")
                break
            except ZenohConfigError as e:
                if time.monotonic() >= deadline:
                    who = f" as {self.credentials.user!r} (wrong password?)" if self.credentials else ""
                    raise DriverLost(f"no driver {self.config.name!r} at {self.connect}{who}: {e}") from e
                time.sleep(0.2)
        k = self.keys
        self._decls.append(s.declare_subscriber(k.joints, self._on_joints))
        self._decls.append(s.declare_subscriber(k.safety_state, self._on_safety))
        self._decls.append(s.liveliness().declare_subscriber(k.alive_driver, self._on_driver, history=True))
        if not self._alive.wait(max(0.05, deadline - time.monotonic())):
            self.close()
            raise DriverLost(f"no driver {self.config.name!r} at {self.connect} within {self._wait_driver_s} s")

    def close(self) -> None:
        """Release the executive token, undeclare everything and close the session (idempotent)."""
        self.release_executive_alive()
        for d in reversed(self._decls):
            try:
                d.undeclare()
            except Exception:  # session already closing
                pass
        self._decls.clear()
        if self._session is not None:
            session, self._session = self._session, None
            try:
                session.close()
            except Exception as e:  # e.g. "close operation timed out" with a frozen driver
                log.warning("closing the zenoh session failed: %s", e)

    @property
    def session(self) -> zenoh.Session:
        """The open zenoh session (for the executive's own publishers, e.g. ``bt/snapshot``)."""
        if self._session is None:
            raise DriverLost(f"the client of {self.connect} is closed")
        return self._session

    # --- liveliness --------------------------------------------------------------------------
    @property
    def driver_alive(self) -> bool:
        """True while the driver's liveliness token is present."""
        return self._alive.is_set() and not self._lost.is_set()

    @property
    def driver_lost_at(self) -> float | None:
        """``time.monotonic()`` when the token disappeared, or None."""
        return self._lost_at

    def add_lost_callback(self, callback: Callable[[], None]) -> None:
        """Call ``callback()`` when the driver is lost (at once if it already is)."""
        self._lost_callbacks.append(callback)
        if self._lost.is_set():
            callback()

    def wait_lost(self, timeout_s: float) -> bool:
        """Block until the driver is lost or ``timeout_s`` [s, wall] passed; True if lost."""
        return self._lost.wait(timeout_s)

    def _on_driver(self, sample: zenoh.Sample) -> None:
        if sample.kind == zenoh.SampleKind.PUT:
            self._lost.clear()
            self._lost_at = None
            self._alive.set()
            return
        self._lost_at = time.monotonic()
        self._lost.set()
        with self._pending_lock:
            pending = list(self._pending)
        for token in pending:  # wake every blocked get now rather than at its timeout
            token.cancel()
        log.warning("driver %s lost (liveliness token gone)", self.config.name)
        for cb in list(self._lost_callbacks):
            try:
                cb()
            except Exception:
                log.exception("driver-lost callback failed")

    def _check_alive(self) -> None:
        if self._lost.is_set() or self._session is None:
            raise DriverLost(f"driver {self.config.name!r} at {self.connect} is lost")

    def declare_executive_alive(self) -> None:
        """Declare ``alive/executive``: the driver holds position when it disappears."""
        if self._exec_token is None and self._session is not None:
            self._exec_token = self._session.liveliness().declare_token(self.keys.alive_executive)

    def release_executive_alive(self) -> None:
        if self._exec_token is not None:
            try:
                self._exec_token.undeclare()
            except Exception:  # session already closing
                pass
            self._exec_token = None

    # --- queries -----------------------------------------------------------------------------
    def _query(self, key: str, payload: bytes | None, timeout_s: float, *,
               any_key: bool = False) -> list[zenoh.Reply]:
        """All replies of one ``get``; raises DriverLost/DriverTimeout instead of returning none.

        The get is registered so that losing the driver cancels it at once (see ``_on_driver``).
        """
        self._check_alive()
        assert self._session is not None
        token = zenoh.CancellationToken()
        with self._pending_lock:
            self._pending.add(token)
        t0 = time.monotonic()
        try:
            handler = self._session.get(key, payload=payload, timeout=timeout_s, cancellation_token=token,
                                        accept_replies=zenoh.ReplyKeyExpr.ANY if any_key else None,
                                        consolidation=zenoh.ConsolidationMode.NONE,
                                        express=True)  # no tx batching: replies inherit it
            replies = list(handler)  # blocks until the query is final: all replies, timeout or cancel
        except Exception as e:
            raise DriverLost(f"query {key} failed: {e}") from e
        finally:
            with self._pending_lock:
                self._pending.discard(token)
        if self._lost.is_set():
            raise DriverLost(f"driver {self.config.name!r} lost while waiting on {key}")
        if not replies:
            if time.monotonic() - t0 < 0.9 * timeout_s:  # finalised early: no queryable answers any more
                self._lost.wait(0.1)  # its liveliness token usually goes in the same instant
                raise DriverLost(f"no reply on {key}: the driver is gone")
            raise DriverTimeout(f"no reply on {key} within {timeout_s:.3g} s")
        return replies

    def _one(self, key: str, payload: bytes | None, timeout_s: float) -> bytes:
        reply = self._query(key, payload, timeout_s)[0]
        return _sample(reply).payload.to_bytes()

    # --- state -------------------------------------------------------------------------------
    def _on_joints(self, sample: zenoh.Sample) -> None:
        try:
            js = codec.decode_joint_state(sample.payload.to_bytes())
        except DecodeError:
            log.warning("malformed joint state dropped")
            return
        with self._state_lock:
            self._state = js
        self._state_event.set()
        for cb in list(self._state_callbacks):
            cb(js)

    def add_state_callback(self, callback: Callable[[JointStateData], None]) -> None:
        """Call ``callback(state)`` (from a zenoh thread, keep it short) on every joint-state message."""
        self._state_callbacks.append(callback)

    def _on_safety(self, sample: zenoh.Sample) -> None:
        try:
            self._safety = codec.decode_json_object(sample.payload.to_bytes())
            self._safety_event.set()
        except DecodeError:
            log.warning("malformed safety state dropped")

    def joint_state(self, timeout_s: float = 1.0) -> JointStateData:
        """The latest published state of every joint (waits up to ``timeout_s`` for the first)."""
        self._check_alive()
        if not self._state_event.wait(timeout_s):
            self._check_alive()
            raise DriverTimeout(f"no joint state on {self.keys.joints} within {timeout_s} s")
        with self._state_lock:
            assert self._state is not None
            return self._state

    def safety_state(self) -> dict[str, Any]:
        """The latest safety/state JSON (empty until the first arrives, at least every 0.5 s)."""
        return dict(self._safety)

    def clock(self, timeout_s: float = 2.0) -> str:
        """The driver's clock (drivers/clock.py) from its safety state; ``realtime`` when it names none
        (hardware), waiting up to ``timeout_s`` for the first safety state."""
        self._check_alive()
        self._safety_event.wait(timeout_s)
        return str(self._safety.get("clock", REALTIME))

    def _state_at(self, stamp_s: float | None, timeout_s: float = 1.0) -> None:
        """Wait until the latest joint state is stamped ``stamp_s`` or later (the driver published it before its
        reply, so it is on its way): a caller reading the state after a reply reads the state of that moment."""
        if stamp_s is None:
            return
        deadline = time.monotonic() + timeout_s
        while time.monotonic() < deadline:
            with self._state_lock:
                if self._state is not None and self._state.stamp_s >= float(stamp_s) - 1e-9:
                    return
            time.sleep(0.001)

    # --- motion ------------------------------------------------------------------------------
    def send_goal(self, trajectory: TrajectoryData, timeout_s: float = 2.0) -> str:
        """Submit a goal; returns its id. Raises GoalRejected with the driver's reason.

        A malformed accept reply leaves the goal's id unknown while the arms may move: every goal is
        cancelled (best effort) and GoalRejected raised.
        """
        reply = self._one(self.keys.goal, codec.encode_trajectory(trajectory), timeout_s)
        try:
            obj = codec.decode_json_object(reply, ("goal_id",))
        except DecodeError as e:
            try:
                self.cancel("*")
            except Exception as c:  # the driver may be gone as well: the reason above still stands
                log.warning("cancelling after a malformed goal reply failed: %s", c)
            raise GoalRejected(f"malformed reply to the goal ({e}); every goal was cancelled") from e
        goal_id = str(obj["goal_id"])
        with self._goal_lock:
            self._goal_id = goal_id
        return goal_id

    def wait_result(self, goal_id: str, timeout_s: float) -> ExecutionResult:
        """Wait for the end of ``goal_id``; a lost or silent driver is a failed result, not an exception."""
        def ask() -> dict[str, Any]:
            return codec.decode_json_object(
                self._one(self.keys.result, codec.encode_json({"goal_id": goal_id}), timeout_s), ("status",))

        try:
            obj = _again_on_garbage(f"result of {goal_id}", ask)
        except DriverLost as e:
            return ExecutionResult(goal_id, "driver_lost", "driver_lost", str(e))
        except DriverTimeout as e:
            return ExecutionResult(goal_id, "driver_timeout", "driver_timeout", str(e))
        finally:
            with self._goal_lock:
                if self._goal_id == goal_id:
                    self._goal_id = None
        self._state_at(obj.get("state_stamp_s"))
        return ExecutionResult(goal_id, str(obj["status"]), str(obj.get("error", "")), str(obj.get("message", "")),
                               float(obj.get("duration_s") or 0.0), obj.get("tracking_error_max"))

    def execute(self, trajectory: TrajectoryData, timeout_s: float | None = None) -> ExecutionResult:
        """Run ``trajectory`` to its end (goal, then result); :meth:`cancel` from another thread stops it.

        Args:
            trajectory: joints of any subset of the robot; all move synchronised.
            timeout_s: wall time to wait for the result [s]; default duration + 5 s.

        Raises:
            GoalRejected: the driver refused the goal (reason attached).
            DriverLost: the driver is gone before the goal was accepted.
        """
        goal_id = self.send_goal(trajectory)
        return self.wait_result(goal_id, timeout_s if timeout_s is not None else trajectory.duration_s + 5.0)

    def cancel(self, goal_id: str | None = None, timeout_s: float = 1.0) -> bool:
        """Cancel ``goal_id`` (default: the goal this client is executing); True if one was stopped."""
        with self._goal_lock:
            gid = goal_id or self._goal_id
        if gid is None:
            return False
        obj = codec.decode_json_object(self._one(self.keys.cancel, codec.encode_json({"goal_id": gid}), timeout_s))
        return bool(obj.get("cancelled", False))

    # --- hands -------------------------------------------------------------------------------
    def hand(self, side: str, positions: dict[str, float], max_efforts: dict[str, float] | None = None,
             timeout_s: float = 10.0) -> HandResult:
        """Drive ``side``'s hand joints to ``positions`` [rad] under ``max_efforts`` [N m]; reply once settled.

        Raises:
            GoalRejected: unknown joints, out-of-limit or non-finite targets, e-stop.
            DecodeError: two malformed replies in a row (a command is sent again after one).
        """
        return _again_on_garbage(f"{side} hand", lambda: self._hand_once(side, positions, max_efforts, timeout_s))

    def _hand_once(self, side: str, positions: dict[str, float], max_efforts: dict[str, float] | None,
                   timeout_s: float) -> HandResult:
        names = tuple(positions)
        efforts = np.array([(max_efforts or {}).get(n, 1.0) for n in names], np.float64)
        cmd = JointStateData(names, np.array([positions[n] for n in names], np.float64), np.zeros(len(names)),
                             efforts, 0.0)
        reply = self._query(self.keys.hand(side), codec.encode_joint_state(cmd), timeout_s)[0]
        sample = _sample(reply)
        state = codec.decode_joint_state(sample.payload.to_bytes())
        meta: dict[str, Any] = {"settled": True, "stalled": []}
        if sample.attachment is not None:
            try:
                meta = json.loads(sample.attachment.to_bytes())
            except json.JSONDecodeError as e:
                raise DecodeError(f"hand reply attachment is not JSON: {e}") from e
        self._state_at(meta.get("state_stamp_s"))
        return HandResult(state, tuple(str(n) for n in meta.get("stalled", ())), bool(meta.get("settled", True)))

    # --- camera ------------------------------------------------------------------------------
    def capture(self, camera: str = "head", timeout_s: float = 10.0) -> RgbdFrame:
        """One registered RGB-D frame: four replies (rgb, depth, info, pose) with one stamp.

        Raises:
            DecodeError: a part is missing, malformed, or the stamps differ, twice in a row (a capture is
                asked again after one such frame).
        """
        return _again_on_garbage(f"capture of {camera!r}", lambda: self._capture_once(camera, timeout_s))

    def _capture_once(self, camera: str, timeout_s: float) -> RgbdFrame:
        replies = self._query(self.keys.capture(camera), None, timeout_s, any_key=True)
        parts: dict[str, bytes] = {}
        for r in replies:
            sample = _sample(r)
            parts[str(sample.key_expr).rsplit("/", 1)[-1]] = sample.payload.to_bytes()
        missing = [p for p in CAPTURE_PARTS if p not in parts]
        if missing:
            raise DecodeError(f"capture of {camera!r} lacks part(s) {missing}")
        rgb, t_rgb, _ = decode_image(parts["rgb"])
        depth, t_depth, _ = decode_image(parts["depth"])
        K, _, _, t_info = decode_camera_info(parts["info"])
        T_world_camera, t_pose, _, _ = decode_transform(parts["pose"])
        if len({t_rgb, t_depth, t_info, t_pose}) != 1:
            raise DecodeError(f"capture parts carry different stamps {t_rgb, t_depth, t_info, t_pose}")
        return RgbdFrame(rgb, depth, K, T_world_camera, t_rgb, camera)

    # --- safety ------------------------------------------------------------------------------
    def estop(self) -> None:
        """Engage the e-stop: the driver holds and refuses motion until :meth:`reset`."""
        self._check_alive()
        assert self._session is not None
        self._session.put(self.keys.estop, codec.encode_bool(True), express=True,
                          priority=zenoh.Priority.REAL_TIME)

    def reset(self) -> None:
        """Release the e-stop."""
        self._check_alive()
        assert self._session is not None
        self._session.put(self.keys.reset, codec.encode_bool(True))

    # --- sim only ----------------------------------------------------------------------------
    def reset_scene(self, spec: dict[str, Any], timeout_s: float = 120.0) -> dict[str, Any]:
        """Sim only: reset the scene ``{category, instance, yaw_deg, seed}``; returns what was loaded."""
        return codec.decode_json_object(self._one(self.keys.sim_reset, codec.encode_json(spec), timeout_s))

    def evaluate(self, timeout_s: float = 30.0) -> dict[str, Any]:
        """Sim only: the ground-truth evaluation (never feed it to the pipeline)."""
        return codec.decode_json_object(self._one(self.keys.sim_evaluate, None, timeout_s))


def _again_on_garbage(what: str, ask: Callable[[], T]) -> T:
    """An idempotent query asked a second time when its reply is malformed (a second DecodeError propagates)."""
    try:
        return ask()
    except DecodeError as e:
        log.warning("%s: malformed reply (%s); asking again", what, e)
        return ask()


def _sample(reply: zenoh.Reply) -> zenoh.Sample:
    """The reply's sample; a ``reply_err`` is raised as EStopActive (e-stop refusals) or GoalRejected."""
    if reply.ok is not None:
        return reply.ok
    reason = reply.err.payload.to_bytes().decode(errors="replace") if reply.err is not None else "empty reply"
    if reason.startswith(ESTOP_PREFIX):
        raise EStopActive(reason)
    raise GoalRejected(reason)
