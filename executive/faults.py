"""Seeded fault injection: one API for the CLI (``--inject NAME[@stage][:probability]``) and tests.

Skill faults replace a stage's work by the failure a real fault of that kind produces:

- ``registration_diverged``: the registration's fit is rejected (stage ``register``).
- ``no_grasp``: the supportive grasp sampler finds nothing (stage ``sample``).
- ``ik_unreachable``: the handover search finds no reachable pose (stage ``plan_handover``).

Each spec fires at its stage with its probability (default 1: the first time only, so the tree
can show its recovery); the same seed injects the same faults at the same moments.
"""

from __future__ import annotations

import threading
from dataclasses import dataclass, field

import numpy as np

from executive.blackboard.skill import Failed
from skills.errors import InvalidInput

# fault name -> (default stage, cause it produces, message)
SKILL_FAULTS: dict[str, tuple[str, str, str]] = {
    "registration_diverged": ("register", "registration_diverged", "injected: registration diverged"),
    "no_grasp": ("sample", "no_supportive_grasp", "injected: no antipodal grasp found"),
    "ik_unreachable": ("plan_handover", "handover_infeasible", "injected: no reachable handover pose"),
}
FAULTS = tuple(SKILL_FAULTS)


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
        name, _, probability_text = text.partition(":")
        name, _, stage = name.partition("@")
        if name not in SKILL_FAULTS:
            raise InvalidInput(f"unknown fault {name!r}; valid faults: {', '.join(FAULTS)}")
        default_stage = SKILL_FAULTS[name][0]
        stage = stage or default_stage
        if stage != default_stage:
            raise InvalidInput(f"fault {name!r} acts at stage {default_stage!r}, not {stage!r}")
        try:
            probability = float(probability_text) if probability_text else 1.0
        except ValueError as e:
            raise InvalidInput(f"fault {text!r}: probability must be a number in [0, 1]") from e
        if not 0.0 <= probability <= 1.0:
            raise InvalidInput(f"fault {text!r}: probability must be in [0, 1], got {probability}")
        return cls(name, stage, probability, once=not probability_text)


@dataclass
class FaultInjector:
    """Decides, seeded, when each fault fires; records what fired (for the run result)."""

    specs: list[FaultSpec]
    seed: int = 0
    log: list[dict[str, object]] = field(default_factory=list)

    def __post_init__(self) -> None:
        self._rng = np.random.default_rng(self.seed)
        self._lock = threading.Lock()

    @classmethod
    def from_specs(cls, texts: list[str], seed: int = 0) -> FaultInjector:
        return cls([FaultSpec.parse(t) for t in texts], seed)

    def sim_args(self) -> list[str]:
        """Flags for the stand-in (none of the skill faults needs one)."""
        return []

    def skill_fault(self, stage: str) -> Failed | None:
        """The injected failure of ``stage`` now, or None (called once per run of the stage)."""
        with self._lock:
            for spec in self.specs:
                if spec.stage != stage or (spec.once and spec.fired):
                    continue
                if self._rng.random() < spec.probability:
                    spec.fired += 1
                    _, cause, message = SKILL_FAULTS[spec.name]
                    self.log.append({"fault": spec.name, "stage": stage, "n": spec.fired})
                    return Failed(cause, message, {"injected": spec.name})
        return None
