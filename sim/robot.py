"""The dual-arm robot in PyBullet: joint maps, position control under force limits, link poses.

Joints are addressed by name; the actuated set and its order come from ``config/robot.yaml``.
Position control uses each joint's URDF effort limit as the motor force limit, and every
target is clipped to the joint's position limits.
"""

from __future__ import annotations

import numpy as np
import pybullet as pb

from core.robot_config import RobotConfig

ARM_POSITION_GAIN = 0.3
ARM_VELOCITY_GAIN = 1.0
FINGER_FRICTION = 1.5
# Torsional friction of every finger, the supportive gripper's pads included. Bullet's point contacts have
# almost none, and an object held by its sides creeps about the line through the contacts (a bottle turns
# several degrees within seconds in the still gripper). A torsional friction of 1.5 on the supportive pads
# stops that creep (to under a degree), but then the lying watering can no longer settles between the closing
# fingers and the supportive grasp misses it, so they keep this value and the executive measures and handles
# the slip instead (skills/refine/in_hand.py).
FINGER_SPINNING_FRICTION = 0.01


def pose_matrix(position: tuple[float, ...] | np.ndarray, quat_xyzw: tuple[float, ...] | np.ndarray) -> np.ndarray:
    """4x4 homogeneous transform from a position [m] and a quaternion [x, y, z, w]."""
    T = np.eye(4)
    T[:3, :3] = np.asarray(pb.getMatrixFromQuaternion(list(quat_xyzw))).reshape(3, 3)
    T[:3, 3] = np.asarray(position, dtype=float)
    return T


class SimRobot:
    """Name-based access to the robot body loaded from the configured URDF (fixed base)."""

    def __init__(self, client: int, config: RobotConfig) -> None:
        self.client = client
        self.config = config
        self.body = pb.loadURDF(str(config.urdf_path), useFixedBase=True,
                                flags=pb.URDF_USE_INERTIA_FROM_FILE | pb.URDF_USE_SELF_COLLISION
                                | pb.URDF_USE_SELF_COLLISION_EXCLUDE_PARENT,
                                physicsClientId=client)
        self.joint_index: dict[str, int] = {}
        self.link_index: dict[str, int] = {"base_link": -1}
        self.max_force: dict[str, float] = {}
        for i in range(pb.getNumJoints(self.body, physicsClientId=client)):
            info = pb.getJointInfo(self.body, i, physicsClientId=client)
            self.joint_index[info[1].decode()] = i
            self.link_index[info[12].decode()] = i
            self.max_force[info[1].decode()] = float(info[10])
        self.link_names: dict[int, str] = {i: n for n, i in self.link_index.items()}  # index -> link name
        self.names: tuple[str, ...] = config.joint_names
        missing = [n for n in self.names if n not in self.joint_index]
        if missing:
            raise ValueError(f"URDF lacks configured joints {missing}")
        self.indices = [self.joint_index[n] for n in self.names]
        self.lower = np.array([config.limits[n].lower for n in self.names])
        self.upper = np.array([config.limits[n].upper for n in self.names])
        self.forces = np.array([self.max_force[n] for n in self.names])
        self._targets = np.zeros(len(self.names))
        self._target_velocities = np.zeros(len(self.names))
        self._set_friction()
        self._disable_default_motors()

    def _set_friction(self) -> None:
        for name, idx in self.link_index.items():
            if idx < 0:
                continue
            if "finger" in name or "thumb" in name or "index" in name or "middle" in name \
                    or "ring" in name or "little" in name or "palm" in name:
                pb.changeDynamics(self.body, idx, lateralFriction=FINGER_FRICTION,
                                  spinningFriction=FINGER_SPINNING_FRICTION, rollingFriction=0.0001,
                                  frictionAnchor=True, physicsClientId=self.client)

    def _disable_default_motors(self) -> None:
        for idx in range(pb.getNumJoints(self.body, physicsClientId=self.client)):
            pb.setJointMotorControl2(self.body, idx, pb.VELOCITY_CONTROL, force=0.0, physicsClientId=self.client)

    def index_of(self, joint: str) -> int:
        """Position of ``joint`` in :attr:`names`."""
        return self.names.index(joint)

    def reset(self, positions: dict[str, float]) -> None:
        """Teleport the robot's joints to ``positions`` (rad) with zero velocity; also sets targets.

        Motor force caps return to the URDF effort limits (hand commands may have lowered them).
        """
        self.forces = np.array([self.max_force[n] for n in self.names])
        for j, n in enumerate(self.names):
            q = float(np.clip(positions.get(n, self._targets[j]), self.lower[j], self.upper[j]))
            pb.resetJointState(self.body, self.joint_index[n], q, 0.0, physicsClientId=self.client)
            self._targets[j] = q
            self._target_velocities[j] = 0.0
        self.apply_targets()

    def set_targets(self, targets: dict[str, float], forces: dict[str, float] | None = None,
                    velocities: dict[str, float] | None = None) -> None:
        """Set position targets (clipped to limits) for some joints.

        Args:
            targets: joint -> position target [rad]; its velocity feed-forward resets to 0.
            forces: optional joint -> motor force cap [N m] (clipped to the URDF effort limit).
            velocities: optional joint -> velocity feed-forward [rad/s].
        """
        for n, q in targets.items():
            j = self.index_of(n)
            self._targets[j] = float(np.clip(q, self.lower[j], self.upper[j]))
            self._target_velocities[j] = 0.0
        for n, v in (velocities or {}).items():
            self._target_velocities[self.index_of(n)] = float(v)
        if forces:
            for n, f in forces.items():
                j = self.index_of(n)
                self.forces[j] = float(np.clip(f, 0.0, self.max_force[n]))

    def targets(self) -> np.ndarray:
        """Current position targets, in :attr:`names` order [rad]."""
        return self._targets.copy()

    def apply_targets(self) -> None:
        """Send the position targets to PyBullet's motors (call once per physics step)."""
        pb.setJointMotorControlArray(self.body, self.indices, pb.POSITION_CONTROL,
                                     targetPositions=self._targets.tolist(),
                                     targetVelocities=self._target_velocities.tolist(),
                                     forces=self.forces.tolist(),
                                     positionGains=[ARM_POSITION_GAIN] * len(self.indices),
                                     velocityGains=[ARM_VELOCITY_GAIN] * len(self.indices),
                                     physicsClientId=self.client)

    def state(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(positions [rad], velocities [rad/s], applied motor torques [N m]) in :attr:`names` order."""
        states = pb.getJointStates(self.body, self.indices, physicsClientId=self.client)
        q = np.array([s[0] for s in states])
        dq = np.array([s[1] for s in states])
        tau = np.array([s[3] for s in states])
        return q, dq, tau

    def link_pose(self, link: str) -> np.ndarray:
        """T_world_link (4x4) of a URDF link frame (the link's joint frame, as in pinocchio)."""
        idx = self.link_index[link]
        if idx < 0:
            pos, quat = pb.getBasePositionAndOrientation(self.body, physicsClientId=self.client)
            return pose_matrix(pos, quat)
        st = pb.getLinkState(self.body, idx, computeForwardKinematics=True, physicsClientId=self.client)
        return pose_matrix(st[4], st[5])

    def links_of(self, prefixes: tuple[str, ...]) -> set[int]:
        """Link indices whose names start with any of ``prefixes``."""
        return {i for n, i in self.link_index.items() if n.startswith(prefixes)}
