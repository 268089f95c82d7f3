"""The one grasp sequence of both hands: preshape -> pregrasp (planned) -> straight approach -> close -> the
fingers' verdict. The supportive grasp, the direct functional grasp and the handover's right hand run it."""

from __future__ import annotations

import threading
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np

from skills.base.context import SkillContext
from skills.base.leaf import Failed
from skills.grasp.inhand import HoldCheck, fingers_hold
from skills.robot.motion import arm_goal, command_hand, move_joints, move_linear


@dataclass(frozen=True)
class HandSequence:
    """One hand's grasp: where it goes and how its fingers move.

    Attributes:
        side: ``left`` or ``right``.
        T_world_grasp: (4, 4) tool pose the straight approach ends at (``left_ee`` / ``right_palm_center``).
        open_q, closed_q: the fingers' open and closed targets [rad] the verdict measures closure between.
        efforts: the fingers' efforts [N m].
        preshape_q: the finger targets to come down with (None: the fingers stay as they are).
        q_pregrasp_arm: (7,) the arm's pregrasp joints [rad], reached by a planned motion (None: the arm is there).
        pregrasp_what, approach_what: what the run record calls the two motions.
        allowed: contact regions the approach's collision check allows.
    """

    side: str
    T_world_grasp: np.ndarray
    open_q: dict[str, float]
    closed_q: dict[str, float]
    efforts: dict[str, float]
    preshape_q: dict[str, float] | None = None
    q_pregrasp_arm: np.ndarray | None = None
    pregrasp_what: str = "arm to pregrasp"
    approach_what: str = "approach"
    allowed: tuple[Any, ...] = ()


@dataclass(frozen=True)
class ClosedHand:
    """The hand once closed: the driver's reply (``HandResult``) and the fingers' verdict on it."""

    reply: Any
    hold: HoldCheck


def grasp_sequence(ctx: SkillContext, seq: HandSequence, cancel: threading.Event,
                   before_close: Callable[[], None] | None = None) -> Failed | ClosedHand:
    """Run ``seq``: preshape, pregrasp, approach, (``before_close``, e.g. a picture), close; returns the failure of
    a motion, or the closed hand with the fingers' verdict (held when they stopped short on something)."""
    if seq.preshape_q is not None:
        command_hand(ctx, seq.side, seq.preshape_q, seq.efforts)
    if seq.q_pregrasp_arm is not None:
        failure = move_joints(ctx, arm_goal(ctx, seq.side, seq.q_pregrasp_arm), cancel, seq.pregrasp_what)
        if failure:
            return failure
    failure = move_linear(ctx, seq.side, seq.T_world_grasp, cancel, seq.approach_what, allowed=seq.allowed)
    if failure:
        return failure
    if before_close is not None:
        before_close()
    closed = command_hand(ctx, seq.side, seq.closed_q, seq.efforts)
    return ClosedHand(closed, fingers_hold(closed.state.as_dict(), seq.open_q, seq.closed_q, closed.stalled))
