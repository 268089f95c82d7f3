"""Leaf ``Observe``: bring the held object to the view pose f_o (camera z + 0.6 m, approach along
the camera axis, sampled around for feasibility) and capture it; writes ``view`` and ``view_frame``.

``params.view_index`` (raised by the OtherViewPose retry) picks the next-best feasible pose.
"""

from __future__ import annotations

import threading
from typing import Any

import numpy as np

from skills.base import keys
from skills.base.leaf import Done, Failed, Outcome, SkillBehaviour
from skills.grasp import evidence
from skills.grasp.inhand import fingers_hold
from skills.handover.params import HandoverLeafParams
from skills.observe.view_pose import ViewPoseParams, compute_view_pose
from skills.robot import models, motion

DROP_TOL_M = 0.03  # before the in-hand correction the object is within a few centimetres of its grasp pose


class Observe(SkillBehaviour):
    STAGE = "observe"
    READS = (keys.EXECUTED_GRASP, keys.REGISTRATION)
    WRITES = (keys.VIEW, keys.VIEW_FRAME)

    def gather(self) -> dict[str, Any]:
        inputs = super().gather()
        inputs["view_index"] = int((self.bb.get(keys.PARAMS) or {}).get("view_index", 0))
        return inputs

    def work(self, inputs: dict[str, Any], cancel: threading.Event) -> Outcome:
        ctx = self.context
        assert ctx is not None
        executed, reg = inputs[keys.EXECUTED_GRASP], inputs[keys.REGISTRATION]
        robot = ctx.robot
        kin = models.kinematics(ctx)
        models.set_obstacles(kin, None)
        center_object, radius = models.object_box(reg)
        kin.collision.set_held_object(radius, (executed["T_ee_object"] @ np.append(center_object, 1.0))[:3])
        params = ctx.tree.skill_params("observe", ViewPoseParams)
        view = compute_view_pose(kin.collision, motion.measured_q(ctx), params, skip=inputs["view_index"],
                                 rng=np.random.default_rng(int(ctx.rng.integers(1 << 30))),
                                 deterministic=ctx.deterministic)
        components = {"observation_pose_computation": view.seconds}
        if not view.found:
            kin.collision.set_held_object(None)
            return Failed("ik_failed", f"no feasible view pose: {view.reason}",
                          {"candidates_tried": view.candidates_tried}, components)
        # the object is held: as gently as the handover leaf carries it (skills.handover.carry_speed)
        carry = ctx.tree.skill_params("handover", HandoverLeafParams).carry_speed
        failure = motion.carry(ctx, "left", view.q_left, cancel, "to the view pose", speed=carry)
        kin.collision.set_held_object(None)
        if failure:
            return Failed(failure.cause, failure.message, failure.evidence, components)
        q = motion.measured_q(ctx)
        hold = fingers_hold(q, robot.hand_preset("left", "open"), robot.hand_preset("left", "closed"))
        if not hold.held:
            return Failed("object_dropped", f"the object left the gripper on the way: {hold.reason}", {}, components)
        frame = ctx.client.capture(robot.camera.name)
        if ctx.recorder is not None:
            ctx.recorder.save_image(f"view_{inputs['view_index']:02d}", frame.rgb, frame.depth, frame.K,
                                    frame.T_world_camera)
        T_world_ee = kin.model.fk(q, robot.frames["left_ee"])
        # the fingers hold their stall positions even when the object slipped out: look for it where it should be
        seen = evidence.object_evidence(ctx, q, "left", frame, reg, T_world_ee @ executed["T_ee_object"], DROP_TOL_M,
                                       ctx.robot.table.top_z + 0.01)
        # gone: absent where it should be, and nothing else next to the gripper either (turned in the grasp is
        # not gone: the in-hand correction measures that)
        if seen.gone:
            return Failed("object_dropped", f"the camera sees through where the object should be at the view pose "
                          f"({seen.describe()})", {"points": seen.seen, "seen_through": seen.seen_through},
                          components)
        return Done({keys.VIEW: {"T_world_ee": T_world_ee, "view_index": inputs["view_index"]},
                     keys.VIEW_FRAME: frame}, components,
                    feedback=f"view pose {inputs['view_index']} ({view.candidates_tried} candidates); "
                             f"{seen.describe()}")
