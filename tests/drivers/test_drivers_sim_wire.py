"""The wire protocol against the real PyBullet stand-in (SimBackend) in a spawned driver process.

Real zenoh on loopback (own port, scouting off), real physics: trajectories, synchronised arms,
captures, goal rejection, e-stop and the executive-liveliness hold.
"""

from __future__ import annotations

import time
from collections.abc import Iterator

import numpy as np
import pytest
import zenoh
from driver_harness import SIM, free_port, positions, ramp, toward_middle, wait_for

from core.robot_config import load_robot_config
from core.trajectory import TrajectoryData
from drivers import codec
from drivers.client import RobotClient
from drivers.codec_camera import decode_camera_info, decode_image, decode_transform
from drivers.errors import EStopActive, GoalRejected
from drivers.keys import CAPTURE_PARTS
from drivers.serve import ServerProcess, ServeSpec
from drivers.types import JointStateData
from drivers.zconfig import loopback

pytestmark = pytest.mark.slow
CFG = load_robot_config()
LEFT, RIGHT = CFG.groups["left_arm"], CFG.groups["right_arm"]


@pytest.fixture(scope="module")
def endpoint() -> Iterator[str]:
    port = free_port()
    with ServerProcess(ServeSpec(backend=SIM, port=port)):
        yield loopback(port)


@pytest.fixture()
def client(endpoint: str) -> Iterator[RobotClient]:
    with RobotClient(CFG, endpoint) as c:
        c.reset()
        yield c


def test_trajectory_round_trip_moves_the_simulated_arm_to_its_goal(client: RobotClient) -> None:
    q0 = positions(client.joint_state(), LEFT)
    q1 = toward_middle(CFG, LEFT, q0, 0.3)
    result = client.execute(ramp(LEFT, q0, q1, 1.0), timeout_s=20.0)
    assert result.success, result
    time.sleep(0.2)
    np.testing.assert_allclose(positions(client.joint_state(), LEFT), q1, atol=0.02)


def test_both_arms_move_synchronised_when_one_trajectory_names_both(client: RobotClient) -> None:
    names = LEFT[:3] + RIGHT[:3]
    q0 = positions(client.joint_state(), names)
    q1 = toward_middle(CFG, names, q0, 0.25)
    samples: list[JointStateData] = []
    client.add_state_callback(samples.append)
    result = client.execute(ramp(names, q0, q1, 1.0), timeout_s=20.0)
    assert result.success, result
    # progress fraction of every joint at every sample: all joints are at the same fraction
    fractions = np.array([(positions(s, names) - q0) / (q1 - q0) for s in samples[:]])
    moving = fractions[(fractions.mean(axis=1) > 0.1) & (fractions.mean(axis=1) < 0.9)]
    assert len(moving) >= 5
    assert np.max(np.ptp(moving, axis=1)) < 0.1  # left and right joints within 10 % of the path


def test_capture_returns_four_parts_with_one_stamp_and_K_reprojects_the_table_edge(client: RobotClient) -> None:
    session = client._session
    assert session is not None
    raw = [r.ok for r in session.get(client.keys.capture("head"), accept_replies=zenoh.ReplyKeyExpr.ANY,
                                     timeout=10.0) if r.ok is not None]
    keys = sorted(str(r.key_expr) for r in raw)
    assert keys == sorted(client.keys.camera_part("head", p) for p in CAPTURE_PARTS)
    parts = {str(r.key_expr).rsplit("/", 1)[-1]: r.payload.to_bytes() for r in raw}
    stamps = {decode_image(parts["rgb"])[1], decode_image(parts["depth"])[1], decode_camera_info(parts["info"])[3],
              decode_transform(parts["pose"])[1]}
    assert len(stamps) == 1
    frame = client.capture("head")
    assert frame.rgb.shape == (CFG.camera.height, CFG.camera.width, 3) and frame.rgb.dtype == np.uint8
    assert frame.depth.shape == frame.rgb.shape[:2] and frame.depth.dtype == np.float32
    np.testing.assert_allclose(frame.K, CFG.camera.intrinsics(), atol=1e-9)
    # the far table edge (x = 0.92 m, z = 0.75 m) projected with K and T_world_camera must fall on the
    # edge in the (noise-free, depth-registered) colour image: background above, table from ceil(v) down
    table = CFG.table
    x_far = table.center_xyz[0] + table.size_xyz[0] / 2
    T_camera_world = np.linalg.inv(frame.T_world_camera)
    K = frame.K
    for y in (0.0, 0.15):
        p_c = T_camera_world @ np.array([x_far, y, table.top_z, 1.0])
        u, v = K[0, 0] * p_c[0] / p_c[2] + K[0, 2], K[1, 1] * p_c[1] / p_c[2] + K[1, 2]
        column = frame.rgb[:, int(round(u))].astype(int)
        background = (column == column[0]).all(axis=1)
        edge_row = int(np.argmax(~background))  # first row that is not the background
        assert abs(edge_row - v) <= 1.0, (y, edge_row, v)
        # depth below the edge back-projects onto the table plane (median over noisy pixels)
        rows = np.arange(edge_row + 5, edge_row + 60)
        d = frame.depth[rows, int(round(u))].astype(np.float64)
        ok = d > 0
        rays = np.stack([(round(u) - K[0, 2]) / K[0, 0] * d, (rows - K[1, 2]) / K[1, 1] * d, d, np.ones_like(d)])
        z = (frame.T_world_camera @ rays)[2][ok]
        assert ok.mean() > 0.8 and abs(np.median(z) - table.top_z) < 0.005


def test_bad_goals_are_rejected_with_a_reason_and_the_server_keeps_serving(client: RobotClient,
                                                                           endpoint: str) -> None:
    q0 = positions(client.joint_state(), LEFT)
    over = q0.copy()
    over[0] = CFG.limits[LEFT[0]].upper + 0.2
    nan = q0.copy()
    nan[1] = np.nan
    bad = {
        "unknown joint": TrajectoryData(("no_such_joint",), np.array([1.0]), np.zeros((1, 1))),
        "outside": TrajectoryData(LEFT, np.array([10.0]), over[None]),
        "non-finite": TrajectoryData(LEFT, np.array([1.0]), nan[None]),
        "not strictly increasing": TrajectoryData(LEFT, np.array([1.0, 0.5]), np.vstack([q0, q0])),
    }
    for needle, traj in bad.items():
        with pytest.raises(GoalRejected, match=needle):
            client.execute(traj)
    session = client._session  # raw malformed payloads, as a foreign client would send them
    assert session is not None
    for key, payload in ((client.keys.goal, b"\x00\x01garbage"), (client.keys.result, b"not json"),
                         (client.keys.cancel, b"[1, 2]"), (client.keys.hand("left"), b"junk")):
        replies = list(session.get(key, payload=payload, timeout=5.0))
        assert len(replies) == 1 and replies[0].err is not None, key
        assert replies[0].err.payload.to_bytes().decode()
    with pytest.raises(GoalRejected, match="valid left hand joints"):
        client.hand("left", {"right_index_joint1": 0.1})
    q1 = toward_middle(CFG, LEFT, q0, 0.05)
    assert client.execute(ramp(LEFT, q0, q1, 0.3), timeout_s=20.0).success  # still serving


def test_estop_during_a_trajectory_stops_the_arm_within_50_ms_of_robot_time(client: RobotClient) -> None:
    q0 = positions(client.joint_state(), LEFT)
    q1 = toward_middle(CFG, LEFT, q0, 1.0)
    traj = ramp(LEFT, q0, q1, 3.0)
    samples: list[JointStateData] = []
    client.add_state_callback(samples.append)
    goal_id = client.send_goal(traj)
    start = client.joint_state().stamp_s
    assert wait_for(lambda: client.joint_state().stamp_s > start + 1.0, 20.0)
    client.estop()
    result = client.wait_result(goal_id, 10.0)
    assert not result.success and result.error == "estop"
    assert wait_for(lambda: client.safety_state().get("estop") is True, 3.0)
    t_estop = float(client.safety_state()["estop_stamp_s"])
    time.sleep(0.5)
    after = [s for s in list(samples) if s.stamp_s >= t_estop + 0.05]
    assert len(after) >= 5
    speeds = np.array([np.abs(s.velocity[[s.names.index(n) for n in LEFT]]) for s in after])
    assert speeds.max() < 0.05, speeds.max()  # rad/s: stopped 50 ms of robot time after the e-stop
    q_stop = positions(after[0], LEFT)
    assert np.abs(q_stop - q1).max() > 0.3  # stopped well short of the goal
    with pytest.raises(EStopActive):
        client.execute(ramp(LEFT, q_stop, q_stop + 0.01, 0.5))
    client.reset()
    assert wait_for(lambda: client.safety_state().get("estop") is False, 3.0)


def test_the_executive_session_closing_makes_the_driver_hold_position(endpoint: str) -> None:
    with RobotClient(CFG, endpoint) as monitor:
        q0 = positions(monitor.joint_state(), LEFT)
        q1 = toward_middle(CFG, LEFT, q0, 1.0)
        executive = RobotClient(CFG, endpoint).__enter__()
        executive.declare_executive_alive()
        assert wait_for(lambda: monitor.safety_state().get("executive_alive") is True, 3.0)
        goal_id = executive.send_goal(ramp(LEFT, q0, q1, 3.0))
        start = monitor.joint_state().stamp_s
        assert wait_for(lambda: monitor.joint_state().stamp_s > start + 1.0, 20.0)
        executive.close()  # the token disappears with the session
        assert wait_for(lambda: monitor.safety_state().get("holding") == "executive_lost", 3.0)
        time.sleep(0.3)
        q_a = positions(monitor.joint_state(), LEFT)
        time.sleep(0.5)
        q_b = positions(monitor.joint_state(), LEFT)
        assert np.abs(q_b - q_a).max() < 0.005  # holding
        assert np.abs(q_b - q1).max() > 0.3  # never reached the goal
        result = codec.decode_json_object(list(monitor._session.get(  # type: ignore[union-attr]
            monitor.keys.result, payload=codec.encode_json({"goal_id": goal_id}), timeout=5.0))[0].ok.payload
            .to_bytes())
        assert result["error"] == "executive_lost"


def test_sim_reset_loads_the_scene_and_a_bad_spec_is_refused_with_its_reason(client: RobotClient) -> None:
    loaded = client.reset_scene({"category": "spray_bottle", "instance": "white", "yaw_deg": 0.0, "seed": 1})
    assert loaded["category"] == "spray_bottle" and loaded["seed"] == 1
    with pytest.raises(GoalRejected, match="category"):
        client.reset_scene({"category": "teapot", "instance": "white", "yaw_deg": 0.0, "seed": 1})
    assert client.evaluate()["instance"] == "white"
