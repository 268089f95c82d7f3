"""Closed-form inverse kinematics of a 7-DoF S-R-S arm, all solutions along the elbow swivel.

An S-R-S arm has a spherical shoulder (joints 1-3: z, y, z axes through one point S), an
elbow (joint 4, y) and a spherical wrist (joints 5-7: z, y, z through W), with the links along
the joints' z axes: the arms of ``robot.yaml`` are built so. For a tool pose, the wrist centre W
follows from the pose alone; the elbow angle from ``|W - S|`` (two signs); the shoulder is the
reference shoulder (joint 3 at 0) turned about the S-W axis by the swivel angle psi, and each
spherical joint has two Euler branches. So every pose has, per psi, up to 8 solutions
(elbow x shoulder x wrist branch), computed here for many psi at once (numpy).

Joints 1-6 depend only on the tool position and z axis (and psi): the roll about the tool z
is joint 7 alone when the tool frame sits on the last joint's axis.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from skills.kinematics.model import FullConfig, RobotModel

_AXES = ("JointModelRZ", "JointModelRY", "JointModelRZ", "JointModelRY", "JointModelRZ", "JointModelRY",
         "JointModelRZ")
BRANCHES = 8  # elbow sign x shoulder Euler branch x wrist Euler branch


@dataclass(frozen=True)
class SrsArm:
    """The geometry of one S-R-S arm (see the module doc).

    Attributes:
        T_world_base: (4, 4) joint 1's frame at q1 = 0, world.
        shoulder_m: S on the base z axis [m].
        upper_m: S to the elbow [m]. fore_m: elbow to W [m].
        wrist_m: W to the last joint's origin along its z [m].
        T_last_tool: (4, 4) tool frame in the last joint's frame.
        lower, upper: (7,) joint limits [rad].
    """

    T_world_base: np.ndarray
    shoulder_m: float
    upper_m: float
    fore_m: float
    wrist_m: float
    T_last_tool: np.ndarray
    lower: np.ndarray
    upper: np.ndarray


def srs_arm(robot: RobotModel, arm: str, frame: str | None = None, q_full: FullConfig | None = None) -> SrsArm | None:
    """The S-R-S geometry of ``arm`` with ``frame`` as its tool, or None when the chain is not one
    (other axes, offsets off the joints' z axes or rotated joint frames)."""
    chain = robot.chains[arm]
    model = chain.model
    if model.njoints != 8 or tuple(model.joints[i].shortname() for i in range(1, 8)) != _AXES:
        return None
    z = []
    for i in range(2, 8):
        P = model.jointPlacements[i]
        if not np.allclose(P.rotation, np.eye(3), atol=1e-12) or not np.allclose(P.translation[:2], 0.0, atol=1e-12):
            return None
        z.append(float(P.translation[2]))
    T_last_tool = robot.T_last_frame(q_full, arm, frame or robot.default_frame(arm))
    return SrsArm(np.array(model.jointPlacements[1].homogeneous), z[0], z[1] + z[2], z[3] + z[4], z[5],
                  T_last_tool, chain.lower.copy(), chain.upper.copy())


def _rz(a: np.ndarray) -> np.ndarray:
    c, s = np.cos(a), np.sin(a)
    R = np.zeros((*np.shape(a), 3, 3))
    R[..., 0, 0], R[..., 0, 1], R[..., 1, 0], R[..., 1, 1], R[..., 2, 2] = c, -s, s, c, 1.0
    return R


def _ry(a: np.ndarray) -> np.ndarray:
    c, s = np.cos(a), np.sin(a)
    R = np.zeros((*np.shape(a), 3, 3))
    R[..., 0, 0], R[..., 0, 2], R[..., 2, 0], R[..., 2, 2], R[..., 1, 1] = c, s, -s, c, 1.0
    return R


def _wrap(a: np.ndarray) -> np.ndarray:
    return (a + np.pi) % (2 * np.pi) - np.pi


def _zyz(R: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Both Euler branches (2, ..., 3) of ``R = Rz(a) Ry(b) Rz(c)`` (..., 3, 3): b >= 0, then b <= 0."""
    b = np.arctan2(np.hypot(R[..., 0, 2], R[..., 1, 2]), R[..., 2, 2])
    a = np.arctan2(R[..., 1, 2], R[..., 0, 2])
    c = np.arctan2(R[..., 2, 1], -R[..., 2, 0])
    first = np.stack([a, b, c], axis=-1)
    second = np.stack([_wrap(a + np.pi), -b, _wrap(c + np.pi)], axis=-1)
    return first, second


def srs_ik(arm: SrsArm, T_world_tool: np.ndarray, swivel_rad: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Every solution of the tool pose (or of N poses at once) for the given swivel angles.

    Args:
        arm: the arm geometry.
        T_world_tool: (4, 4) tool pose, world; or (N, 4, 4) poses, solved together.
        swivel_rad: (P,) swivel angles of the elbow about the S-W axis [rad] (0: joint 3 at 0).

    Returns:
        q: (P * BRANCHES, 7) joint positions [rad], psi-major (row ``k * BRANCHES + branch``), or
        (N, P * BRANCHES, 7) for N poses; zeros where the wrist centre is out of reach;
        ok: (P * BRANCHES,) or (N, P * BRANCHES): the solution exists (W within reach) and is within the limits.
    """
    T = np.asarray(T_world_tool, dtype=float)
    single = T.ndim == 2
    T = T.reshape(-1, 4, 4)
    psi = np.asarray(swivel_rad, dtype=float).reshape(-1)
    n = len(psi)
    T_base_last = np.linalg.inv(arm.T_world_base) @ T @ np.linalg.inv(arm.T_last_tool)  # (N, 4, 4)
    R7 = T_base_last[:, :3, :3]
    w = T_base_last[:, :3, 3] - arm.wrist_m * R7[:, :, 2] - np.array([0.0, 0.0, arm.shoulder_m])  # (N, 3) S -> W
    d = np.linalg.norm(w, axis=1)
    a, b = arm.upper_m, arm.fore_m
    c4 = (d * d - a * a - b * b) / (2 * a * b)
    valid = (c4 >= -1.0) & (c4 <= 1.0) & (d >= 1e-9)  # (N,)
    c4 = np.clip(c4, -1.0, 1.0)
    rho = np.hypot(w[:, 0], w[:, 1])
    q1_ref = np.where(rho > 1e-12, np.arctan2(w[:, 1], w[:, 0]), 0.0)
    phi = np.arctan2(rho, w[:, 2])
    u = w / np.where(d >= 1e-9, d, 1.0)[:, None]
    K = np.zeros((len(T), 3, 3))
    K[:, 0, 1], K[:, 0, 2], K[:, 1, 2] = -u[:, 2], u[:, 1], -u[:, 0]
    K[:, 1, 0], K[:, 2, 0], K[:, 2, 1] = u[:, 2], -u[:, 1], u[:, 0]
    s, c = np.sin(psi)[None, :, None, None], np.cos(psi)[None, :, None, None]
    R_psi = np.eye(3) + s * K[:, None] + (1 - c) * (K @ K)[:, None]  # (N, P, 3, 3) about S-W by psi
    q = np.zeros((len(T), n, 2, 2, 2, 7))  # pose, psi, elbow, shoulder, wrist
    for e, q4 in enumerate((np.arccos(c4), -np.arccos(c4))):  # (N,)
        q2_ref = phi - np.arctan2(b * np.sin(q4), a + b * np.cos(q4))
        R03 = R_psi @ (_rz(q1_ref) @ _ry(q2_ref))[:, None]  # (N, P, 3, 3)
        R47 = np.swapaxes(R03 @ _ry(q4)[:, None], -1, -2) @ R7[:, None]  # the same for both shoulder branches
        shoulders, wrists = _zyz(R03), _zyz(R47)
        for sh in range(2):
            for wr in range(2):
                q[:, :, e, sh, wr, :3] = shoulders[sh]
                q[:, :, e, sh, wr, 3] = q4[:, None]
                q[:, :, e, sh, wr, 4:] = wrists[wr]
    out = q.reshape(len(T), n * BRANCHES, 7)
    out[~valid] = 0.0
    ok = np.all((out >= arm.lower) & (out <= arm.upper), axis=2) & valid[:, None]
    return (out[0], ok[0]) if single else (out, ok)
