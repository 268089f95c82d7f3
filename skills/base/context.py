"""What every leaf receives in ``setup(context=...)``: the driver, the pool, models, configs."""

from __future__ import annotations

from concurrent.futures import Executor
from dataclasses import dataclass
from typing import Any, Protocol

import numpy as np


class SkillFaults(Protocol):
    """Fault injection seen by the skills (executive.faults implements it)."""

    def skill_fault(self, stage: str) -> Any:
        """A Failed outcome to return instead of running ``stage``'s work, or None."""
        ...


@dataclass
class SkillContext:
    """Shared, long-lived resources of one tree run.

    The robot and collision models are per worker thread (``skills.robot.models.kinematics``):
    pinocchio's Data is not thread-safe.

    Attributes:
        client: drivers.client.RobotClient connected to the driver (None in offline tests).
        pool: worker pool running the skills' heavy work off the tick thread.
        robot: core.robot_config.RobotConfig.
        category: core.objects.category.CategoryConfig of the object category.
        tree: trees.config.TreeConfig (skill parameters, attempt bounds).
        rng: the run's seeded generator (DESIGN.md §3).
        injector: fault injection hooks, or None.
        recorder: run record writer (images, events), or None.
        deterministic: the driver runs the lockstep clock (``drivers.clock``): every anytime search stops on
            its budget of evaluations or iterations, never on seconds, so the same seed gives the same run.
    """

    client: Any
    pool: Executor
    robot: Any
    category: Any
    tree: Any
    rng: np.random.Generator
    injector: SkillFaults | None = None
    recorder: Any = None
    deterministic: bool = False
