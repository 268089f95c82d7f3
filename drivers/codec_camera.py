"""CDR encoding of the four capture parts: Image rgb8, Image 32FC1, CameraInfo, TransformStamped."""

from __future__ import annotations

import numpy as np
from scipy.spatial.transform import Rotation

from drivers.codec import (
    CAMERA_INFO,
    IMAGE,
    TRANSFORM,
    CameraInfo,
    Image,
    Quaternion,
    RegionOfInterest,
    Transform,
    TransformStamped,
    Vector3,
    decode,
    encode,
    stamp_msg,
    stamp_s,
)
from drivers.errors import DecodeError

_ENCODINGS = {"rgb8": (np.uint8, 3), "32FC1": (np.float32, 1)}


def encode_image(img: np.ndarray, encoding: str, t_s: float, frame_id: str) -> bytes:
    """CDR sensor_msgs/Image of ``img`` ((H, W, 3) uint8 for rgb8, (H, W) float32 [m] for 32FC1)."""
    dtype, channels = _ENCODINGS[encoding]
    a = np.ascontiguousarray(img, dtype=dtype)
    h, w = a.shape[:2]
    return encode(Image(header=stamp_msg(t_s, frame_id), height=h, width=w, encoding=encoding,
                        is_bigendian=0, step=w * channels * a.itemsize,
                        data=a.reshape(-1).view(np.uint8)))


def decode_image(data: bytes) -> tuple[np.ndarray, float, str]:
    """(array, stamp [s], encoding) of a CDR Image in rgb8 or 32FC1."""
    msg = decode(data, IMAGE)
    if msg.encoding not in _ENCODINGS:
        raise DecodeError(f"image encoding {msg.encoding!r}; valid: {', '.join(_ENCODINGS)}")
    dtype, channels = _ENCODINGS[msg.encoding]
    raw = np.asarray(msg.data, np.uint8)
    expected = msg.height * msg.width * channels * np.dtype(dtype).itemsize
    if raw.size != expected or msg.step * msg.height != expected:
        raise DecodeError(f"image {msg.width}x{msg.height} {msg.encoding} carries {raw.size} bytes, "
                          f"expected {expected}")
    shape = (msg.height, msg.width, channels) if channels > 1 else (msg.height, msg.width)
    a = raw.view(dtype).reshape(shape)
    return a, stamp_s(msg.header), str(msg.encoding)


def encode_camera_info(K: np.ndarray, width: int, height: int, t_s: float, frame_id: str) -> bytes:
    """CDR CameraInfo, plumb_bob with zero distortion; P = [K | 0]."""
    K = np.asarray(K, np.float64).reshape(3, 3)
    P = np.hstack([K, np.zeros((3, 1))])
    return encode(CameraInfo(header=stamp_msg(t_s, frame_id), height=height, width=width,
                             distortion_model="plumb_bob", d=np.zeros(5), k=K.reshape(-1),
                             r=np.eye(3).reshape(-1), p=P.reshape(-1), binning_x=0, binning_y=0,
                             roi=RegionOfInterest(x_offset=0, y_offset=0, height=0, width=0,
                                                  do_rectify=False)))


def decode_camera_info(data: bytes) -> tuple[np.ndarray, int, int, float]:
    """(K (3, 3), width, height, stamp [s]) of a CDR CameraInfo."""
    msg = decode(data, CAMERA_INFO)
    k = np.asarray(msg.k, np.float64)
    if k.size != 9:
        raise DecodeError(f"CameraInfo.k has {k.size} values, expected 9")
    return k.reshape(3, 3), int(msg.width), int(msg.height), stamp_s(msg.header)


def encode_transform(T_parent_child: np.ndarray, t_s: float, parent: str, child: str) -> bytes:
    """CDR TransformStamped of a 4x4 pose (quaternion [x, y, z, w])."""
    T = np.asarray(T_parent_child, np.float64)
    x, y, z, w = Rotation.from_matrix(T[:3, :3]).as_quat()
    return encode(TransformStamped(header=stamp_msg(t_s, parent), child_frame_id=child,
                                   transform=Transform(translation=Vector3(x=T[0, 3], y=T[1, 3], z=T[2, 3]),
                                                       rotation=Quaternion(x=x, y=y, z=z, w=w))))


def decode_transform(data: bytes) -> tuple[np.ndarray, float, str, str]:
    """(T_parent_child (4, 4), stamp [s], parent frame, child frame) of a CDR TransformStamped."""
    msg = decode(data, TRANSFORM)
    tr, q = msg.transform.translation, msg.transform.rotation
    quat = np.array([q.x, q.y, q.z, q.w])
    if not np.all(np.isfinite(quat)) or np.linalg.norm(quat) < 1e-9:
        raise DecodeError("TransformStamped rotation is not a valid quaternion")
    T = np.eye(4)
    T[:3, :3] = Rotation.from_quat(quat).as_matrix()
    T[:3, 3] = [tr.x, tr.y, tr.z]
    return T, stamp_s(msg.header), str(msg.header.frame_id), str(msg.child_frame_id)
