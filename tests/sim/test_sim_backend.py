"""SimBackend: trajectory tracking, force-limited fingers that stall on contact, capture, bad input."""

from __future__ import annotations

from collections.abc import Iterator
from pathlib import Path

import numpy as np
import pybullet as pb
import pytest
import trimesh

from core.errors import InvalidInput
from core.objects.instance import write_instance
from core.trajectory import TrajectoryData
from drivers.backend import Backend
from sim.backend import SimBackend
from sim.trajectory import sample


@pytest.fixture(scope="module")
def backend() -> Iterator[SimBackend]:
    with SimBackend(seed=0) as b:
        yield b


def test_sim_backend_satisfies_the_backend_protocol(backend: SimBackend) -> None:
    assert isinstance(backend, SimBackend)
    proto: Backend = backend  # static check (mypy) that the protocol is implemented
    assert proto.joint_names() == backend.config.joint_names
    assert set(proto.joint_limits()) == set(backend.config.joint_names)


def test_hermite_sampling_passes_through_points_with_their_velocities() -> None:
    traj = TrajectoryData(("a",), np.array([0.0, 1.0, 2.0]), np.array([[0.0], [1.0], [0.0]]),
                          np.array([[0.0], [0.5], [0.0]]))
    q, dq = sample(traj, 1.0)
    assert q[0] == pytest.approx(1.0) and dq[0] == pytest.approx(0.5)
    q, _ = sample(traj, 0.5)
    assert 0.0 < q[0] < 1.0
    lin = TrajectoryData(("a",), np.array([0.0, 2.0]), np.array([[0.0], [1.0]]))
    assert sample(lin, 0.5)[0][0] == pytest.approx(0.25)
    assert sample(lin, 9.0)[0][0] == pytest.approx(1.0)


def test_arm_tracks_a_trajectory_and_holds_the_end(backend: SimBackend) -> None:
    backend.robot.reset(backend.config.home)
    names = backend.config.groups["left_arm"]
    q0 = np.array([backend.config.home[n] for n in names])
    q1 = q0 + np.array([0.2, -0.15, 0.1, -0.2, 0.1, 0.15, -0.1])
    s = np.linspace(0.0, 1.0, 11)[:, None]
    blend = 3 * s**2 - 2 * s**3
    times = np.linspace(0.1, 1.5, 11)
    vel = np.gradient((q0 + blend * (q1 - q0)), times, axis=0)
    backend.start_trajectory(TrajectoryData(names, times, q0 + blend * (q1 - q0), vel))
    t_start = backend.time_s()
    worst = 0.0
    while not backend.trajectory_done():
        backend.step(0.05)
        worst = max(worst, max(backend.tracking_error().values()))
    assert backend.time_s() - t_start == pytest.approx(1.5, abs=0.06)
    backend.step(0.5)
    q = backend.joint_state().as_dict()
    assert np.allclose([q[n] for n in names], q1, atol=5e-3)
    assert worst < 0.05  # rad, while moving at up to ~0.3 rad/s


def test_trajectory_outside_limits_is_clipped_and_bad_goals_raise(backend: SimBackend) -> None:
    name = "left_arm_joint4"
    upper = backend.config.limits[name].upper
    backend.start_trajectory(TrajectoryData((name,), np.array([0.5]), np.array([[upper + 1.0]])))
    backend.step(1.5)
    assert backend.joint_state().as_dict()[name] <= upper + 1e-3
    with pytest.raises(InvalidInput, match="unknown joint"):
        backend.start_trajectory(TrajectoryData(("elbow",), np.array([1.0]), np.array([[0.0]])))
    with pytest.raises(InvalidInput, match="strictly increasing"):
        backend.start_trajectory(TrajectoryData((name,), np.array([1.0, 1.0]), np.array([[0.0], [0.1]])))
    with pytest.raises(InvalidInput, match="side"):
        backend.command_hand("middle", {}, {})
    with pytest.raises(InvalidInput, match="no joint"):
        backend.command_hand("left", {"right_index_joint1": 1.0}, {})
    backend.hold()
    assert backend.trajectory_done()


def test_free_fingers_reach_their_goal_and_settle(backend: SimBackend) -> None:
    backend.robot.reset(backend.config.home)
    joints = backend.config.groups["right_hand"]
    goal = {"right_index_joint1": 0.8, "right_index_joint2": 0.5}
    backend.command_hand("right", goal, {n: 2.0 for n in joints})
    assert backend.hand_settled("right") is None
    for _ in range(100):
        backend.step(0.02)
        if backend.hand_settled("right") is not None:
            break
    result = backend.hand_settled("right")
    assert result is not None and result.settled and result.stalled == ()
    q = result.state.as_dict()
    assert q["right_index_joint1"] == pytest.approx(0.8, abs=0.02)


def test_fingers_stall_on_an_object_and_press_at_most_max_effort(backend: SimBackend, tmp_path: Path) -> None:
    box = trimesh.creation.box(extents=[0.06, 0.06, 0.06])
    inst = write_instance(tmp_path / "box", box, "spray_bottle", 5.0, np.zeros(3), np.array([1.0, 0, 0]))
    backend.robot.reset(backend.config.home)
    T_ee = backend.robot.link_pose("left_ee")
    backend.place_object(inst, T_ee)  # a heavy box between the open fingers, floating (gravity off here)
    pb.setGravity(0.0, 0.0, 0.0, physicsClientId=backend.world.client)
    try:
        joints = backend.config.groups["left_hand"]
        cap = 1.5
        backend.command_hand("left", {n: 1.2 for n in joints if n.endswith("joint1")}, {n: cap for n in joints})
        for _ in range(200):
            backend.step(0.02)
            if backend.hand_settled("left") is not None:
                break
        result = backend.hand_settled("left")
        assert result is not None
        assert {"left_finger_a_joint1", "left_finger_b_joint1", "left_finger_c_joint1"} <= set(result.stalled)
        assert np.all(np.abs(result.state.effort) <= cap + 1e-6)
        q = result.state.as_dict()
        assert q["left_finger_a_joint1"] < 0.9  # stopped on the box, far short of 1.2
        assert backend.contacts()["left_hand"]
    finally:
        pb.setGravity(0.0, 0.0, -9.81, physicsClientId=backend.world.client)


def test_capture_gives_a_registered_frame_at_the_camera_link(backend: SimBackend) -> None:
    frame = backend.capture("head")
    cam = backend.config.camera
    assert frame.rgb.shape == (cam.height, cam.width, 3) and frame.rgb.dtype == np.uint8
    assert frame.depth.shape == (cam.height, cam.width) and frame.depth.dtype == np.float32
    assert np.allclose(frame.K, cam.intrinsics())
    assert np.allclose(frame.T_world_camera, backend.robot.link_pose("head_camera_optical"))
    assert frame.stamp_s == backend.time_s()
    valid = frame.depth[frame.depth > 0]
    assert valid.size > 0.35 * frame.depth.size and 0.4 < np.median(valid) < 1.5  # the table fills the lower image
    with pytest.raises(InvalidInput, match="unknown camera"):
        backend.capture("wrist")
