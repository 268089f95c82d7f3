"""Leaves ``PlanHandover`` (Algorithm 1: h* = (q*, f*)) and ``DirectPlan`` (is the functional
grasp reachable straight from the table?)."""

from __future__ import annotations

import threading
from typing import Any

from core import geometry
from skills.base import keys
from skills.base.leaf import Done, Failed, Outcome, SkillBehaviour
from skills.kinematics.ik import solve_ik
from skills.plan_handover.algorithm import plan_handover
from skills.plan_handover.params import HandoverParams
from skills.plan_handover.problem import registration_problem
from skills.robot import models, motion
from skills.sample.params import SampleParams


class PlanHandover(SkillBehaviour):
    """Algorithm 1 over the sampled supportive grasps; writes ``plan``."""

    STAGE = "plan_handover"
    READS = (keys.GRASPS, keys.REGISTRATION, keys.OBSERVATION)
    WRITES = (keys.PLAN,)

    def work(self, inputs: dict[str, Any], cancel: threading.Event) -> Outcome:
        ctx = self.context
        assert ctx is not None
        reg, grasps, obs = inputs[keys.REGISTRATION], inputs[keys.GRASPS], inputs[keys.OBSERVATION]
        kin = models.kinematics(ctx)
        models.set_obstacles(kin, obs.points_world)
        params = ctx.tree.skill_params("plan_handover", HandoverParams, seed=int(ctx.rng.integers(1 << 30)))
        thickness = ctx.tree.skill_params("sample", SampleParams).finger_thickness_m
        problem = registration_problem(reg, ctx.category, kin.model, kin.collision, params,
                                       kin.model.full_q(motion.measured_q(ctx)), thickness, ctx.deterministic)
        plan = plan_handover(grasps.grasps, problem)
        components = {"handover_pose_computation": plan.seconds}
        if not plan.found:
            return Failed("handover_infeasible", plan.reason, {"rejected": plan.rejected,
                                                               "n_evaluated": plan.n_evaluated}, components)
        return Done({keys.PLAN: plan}, components,
                    feedback=f"grasp {plan.grasp_index}, cost {plan.cost:.3f}, {plan.n_evaluated} candidates")


class DirectPlan(SkillBehaviour):
    """The direct branch's check: IK of the right arm for the functional grasp and its pregrasp on
    the table, collision-free against the table and the observed object; writes ``direct``."""

    STAGE = "direct_plan"
    READS = (keys.REGISTRATION, keys.OBSERVATION)
    WRITES = (keys.DIRECT,)

    def work(self, inputs: dict[str, Any], cancel: threading.Event) -> Outcome:
        from skills.kinematics.collision import AllowedContact

        ctx = self.context
        assert ctx is not None
        reg, obs = inputs[keys.REGISTRATION], inputs[keys.OBSERVATION]
        kin = models.kinematics(ctx)
        models.set_obstacles(kin, obs.points_world)
        q_now = kin.model.full_q(motion.measured_q(ctx))
        T_grasp = reg.T_world_palm_functional
        T_pre = T_grasp @ geometry.translation(ctx.category.grasp.pregrasp_offset_m)
        right = kin.model.group_indices("right")
        pre = solve_ik(kin.model, "right", T_pre, q_ref=q_now[right], q_full=q_now)
        if not pre.found:
            return Failed("ik_failed", f"functional pregrasp not reachable from the table: {pre.reason}")
        grasp = solve_ik(kin.model, "right", T_grasp, q_ref=pre.q, q_full=q_now)
        if not grasp.found:
            return Failed("ik_failed", f"functional grasp not reachable from the table: {grasp.reason}")
        p = T_grasp[:3, 3]
        touch = (AllowedContact("right_hand", (float(p[0]), float(p[1]), float(p[2])), 0.10),)
        q_closed = q_now.copy()  # the closed fingers wrap around the object: they must clear the table
        for joint, value in ctx.category.grasp.closed_map().items():
            q_closed[kin.model.index[joint]] = value
        for name, q, base in (("pregrasp", pre.q, q_now), ("grasp", grasp.q, q_closed)):
            check = kin.collision.check(kin.model.with_arm(base, "right", q), touch if name == "grasp" else ())
            if not check.free:
                return Failed("motion_plan_failed", f"direct functional {name} collides: {check.reason}")
        return Done({keys.DIRECT: {"q_pregrasp": pre.q, "q_grasp": grasp.q}}, feedback="direct grasp reachable")

