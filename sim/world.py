"""The PyBullet world: physics client, gravity, the table and the robot.

World frame = robot base frame (x forward, z up), metres. One :class:`SimWorld` owns one
PyBullet physics client (DIRECT by default, GUI on request) stepping at 1/240 s.
"""

from __future__ import annotations

from dataclasses import dataclass

import pybullet as pb

from core.robot_config import RobotConfig, load_robot_config
from sim.robot import SimRobot

TIMESTEP_S = 1.0 / 240.0
GRAVITY_MPS2 = 9.81
TABLE_FRICTION = 0.8


@dataclass(frozen=True)
class WorldParams:
    """Physics settings.

    timestep_s: physics substep [s]; solver_iterations: constraint solver iterations per step.
    """

    timestep_s: float = TIMESTEP_S
    solver_iterations: int = 50
    gui: bool = False

    def __post_init__(self) -> None:
        if not 0.0 < self.timestep_s <= 0.01:
            raise ValueError(f"timestep_s must be in (0, 0.01] s, got {self.timestep_s}")
        if self.solver_iterations < 1:
            raise ValueError(f"solver_iterations must be >= 1, got {self.solver_iterations}")


class SimWorld:
    """A PyBullet client holding the table and the dual-arm robot (fixed base)."""

    def __init__(self, robot_config: RobotConfig | None = None, params: WorldParams | None = None) -> None:
        self.config = robot_config if robot_config is not None else load_robot_config()
        self.params = params if params is not None else WorldParams()
        self.client = pb.connect(pb.GUI if self.params.gui else pb.DIRECT)
        self.steps = 0
        self._build()

    def _build(self) -> None:
        pb.setGravity(0.0, 0.0, -GRAVITY_MPS2, physicsClientId=self.client)
        pb.setPhysicsEngineParameter(fixedTimeStep=self.params.timestep_s,
                                     numSolverIterations=self.params.solver_iterations,
                                     numSubSteps=0, physicsClientId=self.client)
        self.table_id = self._make_table()
        self.floor_id = self._make_floor()
        self.robot = SimRobot(self.client, self.config)

    def rebuild(self) -> None:
        """Empty the physics world and build the table and the robot anew, as in a fresh client: nothing of
        the earlier scenes (contact caches, body order) is left to change how the next one moves. Robot time
        goes on from where it was."""
        pb.resetSimulation(physicsClientId=self.client)
        self._build()

    def _make_table(self) -> int:
        table = self.config.table
        half = [s / 2.0 for s in table.size_xyz]
        col = pb.createCollisionShape(pb.GEOM_BOX, halfExtents=half, physicsClientId=self.client)
        vis = pb.createVisualShape(pb.GEOM_BOX, halfExtents=half, rgbaColor=[0.55, 0.42, 0.3, 1.0],
                                   physicsClientId=self.client)
        body = pb.createMultiBody(0.0, col, vis, basePosition=list(table.center_xyz),
                                  physicsClientId=self.client)
        pb.changeDynamics(body, -1, lateralFriction=TABLE_FRICTION, physicsClientId=self.client)
        return int(body)

    def _make_floor(self) -> int:
        """A floor at z = 0 that an object knocked off the table lands on (collision only: not rendered, so
        perception sees the table scene it was made for)."""
        col = pb.createCollisionShape(pb.GEOM_BOX, halfExtents=[3.0, 3.0, 0.05], physicsClientId=self.client)
        body = pb.createMultiBody(0.0, col, -1, basePosition=[0.0, 0.0, -0.05], physicsClientId=self.client)
        pb.changeDynamics(body, -1, lateralFriction=TABLE_FRICTION, physicsClientId=self.client)
        return int(body)

    @property
    def time_s(self) -> float:
        """Simulated time since the world was made [s]."""
        return self.steps * self.params.timestep_s

    def step(self) -> None:
        """Advance physics by one substep."""
        pb.stepSimulation(physicsClientId=self.client)
        self.steps += 1

    def close(self) -> None:
        """Disconnect the physics client (idempotent)."""
        if self.client >= 0 and pb.isConnected(self.client):
            pb.disconnect(self.client)
        self.client = -1

    def __enter__(self) -> SimWorld:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()
