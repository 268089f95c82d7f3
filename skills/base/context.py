"""What every leaf receives in ``setup(context=...)``: the driver, the pool, models, configs."""

from __future__ import annotations

from concurrent.futures import Executor
from dataclasses import dataclass
from typing import Any, Protocol

import numpy as np

from core.objects.category import CategoryConfig
from core.robot_config import RobotConfig
from core.tree_config import TreeConfig
from drivers.client import RobotClient


class SkillFaults(Protocol):
    """Fault injection seen by the skills (executive.faults implements it)."""

    def skill_fault(self, stage: str) -> Any:
        """A Failed outcome to return instead of running ``stage``'s work, or None."""
        ...


class RunRecorder(Protocol):
    """The run record as the skills write to it (executive.record.RunRecorder implements it)."""

    def event(self, kind: str, **data: Any) -> None:
        """Append one event line."""
        ...

    def save_image(self, name: str, rgb: np.ndarray | None = None, depth: np.ndarray | None = None,
                   K: np.ndarray | None = None, T_world_camera: np.ndarray | None = None) -> None:
        """Keep a colour and/or depth image (and the measured depth with its camera, given K and the pose)."""
        ...


@dataclass
class SkillContext:
    """Shared, long-lived resources of one tree run.

    The robot and collision models are per worker thread (``skills.robot.models.kinematics``):
    pinocchio's Data is not thread-safe.

    Attributes:
        client: the RobotClient connected to the driver.
        pool: worker pool running the skills' heavy work off the tick thread.
        robot: the robot description.
        category: the object category's config.
        tree: the tree config (skill parameters, attempt bounds).
        rng: the run's seeded generator (DESIGN.md §3).
        injector: fault injection hooks, or None.
        recorder: run record writer (images, events), or None.
        deterministic: the driver runs the lockstep clock (``drivers.clock``): every anytime search stops on
            its budget of evaluations or iterations, never on seconds, so the same seed gives the same run.
    """

    client: RobotClient
    pool: Executor
    robot: RobotConfig
    category: CategoryConfig
    tree: TreeConfig
    rng: np.random.Generator
    injector: SkillFaults | None = None
    recorder: RunRecorder | None = None
    deterministic: bool = False
