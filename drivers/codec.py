"""CDR encoding of the wire messages with rosbags' ROS 2 Humble typestore (DESIGN.md §5).

Conversions go between the plain data of :mod:`drivers.types` and CDR bytes, so a ROS 2 robot can
be bridged without re-encoding. Every decoder raises :class:`drivers.errors.DecodeError` with a
one-line reason on a malformed payload.
"""

from __future__ import annotations

import json
import math
from typing import Any

import numpy as np
from rosbags.typesys import Stores, get_typestore

from core.trajectory import TrajectoryData
from drivers.errors import DecodeError
from drivers.types import JointStateData

TYPESTORE = get_typestore(Stores.ROS2_HUMBLE)
_T = TYPESTORE.types
Header = _T["std_msgs/msg/Header"]
Time = _T["builtin_interfaces/msg/Time"]
Duration = _T["builtin_interfaces/msg/Duration"]
JointState = _T["sensor_msgs/msg/JointState"]
JointTrajectory = _T["trajectory_msgs/msg/JointTrajectory"]
JointTrajectoryPoint = _T["trajectory_msgs/msg/JointTrajectoryPoint"]
Image = _T["sensor_msgs/msg/Image"]
CameraInfo = _T["sensor_msgs/msg/CameraInfo"]
RegionOfInterest = _T["sensor_msgs/msg/RegionOfInterest"]
TransformStamped = _T["geometry_msgs/msg/TransformStamped"]
Transform = _T["geometry_msgs/msg/Transform"]
Vector3 = _T["geometry_msgs/msg/Vector3"]
Quaternion = _T["geometry_msgs/msg/Quaternion"]
Bool = _T["std_msgs/msg/Bool"]

JOINT_STATE, TRAJECTORY, IMAGE = JointState.__msgtype__, JointTrajectory.__msgtype__, Image.__msgtype__
CAMERA_INFO, TRANSFORM, BOOL = CameraInfo.__msgtype__, TransformStamped.__msgtype__, Bool.__msgtype__


def encode(msg: Any) -> bytes:
    """CDR bytes (little endian, with the 4-byte encapsulation header) of a rosbags message."""
    return bytes(TYPESTORE.serialize_cdr(msg, msg.__msgtype__))


def decode(data: bytes, msgtype: str) -> Any:
    """The rosbags message of type ``msgtype`` in ``data``.

    Raises:
        DecodeError: the bytes are not a CDR ``msgtype``.
    """
    try:
        return TYPESTORE.deserialize_cdr(data, msgtype)
    except Exception as e:  # rosbags raises struct/index/value errors on truncated or foreign bytes
        raise DecodeError(f"payload is not a CDR {msgtype} ({len(data)} bytes): {type(e).__name__}") from e


def stamp_msg(t_s: float, frame_id: str = "") -> Any:
    """A std_msgs/Header at robot time ``t_s`` [s]."""
    sec = int(math.floor(t_s))
    return Header(stamp=Time(sec=sec, nanosec=min(int(round((t_s - sec) * 1e9)), 999_999_999)),
                  frame_id=frame_id)


def stamp_s(header: Any) -> float:
    """Robot time [s] of a std_msgs/Header."""
    return float(header.stamp.sec) + 1e-9 * float(header.stamp.nanosec)


# --- JointState ---------------------------------------------------------------------------------
def joint_state_to_msg(js: JointStateData) -> Any:
    return JointState(header=stamp_msg(js.stamp_s), name=list(js.names),
                      position=np.asarray(js.position, np.float64),
                      velocity=np.asarray(js.velocity, np.float64),
                      effort=np.asarray(js.effort, np.float64))


def joint_state_from_msg(msg: Any) -> JointStateData:
    n = len(msg.name)
    arrays = []
    for field_name in ("position", "velocity", "effort"):
        a = np.asarray(getattr(msg, field_name), np.float64)
        if a.size == 0:
            a = np.zeros(n) if field_name != "position" else a
        if a.shape != (n,):
            raise DecodeError(f"JointState.{field_name} has {a.size} values for {n} names")
        arrays.append(a)
    names = tuple(str(s) for s in msg.name)
    return JointStateData(names, arrays[0], arrays[1], arrays[2], stamp_s(msg.header))


def encode_joint_state(js: JointStateData) -> bytes:
    return encode(joint_state_to_msg(js))


def decode_joint_state(data: bytes) -> JointStateData:
    return joint_state_from_msg(decode(data, JOINT_STATE))


# --- JointTrajectory ----------------------------------------------------------------------------
def _duration(t_s: float) -> Any:
    sec = int(math.floor(t_s))
    return Duration(sec=sec, nanosec=min(int(round((t_s - sec) * 1e9)), 999_999_999))


def encode_trajectory(traj: TrajectoryData, stamp: float = 0.0) -> bytes:
    """CDR JointTrajectory; NaN/inf pass through unchanged so the driver can reject them."""
    points = []
    empty = np.zeros(0)
    for i, t in enumerate(np.asarray(traj.times_s, np.float64)):
        vel = empty if traj.velocities is None else np.asarray(traj.velocities[i], np.float64)
        acc = empty if traj.accelerations is None else np.asarray(traj.accelerations[i], np.float64)
        t_enc = float(t) if math.isfinite(t) else -1.0  # Duration cannot carry NaN: mark as invalid
        if t_enc < 0.0:
            points.append(JointTrajectoryPoint(positions=np.asarray(traj.positions[i], np.float64),
                                               velocities=vel, accelerations=acc, effort=empty,
                                               time_from_start=Duration(sec=-1, nanosec=0)))
            continue
        points.append(JointTrajectoryPoint(positions=np.asarray(traj.positions[i], np.float64),
                                           velocities=vel, accelerations=acc, effort=empty,
                                           time_from_start=_duration(t_enc)))
    return encode(JointTrajectory(header=stamp_msg(stamp), joint_names=list(traj.joint_names), points=points))


def decode_trajectory(data: bytes) -> TrajectoryData:
    """TrajectoryData of a CDR JointTrajectory.

    Raises:
        DecodeError: malformed bytes, or points whose arrays do not match the joint names.
    """
    msg = decode(data, TRAJECTORY)
    names = tuple(str(s) for s in msg.joint_names)
    n, j = len(msg.points), len(names)
    if n == 0:
        raise DecodeError("JointTrajectory has no points")
    times = np.array([float(p.time_from_start.sec) + 1e-9 * p.time_from_start.nanosec for p in msg.points])
    pos = np.full((n, j), np.nan)
    has_vel = all(len(p.velocities) for p in msg.points)
    has_acc = all(len(p.accelerations) for p in msg.points)
    vel = np.zeros((n, j)) if has_vel else None
    acc = np.zeros((n, j)) if has_acc else None
    for i, p in enumerate(msg.points):
        for label, arr, out in (("positions", p.positions, pos), ("velocities", p.velocities, vel),
                                ("accelerations", p.accelerations, acc)):
            if out is None:
                continue
            if len(arr) != j:
                raise DecodeError(f"point {i}: {len(arr)} {label} for {j} joint names")
            out[i] = arr
    return TrajectoryData(names, times, pos, vel, acc)


# --- Bool and JSON ------------------------------------------------------------------------------
def encode_bool(value: bool) -> bytes:
    return encode(Bool(data=bool(value)))


def decode_bool(data: bytes) -> bool:
    return bool(decode(data, BOOL).data)


def encode_json(obj: Any) -> bytes:
    return json.dumps(obj, allow_nan=False).encode()


def decode_json(data: bytes) -> Any:
    """The JSON value in ``data``; raises DecodeError with the parser's message otherwise."""
    try:
        return json.loads(data.decode())
    except (UnicodeDecodeError, json.JSONDecodeError) as e:
        raise DecodeError(f"payload is not JSON: {e}") from e


def decode_json_object(data: bytes, required: tuple[str, ...] = ()) -> dict[str, Any]:
    obj = decode_json(data)
    if not isinstance(obj, dict):
        raise DecodeError(f"expected a JSON object, got {type(obj).__name__}")
    missing = [k for k in required if k not in obj]
    if missing:
        raise DecodeError(f"JSON object lacks key(s) {missing}")
    return obj
