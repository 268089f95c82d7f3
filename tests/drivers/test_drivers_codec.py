"""CDR codec: every wire message round-trips; malformed bytes raise DecodeError with a reason."""

from __future__ import annotations

import numpy as np
import pytest

from core.trajectory import TrajectoryData
from drivers import codec
from drivers.codec_camera import (
    decode_camera_info,
    decode_image,
    decode_transform,
    encode_camera_info,
    encode_image,
    encode_transform,
)
from drivers.errors import DecodeError
from drivers.types import JointStateData


def test_joint_state_round_trip_keeps_names_values_and_stamp() -> None:
    rng = np.random.default_rng(0)
    js = JointStateData(("a", "b", "c"), rng.normal(size=3), rng.normal(size=3), rng.normal(size=3), 12.345678)
    out = codec.decode_joint_state(codec.encode_joint_state(js))
    assert out.names == js.names
    np.testing.assert_array_equal(out.position, js.position)
    np.testing.assert_array_equal(out.effort, js.effort)
    assert out.stamp_s == pytest.approx(js.stamp_s, abs=1e-9)


def test_trajectory_round_trip_with_and_without_velocities() -> None:
    rng = np.random.default_rng(1)
    t = np.array([0.1, 0.25, 1.5])
    q = rng.normal(size=(3, 2))
    for vel in (None, rng.normal(size=(3, 2))):
        out = codec.decode_trajectory(codec.encode_trajectory(TrajectoryData(("j1", "j2"), t, q, vel)))
        assert out.joint_names == ("j1", "j2")
        np.testing.assert_allclose(out.times_s, t, atol=1e-9)
        np.testing.assert_array_equal(out.positions, q)
        assert (out.velocities is None) == (vel is None)


def test_nan_positions_survive_encoding_so_the_driver_can_reject_them() -> None:
    traj = TrajectoryData(("j1",), np.array([0.5]), np.array([[np.nan]]))
    assert np.isnan(codec.decode_trajectory(codec.encode_trajectory(traj)).positions[0, 0])


def test_images_camera_info_and_transform_round_trip() -> None:
    rng = np.random.default_rng(2)
    rgb = rng.integers(0, 255, (54, 96, 3), dtype=np.uint8)
    depth = rng.random((54, 96)).astype(np.float32)
    a, t, enc = decode_image(encode_image(rgb, "rgb8", 3.5, "cam"))
    assert enc == "rgb8" and t == 3.5 and np.array_equal(a, rgb)
    d, _, enc = decode_image(encode_image(depth, "32FC1", 3.5, "cam"))
    assert enc == "32FC1" and np.array_equal(d, depth)
    K = np.array([[500.0, 0, 47.5], [0, 510.0, 26.5], [0, 0, 1]])
    K2, w, h, _ = decode_camera_info(encode_camera_info(K, 96, 54, 3.5, "cam"))
    assert (w, h) == (96, 54) and np.array_equal(K2, K)
    T = np.eye(4)
    T[:3, :3] = np.array([[0, -1, 0], [1, 0, 0], [0, 0, 1.0]])
    T[:3, 3] = [0.1, -0.2, 1.3]
    T2, _, parent, child = decode_transform(encode_transform(T, 3.5, "world", "cam"))
    assert (parent, child) == ("world", "cam")
    np.testing.assert_allclose(T2, T, atol=1e-12)


@pytest.mark.parametrize("payload", [b"", b"\x00\x01\x00\x00garbage", b"{not cdr}"])
def test_malformed_cdr_raises_decode_error(payload: bytes) -> None:
    with pytest.raises(DecodeError, match="not a CDR"):
        codec.decode_trajectory(payload)


def test_json_helpers_reject_non_objects_and_missing_keys() -> None:
    with pytest.raises(DecodeError, match="not JSON"):
        codec.decode_json_object(b"{")
    with pytest.raises(DecodeError, match="goal_id"):
        codec.decode_json_object(b"{}", ("goal_id",))
    assert codec.decode_json_object(codec.encode_json({"goal_id": "x"}), ("goal_id",)) == {"goal_id": "x"}
