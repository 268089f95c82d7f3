"""Leaf ``Handover``: both arms to h* = (q*, f'), the right hand approaches from its pregrasp and
closes (index on the trigger, palm around the handle), the left hand opens and retreats."""

from __future__ import annotations

import threading
from typing import Any

import numpy as np

from executive.blackboard import actions, keys
from executive.blackboard.skill import Done, Failed, Outcome, SkillBehaviour
from skills.grasp.inhand import fingers_hold

RETREAT_M = 0.10


def _offset(xyz: Any) -> np.ndarray:
    T = np.eye(4)
    T[:3, 3] = np.asarray(xyz, dtype=float)
    return T


class Handover(SkillBehaviour):
    """Execute the handover of the (refined) plan."""

    STAGE = "handover"
    READS = (keys.PLAN, keys.EXECUTED_GRASP, keys.REGISTRATION)

    def work(self, inputs: dict[str, Any], cancel: threading.Event) -> Outcome:
        from skills.kinematics.collision import AllowedContact

        ctx = self.context
        assert ctx is not None
        plan, executed, reg = inputs[keys.PLAN], inputs[keys.EXECUTED_GRASP], inputs[keys.REGISTRATION]
        grasp = ctx.category.grasp
        robot = ctx.robot
        kin = actions.kinematics(ctx)
        actions.set_obstacles(kin, None)
        v = np.asarray(reg.mesh_in_object_frame().vertices)
        center_object = np.append(0.5 * (v.min(axis=0) + v.max(axis=0)), 1.0)
        kin.collision.set_held_object(float(executed["radius_m"]), (executed["T_ee_object"] @ center_object)[:3])
        q_full = kin.model.full_q(actions.measured_q(ctx))
        T_pre = plan.f_star @ _offset(grasp.pregrasp_offset_m)
        pre = kin.model.ik("right", T_pre, q_ref=plan.q_right, q_full=q_full)
        if not pre.found:
            return Failed("ik_failed", f"functional pregrasp at the handover: {pre.reason}")
        actions.command_hand(ctx, "right", grasp.open_map(), grasp.effort_map())
        # the right hand ends next to the held object: near f* it may enter the object's bounding sphere
        touch = (AllowedContact("right_hand", tuple(float(x) for x in plan.f_star[:3, 3]), 0.15),)
        goal = {**actions.arm_goal(ctx, "left", plan.q_left), **actions.arm_goal(ctx, "right", pre.q)}
        failure = actions.move_joints(ctx, goal, cancel, "both arms to the handover pose", allowed=touch)
        if failure:
            return failure
        failure = actions.move_linear(ctx, "right", plan.f_star, cancel, "right hand approach", allowed=touch)
        if failure:
            return failure
        closed = actions.command_hand(ctx, "right", grasp.closed_map(), grasp.effort_map())
        hold = fingers_hold(closed.state.as_dict(), grasp.open_map(), grasp.closed_map(), closed.stalled)
        if not hold.held:
            return Failed("functional_grasp_missed", f"right hand closed on nothing: {hold.reason}",
                          {"closure": hold.closure})
        actions.command_hand(ctx, "left", robot.hand_preset("left", "open"), robot.hand_preset("left", "max_effort_nm"))
        kin.collision.set_held_object(None)
        failure = actions.move_linear(ctx, "left", plan.q_star @ _offset((0.0, 0.0, -RETREAT_M)), cancel,
                                      "left hand retreat")
        if failure:
            return failure
        home_left = {j: robot.home[j] for j in robot.groups["left_arm"]}
        failure = actions.move_joints(ctx, home_left, cancel, "left arm home")
        if failure:
            return failure
        after = fingers_hold(actions.measured_q(ctx), grasp.open_map(), grasp.closed_map())
        if not after.held:
            return Failed("functional_grasp_missed", f"the right hand lost the object: {after.reason}")
        return Done(feedback=f"functional grasp held (closure {after.closure:.2f})")
