"""Leaves ``Prepare`` (arms home, hands open), ``SupportiveGrasp`` (left hand picks the object)
and ``DirectExecute`` (the right hand takes the functional grasp straight from the table).

The supportive grasp: pregrasp (planned, around the object) -> straight approach -> close ->
check the fingers stopped on the object -> lift -> check the camera sees the object in the
gripper. The object may move while the fingers close (it does in physics): ``refine`` measures it.
"""

from __future__ import annotations

import threading
from typing import Any

import numpy as np

from executive.blackboard import actions, keys
from executive.blackboard.skill import Done, Failed, Outcome, SkillBehaviour
from skills.grasp.inhand import MIN_SEEN, fingers_hold

LIFT_M = 0.12
LIFT_SEEN_TOL_M = 0.035  # the object may have moved in the grasp (refine measures it later)
DIRECT_SEEN_TOL_M = 0.03  # the object moves in the right hand as it closes on it on the table


def translated(T: np.ndarray, dxyz_world: tuple[float, float, float]) -> np.ndarray:
    out = T.copy()
    out[:3, 3] += np.asarray(dxyz_world)
    return out


class Prepare(SkillBehaviour):
    """Open the hands and bring both arms home (the start of every attempt).

    A retry can start with the object still in the left gripper (a failed handover): the right hand
    opens first, the arms go home, and only then the left hand opens, over the table's edge rather
    than from the handover pose."""

    STAGE = "prepare"

    def work(self, inputs: dict[str, Any], cancel: threading.Event) -> Outcome:
        ctx = self.context
        assert ctx is not None
        robot = ctx.robot
        open_right = robot.hand_preset("right", "open")
        actions.command_hand(ctx, "right", open_right, robot.hand_preset("right", "max_effort_nm"))
        kin = actions.kinematics(ctx)
        kin.collision.set_held_object(None)
        actions.set_obstacles(kin, None)
        home = {j: robot.home[j] for j in (*robot.groups["left_arm"], *robot.groups["right_arm"])}
        failure = actions.move_joints(ctx, home, cancel, "arms home")
        if failure is not None and failure.cause == "motion_plan_failed" and not cancel.is_set():
            # the arms may end an attempt entangled (a handover that failed half-way): one arm after the other,
            # each allowed to step out of a start in collision first
            for group in ("right_arm", "left_arm"):
                one = {j: robot.home[j] for j in robot.groups[group]}
                failure = actions.move_joints(ctx, one, cancel, f"{group.replace('_', ' ')} home", fix_start_rad=0.2)
                if failure is not None:
                    break
        actions.command_hand(ctx, "left", robot.hand_preset("left", "open"), robot.hand_preset("left", "max_effort_nm"))
        return failure or Done(feedback="arms home, hands open")


class SupportiveGrasp(SkillBehaviour):
    """Execute the plan's supportive grasp q with the left gripper; writes ``executed_grasp``."""

    STAGE = "grasp"
    READS = (keys.PLAN, keys.GRASPS, keys.REGISTRATION, keys.OBSERVATION)
    WRITES = (keys.EXECUTED_GRASP,)

    def work(self, inputs: dict[str, Any], cancel: threading.Event) -> Outcome:
        ctx = self.context
        assert ctx is not None
        plan, reg, obs = inputs[keys.PLAN], inputs[keys.REGISTRATION], inputs[keys.OBSERVATION]
        grasp = inputs[keys.GRASPS].grasps[plan.grasp_index]
        kin = actions.kinematics(ctx)
        kin.collision.set_held_object(None)
        actions.set_obstacles(kin, obs.points_world)
        robot = ctx.robot
        open_q, closed_q = robot.hand_preset("left", "open"), robot.hand_preset("left", "closed")
        efforts = robot.hand_preset("left", "max_effort_nm")
        actions.command_hand(ctx, "left", open_q, efforts)
        failure = actions.move_joints(ctx, actions.arm_goal(ctx, "left", plan.q_pregrasp_left), cancel,
                                      "left arm to pregrasp")
        if failure:
            return failure
        failure = actions.move_linear(ctx, "left", grasp.T_world_grasp, cancel, "approach supportive grasp")
        if failure:
            return failure
        closed = actions.command_hand(ctx, "left", closed_q, efforts)
        hold = fingers_hold(closed.state.as_dict(), open_q, closed_q, closed.stalled)
        if not hold.held:
            return Failed("grasp_missed", f"supportive grasp: {hold.reason}", {"closure": hold.closure})
        failure = actions.move_linear(ctx, "left", translated(grasp.T_world_grasp, (0.0, 0.0, LIFT_M)), cancel,
                                      "lift")
        if failure:
            return failure
        after = actions.measured_q(ctx)
        hold = fingers_hold(after, open_q, closed_q)
        if not hold.held:
            return Failed("grasp_missed", f"object slipped out while lifting: {hold.reason}", {"closure": hold.closure})
        T_ee_object = np.linalg.inv(grasp.T_world_grasp) @ reg.T_world_object
        T_world_ee = kin.model.fk(after, robot.frames["left_ee"])
        frame = ctx.client.capture(robot.camera.name)
        if ctx.recorder is not None:
            ctx.recorder.save_image(f"lifted_{self.attempt():02d}", frame.rgb, frame.depth)
        # the table under the lifted object does not count
        seen = actions.object_evidence(ctx, after, "left", frame, reg, T_world_ee @ T_ee_object, LIFT_SEEN_TOL_M,
                                       min_z_world=robot.table.top_z + 0.02)
        n_seen = seen.seen
        if not seen.present:
            # the gripper may hide the object from the head camera: it missed if the object is still seen where
            # it lay, or if the camera sees through where it should hang; if it is hidden, the fingers' verdict
            # stands (Observe looks again at the view pose)
            n_left = actions.object_seen_in_hand(ctx, after, "left", frame, reg, reg.T_world_object, LIFT_SEEN_TOL_M,
                                                 min_z_world=robot.table.top_z + 0.02)
            if n_left >= MIN_SEEN:
                return Failed("grasp_missed", f"the object is still where it lay ({n_left} points seen there, "
                              f"{n_seen} in the gripper)", {"points": n_seen, "points_on_table": n_left})
            if seen.gone:
                return Failed("grasp_missed", f"the camera sees through where the object should hang "
                              f"({seen.describe()})", {"points": n_seen, "seen_through": seen.seen_through})
        actions.record_estimate(ctx, "grasp", T_world_grasp=grasp.T_world_grasp, T_ee_object=T_ee_object)
        executed = {"T_ee_object": T_ee_object, "grasp_index": plan.grasp_index, "width_m": grasp.width_m,
                    "points_seen": n_seen, "closure": hold.closure, "radius_m": actions.object_box(reg)[1]}
        return Done({keys.EXECUTED_GRASP: executed},
                    feedback=f"holding (closure {hold.closure:.2f}, {n_seen} points seen)")


class DirectExecute(SkillBehaviour):
    """Take the functional grasp straight from the table with the right hand (the direct branch)."""

    STAGE = "direct_execute"
    READS = (keys.DIRECT, keys.REGISTRATION, keys.OBSERVATION)

    def work(self, inputs: dict[str, Any], cancel: threading.Event) -> Outcome:
        ctx = self.context
        assert ctx is not None
        direct, reg, obs = inputs[keys.DIRECT], inputs[keys.REGISTRATION], inputs[keys.OBSERVATION]
        grasp = ctx.category.grasp
        kin = actions.kinematics(ctx)
        actions.set_obstacles(kin, obs.points_world)
        actions.command_hand(ctx, "right", grasp.open_map(), grasp.effort_map())
        failure = actions.move_joints(ctx, actions.arm_goal(ctx, "right", direct["q_pregrasp"]), cancel,
                                      "right arm to functional pregrasp")
        if failure:
            return failure
        failure = actions.move_linear(ctx, "right", reg.T_world_palm_functional, cancel, "approach functional grasp")
        if failure:
            return failure
        closed = actions.command_hand(ctx, "right", grasp.closed_map(), grasp.effort_map())
        hold = fingers_hold(closed.state.as_dict(), grasp.open_map(), grasp.closed_map(), closed.stalled)
        if not hold.held:
            return Failed("functional_grasp_missed", f"direct functional grasp: {hold.reason}")
        failure = actions.move_linear(ctx, "right", translated(reg.T_world_palm_functional, (0.0, 0.0, LIFT_M)),
                                      cancel, "lift")
        if failure:
            return failure
        # the fingers alone cannot tell whether the object came along: squeeze again and look
        T_palm_object = np.linalg.inv(reg.T_world_palm_functional) @ reg.T_world_object
        failure, feedback = actions.verify_right_hold(ctx, reg, T_palm_object, DIRECT_SEEN_TOL_M, "direct_lifted")
        return failure or Done(feedback=f"{feedback}, taken straight from the table")
