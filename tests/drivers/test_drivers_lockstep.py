"""The lockstep clock over real zenoh: robot time stands still while the executive computes, advances only
through commands and their bounded settle, and replies come with the state of their moment."""

from __future__ import annotations

import time

import numpy as np
from driver_harness import SIM, free_port, positions, ramp, toward_middle

from core.robot_config import load_robot_config
from drivers.client import RobotClient
from drivers.serve import ServerProcess, ServeSpec
from drivers.server_params import ServerParams
from drivers.zconfig import loopback
from sim.scene import CATEGORIES_DIR

CFG = load_robot_config()
LEFT = CFG.groups["left_arm"]


def test_lockstep_robot_time_stands_still_between_commands_and_advances_by_the_goal_and_its_settle() -> None:
    port = free_port()
    params = ServerParams(clock="lockstep", settle_max_s=0.25)
    with ServerProcess(ServeSpec(port=port, params=params)), RobotClient(CFG, loopback(port)) as client:
        assert client.clock() == "lockstep"
        t0 = client.joint_state().stamp_s
        time.sleep(0.5)  # the executive "computes": nothing moves, so no robot time passes
        assert client.joint_state().stamp_s == t0
        assert client.safety_state()["time_s"] == t0
        q0 = positions(client.joint_state(), LEFT)
        q1 = toward_middle(CFG, LEFT, q0, 0.2)
        result = client.execute(ramp(LEFT, q0, q1, 1.0))
        assert result.success
        state = client.joint_state()  # the reply waited until this state had arrived
        elapsed = state.stamp_s - t0
        # the goal's 1 s and its settle (the kinematic backend has no object: at rest after 0.1 s), in 2 ms steps
        assert 1.0 + 0.1 - 0.005 <= elapsed <= 1.0 + 0.1 + 0.01, elapsed
        np.testing.assert_allclose(positions(state, LEFT), q1, atol=1e-6)
        time.sleep(0.3)
        assert client.joint_state().stamp_s == state.stamp_s
        fingers = {"left_finger_a_joint1": 0.3}
        reply = client.hand("left", fingers, {"left_finger_a_joint1": 2.0})
        assert reply.settled and client.joint_state().stamp_s > state.stamp_s


def test_lockstep_settles_a_falling_object_before_the_reply_within_its_bound() -> None:
    port = free_port()
    params = ServerParams(clock="lockstep", settle_max_s=0.5, dt_s=1 / 240)
    train_00 = str(CATEGORIES_DIR / "spray_bottle" / "instances" / "train" / "train_00")
    scene = {"category": "spray_bottle", "instance": train_00, "yaw_deg": 0.0, "seed": 3}
    with ServerProcess(ServeSpec(backend=SIM, port=port, params=params, scene=scene)), \
            RobotClient(CFG, loopback(port), wait_driver_s=20.0) as client:
        t0 = client.joint_state().stamp_s
        fingers = {"left_finger_a_joint1": 0.3}
        client.hand("left", fingers, {"left_finger_a_joint1": 2.0})
        t1 = client.joint_state().stamp_s
        assert t1 > t0
        # the object rests on the table: the settle ends after SETTLE_STILL_S, far before its 0.5 s bound
        client.hand("left", {"left_finger_a_joint1": 0.0}, {"left_finger_a_joint1": 2.0})
        t2 = client.joint_state().stamp_s
        assert t2 > t1
        time.sleep(0.3)
        assert client.joint_state().stamp_s == t2
