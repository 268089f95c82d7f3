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

from core import geometry
from core.geometry import translated
from skills.base import keys
from skills.base.leaf import Done, Failed, Outcome, SkillBehaviour
from skills.base.record import record_estimate
from skills.grasp import evidence, holding
from skills.grasp.inhand import HoldCheck, fingers_hold, gripper_side_fingers, missing_side_finger
from skills.grasp.params import (
    DIRECT_SEEN_TOL_M,
    LIFT_M,
    LIFT_SEEN_TOL_M,
    PUT_DOWN_CLEARANCE_M,
    PUT_DOWN_IK_TRIES,
    SupportiveGraspParams,
)
from skills.grasp.preshape import SupportivePreshape
from skills.handover.params import HandoverLeafParams
from skills.kinematics.ik import solve_ik
from skills.robot import models, motion
from skills.robot.hand_sequence import HandSequence, grasp_sequence
from skills.sample.params import SampleParams


class Prepare(SkillBehaviour):
    """Open the hands and bring both arms home (the start of every attempt).

    A retry can start with the object still in the left gripper (a failed handover, or a handover found
    infeasible after the in-hand correction): the right hand opens and its arm goes home first, then the left
    hand puts the object back on the table where the supportive grasp took it (:mod:`skills.grasp.place`),
    opens and lifts away; then both arms go home. Where that cannot be planned, the arms go home and the left
    hand opens there, over the table's edge (the object may fall off the table)."""

    STAGE = "prepare"
    READS = (keys.EXECUTED_GRASP, keys.REGISTRATION, keys.FAILURE)

    def gather(self) -> dict[str, Any]:
        # nothing was grasped before the first attempt
        return {key: self.bb.get(key) if self.bb.exists(key) else None for key in self.READS}

    def work(self, inputs: dict[str, Any], cancel: threading.Event) -> Outcome:
        ctx = self.context
        assert ctx is not None
        robot = ctx.robot
        open_right = robot.hand_preset("right", "open")
        motion.command_hand(ctx, "right", open_right, robot.hand_preset("right", "max_effort_nm"))
        kin = models.kinematics(ctx)
        kin.collision.set_held_object(None)
        models.set_obstacles(kin, None)
        note = ""
        held = self._holding(inputs)
        if held:
            placed = self._put_down(inputs, cancel, kin, pose_known=held == "known")
            if placed is not None and cancel.is_set():
                return placed
            note = "; the object put back on the table" if placed is None else \
                f"; could not put the object down ({placed.message}): the left hand opens at home"
        home = {j: robot.home[j] for j in (*robot.groups["left_arm"], *robot.groups["right_arm"])}
        failure = motion.move_joints(ctx, home, cancel, "arms home")
        if failure is not None and failure.cause == "motion_plan_failed" and not cancel.is_set():
            # the arms may end an attempt entangled (a handover that failed half-way): one arm after the other,
            # each allowed to step out of a start in collision first; where the right arm finds no way home past
            # the left, the left goes first
            for order in (("right_arm", "left_arm"), ("left_arm", "right_arm")):
                for group in order:
                    one = {j: robot.home[j] for j in robot.groups[group]}
                    failure = motion.move_joints(ctx, one, cancel, f"{group.replace('_', ' ')} home",
                                                  fix_start_rad=0.2)
                    if failure is not None:
                        break
                if failure is None or failure.cause != "motion_plan_failed" or cancel.is_set():
                    break
        motion.command_hand(ctx, "left", robot.hand_preset("left", "open"), robot.hand_preset("left", "max_effort_nm"))
        return failure or Done(feedback="arms home, hands open" + note)

    def _holding(self, inputs: dict[str, Any]) -> str:
        """Whether the attempt before ended with the object in the left gripper: "known" (no handover around the
        held grasp after the in-hand correction, or a handover the right hand backed off from: the left hand never
        opened, and its fingers still stop short of closed), "lost" (the camera saw the object gone from where it
        should be at the view pose, or no view pose's in-hand fit found it, but the fingers, closed again, still
        stop on something: it hangs turned far in the grasp, and carried home and let go there it falls off the
        table), or "" (nothing held)."""
        ctx = self.context
        assert ctx is not None
        executed, reg, last = inputs[keys.EXECUTED_GRASP], inputs[keys.REGISTRATION], inputs[keys.FAILURE]
        if not executed or reg is None or "T_world_grasp" not in executed or last is None:
            return ""
        if (last.cause == "object_dropped" and last.stage == "observe") or last.cause == "refinement_failed":
            return "lost" if holding.squeeze_left(ctx).held else ""
        # after any other failure the left hand holds nothing or has opened (its fingers then stand part-closed
        # and look "short" of closed, so their positions alone would have the hand put down an object it never held)
        if not ((last.cause == "handover_infeasible" and last.stage == "refine")
                or last.cause == "functional_grasp_missed"):
            return ""
        robot = ctx.robot
        left = fingers_hold(motion.measured_q(ctx), robot.hand_preset("left", "open"),
                            robot.hand_preset("left", "closed"))
        return "known" if left.held else ""

    def _put_down(self, inputs: dict[str, Any], cancel: threading.Event, kin: Any,
                  pose_known: bool = True) -> Failed | None:
        """Right arm home, the left hand to above where it picked the object, down (as far as the object's
        estimate in the gripper allows, ``put_down_pose``), open, up."""
        from skills.grasp.place import put_down_pose

        ctx = self.context
        assert ctx is not None
        robot = ctx.robot
        executed, reg = inputs[keys.EXECUTED_GRASP], inputs[keys.REGISTRATION]
        home_right = {j: robot.home[j] for j in robot.groups["right_arm"]}
        failure = motion.move_joints(ctx, home_right, cancel, "right arm home", fix_start_rad=0.2)
        if failure is not None:
            return failure
        T_ee_object = np.asarray(executed["T_ee_object"])
        T_put = put_down_pose(np.asarray(executed["T_world_grasp"]), T_ee_object,
                              np.asarray(reg.mesh_in_object_frame().vertices), robot.table.top_z, PUT_DOWN_CLEARANCE_M,
                              pose_known=pose_known)
        T_above = translated(T_put, (0.0, 0.0, LIFT_M))
        # the held object must not drag over the table on the way
        kin.collision.set_held_object(*models.held_spheres(reg, T_ee_object))
        try:
            q = motion.measured_q(ctx)
            above = models.collision_free_ik(kin, "left", T_above,
                                              np.array([q[j] for j in robot.groups["left_arm"]]), kin.model.full_q(q),
                                              PUT_DOWN_IK_TRIES, np.random.default_rng(int(ctx.rng.integers(1 << 30))))
            if above is None:
                return Failed("ik_failed", f"above the put-down pose: no collision-free IK solution in "
                              f"{PUT_DOWN_IK_TRIES} tries")
            failure = motion.move_joints(ctx, motion.arm_goal(ctx, "left", above.q), cancel,
                                          "left arm above the put-down pose", fix_start_rad=0.2,
                                          speed=ctx.tree.skill_params("handover", HandoverLeafParams).carry_speed)
        finally:
            kin.collision.set_held_object(None)
        failure = failure or motion.move_linear(ctx, "left", T_put, cancel, "left hand down to the table")
        if failure is not None:
            return failure
        motion.command_hand(ctx, "left", robot.hand_preset("left", "open"), robot.hand_preset("left", "max_effort_nm"))
        # the object is down: a gripper that cannot back up straight is taken home by the planner
        motion.move_linear(ctx, "left", T_above, cancel, "left hand up from the table")
        return None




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
        kin = models.kinematics(ctx)
        kin.collision.set_held_object(None)
        models.set_obstacles(kin, obs.points_world)
        robot = ctx.robot
        open_q, closed_q = robot.hand_preset("left", "open"), robot.hand_preset("left", "closed")
        efforts = robot.hand_preset("left", "max_effort_nm")
        preshape = self._preshape(kin, grasp)
        closing = grasp_sequence(ctx, HandSequence(
            "left", grasp.T_world_grasp, open_q, closed_q, efforts, preshape_q=preshape,
            q_pregrasp_arm=plan.q_pregrasp_left, pregrasp_what="left arm to pregrasp",
            approach_what="approach supportive grasp"), cancel)
        if isinstance(closing, Failed):
            return closing
        hold = closing.hold
        if not hold.held:
            return Failed("grasp_missed", f"supportive grasp: {hold.reason}", {"closure": hold.closure})
        T_grasp = grasp.T_world_grasp
        params = ctx.tree.skill_params("grasp", SupportiveGraspParams)
        if params.side_regrasp_m > 0.0 and (not params.side_regrasp_categories
                                            or ctx.category.name in params.side_regrasp_categories):
            shifted = self._side_regrasp(cancel, kin, params, grasp.T_world_grasp, grasp.T_world_pregrasp, hold, reg,
                                         preshape)
            if isinstance(shifted, Failed):
                return shifted
            T_grasp, hold = shifted
            if not hold.held:
                return Failed("grasp_missed", f"supportive grasp, shifted: {hold.reason}", {"closure": hold.closure})
        failure = motion.move_linear(ctx, "left", translated(T_grasp, (0.0, 0.0, LIFT_M)), cancel, "lift")
        if failure:
            return failure
        after = motion.measured_q(ctx)
        hold = fingers_hold(after, open_q, closed_q)
        if not hold.held:
            return Failed("grasp_missed", f"object slipped out while lifting: {hold.reason}", {"closure": hold.closure})
        T_ee_object = np.linalg.inv(T_grasp) @ reg.T_world_object
        T_world_ee = kin.model.fk(after, robot.frames["left_ee"])
        frame = ctx.client.capture(robot.camera.name)
        if ctx.recorder is not None:
            ctx.recorder.save_image(f"lifted_{self.attempt():02d}", frame.rgb, frame.depth)
        # the table under the lifted object does not count
        seen = evidence.object_evidence(ctx, after, "left", frame, reg, T_world_ee @ T_ee_object, LIFT_SEEN_TOL_M,
                                       min_z_world=robot.table.top_z + 0.02)
        n_seen = seen.seen

        def on_table() -> int:
            return evidence.object_seen_in_hand(ctx, after, "left", frame, reg, reg.T_world_object, LIFT_SEEN_TOL_M,
                                               min_z_world=robot.table.top_z + 0.02)

        failure, squeezed = holding.lift_verdict(seen, on_table, lambda: holding.squeeze_left(ctx))
        if squeezed is not None:
            if ctx.recorder is not None:
                ctx.recorder.event("hand", stage="grasp", side="left", held=squeezed.held, reason=squeezed.reason,
                                   closure=round(squeezed.closure, 3), why=f"closed again: {seen.describe()}")
            hold = squeezed
        if failure is not None:
            return failure
        record_estimate(ctx, "grasp", T_world_grasp=T_grasp, T_ee_object=T_ee_object)
        executed = {"T_ee_object": T_ee_object, "T_world_grasp": T_grasp,
                    "grasp_index": plan.grasp_index, "width_m": grasp.width_m,
                    "points_seen": n_seen, "closure": hold.closure, "radius_m": models.object_box(reg)[1]}
        return Done({keys.EXECUTED_GRASP: executed},
                    feedback=f"holding (closure {hold.closure:.2f}, {n_seen} points seen)")

    def _preshape(self, kin: Any, grasp: Any) -> dict[str, float]:
        """The finger targets to come down with: opened ``grasp.open_width_m`` wide (the sampler checked that
        the fingers close from there onto the contacts, not onto a handle), else the open preset."""
        ctx = self.context
        assert ctx is not None
        open_q = ctx.robot.hand_preset("left", "open")
        preshape = SupportivePreshape(kin.model, open_q, ctx.robot.hand_preset("left", "closed"),
                                      ctx.tree.skill_params("sample", SampleParams).finger_thickness_m)
        return preshape.approach(grasp) or open_q

    def _side_regrasp(self, cancel: threading.Event, kin: Any, params: SupportiveGraspParams, T_grasp: np.ndarray,
                      T_pre: np.ndarray, hold: HoldCheck, reg: Any,
                      preshape: dict[str, float]) -> tuple[np.ndarray, HoldCheck] | Failed:
        """While one side finger closed on nothing: open, shift the gripper toward the other along its y axis
        (up to the pregrasp, across, down again) and close; returns the grasp pose and the fingers' verdict
        (unchanged where the shifted grasp is unreachable or comes within ``side_regrasp_keep_off_m`` of the
        functional point)."""
        ctx = self.context
        assert ctx is not None
        robot = ctx.robot
        open_q, closed_q = robot.hand_preset("left", "open"), robot.hand_preset("left", "closed")
        efforts = robot.hand_preset("left", "max_effort_nm")
        q_full = kin.model.full_q(motion.measured_q(ctx))
        sides = gripper_side_fingers(kin.model, q_full)
        for _ in range(params.side_regrasp_tries):
            y = missing_side_finger(hold, sides)
            if y == 0.0:
                break
            shift = geometry.translation((0.0, -np.sign(y) * params.side_regrasp_m, 0.0))
            T_g, T_p = T_grasp @ shift, T_pre @ shift
            if np.linalg.norm(T_g[:3, 3] - np.asarray(reg.functional_point_world)) < params.side_regrasp_keep_off_m:
                break
            left = np.array([motion.measured_q(ctx)[j] for j in robot.groups["left_arm"]])
            if not (solve_ik(kin.model, "left", T_p, q_ref=left, q_full=q_full).found
                    and solve_ik(kin.model, "left", T_g, q_ref=left, q_full=q_full).found):
                break
            if ctx.recorder is not None:
                ctx.recorder.event("side_regrasp", stage=self.STAGE, loose_y_m=round(y, 4),
                                   shift_m=round(float(-np.sign(y) * params.side_regrasp_m), 4),
                                   stalled=list(hold.stalled))
            motion.command_hand(ctx, "left", preshape, efforts)
            for T, what in ((T_pre, "left hand up (side re-grasp)"), (T_p, "left hand across (side re-grasp)"),
                            (T_g, "left hand down (side re-grasp)")):
                failure = motion.move_linear(ctx, "left", T, cancel, what)
                if failure:
                    return failure
            closed = motion.command_hand(ctx, "left", closed_q, efforts)
            hold = fingers_hold(closed.state.as_dict(), open_q, closed_q, closed.stalled)
            T_grasp, T_pre = T_g, T_p
        return T_grasp, hold


class DirectExecute(SkillBehaviour):
    """Take the functional grasp straight from the table with the right hand (the direct branch)."""

    STAGE = "direct_execute"
    READS = (keys.DIRECT, keys.REGISTRATION, keys.OBSERVATION)

    def work(self, inputs: dict[str, Any], cancel: threading.Event) -> Outcome:
        ctx = self.context
        assert ctx is not None
        direct, reg, obs = inputs[keys.DIRECT], inputs[keys.REGISTRATION], inputs[keys.OBSERVATION]
        grasp = ctx.category.grasp
        kin = models.kinematics(ctx)
        models.set_obstacles(kin, obs.points_world)
        closing = grasp_sequence(ctx, HandSequence(
            "right", reg.T_world_palm_functional, grasp.open_map(), grasp.closed_map(), grasp.effort_map(),
            preshape_q=grasp.open_map(), q_pregrasp_arm=direct["q_pregrasp"],
            pregrasp_what="right arm to functional pregrasp", approach_what="approach functional grasp"), cancel)
        if isinstance(closing, Failed):
            return closing
        hold = closing.hold
        if not hold.held:
            return Failed("functional_grasp_missed", f"direct functional grasp: {hold.reason}")
        failure = motion.move_linear(ctx, "right", translated(reg.T_world_palm_functional, (0.0, 0.0, LIFT_M)),
                                      cancel, "lift")
        if failure:
            return failure
        # the fingers alone cannot tell whether the object came along: squeeze again and look
        T_palm_object = np.linalg.inv(reg.T_world_palm_functional) @ reg.T_world_object
        failure, feedback = holding.verify_right_hold(ctx, reg, T_palm_object, DIRECT_SEEN_TOL_M, "direct_lifted")
        return failure or Done(feedback=f"{feedback}, taken straight from the table")
