"""Robot model from the URDF via pinocchio: joint maps, forward kinematics, arm Jacobians.

Everything comes from ``RobotConfig.urdf_path`` (never from the simulator). A *full
configuration* is either a ``dict`` joint name -> position [rad] (missing joints take their
home value) or an array (31,) in ``RobotConfig.joint_names`` order (left_arm, right_arm,
left_hand, right_hand). Poses are 4x4 ``T_world_<frame>`` in the robot base (world) frame.

IK lives in :mod:`skills.kinematics.ik` (``solve_ik(model, arm, T_world_target, ...)``).
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import Literal

import numpy as np
import pinocchio as pin

from core.errors import ConfigError, InvalidInput
from core.robot_config import RobotConfig

Arm = Literal["left", "right"]
ARMS: tuple[str, str] = ("left", "right")
FullConfig = Mapping[str, float] | np.ndarray


@dataclass(frozen=True)
class ArmChain:
    """One 7-DoF arm as a reduced pinocchio model (the other joints are fixed).

    Attributes:
        arm: ``left`` or ``right``.
        joint_names: the 7 arm joints, base to flange.
        model: reduced pinocchio model holding only these joints (q index i = joint i).
        last_joint_id: id of the arm's last joint in ``model``.
        shoulder_world: (3,) shoulder centre (joint-2 origin, on the joint-1 axis) [m], world.
        upper_arm_m: shoulder to elbow (joint-4 origin) distance [m].
        forearm_m: elbow to wrist centre (joint-6 origin) distance [m].
        lower: (7,) lower position limits [rad]; upper: (7,) upper limits [rad].
    """

    arm: str
    joint_names: tuple[str, ...]
    model: pin.Model
    last_joint_id: int
    shoulder_world: np.ndarray
    upper_arm_m: float
    forearm_m: float
    lower: np.ndarray
    upper: np.ndarray


class RobotModel:
    """Pinocchio model of the dual-arm robot built from the URDF of a :class:`RobotConfig`.

    Not thread-safe (holds pinocchio ``Data``); give each worker thread its own instance
    (``RobotModel.from_config`` takes ~20 ms).
    """

    def __init__(self, cfg: RobotConfig, model: pin.Model) -> None:
        self.cfg = cfg
        self.model = model
        self.data = model.createData()
        self.joint_names: tuple[str, ...] = cfg.joint_names
        missing = [j for j in self.joint_names if not model.existJointName(j)]
        if missing:
            raise ConfigError(f"joints {missing} of robot.yaml are not in the URDF {cfg.urdf_path}")
        # index of each cfg joint in pinocchio's q vector (all joints are 1-DoF revolute)
        self._pin_idx = np.array([model.joints[model.getJointId(j)].idx_q for j in self.joint_names])
        self.index: dict[str, int] = {j: i for i, j in enumerate(self.joint_names)}
        self.lower = np.array([cfg.limits[j].lower for j in self.joint_names])
        self.upper = np.array([cfg.limits[j].upper for j in self.joint_names])
        self.home = np.array([cfg.home[j] for j in self.joint_names])
        self.chains: dict[str, ArmChain] = {a: self._build_chain(a) for a in ARMS}

    @classmethod
    def from_config(cls, cfg: RobotConfig) -> RobotModel:
        """Build the model from ``cfg.urdf_path``.

        Raises:
            ConfigError: the URDF cannot be parsed or lacks joints named in the config.
        """
        try:
            model = pin.buildModelFromUrdf(str(cfg.urdf_path))
        except (RuntimeError, ValueError) as e:
            raise ConfigError(f"cannot build a pinocchio model from {cfg.urdf_path}: {e}") from e
        return cls(cfg, model)

    # ----------------------------------------------------------------- joint maps
    def group_indices(self, group: str) -> np.ndarray:
        """Indices into a full configuration of a group (``left_arm``, ``right_arm``,
        ``left_hand``, ``right_hand``) or of an arm (``left`` / ``right``)."""
        group = f"{group}_arm" if group in ARMS else group
        if group not in self.cfg.groups:
            raise InvalidInput(f"unknown group {group!r}; valid: left, right, {', '.join(self.cfg.groups)}")
        return np.array([self.index[j] for j in self.cfg.groups[group]])

    def arm_joint_names(self, arm: str) -> tuple[str, ...]:
        """The 7 joint names of ``arm`` (``left`` / ``right``), base to flange."""
        return self._chain(arm).joint_names

    def full_q(self, q: FullConfig | None = None) -> np.ndarray:
        """A full configuration (31,) in ``joint_names`` order from a dict or an array.

        Args:
            q: dict (missing joints take home values), array (31,), or None (home).

        Raises:
            InvalidInput: unknown joint names, wrong shape, or non-finite values.
        """
        if q is None:
            return self.home.copy()
        if isinstance(q, Mapping):
            out = self.home.copy()
            for name, value in q.items():
                i = self.index.get(name)
                if i is None:
                    raise InvalidInput(f"unknown joint {name!r}; valid joints: {', '.join(self.joint_names)}")
                out[i] = float(value)
        else:
            out = np.asarray(q, dtype=float)
            if out.shape != (len(self.joint_names),):
                raise InvalidInput(f"full configuration must have shape ({len(self.joint_names)},), got {out.shape}")
            out = out.copy()
        if not np.all(np.isfinite(out)):
            raise InvalidInput("configuration contains non-finite values")
        return out

    def with_arm(self, q_full: np.ndarray, arm: str, q_arm: np.ndarray) -> np.ndarray:
        """Copy of ``q_full`` (31,) with the 7 joints of ``arm`` replaced by ``q_arm`` (7,)."""
        out = np.array(q_full, dtype=float)
        out[self.group_indices(arm)] = q_arm
        return out

    def within_limits(self, q_full: np.ndarray, tol: float = 1e-9) -> bool:
        """True if every joint of ``q_full`` (31,) lies within its URDF position limits."""
        return bool(np.all(q_full >= self.lower - tol) and np.all(q_full <= self.upper + tol))

    def to_pin(self, q_full: np.ndarray) -> np.ndarray:
        """Pinocchio q vector (nq,) from a full configuration (31,) in ``joint_names`` order."""
        q_pin = np.zeros(self.model.nq)
        q_pin[self._pin_idx] = q_full
        return q_pin

    # ----------------------------------------------------------------- kinematics
    def frame_id(self, frame: str) -> int:
        """Pinocchio frame id of a URDF link/frame name (or a ``cfg.frames`` alias such as ``camera``)."""
        frame = self.cfg.frames.get(frame, frame)
        if not self.model.existFrame(frame):
            names = sorted({f.name for f in self.model.frames})
            raise InvalidInput(f"unknown frame {frame!r}; valid frames: {', '.join(names)}")
        return int(self.model.getFrameId(frame))

    def forward(self, q: FullConfig | None) -> None:
        """Run forward kinematics of the full model; afterwards ``data.oMi`` / ``data.oMf`` hold
        the joint and frame placements in the world frame."""
        pin.framesForwardKinematics(self.model, self.data, self.to_pin(self.full_q(q)))

    def fk(self, q: FullConfig | None, frame: str) -> np.ndarray:
        """Pose (4x4) of ``frame`` in the world frame at configuration ``q``.

        Args:
            q: full configuration (dict or (31,) array; None = home).
            frame: URDF link/frame name or ``cfg.frames`` alias (``left_ee``, ``camera``...).
        """
        fid = self.frame_id(frame)
        self.forward(q)
        return np.array(self.data.oMf[fid].homogeneous)

    def fk_many(self, q: FullConfig | None, frames: tuple[str, ...]) -> dict[str, np.ndarray]:
        """Poses (4x4, world) of several frames from one forward-kinematics pass."""
        ids = [self.frame_id(f) for f in frames]
        self.forward(q)
        return {f: np.array(self.data.oMf[i].homogeneous) for f, i in zip(frames, ids, strict=True)}

    def jacobian(self, q: FullConfig | None, arm: str, frame: str | None = None) -> np.ndarray:
        """Geometric Jacobian (6, 7) of ``frame`` w.r.t. the 7 joints of ``arm``.

        Rows are [linear; angular] velocity of the frame origin expressed in the world frame
        (pinocchio LOCAL_WORLD_ALIGNED) per joint velocity [m/s, rad/s per rad/s].
        """
        frame = frame or self.default_frame(arm)
        fid = self.frame_id(frame)
        q_pin = self.to_pin(self.full_q(q))
        J = pin.computeFrameJacobian(self.model, self.data, q_pin, fid, pin.LOCAL_WORLD_ALIGNED)
        cols = [self.model.joints[self.model.getJointId(j)].idx_v for j in self.arm_joint_names(arm)]
        return np.array(J[:, cols])

    def default_frame(self, arm: str) -> str:
        """Tool frame of an arm: ``left_ee`` (gripper) or ``right_palm_center`` (hand)."""
        self._chain(arm)
        return self.cfg.frames["left_ee"] if arm == "left" else self.cfg.frames["right_ee"]

    def T_last_frame(self, q: FullConfig | None, arm: str, frame: str) -> np.ndarray:
        """Pose (4x4) of ``frame`` relative to the last arm joint's frame (depends on the hand
        joints only, e.g. for ``right_index_tip``)."""
        chain = self._chain(arm)
        fid = self.frame_id(frame)
        parent = self.model.frames[fid].parentJoint
        last_full = self.model.getJointId(chain.joint_names[-1])
        if not self._is_descendant(parent, last_full):
            raise InvalidInput(f"frame {frame!r} is not moved by the {arm} arm's last joint")
        self.forward(q)
        return np.array((self.data.oMi[last_full].actInv(self.data.oMf[fid])).homogeneous)

    # ----------------------------------------------------------------- internals
    def _chain(self, arm: str) -> ArmChain:
        if arm not in ARMS:
            raise InvalidInput(f"unknown arm {arm!r}; valid arms: left, right")
        return self.chains[arm]

    def _is_descendant(self, joint_id: int, ancestor_id: int) -> bool:
        while joint_id > 0:
            if joint_id == ancestor_id:
                return True
            joint_id = self.model.parents[joint_id]
        return ancestor_id == 0

    def _build_chain(self, arm: str) -> ArmChain:
        joints = self.cfg.groups[f"{arm}_arm"]
        keep = {self.model.getJointId(j) for j in joints}
        lock = [jid for jid in range(1, self.model.njoints) if jid not in keep]
        reduced = pin.buildReducedModel(self.model, lock, self.to_pin(self.home))
        ids = [reduced.getJointId(j) for j in joints]
        if ids != list(range(1, 8)) or reduced.nq != 7:
            raise ConfigError(f"{arm} arm joints {joints} are not a serial 7-DoF chain in the URDF")
        data = reduced.createData()
        pin.forwardKinematics(reduced, data, np.zeros(7))
        p = [np.array(data.oMi[i].translation) for i in range(1, 8)]
        lower = np.array([self.cfg.limits[j].lower for j in joints])
        upper = np.array([self.cfg.limits[j].upper for j in joints])
        return ArmChain(arm, tuple(joints), reduced, 7, p[1], float(np.linalg.norm(p[3] - p[1])),
                        float(np.linalg.norm(p[5] - p[3])), lower, upper)
