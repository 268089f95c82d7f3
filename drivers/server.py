"""The robot side of the wire protocol (DESIGN.md §5): :class:`DriverServer` wraps a backend.

Its zenoh session is a router on ``tcp/127.0.0.1:<port>`` (another address only when given
``listen``); with ``params.credentials_file`` it admits only known users and applies the access
control of ``config/zenoh/access_control.json5`` (the driver's own session is not filtered).
One lock guards every backend call. A stepping thread advances the backend by the clock of
``params.clock`` (drivers/clock.py): under ``fast`` as fast as it steps while something moves (a
trajectory, a hand command, a scene not at rest) and at ``idle_rtf`` x real time otherwise, so an idle
server sleeps; under ``realtime`` at 1x throughout; under ``lockstep`` only while the robot has something
to do and for a bounded settle of the scene after it: the goal's result and the hand's reply wait for the
settle's end, and then robot time stands still until the next command. Queryables reply at once (goal, cancel) or from
worker threads (result, hand, capture, sim) so that zenoh's own threads are never blocked.
"""

from __future__ import annotations

import functools
import json
import logging
import threading
import time
from collections.abc import Callable
from concurrent.futures import ThreadPoolExecutor
from typing import Any

import numpy as np
import zenoh

from core.errors import InvalidInput
from core.robot_config import RobotConfig
from core.trajectory import TrajectoryData
from drivers import codec
from drivers.backend import Backend
from drivers.clock import LOCKSTEP, REALTIME
from drivers.codec_camera import encode_camera_info, encode_image, encode_transform
from drivers.errors import ESTOP_PREFIX, DriverError
from drivers.faults import DriverFaults, Fired
from drivers.goals import ABORTED, SUCCEEDED, Goal, GoalBook
from drivers.keys import HAND_SIDES, Keys
from drivers.safety import LimitTable, check_goal
from drivers.server_params import ServerParams
from drivers.shm import ShmPool
from drivers.zconfig import DEFAULT_PORT, loopback, open_session, router_config

log = logging.getLogger(__name__)
SETTLE_STILL_S = 0.1  # lockstep: the scene at rest this long [s, robot time] ends the settle
QUANTUM_DIGITS = 9  # lockstep: goals and hand targets are rounded to 1e-9 (rad, s)
LOCKSTEP_IDLE_PERIOD_S = 0.05  # lockstep, nothing to do: the still state is published again this often [s, wall]


class DriverServer:
    """Serve ``backend`` over zenoh until :meth:`close` (use as a context manager).

    Args:
        backend: the robot (see :class:`drivers.backend.Backend`).
        config: robot config; its name sets the key prefix ``rbt/<name>/``.
        port: loopback TCP port of the router.
        listen: endpoint to listen on instead of loopback (e.g. ``tcp/0.0.0.0:7447``).
        params: stepping, timing and safety parameters.
        faults: injected faults (drivers/faults.py), asked at the trigger points; None for none.
    """

    def __init__(self, backend: Backend, config: RobotConfig, port: int = DEFAULT_PORT, *,
                 listen: str | None = None, params: ServerParams | None = None,
                 faults: DriverFaults | None = None) -> None:
        self.backend = backend
        self.faults = faults
        self._goal_faults: list[tuple[str, float, Fired]] = []  # (goal id, robot time it acts, firing)
        self._left_closed = False
        self.config = config
        self.params = params or ServerParams()
        self.endpoint = listen or loopback(port)
        self.keys = Keys(config.name)
        self.limits = backend.joint_limits()
        self._limit_table = LimitTable(self.limits)
        self._names = tuple(backend.joint_names())
        self._lock = threading.RLock()
        self._wake = threading.Event()
        self._stop = threading.Event()
        self._contending = 0
        self._goals = GoalBook()
        self._hands_pending: dict[str, float] = {}  # side -> robot time it gives up
        self._hand_done: dict[str, threading.Event] = {}
        self._lockstep = self.params.clock == LOCKSTEP
        self._deferred: list[threading.Event] = []  # lockstep: replies released when the settle ends
        self._settle_until: float | None = None
        self._still_s = 0.0
        self._last_pub_s = -1.0
        self._estop = False
        self._estop_stamp_s: float | None = None
        self._executives = 0
        self._hold_reason = ""
        self._session: zenoh.Session | None = None
        self._decls: list[Any] = []
        self._threads: list[threading.Thread] = []
        self._pool = ThreadPoolExecutor(max_workers=32, thread_name_prefix="driver-query")
        self._shm = ShmPool(self.params.shm_pool_bytes, self.params.shm)
        self._supports_sim = all(callable(getattr(backend, m, None)) for m in ("reset_scene", "evaluate"))

    # --- lifecycle ---------------------------------------------------------------------------
    def __enter__(self) -> DriverServer:
        self.start()
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    def start(self) -> None:
        """Open the router session, declare every key, start stepping; the alive token comes last."""
        conf = router_config(self.endpoint, shm=self.params.shm, dictionary_file=self.params.credentials_file,
                             robot=self.config.name)
        s = self._session = open_session(conf, f"driver router on {self.endpoint}")
        k = self.keys
        self._pub_joints = s.declare_publisher(k.joints, congestion_control=zenoh.CongestionControl.DROP,
                                               express=True)
        self._pub_safety = s.declare_publisher(k.safety_state)
        self._decls += [self._pub_joints, self._pub_safety]
        self._queryable(k.goal, self._on_goal)
        self._queryable(k.cancel, self._on_cancel)
        self._queryable(k.result, self._on_result_query)
        for side in HAND_SIDES:
            self._queryable(k.hand(side), self._worker(functools.partial(self._on_hand, side=side)))
        cam = self.config.camera.name
        self._queryable(k.capture(cam), self._worker(lambda q: self._on_capture(q, cam)))
        if self._supports_sim:
            self._queryable(k.sim_reset, self._worker(self._on_sim_reset))
            self._queryable(k.sim_evaluate, self._worker(self._on_sim_evaluate))
        self._decls.append(s.declare_subscriber(k.estop, self._on_estop))
        self._decls.append(s.declare_subscriber(k.reset, self._on_reset))
        self._decls.append(s.liveliness().declare_subscriber(k.alive_executive, self._on_executive, history=True))
        for target in (self._step_loop, self._safety_loop):
            t = threading.Thread(target=target, name=f"driver-{target.__name__}", daemon=True)
            t.start()
            self._threads.append(t)
        self._decls.append(s.liveliness().declare_token(k.alive_driver))
        log.info("driver %s serving on %s (shm: %s)", self.config.name, self.endpoint,
                 "on" if self._shm.available else self._shm.reason)

    def close(self) -> None:
        """Stop stepping, undeclare everything and close the session (idempotent)."""
        self._stop.set()
        self._wake.set()
        for t in self._threads:
            t.join(timeout=2.0)
        self._threads.clear()
        self._pool.shutdown(wait=True, cancel_futures=True)
        for d in reversed(self._decls):
            try:
                d.undeclare()
            except Exception:  # already gone with a closing session
                pass
        self._decls.clear()
        if self._session is not None:
            session, self._session = self._session, None
            try:
                session.close()
            except Exception as e:  # a peer frozen mid-close
                log.warning("closing the zenoh session failed: %s", e)

    def wait_closed(self, stop: threading.Event) -> None:
        """Block until ``stop`` is set (signal handlers set it), then close."""
        while not stop.wait(0.2):
            pass
        self.close()

    # --- backend access ----------------------------------------------------------------------
    def _locked(self) -> _Contend:
        return _Contend(self)

    @property
    def estopped(self) -> bool:
        return self._estop

    def _busy(self) -> bool:
        if self._goals.active is not None or self._hands_pending:
            return True
        if self._lockstep:
            return bool(self._deferred)
        at_rest = getattr(self.backend, "scene_at_rest", None)
        return bool(callable(at_rest) and not at_rest())

    def _rtf(self, busy: bool) -> float | None:
        """Real-time factor of the stepping (None: flat out)."""
        if self.params.clock == REALTIME:
            return 1.0
        return self.params.busy_rtf if busy else self.params.idle_rtf

    def _release(self) -> None:
        """Lockstep: a new command arrived or the settle ended; send what waited for it (caller holds the lock)."""
        for done in self._deferred:
            done.set()
        self._deferred.clear()
        self._settle_until, self._still_s = None, 0.0

    def _settle(self, now: float, h: float) -> bool:
        """Lockstep, nothing active: has the scene rested ``SETTLE_STILL_S`` or the settle's bound passed?"""
        if self._settle_until is None:
            self._settle_until, self._still_s = now + self.params.settle_max_s, 0.0
        at_rest = getattr(self.backend, "object_at_rest", None)
        still = not callable(at_rest) or bool(at_rest())
        self._still_s = self._still_s + h if still else 0.0
        return self._still_s >= SETTLE_STILL_S or now >= self._settle_until - 1e-9

    def _hold(self, error: str, message: str) -> None:
        """Hold position now and abort the active goal with ``error`` (caller holds the lock)."""
        self.backend.hold()
        self._hold_reason = error
        self._goals.finish(self.backend.time_s(), ABORTED, error, message)
        self._release()

    # --- stepping ----------------------------------------------------------------------------
    def _step_loop(self) -> None:
        p = self.params
        next_pub = self.backend.time_s()
        wall0, robot0, was_busy = time.perf_counter(), 0.0, None
        while not self._stop.is_set():
            if self._lockstep and self._idle_lockstep():
                continue
            with self._lock:
                busy = self._busy()
                if busy != was_busy:
                    wall0, robot0, was_busy = time.perf_counter(), self.backend.time_s(), busy
                try:
                    self.backend.step(p.dt_s if busy else max(p.dt_s, p.idle_dt_s))
                    now = self.backend.time_s()
                    self._after_step(now)
                    settled = (self._lockstep and self._deferred and self._goals.active is None
                               and not self._hands_pending and self._settle(now, p.dt_s))
                    js = self.backend.joint_state() if (now >= next_pub or settled) else None
                    if js is not None:
                        self._last_pub_s = js.stamp_s
                        # published before the replies that waited for the settle, so they find it
                        self._pub_joints.put(codec.encode_joint_state(js))
                    if settled:
                        self._release()
                except Exception:
                    log.exception("backend step failed; holding")
                    self._hold("backend", "backend step raised")
                    js = None
                    now = self.backend.time_s()
            if js is not None:
                # a fixed schedule in robot time (steps need not divide the period), no bursts after a lag
                next_pub = max(next_pub + p.state_period_s, now - 0.5 * p.state_period_s)
            rtf = self._rtf(busy)
            if rtf is not None:
                lag = wall0 + (now - robot0) / rtf - time.perf_counter()
                if lag > 0 and self._wake.wait(lag):
                    self._wake.clear()
                    wall0, robot0, was_busy = time.perf_counter(), now, None
            else:  # flat out, but hand the GIL over every step and the lock to a waiting handler
                time.sleep(1e-4 if self._contending else 0.0)

    def _idle_lockstep(self) -> bool:
        """Lockstep with nothing to do: robot time stands still until a command wakes the loop."""
        with self._lock:
            if self._busy():
                return False
            # the state of the still robot again (a client that connects now gets it), with the same stamp
            js = self.backend.joint_state()
            self._last_pub_s = js.stamp_s
            self._pub_joints.put(codec.encode_joint_state(js))
        self._wake.wait(LOCKSTEP_IDLE_PERIOD_S)
        self._wake.clear()
        return True

    def _after_step(self, now: float) -> None:
        if self._goal_faults:
            self._act_goal_faults(now)
        goal = self._goals.active
        if goal is not None:
            if self.backend.trajectory_done():
                err = self.backend.tracking_error()
                worst = max(err.values(), default=0.0)
                signal_now = not self._lockstep  # lockstep: the reply waits for the settle
                if worst <= self.params.tracking_tol:
                    self._goals.finish(now, SUCCEEDED, tracking_error_max=worst, signal=signal_now)
                else:
                    joint = max(err, key=lambda n: err[n])
                    self._goals.finish(now, ABORTED, "tracking",
                                       f"{joint} ended {worst:.3g} rad from its goal", worst, signal=signal_now)
                if self._lockstep:
                    self._defer(self._goals.done_event(goal.goal_id))
            elif now > goal.deadline_s:
                self._hold("deadline", f"goal still running {self.params.deadline_margin_s} s after "
                           f"its {goal.duration_s:.3g} s duration; holding")
        for side, t_end in list(self._hands_pending.items()):
            if self.backend.hand_settled(side) is not None or now > t_end:
                del self._hands_pending[side]
                if self._lockstep:
                    self._defer(self._hand_done[side])
                else:
                    self._hand_done[side].set()

    def _defer(self, done: threading.Event | None) -> None:
        if done is not None:
            self._deferred.append(done)
            self._settle_until = None  # the settle starts anew after the last one

    # --- zenoh plumbing ----------------------------------------------------------------------
    def _queryable(self, key: str, handler: Callable[[zenoh.Query], None]) -> None:
        assert self._session is not None
        if self.faults is not None and self.faults.has("slow_driver"):  # delay in the pool, never in zenoh's
            self._decls.append(self._session.declare_queryable(
                key, lambda q: self._pool.submit(self._slow_guard, q, handler)))
            return
        self._decls.append(self._session.declare_queryable(key, lambda q: self._guard(q, handler)))

    def _guard(self, query: zenoh.Query, handler: Callable[[zenoh.Query], None]) -> None:
        try:
            handler(query)
        except (DriverError, InvalidInput) as e:  # bad payloads and what the backend refuses
            _reply_err(query, str(e))
        except Exception as e:
            log.exception("handler of %s failed", query.key_expr)
            _reply_err(query, f"internal error: {type(e).__name__}: {e}")

    def _worker(self, handler: Callable[[zenoh.Query], None]) -> Callable[[zenoh.Query], None]:
        """Run ``handler`` on the worker pool (it may wait for robot time to pass)."""
        def submit(query: zenoh.Query) -> None:
            self._pool.submit(self._guard, query, handler)
        return submit

    # --- motion ------------------------------------------------------------------------------
    def _on_goal(self, query: zenoh.Query) -> None:
        traj = codec.decode_trajectory(_payload(query))
        with self._locked():
            if self._estop:
                return _reply_err(query, f"{ESTOP_PREFIX}: goal refused until safety/reset")
            current = self.backend.joint_state().as_dict()
            check = check_goal(traj, self._limit_table, current, self.params.safety)
            if not check.ok or check.trajectory is None:
                return _reply_err(query, f"goal rejected: {check.reason}")
            now = self.backend.time_s()
            self._release()
            if self._goals.active is not None:
                self._goals.finish(now, ABORTED, "preempted", "replaced by a newer goal")
            goal = self._start(quantized(check.trajectory) if self._lockstep else check.trajectory, now)
            garbage = self._arm_goal_faults(goal, traj.joint_names) if self.faults is not None else None
        self._wake.set()  # the stepper runs flat out from now on
        query.reply(query.key_expr, garbage or codec.encode_json({"goal_id": goal.goal_id, "start_s": goal.start_s,
                                                                  "duration_s": goal.duration_s}))
        query.drop()

    def _start(self, traj: TrajectoryData, now: float) -> Goal:
        self.backend.start_trajectory(traj)
        self._hold_reason = ""
        return self._goals.new(traj.joint_names, now, traj.duration_s, self.params.deadline_margin_s)

    def _on_cancel(self, query: zenoh.Query) -> None:
        obj = codec.decode_json_object(_payload(query), ("goal_id",))
        with self._locked():
            active = self._goals.active
            cancelled = active is not None and obj["goal_id"] in (active.goal_id, "*")
            if cancelled:
                self._hold("cancelled", "cancelled by the client")
        query.reply(query.key_expr, codec.encode_json({"goal_id": obj["goal_id"], "cancelled": cancelled}))
        query.drop()

    def _on_result_query(self, query: zenoh.Query) -> None:
        """Reply at once when the goal has ended, else wait for it on the worker pool."""
        goal_id = str(codec.decode_json_object(_payload(query), ("goal_id",))["goal_id"])
        with self._locked():
            done = self._goals.done_event(goal_id)
        if done is None or done.is_set():
            self._reply_result(query, goal_id, done)
        else:
            self._pool.submit(self._guard, query, functools.partial(self._reply_result, goal_id=goal_id, done=done))

    def _reply_result(self, query: zenoh.Query, goal_id: str, done: threading.Event | None) -> None:
        """Wait (robot time passes meanwhile) until ``goal_id`` ended, then reply its JSON."""
        while done is not None and not done.wait(0.1) and not self._stop.is_set():
            pass
        with self._locked():
            goal = self._goals.get(goal_id)
            reply: dict[str, Any] = (goal.as_json() if goal is not None else
                                     {"goal_id": goal_id, "status": ABORTED, "error": "unknown_goal",
                                      "message": f"no goal {goal_id!r} on this driver"})
            reply["state_stamp_s"] = self._last_pub_s
        fired = self.faults.fire("result") if self.faults is not None else []
        garbage = [f.garbage() for f in fired if f.name == "malformed_reply"]
        query.reply(query.key_expr, garbage[0] if garbage else codec.encode_json(reply))
        query.drop()

    # --- hands -------------------------------------------------------------------------------
    def _on_hand(self, query: zenoh.Query, side: str) -> None:
        cmd = codec.decode_joint_state(_payload(query))
        valid = self.config.groups[f"{side}_hand"]
        bad = [n for n in cmd.names if n not in valid]
        if bad or not cmd.names:
            return _reply_err(query, f"hand command names {bad or 'no joints'}; valid {side} hand joints: "
                              f"{', '.join(valid)}")
        if not (np.all(np.isfinite(cmd.position)) and np.all(np.isfinite(cmd.effort))) or (cmd.effort < 0).any():
            return _reply_err(query, "hand command has non-finite positions or negative/non-finite efforts")
        for n, q in zip(cmd.names, cmd.position, strict=True):
            lim = self.limits[n]
            if not lim.lower - 1e-6 <= q <= lim.upper + 1e-6:
                return _reply_err(query, f"{n} = {q:.6g} outside [{lim.lower:.6g}, {lim.upper:.6g}]")
        garbage = self._hand_faults(side, cmd.names, cmd.position) if self.faults is not None else None
        with self._locked():
            if self._estop:
                return _reply_err(query, f"{ESTOP_PREFIX}: hand command refused until safety/reset")
            self._release()
            targets = np.round(cmd.position, QUANTUM_DIGITS) if self._lockstep else cmd.position
            self.backend.command_hand(side, dict(zip(cmd.names, map(float, targets), strict=True)),
                                      dict(zip(cmd.names, map(float, cmd.effort), strict=True)))
            done = self._hand_done[side] = threading.Event()
            self._hands_pending[side] = self.backend.time_s() + self.params.hand_timeout_s
        self._wake.set()
        while not done.wait(0.1) and not self._stop.is_set():
            pass
        with self._locked():
            result = self.backend.hand_settled(side)
            if result is None:
                state = self.backend.joint_state()
                idx = [state.names.index(n) for n in valid]
                js = type(state)(tuple(valid), state.position[idx], state.velocity[idx], state.effort[idx],
                                 state.stamp_s)
                meta = {"settled": False, "stalled": []}
            else:
                js, meta = result.state, {"settled": result.settled, "stalled": list(result.stalled)}
            meta["state_stamp_s"] = self._last_pub_s
        query.reply(query.key_expr, garbage or codec.encode_joint_state(js), attachment=json.dumps(meta).encode())
        query.drop()

    # --- camera ------------------------------------------------------------------------------
    def _on_capture(self, query: zenoh.Query, camera: str) -> None:
        fired = self.faults.fire("capture") if self.faults is not None else []
        self._crash_or_freeze(fired)
        with self._locked():
            frame = self.backend.capture(camera)
        cam_frame = self.config.frames["camera"]
        h, w = frame.depth.shape
        t = frame.stamp_s
        depth = np.full_like(frame.depth, np.nan) if any(f.name == "camera_dropout" for f in fired) else frame.depth
        parts = {"rgb": self._shm.wrap(encode_image(frame.rgb, "rgb8", t, cam_frame)),
                 "depth": self._shm.wrap(encode_image(depth, "32FC1", t, cam_frame)),
                 "info": encode_camera_info(frame.K, w, h, t, cam_frame),
                 "pose": encode_transform(frame.T_world_camera, t, "world", cam_frame)}
        for f in fired:
            if f.name == "malformed_reply":
                parts["depth"] = f.garbage()
        for part, payload in parts.items():
            query.reply(self.keys.camera_part(camera, part), payload)
        query.drop()

    # --- safety ------------------------------------------------------------------------------
    def _on_estop(self, sample: zenoh.Sample) -> None:
        try:
            engage = codec.decode_bool(sample.payload.to_bytes())
        except DriverError:
            log.warning("malformed e-stop payload; engaging anyway")  # fail safe
            engage = True
        if engage:
            with self._locked():
                if not self._estop:
                    self._estop, self._estop_stamp_s = True, self.backend.time_s()
                self._hold("estop", "emergency stop")
            self._publish_safety()

    def _on_reset(self, sample: zenoh.Sample) -> None:
        try:
            ok = codec.decode_bool(sample.payload.to_bytes())
        except DriverError:
            log.warning("malformed safety/reset payload ignored")
            return
        if ok:
            with self._locked():
                self._estop, self._hold_reason = False, ""
            self._publish_safety()

    def _on_executive(self, sample: zenoh.Sample) -> None:
        with self._locked():
            if sample.kind == zenoh.SampleKind.PUT:
                self._executives += 1
            else:
                self._executives = max(0, self._executives - 1)
                if self._executives == 0:
                    self._hold("executive_lost", "the executive's liveliness token disappeared")
        self._publish_safety()

    def safety_state(self) -> dict[str, Any]:
        """The JSON of safety/state: e-stop, why the robot holds, executive presence, robot time."""
        with self._locked():
            active = self._goals.active
            return {"estop": self._estop, "estop_stamp_s": self._estop_stamp_s, "holding": self._hold_reason,
                    "executive_alive": self._executives > 0, "time_s": self.backend.time_s(),
                    "clock": self.params.clock,
                    "active_goal": None if active is None else active.goal_id}

    def _publish_safety(self) -> None:
        if self._session is not None and not self._stop.is_set():
            self._pub_safety.put(codec.encode_json(self.safety_state()))

    def _safety_loop(self) -> None:
        while not self._stop.wait(self.params.safety_period_s):
            self._publish_safety()

    # --- sim only ----------------------------------------------------------------------------
    def _on_sim_reset(self, query: zenoh.Query) -> None:
        spec = codec.decode_json_object(_payload(query))
        with self._locked():
            self._hold("cancelled", "scene reset")
            out = self.backend.reset_scene(spec)
        query.reply(query.key_expr, codec.encode_json(out))
        query.drop()

    def _on_sim_evaluate(self, query: zenoh.Query) -> None:
        with self._locked():
            out = self.backend.evaluate()
        query.reply(query.key_expr, codec.encode_json(out))
        query.drop()


    # --- fault injection (drivers/faults.py) ------------------------------------------------
    def _slow_guard(self, query: zenoh.Query, handler: Callable[[zenoh.Query], None]) -> None:
        """slow_driver: handle the query late (on the pool, never on a zenoh thread)."""
        assert self.faults is not None
        for f in self.faults.fire("reply"):
            time.sleep(f.delay_s)
        self._guard(query, handler)

    def _crash_or_freeze(self, fired: list[Fired]) -> None:
        for f in fired:
            if f.name == "driver_crash":
                DriverFaults.crash()
            elif f.name == "driver_freeze":
                DriverFaults.freeze()

    def _disturb(self, kind: str, fired: Fired) -> None:
        """Object-level faults act through the backend's optional ``disturb_object`` (the stand-in)."""
        disturb = getattr(self.backend, "disturb_object", None)
        if not callable(disturb):
            log.warning("fault %s needs a backend with disturb_object (the stand-in); skipped", fired.name)
            return
        disturb(kind, np.random.default_rng(fired.seed))

    def _arm_goal_faults(self, goal: Goal, joints: tuple[str, ...]) -> bytes | None:
        """Arm the faults firing at this goal (caller holds the lock); a malformed reply's garbage."""
        assert self.faults is not None
        fired = self.faults.fire("goal")
        if self._left_closed and set(self.config.groups["left_arm"]) & set(joints):
            self._left_closed = False  # the lift: the first left-arm goal after the gripper closed
            fired += self.faults.fire("lift")
        garbage = None
        for f in fired:
            if f.name == "malformed_reply":
                garbage = f.garbage()
            else:  # acts part of the way through the goal (drivers.faults.GOAL_FRACTION)
                self._goal_faults.append((goal.goal_id, goal.start_s + f.goal_fraction * goal.duration_s, f))
        return garbage

    def _act_goal_faults(self, now: float) -> None:
        """Goal faults whose robot time came (caller holds the lock)."""
        due = [g for g in self._goal_faults if now >= g[1]]
        self._goal_faults = [g for g in self._goal_faults if now < g[1]]
        active = self._goals.active
        for goal_id, _, f in due:
            self._crash_or_freeze([f])
            if f.name == "estop":
                if not self._estop:
                    self._estop, self._estop_stamp_s = True, now
                self._hold("estop", "emergency stop")
                self._publish_safety()
            elif f.name == "motion_blocked" and active is not None and active.goal_id == goal_id:
                self._hold("blocked", "the arm stopped against an obstacle before the end of the goal")
            elif f.name == "grasp_slip":
                self._disturb("slip", f)

    def _hand_faults(self, side: str, names: tuple[str, ...], targets: np.ndarray) -> bytes | None:
        """Faults of a hand command (before it acts); a malformed reply's garbage."""
        assert self.faults is not None
        fired = self.faults.fire("hand")
        if side == "left":
            open_q = self.config.hand_preset("left", "open")
            closing = [q - open_q.get(n, q) for n, q in zip(names, targets, strict=True)]
            self._left_closed = float(np.mean(closing)) > 0.2  # [rad] on average toward closed
            if self._left_closed:
                fired += self.faults.fire("grasp")
        self._crash_or_freeze(fired)
        garbage = None
        for f in fired:
            if f.name == "malformed_reply":
                garbage = f.garbage()
            elif f.name == "object_displaced_on_grasp":
                with self._locked():
                    self._disturb("push", f)
        return garbage


class _Contend:
    """The server lock, flagged so the stepping thread yields while a handler waits for it."""

    def __init__(self, server: DriverServer) -> None:
        self._s = server

    def __enter__(self) -> None:
        self._s._contending += 1
        self._s._lock.acquire()
        self._s._contending -= 1

    def __exit__(self, *exc: object) -> None:
        self._s._lock.release()


def quantized(traj: TrajectoryData) -> TrajectoryData:
    """``traj`` with times, positions and velocities rounded to ``QUANTUM_DIGITS`` decimals (lockstep): the last
    bits of a computation (a reduction's order) then cannot steer the physics apart in two runs of one seed."""
    def q(a: np.ndarray | None) -> np.ndarray | None:
        return None if a is None else np.round(np.asarray(a, dtype=float), QUANTUM_DIGITS)

    out = q(traj.times_s), q(traj.positions), q(traj.velocities), q(traj.accelerations)
    assert out[0] is not None and out[1] is not None
    return TrajectoryData(traj.joint_names, out[0], out[1], out[2], out[3])


def _payload(query: zenoh.Query) -> bytes:
    return b"" if query.payload is None else query.payload.to_bytes()


def _reply_err(query: zenoh.Query, reason: str) -> None:
    query.reply_err(reason.encode())
    query.drop()
