"""Goal bookkeeping over real zenoh against the pure-kinematics backend: cancel, hands, deadline."""

from __future__ import annotations

import threading
import time

import numpy as np
import zenoh
from driver_harness import free_port, positions, ramp, toward_middle, wait_for

from core.robot_config import load_robot_config
from drivers.client import RobotClient
from drivers.kinematic_backend import KinematicBackend
from drivers.serve import ServerProcess, ServeSpec
from drivers.server import DriverServer
from drivers.server_params import ServerParams
from drivers.zconfig import loopback

CFG = load_robot_config()
LEFT = CFG.groups["left_arm"]


def test_cancel_from_another_thread_stops_a_running_execute_and_hands_report_settled_state() -> None:
    port = free_port()
    with ServerProcess(ServeSpec(port=port, params=ServerParams(busy_rtf=1.0))), \
            RobotClient(CFG, loopback(port)) as client:
        q0 = positions(client.joint_state(), LEFT)
        traj = ramp(LEFT, q0, toward_middle(CFG, LEFT, q0, 0.5), 5.0)
        results = []
        worker = threading.Thread(target=lambda: results.append(client.execute(traj, timeout_s=10.0)))
        worker.start()
        assert wait_for(lambda: client.safety_state().get("active_goal") is not None
                        or np.abs(positions(client.joint_state(), LEFT) - q0).max() > 0.01, 3.0)
        assert client.cancel()
        worker.join(3.0)
        assert results and results[0].status == "aborted" and results[0].error == "cancelled"
        fingers = {"left_finger_a_joint1": 0.2, "left_finger_b_joint1": 0.1}
        result = client.hand("left", fingers, {n: 2.0 for n in fingers})
        assert result.settled
        got = result.state.as_dict()
        assert abs(got["left_finger_a_joint1"] - 0.2) < 1e-9 and abs(got["left_finger_b_joint1"] - 0.1) < 1e-9


class _StuckBackend(KinematicBackend):
    """A robot whose trajectory never finishes (a jammed joint): the driver must hold at the deadline."""

    def trajectory_done(self) -> bool:
        return False


def test_a_goal_that_overruns_its_deadline_is_held_and_aborted() -> None:
    port = free_port()
    backend = _StuckBackend(CFG)
    params = ServerParams(deadline_margin_s=0.2)
    with DriverServer(backend, CFG, port, params=params), RobotClient(CFG, loopback(port)) as client:
        q0 = positions(client.joint_state(), LEFT)
        t0 = time.monotonic()
        result = client.execute(ramp(LEFT, q0, toward_middle(CFG, LEFT, q0, 0.1), 0.3), timeout_s=5.0)
        assert result.status == "aborted" and result.error == "deadline", result
        assert time.monotonic() - t0 < 3.0
        assert client.safety_state() == {} or client.safety_state().get("active_goal") is None
        unknown = client.wait_result("no-such-goal", 2.0)
        assert unknown.status == "aborted" and unknown.error == "unknown_goal"


def _capture_transport(client: RobotClient) -> dict[str, str]:
    assert client._session is not None
    out = {}
    for r in client._session.get(client.keys.capture("head"), accept_replies=zenoh.ReplyKeyExpr.ANY, timeout=5.0):
        assert r.ok is not None
        out[str(r.ok.key_expr).rsplit("/", 1)[-1]] = "shm" if r.ok.payload.as_shm() is not None else "bytes"
    return out


def test_images_travel_through_shared_memory_on_one_host_and_as_bytes_when_it_is_off() -> None:
    port = free_port()
    with ServerProcess(ServeSpec(port=port)), RobotClient(CFG, loopback(port)) as client:
        assert _capture_transport(client) == {"rgb": "shm", "depth": "shm", "info": "bytes", "pose": "bytes"}
        frame = client.capture()
    port = free_port()
    with DriverServer(KinematicBackend(CFG), CFG, port, params=ServerParams(shm=False)), \
            RobotClient(CFG, loopback(port)) as client:
        assert set(_capture_transport(client).values()) == {"bytes"}
        plain = client.capture()
    np.testing.assert_array_equal(plain.rgb, frame.rgb)
    np.testing.assert_array_equal(plain.depth, frame.depth)
