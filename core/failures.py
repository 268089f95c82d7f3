"""Failure records (DESIGN.md §6): every FAILURE that leaves a skill carries one.

A record is ``{cause, stage, attempt, message, evidence}``; retry and fallback branches of
the tree choose on ``cause``. ``internal_error`` marks an unexpected exception: reported,
never swallowed.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass, field
from typing import Any, Literal, get_args

Cause = Literal[
    "perception_no_object",
    "perception_low_confidence",
    "registration_diverged",
    "no_supportive_grasp",
    "handover_infeasible",
    "ik_failed",
    "motion_plan_failed",
    "motion_execution_failed",
    "grasp_missed",
    "object_dropped",
    "refinement_failed",
    "functional_grasp_missed",
    "driver_lost",
    "driver_timeout",
    "estop",
    "invalid_input",
    "internal_error",
]
"""A failure cause of DESIGN.md §6: the one list; the tree's retry branches choose on it."""

CAUSES: tuple[Cause, ...] = get_args(Cause)


@dataclass(frozen=True)
class FailureRecord:
    """Why a skill failed.

    Attributes:
        cause: one of :data:`CAUSES`.
        stage: the pipeline stage (perceive, register, sample, plan_handover, grasp, observe,
            refine, handover, direct, prepare, guard).
        attempt: 1-based attempt of that stage when it failed.
        message: one human-readable line.
        evidence: small JSON-able facts (counts, residuals, distances).
    """

    cause: Cause
    stage: str
    attempt: int = 1
    message: str = ""
    evidence: dict[str, Any] = field(default_factory=dict)

    def __post_init__(self) -> None:
        if self.cause not in CAUSES:
            raise ValueError(f"unknown failure cause {self.cause!r}; valid causes: {', '.join(CAUSES)}")

    def to_json(self) -> dict[str, Any]:
        return _jsonable(asdict(self))


def _jsonable(value: Any, digits: int | None = None) -> Any:
    """Best-effort conversion of numpy values and containers to plain JSON types; with ``digits``,
    Python floats are rounded to that many decimals (numpy scalars and arrays are passed through)."""
    import numpy as np

    if isinstance(value, dict):
        return {str(k): _jsonable(v, digits) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_jsonable(v, digits) for v in value]
    if isinstance(value, np.ndarray):
        return value.tolist()
    if isinstance(value, np.generic):
        return value.item()
    if isinstance(value, float) and digits is not None:
        return round(value, digits)
    if isinstance(value, float | int | str | bool) or value is None:
        return value
    return str(value)


jsonable = _jsonable
