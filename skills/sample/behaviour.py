"""Leaf ``Sample``: supportive grasp candidates Q on the registered mesh (virtual top cameras)."""

from __future__ import annotations

import threading
from typing import Any

from skills.base import keys
from skills.base.leaf import Done, Failed, Outcome, SkillBehaviour
from skills.sample.params import SampleParams
from skills.sample.sampler import sample_supportive_grasps


class Sample(SkillBehaviour):
    """Sample grasps of the left gripper on ``registration.deformed_mesh``; writes ``grasps``.

    The number of virtual cameras comes from ``params.n_cameras`` (the MoreCameras retry
    raises it).
    """

    STAGE = "sample"
    READS = (keys.REGISTRATION,)
    WRITES = (keys.GRASPS,)

    def gather(self) -> dict[str, Any]:
        inputs = super().gather()
        inputs["n_cameras"] = int((self.bb.get(keys.PARAMS) or {}).get("n_cameras", 1))
        return inputs

    def work(self, inputs: dict[str, Any], cancel: threading.Event) -> Outcome:
        assert self.context is not None
        ctx = self.context
        cat = ctx.category
        params = ctx.tree.skill_params(
            "sample", SampleParams, n_cameras=inputs["n_cameras"], width_min_m=cat.gripper_width_min_m,
            width_max_m=cat.gripper_width_max_m, support_z_m=ctx.robot.table.top_z,
            seed=int(ctx.rng.integers(1 << 30)))
        reg = inputs[keys.REGISTRATION]
        result = sample_supportive_grasps(reg.deformed_mesh, params, keep_out_world=reg.functional_point_world)
        components = {"supportive_grasp_sampling": result.seconds}
        if not result.found:
            return Failed("no_supportive_grasp", result.reason, {"n_candidates": result.n_candidates,
                                                                 **result.details}, components)
        return Done({keys.GRASPS: result}, components,
                    feedback=f"{len(result.grasps)} grasps from {params.n_cameras} camera(s)")
