"""Leaf ``Refine``: in-hand ICP at the view pose gives T_view; the functional grasp becomes
f' = f* T_view, and the handover is re-planned around the held grasp when f' leaves it infeasible."""

from __future__ import annotations

import threading
from typing import Any

import numpy as np

from core import geometry
from skills.base import keys
from skills.base.leaf import Done, Failed, Outcome, SkillBehaviour
from skills.base.record import record_estimate
from skills.handover.pregrasp import right_pregrasp
from skills.kinematics.collision import CollisionResult
from skills.kinematics.ik import solve_ik
from skills.plan_handover.algorithm import HandoverProblem, replan_from_grasp
from skills.plan_handover.params import HandoverParams, closed_hand_check_targets
from skills.refine.correction import applied_in_hand_pose
from skills.refine.in_hand import refine_in_hand
from skills.refine.params import InHandParams
from skills.robot import models, motion


class Refine(SkillBehaviour):
    """Writes ``in_hand`` (the measured object pose) and an updated ``plan`` (q*, f')."""

    STAGE = "refine"
    READS = (keys.VIEW_FRAME, keys.PLAN, keys.REGISTRATION, keys.EXECUTED_GRASP, keys.VIEW)
    WRITES = (keys.IN_HAND, keys.PLAN, keys.EXECUTED_GRASP)

    def work(self, inputs: dict[str, Any], cancel: threading.Event) -> Outcome:
        ctx = self.context
        assert ctx is not None
        frame, plan, reg = inputs[keys.VIEW_FRAME], inputs[keys.PLAN], inputs[keys.REGISTRATION]
        executed, view = inputs[keys.EXECUTED_GRASP], inputs[keys.VIEW]
        kin = models.kinematics(ctx)
        T_world_ee = view["T_world_ee"]
        T_ee_object = executed["T_ee_object"]
        expected = T_world_ee @ T_ee_object
        params = ctx.tree.skill_params("refine", InHandParams, seed=int(ctx.rng.integers(1 << 30)))
        result = refine_in_hand(frame.depth, frame.K, frame.T_world_camera, T_world_ee, expected,
                                reg.mesh_in_object_frame(), params)
        components = {k: float(v) for k, v in result.seconds.items()}
        if not result.found:
            return Failed("refinement_failed", result.reason, {"fitness": result.fitness, "rmse_m": result.rmse_m,
                                                               "n_points": result.n_points}, components)
        # the object's actual pose in the gripper, and the functional grasp it implies at q*; a displacement
        # within the measurement's own error leaves the grasp's estimate (InHandParams.min_correction_*)
        measured = np.linalg.inv(T_world_ee) @ result.T_world_object
        T_ee_object_actual, applied = applied_in_hand_pose(T_ee_object, measured, result.rotation_deg,
                                                           result.translation_m, params.min_correction_deg,
                                                           params.min_correction_m)
        T_object_palm = np.linalg.inv(reg.T_world_object) @ reg.T_world_palm_functional
        T_world_object_star = plan.q_star @ T_ee_object_actual
        f_prime = T_world_object_star @ T_object_palm
        executed = {**executed, "T_ee_object": T_ee_object_actual}
        record_estimate(ctx, "refine", T_ee_object=T_ee_object_actual,
                                T_world_object_view=result.T_world_object, f_prime=f_prime, T_world_ee=T_world_ee,
                                T_world_object_expected=expected)
        q_full = kin.model.full_q(motion.measured_q(ctx))
        ik = solve_ik(kin.model, "right", f_prime, q_ref=plan.q_right, q_full=q_full)
        T_pre = f_prime @ geometry.translation(ctx.category.grasp.pregrasp_offset_m)
        pre = solve_ik(kin.model, "right", T_pre, q_ref=ik.q, q_full=q_full) if ik.found else ik
        q_handover = kin.model.with_arm(kin.model.with_arm(q_full, "left", plan.q_left), "right", ik.q)
        # the right hand grasps the held object: check the arms against each other and the world only
        kin.collision.set_held_object(None)
        models.set_obstacles(kin, None)
        check = kin.collision.check(q_handover, _touch(f_prime)) if ik.found and pre.found else None
        closed_fingers = closed_hand_check_targets(ctx.tree.skill_params("plan_handover", HandoverParams),
                                                   ctx.category.grasp.open_map(), ctx.category.grasp.closed_map())
        if check is not None and check.free and closed_fingers:
            # the fingers closed around the handle must not meet the left gripper either (HandoverParams)
            q_closed = q_handover.copy()
            for joint, value in closed_fingers.items():
                q_closed[kin.model.index[joint]] = value
            closed = kin.collision.check(q_closed, _touch(f_prime))
            if not closed.free:
                check = CollisionResult(False, f"closed right hand: {closed.reason}", closed.min_distance_m)
        free = check is not None and check.free
        if free and self._pregrasp(kin, reg, T_ee_object_actual, f_prime, ik.q, q_full, plan.q_left) is None:
            free = False
            why_not = "the right pregrasp of f' has no collision-free IK beside the held object at q*; "
        elif free:
            why_not = ""
        elif check is not None:
            why_not = f"f' collides at q* ({check.reason}); "
        else:
            why_not = f"no IK for f' at q* ({ik.reason or pre.reason}); "
        kin.collision.set_held_object(None)
        kept = "" if applied else " (within the measurement error: not applied)"
        feedback = (f"T_view {result.rotation_deg:.1f} deg / {result.translation_m * 1000:.1f} mm{kept}, "
                    f"fitness {result.fitness:.2f}")
        if free:
            new_plan = _replace(plan, f_star=f_prime, q_right=ik.q, T_world_object_handover=T_world_object_star)
            return Done({keys.IN_HAND: result, keys.PLAN: new_plan, keys.EXECUTED_GRASP: executed}, components,
                        feedback=feedback + ", plan still feasible")
        hp = ctx.tree.skill_params("plan_handover", HandoverParams, seed=int(ctx.rng.integers(1 << 30)))
        points_star = geometry.transform_points(T_world_object_star, reg.mesh_in_object_frame().vertices)
        problem = HandoverProblem(f_prime, kin.model, kin.collision, hp, T_world_object=T_world_object_star,
                                  object_points_world=points_star, q_base=q_full,
                                  functional_pregrasp_offset_m=ctx.category.grasp.pregrasp_offset_m,
                                  right_hand_closed=closed_fingers, deterministic=ctx.deterministic)
        replanned = replan_from_grasp(plan.q_star, problem, q_ref_left=plan.q_left, q_ref_right=plan.q_right)
        components["handover_pose_computation"] = replanned.seconds
        if not replanned.found:
            return Failed("handover_infeasible", f"after in-hand correction: {why_not}{replanned.reason}",
                          {"rejected": replanned.rejected, "T_view_deg": result.rotation_deg,
                           "T_view_m": result.translation_m}, components)
        assert replanned.f_star is not None and replanned.q_right is not None and replanned.q_left is not None
        if self._pregrasp(kin, reg, T_ee_object_actual, replanned.f_star, replanned.q_right, q_full,
                          replanned.q_left) is None:
            return Failed("handover_infeasible", f"after in-hand correction: {why_not}the re-planned handover's "
                          "right pregrasp has no collision-free IK beside the held object",
                          {"T_view_deg": result.rotation_deg, "T_view_m": result.translation_m}, components)
        return Done({keys.IN_HAND: result, keys.PLAN: _replace(replanned, grasp_index=plan.grasp_index),
                     keys.EXECUTED_GRASP: executed}, components, feedback=feedback + ", handover re-planned")

    def _pregrasp(self, kin: Any, reg: Any, T_ee_object: np.ndarray, f: np.ndarray, q_right_ref: np.ndarray,
                  q_full: np.ndarray, q_left: np.ndarray) -> Any | None:
        """The right pregrasp of ``f`` as the Handover leaf will look for it (the object held as its spheres)."""
        ctx = self.context
        assert ctx is not None
        kin.collision.set_held_object(*models.held_spheres(reg, T_ee_object))
        try:
            return right_pregrasp(kin, f @ geometry.translation(ctx.category.grasp.pregrasp_offset_m), f, q_right_ref,
                                  q_full, q_left)
        finally:
            kin.collision.set_held_object(None)


def _touch(T_world_palm: np.ndarray) -> tuple[Any, ...]:
    from skills.kinematics.collision import AllowedContact

    p = (float(T_world_palm[0, 3]), float(T_world_palm[1, 3]), float(T_world_palm[2, 3]))
    return (AllowedContact("right_hand", p, 0.12), AllowedContact("left_hand", p, 0.25))


def _replace(plan: Any, **changes: Any) -> Any:
    import dataclasses

    return dataclasses.replace(plan, **changes)
