"""Leaf ``Handover``: both arms to h* = (q*, f'), the right hand approaches from its pregrasp and
closes (index on the trigger, palm around the handle), the left hand opens and retreats."""

from __future__ import annotations

import dataclasses
import threading
from typing import Any

import numpy as np

from core import geometry
from skills.base import keys
from skills.base.leaf import Done, Failed, Outcome, SkillBehaviour
from skills.base.record import record_estimate
from skills.grasp import evidence, holding
from skills.handover.params import HELD_TOL_M, PREGRASP_IK_TRIES, RETREAT_M, TRANSIT_TOUCH_M, HandoverLeafParams
from skills.handover.pregrasp import right_pregrasp
from skills.kinematics.ik import solve_ik
from skills.robot import models, motion
from skills.robot.hand_sequence import HandSequence, grasp_sequence


class Handover(SkillBehaviour):
    """Execute the handover of the (refined) plan."""

    STAGE = "handover"
    READS = (keys.PLAN, keys.REGISTRATION, keys.EXECUTED_GRASP)

    def work(self, inputs: dict[str, Any], cancel: threading.Event) -> Outcome:
        ctx = self.context
        assert ctx is not None
        self._params = ctx.tree.skill_params("handover", HandoverLeafParams)
        reg = inputs[keys.REGISTRATION]
        kin = models.kinematics(ctx)
        models.set_obstacles(kin, None)
        # the held object as a few spheres while the arms move to the handover pose (it must not drag over the
        # table nor hit the right arm); the right hand may come close near f*
        T_ee_object = inputs[keys.EXECUTED_GRASP]["T_ee_object"]
        self._T_ee_object = T_ee_object  # the object in the left gripper: refined, then re-measured at h*
        self._held = models.held_spheres(reg, T_ee_object)
        kin.collision.set_held_object(*self._held)
        try:
            return self._execute(inputs, cancel, kin)
        finally:
            kin.collision.set_held_object(None)

    def _execute(self, inputs: dict[str, Any], cancel: threading.Event, kin: Any) -> Outcome:
        from skills.kinematics.collision import AllowedContact

        ctx = self.context
        assert ctx is not None
        plan, reg = inputs[keys.PLAN], inputs[keys.REGISTRATION]
        grasp = ctx.category.grasp
        robot = ctx.robot
        q_full = kin.model.full_q(motion.measured_q(ctx))
        # the right hand ends next to the held object: near f* it may enter the object's bounding sphere
        f = plan.f_star[:3, 3]
        f_xyz = (float(f[0]), float(f[1]), float(f[2]))
        touch = (AllowedContact("right_hand", f_xyz, 0.15),)
        # on the way to the pregrasp only the fingertips nearest the handle may come close to the object: a
        # wider allowance lets the right hand sweep through it and push it out of the left gripper
        near = (AllowedContact("right_hand", f_xyz, TRANSIT_TOUCH_M),)
        T_pre = plan.f_star @ geometry.translation(grasp.pregrasp_offset_m)
        failure = self._to_handover_pose(cancel, kin, plan, T_pre, near, q_full)
        if failure:
            return failure
        frame = ctx.client.capture(robot.camera.name)
        if ctx.recorder is not None:
            ctx.recorder.save_image("handover_pose", frame.rgb, frame.depth, frame.K, frame.T_world_camera)
        # the object moves in the left gripper on the way (it turns upright, gravity pulls along its axis):
        # measure it again here, where the right hand will take it; a fit is the evidence that it is still
        # there (else the camera must not see through it), and with follow_remeasure f* follows it
        f_star, found, failure, moved = self._remeasure(inputs, frame, plan.f_star, grasp, near, cancel)
        if failure:
            return failure
        if moved:
            return self._back_off(cancel, f_star, near, near, False, moved, {})
        if not found:
            failure = self._still_held(inputs, frame)
            if failure:
                # not where the plan has it: slipped out, or turned in the gripper (then the tree measures it
                # again at the view pose and tries again)
                return self._back_off(cancel, f_star, near, near, False, failure.message, failure.evidence)
        record_estimate(ctx, "handover", f_star=f_star, T_right_pregrasp=f_star @ geometry.translation(
                                    grasp.pregrasp_offset_m),
                                T_world_ee_left=kin.model.fk(motion.measured_q(ctx), robot.frames["left_ee"]))
        # the right wrist ends inside the object's spheres when its hand wraps the handle: from here on the
        # held object is checked against the world only (Algorithm 1 checked its points against the right arm)
        kin.collision.set_held_object(*self._held, vs_robot=False)
        recorder = ctx.recorder

        def picture() -> None:
            if recorder is not None:
                shot = ctx.client.capture(robot.camera.name)
                recorder.save_image("handover_approached", shot.rgb, shot.depth)

        closing = grasp_sequence(ctx, HandSequence(
            "right", f_star, grasp.open_map(), grasp.closed_map(), grasp.effort_map(),
            approach_what="right hand approach", allowed=touch), cancel, before_close=picture)
        if isinstance(closing, Failed):
            return closing
        closed, hold = closing.reply, closing.hold
        if ctx.recorder is not None:
            ctx.recorder.event("hand", stage="handover", side="right", held=hold.held, reason=hold.reason,
                               short=list(hold.stalled), closure=round(hold.closure, 3),
                               positions={j: round(v, 3) for j, v in closed.state.as_dict().items()
                                          if j in grasp.closed_map()},
                               q={j: round(v, 4) for j, v in motion.measured_q(ctx).items()})
        if ctx.recorder is not None:
            shot = ctx.client.capture(robot.camera.name)
            ctx.recorder.save_image("handover_closed", shot.rgb, shot.depth)
        if not hold.held:
            return self._back_off(cancel, f_star, touch, near, True, f"right hand closed on nothing: {hold.reason}",
                                  {"closure": hold.closure})
        # fingers around the handle without the thumb against it do not carry the object once the left hand
        # lets go: back off while the left hand still holds it (the tree measures it again and retries)
        loose = hold.loose(grasp.hold_joints)
        if loose:
            return self._back_off(cancel, f_star, touch, near, True, f"right hand closed with {', '.join(loose)} on "
                                  f"nothing: it would not hold the object ({hold.reason})", {"closure": hold.closure})
        # where the object sits in the right hand: the left hand's last estimate, seen from the right palm
        q_closed = motion.measured_q(ctx)
        T_world_left = kin.model.fk(q_closed, robot.frames["left_ee"])
        T_world_object = T_world_left @ self._T_ee_object
        T_palm_object = np.linalg.inv(kin.model.fk(q_closed, robot.frames["right_palm_center"])) @ T_world_object
        motion.command_hand(ctx, "left", robot.hand_preset("left", "open"), robot.hand_preset("left", "max_effort_nm"))
        if self._params.squeeze_on_release:
            # the object settles into the right hand as the left lets go: fingers whose contact moved close on
            motion.command_hand(ctx, "right", grasp.closed_map(), grasp.effort_map())
        kin.collision.set_held_object(None)  # the right hand holds it now
        failure = self._left_away(cancel, kin, T_world_left, T_world_object, reg)
        if failure is not None and cancel.is_set():
            return failure
        # the right hand holds the object or nothing: whatever the left arm managed, that decides
        left_note = f"; the left arm stays where it is ({failure.message})" if failure is not None else ""
        if self._params.verify_lift_m > 0.0:
            lifted = self._lift_right(cancel, kin, touch)
            if lifted is not None and cancel.is_set():
                return lifted
            if lifted is not None:  # the hold is then checked where the handover left it
                left_note += f"; not lifted ({lifted.message})"
        failure, feedback = holding.verify_right_hold(ctx, reg, T_palm_object, self._params.seen_tol_m)
        if failure is not None:
            return Failed(failure.cause, failure.message + left_note, failure.evidence)
        return Done(feedback=feedback + left_note)

    def _to_handover_pose(self, cancel: threading.Event, kin: Any, plan: Any, T_pre: np.ndarray, near: Any,
                          q_full: np.ndarray) -> Failed | None:
        """Both arms to h*: the left carries the object there, the right comes to its pregrasp of f*.

        The held object turns in the gripper when the gripper turns more than it must, so the left arm goes
        along the straight line and the shortest turn (``motion.straight_carry``) where it can; its last
        configuration reaches q*'s pose but may be another one, so the right pregrasp is found for it. In
        order: (1) the left's line, then the right's path, planned before anything moves so that the object
        does not wait at h* (it creeps there) while it is searched for; (2) the right first, then the left's
        line with the right at its pregrasp; (3) a planned joint path of both arms to (q*, pregrasp), else one
        arm after the other (the synchronised 14-DoF search can miss the narrow passage where the hands meet).
        """
        ctx = self.context
        assert ctx is not None
        speed = self._params.carry_speed
        what_left, what_right = "left arm to the handover pose", "right arm to the functional pregrasp"
        grasp = ctx.category.grasp

        def pregrasp(q_left: np.ndarray) -> Any:  # the solution nearest q_right first, then from random references
            return right_pregrasp(kin, T_pre, plan.f_star, plan.q_right, q_full, q_left)

        def run(*moves: tuple[Any, str, bool, float]) -> Failed | None:  # (path, what, along it, speed) in turn
            motion.command_hand(ctx, "right", grasp.open_map(), grasp.effort_map())
            for path, what, along, share in moves:
                if path is not None:  # None: that arm is there already
                    failure = motion.execute_path(ctx, path, cancel, what, share, along=along)
                    if failure is not None:
                        return failure
            return None

        start = motion.start_state(ctx)
        line = motion.straight_carry(kin, start, "left", plan.q_left, near)
        motion.record_line(ctx, what_left, line)
        if line.found and (pre := pregrasp(line.path[-1])) is not None:
            after = {**start, **motion.arm_goal(ctx, "left", line.path[-1])}
            right = motion.plan_joints(ctx, motion.arm_goal(ctx, "right", pre.q), what_right, allowed=near,
                                        start=after)
            if not isinstance(right, Failed):
                return run((line, f"{what_left} (straight)", True, speed), (right, what_right, False, 1.0))
            motion.record_line(ctx, f"{what_right} after the line", right)
        pre = pregrasp(plan.q_left)
        if pre is None:
            return Failed("ik_failed", f"functional pregrasp at the handover: no collision-free IK solution in "
                          f"{PREGRASP_IK_TRIES} tries")
        left_goal, right_goal = motion.arm_goal(ctx, "left", plan.q_left), motion.arm_goal(ctx, "right", pre.q)
        right = motion.plan_joints(ctx, right_goal, what_right, allowed=near)
        if not isinstance(right, Failed):
            line = motion.straight_carry(kin, {**start, **right_goal}, "left", plan.q_left, near)
            motion.record_line(ctx, f"{what_left} after the right arm", line)
            if line.found:
                return run((right, what_right, False, 1.0), (line, f"{what_left} (straight)", True, speed))
        motion.command_hand(ctx, "right", grasp.open_map(), grasp.effort_map())
        failure = motion.move_joints(ctx, {**left_goal, **right_goal}, cancel, "both arms to the handover pose",
                                      allowed=near, speed=speed)
        if failure is not None and failure.cause == "motion_plan_failed" and not cancel.is_set():
            failure = (motion.move_joints(ctx, left_goal, cancel, what_left, allowed=near, speed=speed)
                       or motion.move_joints(ctx, right_goal, cancel, what_right, allowed=near))
        return failure

    def _left_away(self, cancel: threading.Event, kin: Any, T_world_left: np.ndarray, T_world_object: np.ndarray,
                   reg: Any) -> Failed | None:
        """The open left gripper backs out along its approach axis from where it is, then goes home around the
        object, which hangs in the right hand now (its registered points are an obstacle there; the right hand,
        which holds it, may touch them). If the way home cannot be planned around it, the arm stays where it backed
        out to: the plain way home can sweep the gripper through the object held in the right hand and knock it (a
        can knocked that way can come to rest on the left fingers while the tree reports success). Returns the
        failure of the way home (the caller then leaves the open gripper where it stopped and checks the right
        hand's hold)."""
        from skills.kinematics.collision import AllowedContact

        ctx = self.context
        assert ctx is not None
        robot = ctx.robot
        retreat = None
        for share in (1.0, 0.5):  # a shorter retreat where the full one leaves the arm's reach
            back = T_world_left @ geometry.translation((0.0, 0.0, -share * RETREAT_M))
            retreat = motion.move_linear(ctx, "left", back, cancel, "left hand retreat")
            if retreat is None or retreat.cause != "ik_failed":
                break
        if retreat is not None and retreat.cause not in ("motion_execution_failed", "ik_failed"):
            return retreat
        home_left = {j: robot.home[j] for j in robot.groups["left_arm"]}
        points = geometry.transform_points(T_world_object, reg.mesh_in_object_frame().vertices)
        centre = points.mean(axis=0)
        c = (float(centre[0]), float(centre[1]), float(centre[2]))
        holder = (AllowedContact("right_hand", c, 0.3),)
        models.set_obstacles(kin, points)
        try:
            failure = motion.move_joints(ctx, home_left, cancel, "left arm home around the object", allowed=holder,
                                          fix_start_rad=0.2)
        finally:
            models.set_obstacles(kin, None)
        if failure:
            if retreat is not None:
                return Failed(failure.cause, f"{retreat.message}; then {failure.message}", failure.evidence)
            return failure
        return None

    def _lift_right(self, cancel: threading.Event, kin: Any, allowed: Any) -> Failed | None:
        """The right hand, holding the object, straight up by ``verify_lift_m`` (its arm and hand checked against
        the world and the left arm on the way). Returns the move's failure."""
        ctx = self.context
        assert ctx is not None
        T_right = kin.model.fk(motion.measured_q(ctx), kin.model.default_frame("right"))
        T_up = geometry.translation((0.0, 0.0, self._params.verify_lift_m)) @ T_right  # left-multiplied: world z
        return motion.move_linear(ctx, "right", T_up, cancel, "right hand lifts the object", allowed=allowed,
                                   check_collisions=True)

    def _back_off(self, cancel: threading.Event, f_star: np.ndarray, allowed: Any, transit: Any, approached: bool,
                  why: str, evidence: dict[str, Any]) -> Failed:
        """The functional grasp is not made here: the right hand opens, backs out to its pregrasp and goes home.

        Returns ``functional_grasp_missed`` while the left hand still holds the object (squeezed again: fingers
        that stop short hold it; the tree measures it again at a view pose and hands it over again),
        ``object_dropped`` when the left hand closes on nothing, or the failure of the right arm's moves.
        """
        ctx = self.context
        assert ctx is not None
        robot, grasp = ctx.robot, ctx.category.grasp
        motion.command_hand(ctx, "right", grasp.open_map(), grasp.effort_map())
        if approached:
            failure = motion.move_linear(ctx, "right", f_star @ geometry.translation(grasp.pregrasp_offset_m), cancel,
                                          "right hand backs off", allowed=allowed)
            if failure is not None and failure.cause not in ("motion_execution_failed", "ik_failed"):
                return Failed(failure.cause, f"{why}; backing off: {failure.message}", failure.evidence)
        # on the way home the right arm keeps clear of the object in the left hand again (near f* it may touch)
        kin = models.kinematics(ctx)
        kin.collision.set_held_object(*self._held)
        home_right = {j: robot.home[j] for j in robot.groups["right_arm"]}
        failure = motion.move_joints(ctx, home_right, cancel, "right arm home", allowed=transit, fix_start_rad=0.2)
        if failure is not None:
            return Failed(failure.cause, f"{why}; then {failure.message}", failure.evidence)
        left = holding.squeeze_left(ctx)
        if not left.held:
            return Failed("object_dropped", f"{why}; the left hand closes on nothing ({left.reason})",
                          {**evidence, "left_closure": left.closure})
        return Failed("functional_grasp_missed", f"{why}; the right hand backed off, the left hand still holds the "
                      f"object ({left.reason})", {**evidence, "left_closure": left.closure})

    def _still_held(self, inputs: dict[str, Any], frame: Any) -> Failed | None:
        """``object_dropped`` when the camera sees through where the object should be in the left hand at the
        handover pose (the fingers keep their stall positions when it slips out, so they cannot tell)."""
        ctx = self.context
        assert ctx is not None
        q = motion.measured_q(ctx)
        T_world_ee = models.kinematics(ctx).model.fk(q, ctx.robot.frames["left_ee"])
        seen = evidence.object_evidence(ctx, q, "left", frame, inputs[keys.REGISTRATION],
                                       T_world_ee @ inputs[keys.EXECUTED_GRASP]["T_ee_object"], HELD_TOL_M,
                                       ctx.robot.table.top_z + 0.01)
        # hidden by the arms is not gone (the fingers' hold stands), nor is an object turned in the grasp
        if seen.gone:
            return Failed("object_dropped", f"the camera sees through where the object should be in the left hand "
                          f"at the handover pose ({seen.describe()})",
                          {"points": seen.seen, "seen_through": seen.seen_through})
        return None

    def _remeasure(self, inputs: dict[str, Any], frame: Any, f_star: np.ndarray, grasp: Any, touch: Any,
                   cancel: threading.Event) -> tuple[np.ndarray, bool, Failed | None, str]:
        """In-hand ICP on the handover pose's frame (the right hand's pixels removed). With ``follow_remeasure``
        f* follows the object when the fit is good and the corrected right pregrasp is reachable; else f* stays.
        Returns (f*, whether the fit found the object, failure of the move to a corrected pregrasp, why the object
        counts as moved in the gripper or "")."""
        from skills.refine.in_hand import refine_in_hand
        from skills.refine.params import InHandParams

        ctx = self.context
        assert ctx is not None
        p = self._params
        if not p.remeasure:
            return f_star, False, None, ""
        reg, executed = inputs[keys.REGISTRATION], inputs[keys.EXECUTED_GRASP]
        kin = models.kinematics(ctx)
        q = motion.measured_q(ctx)
        T_world_ee = kin.model.fk(q, ctx.robot.frames["left_ee"])
        expected = T_world_ee @ executed["T_ee_object"]
        params = ctx.tree.skill_params("refine", InHandParams, seed=int(ctx.rng.integers(1 << 30)))
        params = dataclasses.replace(params, max_rotation_deg=min(params.max_rotation_deg, p.remeasure_max_deg),
                                     max_translation_m=min(params.max_translation_m, p.remeasure_max_m),
                                     min_fitness=min(params.min_fitness, p.remeasure_min_fitness),
                                     wide_min_fitness=min(params.wide_min_fitness, p.remeasure_min_fitness))
        depth = evidence.depth_without_hand(ctx, q, frame, "right")
        result = refine_in_hand(depth, frame.K, frame.T_world_camera, T_world_ee, expected,
                                reg.mesh_in_object_frame(), params)
        if ctx.recorder is not None:  # what the measurement saw, for re-running it offline
            ctx.recorder.save_image("handover_pose_without_hand", depth=depth, K=frame.K,
                                    T_world_camera=frame.T_world_camera)
        if not result.found:
            self.feedback_message = f"handover pose: object not re-measured ({result.reason})"
            if ctx.recorder is not None:
                ctx.recorder.event("estimate_failed", stage="handover_remeasure", reason=result.reason,
                                   T_world_ee=T_world_ee, T_world_object_expected=expected)
            return f_star, False, None, ""
        T_object_palm = np.linalg.inv(reg.T_world_object) @ reg.T_world_palm_functional
        f_new = result.T_world_object @ T_object_palm
        record_estimate(ctx, "handover_remeasure", f_prime=f_new,
                                T_ee_object=np.linalg.inv(T_world_ee) @ result.T_world_object, T_world_ee=T_world_ee,
                                T_world_object_expected=expected)
        if result.rotation_deg > p.moved_deg or result.translation_m > p.moved_m:
            return f_star, True, None, (f"the object moved in the left gripper on the way to the handover pose "
                                        f"({result.rotation_deg:.0f} deg, {1000 * result.translation_m:.0f} mm)")
        if not p.follow_remeasure:
            return f_star, True, None, ""
        self._T_ee_object = np.linalg.inv(T_world_ee) @ result.T_world_object
        if np.linalg.norm(f_new[:3, 3] - f_star[:3, 3]) < p.remeasure_min_m:
            return f_new, True, None, ""
        q_full = kin.model.full_q(q)
        T_pre = f_new @ geometry.translation(grasp.pregrasp_offset_m)
        pre = solve_ik(kin.model, "right", T_pre, q_ref=np.array([q[j] for j in ctx.robot.groups["right_arm"]]),
                       q_full=q_full)
        if not (pre.found and kin.collision.is_free(kin.model.with_arm(q_full, "right", pre.q), touch)):
            return f_star, True, None, ""  # the corrected pregrasp is out of reach: keep the plan's
        failure = motion.move_joints(ctx, motion.arm_goal(ctx, "right", pre.q), cancel,
                                      "right arm to the corrected pregrasp", allowed=touch)
        return f_new, True, failure, ""
