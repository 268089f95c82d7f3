"""Leaves ``Capture`` (one RGB-D frame from the head camera) and ``Perceive`` (find the object).

Perception methods are tried in order (``PERCEPTION_METHODS``): a learned method slots in
front of the geometric one, which stays as the fallback.
"""

from __future__ import annotations

import dataclasses
import threading
from typing import Any

from skills.base import keys
from skills.base.leaf import Done, Failed, Outcome, SkillBehaviour
from skills.perceive.geometric import perceive_geometric
from skills.perceive.params import PerceiveParams, params_for_category


class Capture(SkillBehaviour):
    """Grab one registered RGB-D frame of the head camera; writes ``frame``."""

    STAGE = "capture"
    WRITES = (keys.FRAME,)

    def work(self, inputs: dict[str, Any], cancel: threading.Event) -> Outcome:
        assert self.context is not None
        frame = self.context.client.capture(self.context.robot.camera.name)
        if self.context.recorder is not None:
            self.context.recorder.save_image(f"scene_{self.attempt():02d}", frame.rgb, frame.depth)
        return Done({keys.FRAME: frame}, feedback=f"frame at t={frame.stamp_s:.2f} s")


def perceive_params(context: Any) -> PerceiveParams:
    """Perception parameters: the category's size range (lower bounds widened for a partial view)
    plus the tree config's overrides."""
    cat = context.category
    base = params_for_category(cat.name, cat.extent_min_m, cat.extent_max_m, seed=int(context.rng.integers(1 << 30)))
    # overrides from the tree config are checked like every config key (unknown ones are rejected)
    return context.tree.skill_params("perceive", PerceiveParams, **dataclasses.asdict(base))


class Perceive(SkillBehaviour):
    """Segment the object above the table and estimate its pose; writes ``observation``."""

    STAGE = "perceive"
    READS = (keys.FRAME,)
    WRITES = (keys.OBSERVATION,)

    def setup(self, **kwargs: Any) -> None:
        super().setup(**kwargs)
        assert self.context is not None
        self._canonical = self.context.category.canonical().load_mesh()

    def work(self, inputs: dict[str, Any], cancel: threading.Event) -> Outcome:
        assert self.context is not None
        frame = inputs[keys.FRAME]
        obs = perceive_geometric(frame.depth, frame.K, frame.T_world_camera, self._canonical,
                                 perceive_params(self.context))
        components = {k: float(v) for k, v in obs.seconds.items()}
        if not obs.found:
            return Failed(obs.cause or "perception_no_object", obs.reason,
                          {"score": obs.score, "fitness": obs.fitness, "points": int(len(obs.points_world))},
                          components=components)
        return Done({keys.OBSERVATION: obs}, components,
                    feedback=f"{len(obs.points_world)} points, score {obs.score:.2f}")
