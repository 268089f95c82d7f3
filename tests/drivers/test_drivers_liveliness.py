"""Liveliness (DESIGN.md §5): a killed driver is seen within 0.5 s, a frozen one within 1.5 s,
a pending execute then fails, and servers on two ports never see each other."""

from __future__ import annotations

import os
import signal
import threading
import time

import numpy as np
import pytest
from driver_harness import free_port, positions, ramp, toward_middle, wait_for

from core.robot_config import load_robot_config
from drivers.client import RobotClient
from drivers.errors import DriverLost
from drivers.serve import ServerProcess, ServeSpec
from drivers.server_params import ServerParams
from drivers.zconfig import loopback

CFG = load_robot_config()
LEFT = CFG.groups["left_arm"]


def _long_goal(client: RobotClient) -> str:
    q0 = positions(client.joint_state(), LEFT)
    # real time while idle, flat out while moving: a 10 s goal at busy_rtf 1 keeps it pending
    return client.send_goal(ramp(LEFT, q0, toward_middle(CFG, LEFT, q0, 0.5), 10.0))


@pytest.mark.slow
def test_sigkill_of_the_server_raises_driver_lost_within_half_a_second_and_fails_the_pending_execute() -> None:
    port = free_port()
    server = ServerProcess(ServeSpec(port=port, params=_realtime())).start()
    try:
        with RobotClient(CFG, loopback(port)) as client:
            goal_id = _long_goal(client)
            outcome: list[object] = []
            waiter = threading.Thread(target=lambda: outcome.append(client.wait_result(goal_id, 30.0)))
            waiter.start()
            time.sleep(0.2)
            t0 = time.monotonic()
            os.kill(server.pid, signal.SIGKILL)
            assert client.wait_lost(2.0)
            assert client.driver_lost_at is not None and client.driver_lost_at - t0 <= 0.5
            waiter.join(2.0)
            assert not waiter.is_alive() and outcome, "the pending execute did not return"
            result = outcome[0]
            assert not result.success and result.status == "driver_lost"  # type: ignore[attr-defined]
            assert time.monotonic() - t0 < 1.0
            assert not client.driver_alive
            with pytest.raises(DriverLost):
                client.joint_state()
    finally:
        server.stop()


@pytest.mark.slow
def test_sigstop_of_the_server_is_seen_as_driver_lost_within_one_and_a_half_seconds() -> None:
    port = free_port()
    server = ServerProcess(ServeSpec(port=port)).start()
    try:
        with RobotClient(CFG, loopback(port)) as client:
            client.joint_state()
            lost: list[float] = []
            client.add_lost_callback(lambda: lost.append(time.monotonic()))
            t0 = time.monotonic()
            os.kill(server.pid, signal.SIGSTOP)
            assert client.wait_lost(3.0)
            assert client.driver_lost_at is not None and client.driver_lost_at - t0 <= 1.5
            assert wait_for(lambda: len(lost) == 1, 1.0)  # the guard's callback ran once
            with pytest.raises(DriverLost):
                client.capture()
            os.kill(server.pid, signal.SIGKILL)  # before closing: a close with a frozen peer waits ~10 s
    finally:
        server.stop()


def test_two_servers_on_two_ports_do_not_see_each_other() -> None:
    port_a, port_b = free_port(), free_port()
    with ServerProcess(ServeSpec(port=port_a)), ServerProcess(ServeSpec(port=port_b)):
        with RobotClient(CFG, loopback(port_a)) as a, RobotClient(CFG, loopback(port_b)) as b:
            q_b = positions(b.joint_state(), LEFT)
            q0 = positions(a.joint_state(), LEFT)
            q1 = toward_middle(CFG, LEFT, q0, 0.2)
            assert a.execute(ramp(LEFT, q0, q1, 0.5), timeout_s=10.0).success
            time.sleep(0.1)
            np.testing.assert_allclose(positions(a.joint_state(), LEFT), q1, atol=1e-9)
            np.testing.assert_array_equal(positions(b.joint_state(), LEFT), q_b)  # b never moved
            # each client sees exactly one driver token and one joint-state publisher
            for c in (a, b):
                assert c._session is not None and c.driver_alive
                # the tokens alive now, by a liveliness subscriber with history (a liveliness get to the
                # router sometimes comes back empty in zenoh 1.10 although the token is alive)
                seen: list[str] = []
                sub = c._session.liveliness().declare_subscriber(c.keys.alive_driver, history=True,
                                                                 handler=lambda s, o=seen: o.append(str(s.key_expr)))
                time.sleep(0.5)
                sub.undeclare()
                assert len(seen) == 1


def test_a_client_without_a_driver_fails_with_driver_lost() -> None:
    with pytest.raises(DriverLost, match="no driver"):
        RobotClient(CFG, loopback(free_port()), wait_driver_s=0.5).open()


def _realtime() -> ServerParams:
    return ServerParams(busy_rtf=1.0)
