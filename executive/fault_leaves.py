"""The cheap leaves of the fault trials on the kinematic backend (``executive.fault_trial``): stages that succeed
at once, that check their frame holds valid depth, or that plan (OMPL), time (ruckig) and execute fixed arm motions
and hand commands over the wire, so that the real tree's guard, retries and fallback meet every driver fault."""

from __future__ import annotations

import threading
from collections.abc import Callable
from typing import Any

import numpy as np

from skills.base import keys
from skills.base.leaf import Done, Failed, Outcome, SkillBehaviour
from skills.robot import motion

KINEMATIC, STAND_IN = "kinematic", "stand-in"
MIN_VALID_DEPTH = 0.05  # a frame with fewer valid depth pixels than this fraction shows nothing


class _Stub(SkillBehaviour):
    """Succeeds at once (the injector hook still runs first)."""

    def work(self, inputs: dict[str, Any], cancel: threading.Event) -> Outcome:
        return Done(feedback="stub (fault trial)")


class NoDirectGrasp(SkillBehaviour):
    STAGE = "direct_plan"

    def work(self, inputs: dict[str, Any], cancel: threading.Event) -> Outcome:
        return Failed("ik_failed", "fault trial: no object on the kinematic backend, so no direct grasp")


def _valid_depth(frame: Any) -> float:
    depth = np.asarray(frame.depth)
    return float(np.mean(np.isfinite(depth) & (depth > 0.0)))


class DepthPerceive(SkillBehaviour):
    """Fails like perception on a frame without valid depth; succeeds otherwise."""

    STAGE = "perceive"
    READS = (keys.FRAME,)

    def work(self, inputs: dict[str, Any], cancel: threading.Event) -> Outcome:
        valid = _valid_depth(inputs[keys.FRAME])
        if valid < MIN_VALID_DEPTH:
            return Failed("perception_no_object", f"only {valid:.1%} of the depth pixels are valid", {"valid": valid})
        return Done(feedback=f"{valid:.0%} valid depth")


class DepthRefine(SkillBehaviour):
    """Fails like the in-hand ICP on a view frame without valid depth; succeeds otherwise."""

    STAGE = "refine"
    READS = (keys.VIEW_FRAME,)

    def work(self, inputs: dict[str, Any], cancel: threading.Event) -> Outcome:
        valid = _valid_depth(inputs[keys.VIEW_FRAME])
        if valid < MIN_VALID_DEPTH:
            return Failed("refinement_failed", f"only {valid:.1%} of the view's depth pixels are valid")
        return Done(feedback=f"{valid:.0%} valid depth")


def toward_middle(ctx: Any, arm: str, fraction: float) -> dict[str, float]:
    """``arm``'s home moved ``fraction`` of the way to the middle of each joint's range [rad]."""
    out = {}
    for n in ctx.robot.groups[f"{arm}_arm"]:
        lim, q = ctx.robot.limits[n], ctx.robot.home[n]
        out[n] = q + fraction * (0.5 * (lim.lower + lim.upper) - q)
    return out


class WireGrasp(SkillBehaviour):
    """Open the left hand, move to a 'pregrasp', close the hand, 'lift' (motions over the wire)."""

    STAGE = "grasp"

    def work(self, inputs: dict[str, Any], cancel: threading.Event) -> Outcome:
        ctx = self.context
        assert ctx is not None
        robot = ctx.robot
        efforts = robot.hand_preset("left", "max_effort_nm")
        motion.command_hand(ctx, "left", robot.hand_preset("left", "open"), efforts)
        failure = motion.move_joints(ctx, toward_middle(ctx, "left", 0.15), cancel, "left arm to pregrasp")
        if failure:
            return failure
        motion.command_hand(ctx, "left", robot.hand_preset("left", "closed"), efforts)
        failure = motion.move_joints(ctx, toward_middle(ctx, "left", 0.25), cancel, "lift")
        return failure or Done(feedback="moved, closed, lifted")


class WireObserve(SkillBehaviour):
    """Move the left arm to a 'view pose' and capture; writes ``view_frame``."""

    STAGE = "observe"
    WRITES = (keys.VIEW_FRAME,)

    def work(self, inputs: dict[str, Any], cancel: threading.Event) -> Outcome:
        ctx = self.context
        assert ctx is not None
        failure = motion.move_joints(ctx, toward_middle(ctx, "left", 0.35), cancel, "to the view pose")
        if failure:
            return failure
        return Done({keys.VIEW_FRAME: ctx.client.capture(ctx.robot.camera.name)}, feedback="view captured")


class WireHandover(SkillBehaviour):
    """Both arms to a 'handover pose', right hand closes, left opens, left arm home (over the wire)."""

    STAGE = "handover"

    def work(self, inputs: dict[str, Any], cancel: threading.Event) -> Outcome:
        ctx = self.context
        assert ctx is not None
        robot = ctx.robot
        goal = {**toward_middle(ctx, "left", 0.2), **toward_middle(ctx, "right", 0.2)}
        failure = motion.move_joints(ctx, goal, cancel, "both arms to the handover pose")
        if failure:
            return failure
        right_closed = {n: 0.5 * (robot.limits[n].lower + robot.limits[n].upper) for n in robot.groups["right_hand"]}
        motion.command_hand(ctx, "right", right_closed, robot.hand_preset("right", "max_effort_nm"))
        motion.command_hand(ctx, "left", robot.hand_preset("left", "open"), robot.hand_preset("left", "max_effort_nm"))
        home = {n: robot.home[n] for n in robot.groups["left_arm"]}
        return motion.move_joints(ctx, home, cancel, "left arm retreat") or Done(feedback="handed over")


def _named(cls: type[SkillBehaviour], stage: str) -> Callable[[], SkillBehaviour]:
    return lambda: cls(name=stage)


def trial_leaves(setup: str) -> dict[str, Callable[[], SkillBehaviour]]:
    """Stage -> leaf factory of ``setup`` (missing stages get the real leaves)."""
    if setup == STAND_IN:
        return {"handover": _named(type("Handover", (_Stub,), {"STAGE": "handover"}), "handover")}
    stubs = {s: type(s.title().replace("_", ""), (_Stub,), {"STAGE": s})
             for s in ("register", "sample", "plan_handover", "direct_execute")}
    cheap: dict[str, type[SkillBehaviour]] = {**stubs, "direct_plan": NoDirectGrasp, "perceive": DepthPerceive,
                                              "grasp": WireGrasp, "observe": WireObserve, "refine": DepthRefine,
                                              "handover": WireHandover}
    return {stage: _named(cls, stage) for stage, cls in cheap.items()}
