"""Leaf ``Register``: fit the category's canonical model to the observed cloud and carry the
functional grasp onto the observed instance.

Registration methods are tried in order (``REGISTRATION_METHODS``): the paper's shape-space
method slots in front of the scaled rigid fit, which stays as the fallback.
"""

from __future__ import annotations

import threading
from typing import Any

from skills.base import keys
from skills.base.leaf import Done, Failed, Outcome, SkillBehaviour
from skills.base.record import record_estimate
from skills.register.calibration import load_calibration, register_category
from skills.register.params import ScaledRigidParams


class Register(SkillBehaviour):
    """Writes ``registration`` (deformed mesh, warp, functional grasp in the world)."""

    STAGE = "register"
    READS = (keys.OBSERVATION,)
    WRITES = (keys.REGISTRATION,)

    def setup(self, **kwargs: Any) -> None:
        super().setup(**kwargs)
        assert self.context is not None
        canonical = self.context.category.canonical()
        self._canonical_mesh = canonical.load_mesh()
        self._functional_point = canonical.functional_point
        self._calibration = load_calibration(self.context.category.folder)

    def work(self, inputs: dict[str, Any], cancel: threading.Event) -> Outcome:
        assert self.context is not None
        obs = inputs[keys.OBSERVATION]
        params = self.context.tree.skill_params("register", ScaledRigidParams,
                                                seed=int(self.context.rng.integers(1 << 30)))
        # tries perception's pose hypotheses (it corrects 180 deg flips) and keeps the best fit; the category's
        # calibration then moves the functional point (skills/register/calibration.py)
        reg = register_category(obs, self.context.category, self._canonical_mesh, self._functional_point, params,
                                self._calibration)
        components = {k: float(v) for k, v in reg.seconds.items()}
        if not reg.found:
            return Failed(reg.cause or "registration_diverged", reg.reason,
                          {"score": reg.score, "residual_m": reg.residual_m, "scale": reg.scale}, components)
        record_estimate(self.context, "register", T_world_object=reg.T_world_object,
                                T_world_palm_functional=reg.T_world_palm_functional,
                                functional_point_world=reg.functional_point_world, scale=reg.scale)
        return Done({keys.REGISTRATION: reg}, components,
                    feedback=f"scale {reg.scale.round(2).tolist()}, residual {reg.residual_m * 1000:.1f} mm")
