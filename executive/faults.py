"""Seeded fault injection: one API for the CLI (``--inject NAME[@stage][:probability]``) and tests.

:data:`REGISTRY` lists every injectable fault: where it acts, at which trigger points, and the causes
(DESIGN.md §6) the tree answers it with (recovering, or ending in a clean FAILURE).

- Skill faults replace a stage's work by the failure a real fault of that kind produces
  (``registration_diverged`` at ``register``, ``no_grasp`` at ``sample``, ``ik_unreachable`` at
  ``plan_handover``, ``handover_missed`` at ``handover``, ``turned_in_hand`` at ``refine``: the object is
  put back on the table and grasped again); :meth:`FaultInjector.skill_fault` is asked
  once per run of a stage.
- Driver and stand-in faults act inside the driver process (drivers/faults.py): the executive passes
  them to the driver it starts (:meth:`FaultInjector.driver_specs`, :meth:`FaultInjector.sim_args`);
  ``@stage`` names their trigger point there.

A spec without a probability fires once (a skill fault the first time; a driver fault at a seeded
event among the first few of its trigger; ``slow_driver`` at every query); with a probability it fires
at each chance with that probability. The same seed injects the same faults at the same moments.
"""

from __future__ import annotations

import threading
from dataclasses import dataclass, field

import numpy as np

from core.errors import InvalidInput
from core.failures import Cause
from drivers.faults import DRIVER_FAULTS, split_spec
from skills.base.leaf import Failed

# fault name -> (default stage, cause it produces, message)
SKILL_FAULTS: dict[str, tuple[str, Cause, str]] = {
    "registration_diverged": ("register", "registration_diverged", "injected: registration diverged"),
    "no_grasp": ("sample", "no_supportive_grasp", "injected: no antipodal grasp found"),
    "ik_unreachable": ("plan_handover", "handover_infeasible", "injected: no reachable handover pose"),
    "handover_missed": ("handover", "functional_grasp_missed",
                        "injected: the right hand closed beside the handle and backed off; the left hand still "
                        "holds the object"),
    "turned_in_hand": ("refine", "handover_infeasible",
                       "injected: the object turned in the left gripper so far that no handover is left around the "
                       "held grasp"),
}


@dataclass(frozen=True)
class FaultInfo:
    """One injectable fault.

    Attributes:
        name: the ``--inject`` name.
        where: ``skill`` (in the executive), ``driver`` or ``stand-in`` (in the driver process).
        stages: skill stage, or the driver trigger points it may act at; the first is the default.
        causes: the failure causes the tree ends with or recovers from (DESIGN.md §6); a fault the tree
            absorbs without any failure has none.
        answer: the tree's expected answer, one line.
    """

    name: str
    where: str
    stages: tuple[str, ...]
    causes: tuple[str, ...]
    answer: str


_DRIVER_ANSWERS: dict[str, tuple[tuple[str, ...], str]] = {
    "camera_dropout": (("perception_no_object", "refinement_failed"),
                       "re-capture (Recapture), or the next view pose (OtherViewPose) for an in-hand capture"),
    "object_displaced_on_grasp": (("grasp_missed",),
                                  "the grasp check misses the object: re-perceive and re-plan (ReplanOnMiss)"),
    "grasp_slip": (("grasp_missed", "object_dropped"),
                   "the lift or view-pose check finds the gripper empty: re-perceive and re-plan (ReplanOnMiss)"),
    "motion_blocked": (("motion_execution_failed",),
                       "the direct branch falls back to the handover; elsewhere a clean FAILURE"),
    "driver_crash": (("driver_lost",), "the guard halts the tree: clean FAILURE"),
    "driver_freeze": (("driver_lost",), "the lease lapses within 1.5 s and the guard halts the tree: clean FAILURE"),
    "estop": (("estop",), "the goal aborts and the guard halts the tree: clean FAILURE"),
    "slow_driver": ((), "absorbed: every wait has room for 0.5 s more"),
    "malformed_reply": (("motion_execution_failed", "driver_timeout"),
                        "idempotent queries are asked again (recovered); a garbled goal reply cancels the goal: "
                        "clean FAILURE"),
}

REGISTRY: dict[str, FaultInfo] = {
    **{name: FaultInfo(name, "skill", (stage,), (cause,), "the retry branch of that cause re-runs it")
       for name, (stage, cause, _) in SKILL_FAULTS.items()},
    **{name: FaultInfo(name, kind.where, kind.triggers, *_DRIVER_ANSWERS[name])
       for name, kind in DRIVER_FAULTS.items()},
}
FAULTS = tuple(REGISTRY)


@dataclass
class FaultSpec:
    """One ``NAME[@stage][:probability]``; ``once`` faults fire at most one time."""

    name: str
    stage: str
    probability: float
    once: bool
    fired: int = 0

    @classmethod
    def parse(cls, text: str) -> FaultSpec:
        name, stage, probability = split_spec(text)
        if name not in REGISTRY:
            raise InvalidInput(f"unknown fault {name!r}; valid faults: {', '.join(FAULTS)}")
        stages = REGISTRY[name].stages
        stage = stage or stages[0]
        if stage not in stages:
            raise InvalidInput(f"fault {name!r} acts at {' or '.join(repr(s) for s in stages)}, not {stage!r}")
        return cls(name, stage, 1.0 if probability is None else probability, once=probability is None)

    @property
    def where(self) -> str:
        return REGISTRY[self.name].where

    @property
    def text(self) -> str:
        """The spec as ``NAME@stage[:probability]``."""
        return f"{self.name}@{self.stage}" + ("" if self.once else f":{self.probability:g}")


@dataclass
class FaultInjector:
    """Decides, seeded, when each skill fault fires; records what fired (for the run result).

    Driver and stand-in faults only pass through: the driver process injects them.
    """

    specs: list[FaultSpec]
    seed: int = 0
    log: list[dict[str, object]] = field(default_factory=list)

    def __post_init__(self) -> None:
        self._rng = np.random.default_rng(self.seed)
        self._lock = threading.Lock()

    @classmethod
    def from_specs(cls, texts: list[str], seed: int = 0) -> FaultInjector:
        return cls([FaultSpec.parse(t) for t in texts], seed)

    def driver_specs(self) -> list[str]:
        """The driver and stand-in faults, for ``ServeSpec.faults``."""
        return [s.text for s in self.specs if s.where != "skill"]

    def sim_args(self) -> list[str]:
        """Flags for ``regrasp sim`` that inject the driver and stand-in faults there (seeded by its ``--seed``)."""
        specs = self.driver_specs()
        return ["--inject", *specs] if specs else []

    def skill_fault(self, stage: str) -> Failed | None:
        """The injected failure of ``stage`` now, or None (called once per run of the stage)."""
        with self._lock:
            for spec in self.specs:
                if spec.where != "skill" or spec.stage != stage or (spec.once and spec.fired):
                    continue
                if self._rng.random() < spec.probability:
                    spec.fired += 1
                    _, cause, message = SKILL_FAULTS[spec.name]
                    self.log.append({"fault": spec.name, "stage": stage, "n": spec.fired})
                    return Failed(cause, message, {"injected": spec.name})
        return None
