"""Physical disturbances of the object for fault injection (drivers/faults.py), acting through physics only.

- ``push`` (``object_displaced_on_grasp``): a force-limited push along the table moves the free object a
  few cm, as a finger that strikes it first would; the fingers then close wherever it went.
- ``slip`` (``grasp_slip``): the left fingers' motor force caps drop to a small fraction, so the held
  object slides out of the gripper under its weight (nothing moves the object by hand).

A disturbance is stepped once per physics substep by :class:`sim.backend.SimBackend` until it is done.
Only the simulated world knows where the object is; nothing here is reported to the pipeline.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Protocol

import numpy as np
import pybullet as pb

from core.errors import InvalidInput

PUSH_DISTANCE_M = (0.03, 0.06)  # how far the push moves the object's centre of mass [m]
PUSH_DURATION_S = 0.4  # the push lasts at most this long [s]
PUSH_MAX_FORCE_N = 20.0  # horizontal force cap of the push [N]
PUSH_GAINS = (2500.0, 100.0)  # PD gains of the push on position [1/s^2] and velocity [1/s] (times the mass)
SLIP_EFFORT_FRACTION = 0.0  # the left fingers keep this fraction of their force caps (limp)
KINDS = ("push", "slip")


class Disturbance(Protocol):
    """Stepped once per physics substep; ``step`` returns False once it is done."""

    report: dict[str, Any]

    def step(self, backend: Any, dt_s: float) -> bool:
        ...


@dataclass
class Push:
    """Push the object's centre of mass horizontally toward ``target_xy`` [m] under a force cap."""

    body: int
    client: int
    mass_kg: float
    target_xy: np.ndarray
    report: dict[str, Any]
    elapsed_s: float = 0.0

    def step(self, backend: Any, dt_s: float) -> bool:
        pos, _ = pb.getBasePositionAndOrientation(self.body, physicsClientId=self.client)
        vel, _ = pb.getBaseVelocity(self.body, physicsClientId=self.client)
        err = self.target_xy - np.asarray(pos[:2])
        kp, kd = PUSH_GAINS
        force = self.mass_kg * (kp * err - kd * np.asarray(vel[:2]))
        norm = float(np.linalg.norm(force))
        if norm > PUSH_MAX_FORCE_N:
            force *= PUSH_MAX_FORCE_N / norm
        pb.applyExternalForce(self.body, -1, [float(force[0]), float(force[1]), 0.0], list(pos), pb.WORLD_FRAME,
                              physicsClientId=self.client)
        self.elapsed_s += dt_s
        return self.elapsed_s < PUSH_DURATION_S


@dataclass
class Slip:
    """Drop the left fingers' force caps once (their position targets stay)."""

    report: dict[str, Any]

    def step(self, backend: Any, dt_s: float) -> bool:
        joints = backend.config.groups["left_hand"]
        caps = {n: SLIP_EFFORT_FRACTION * float(backend.robot.forces[backend.robot.index_of(n)]) for n in joints}
        backend.robot.set_targets({}, forces=caps)
        self.report["left_finger_caps_nm"] = {n: round(v, 4) for n, v in caps.items()}
        return False


def start(backend: Any, kind: str, rng: np.random.Generator) -> Disturbance:
    """The disturbance ``kind`` of ``backend``'s object (seeded by ``rng``).

    Raises:
        InvalidInput: an unknown kind, or no object in the scene.
    """
    if kind not in KINDS:
        raise InvalidInput(f"unknown disturbance {kind!r}; valid disturbances: {', '.join(KINDS)}")
    if backend.object is None:
        raise InvalidInput(f"disturbance {kind!r}: no object in the scene")
    client, body = backend.world.client, backend.object.body
    if kind == "slip":
        return Slip({"kind": "slip"})
    T = backend.object.pose(client)
    axis = T[:3, 2].copy()  # along the object's body axis (it lies on its side): it slides, it does not roll
    axis[2] = 0.0
    if np.linalg.norm(axis) < 1e-3:  # standing upright: any horizontal direction
        angle = rng.uniform(0.0, 2.0 * np.pi)
        axis = np.array([np.cos(angle), np.sin(angle), 0.0])
    axis /= np.linalg.norm(axis)
    direction = axis[:2] * (1.0 if rng.random() < 0.5 else -1.0)
    distance = float(rng.uniform(*PUSH_DISTANCE_M))
    pos, _ = pb.getBasePositionAndOrientation(body, physicsClientId=client)
    mass = float(pb.getDynamicsInfo(body, -1, physicsClientId=client)[0])
    target = np.asarray(pos[:2]) + distance * direction
    return Push(body, client, mass, target, {"kind": "push", "distance_m": round(distance, 4),
                                             "direction_xy": [round(float(v), 4) for v in direction]})
