"""Functional point calibration of the scaled rigid registration (a learned artifact per category).

Scaling the canonical model about its object origin carries the functional point proportionally, but a
category's parts do not scale alike (a smaller spray bottle has a shorter body, not a smaller trigger):
on the training instances the scaled rigid fit puts the trigger point about 12 mm too high. The
calibration is a linear model of that residual in the registered object frame,

    f = s * f0 + offset + gain @ (s - 1),

fitted on the training instances' own annotations, from partial views registered exactly as at run time
(``python -m executive.tools.functional_calibration``; command, seed, figures and the ``provenance:`` block
naming the instances in the file). The palm keeps
its canonical offset from the corrected point. A category without ``functional_calibration.yaml`` (or
with zero coefficients, when they did not help in leave-one-instance-out validation) is left as fitted.
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any

import numpy as np

from core.errors import ConfigError
from core.loader import read_yaml
from core.objects.provenance import Provenance, parse_provenance
from skills.register.params import ScaledRigidParams
from skills.register.types import Registration

FILE_NAME = "functional_calibration.yaml"


@dataclass(frozen=True)
class FunctionalCalibration:
    """``f = s * f0 + offset_m + gain_m @ (s - 1)`` in the registered object frame [m].

    ``functional_weight`` is the registration's ``ScaledRigidParams.functional_weight`` it was fitted for (the
    residuals depend on it); files without the field were fitted unweighted (0).
    """

    offset_m: np.ndarray  # (3,)
    gain_m: np.ndarray  # (3, 3)
    functional_weight: float = 0.0
    provenance: Provenance | None = None  # the instances it was fitted on (core.objects.provenance)

    @property
    def is_identity(self) -> bool:
        return not (np.any(self.offset_m) or np.any(self.gain_m))

    def correction(self, scale: np.ndarray) -> np.ndarray:
        """(3,) object-frame shift of the scaled functional point for per-axis ``scale``."""
        return self.offset_m + self.gain_m @ (np.asarray(scale, dtype=float).reshape(3) - 1.0)

    def apply(self, reg: Registration) -> Registration:
        """The registration with its functional point and palm moved by the correction (found fits only)."""
        if not reg.found or self.is_identity:
            return reg
        R = reg.T_world_object[:3, :3]
        shift_world = R @ self.correction(reg.scale)
        palm = reg.T_world_palm_functional.copy()
        palm[:3, 3] += shift_world
        note = f"; functional point calibrated by {1000 * np.linalg.norm(shift_world):.1f} mm"
        return replace(reg, functional_point_world=reg.functional_point_world + shift_world,
                       T_world_palm_functional=palm, reason=reg.reason + note)


def load_calibration(category_folder: str | Path) -> FunctionalCalibration | None:
    """Read ``<category_folder>/functional_calibration.yaml``; None if the category has none.

    Raises:
        ConfigError: a malformed file.
    """
    path = Path(category_folder) / FILE_NAME
    if not path.is_file():
        return None
    data = read_yaml(path, "functional point calibration")
    if not isinstance(data, dict) or "offset_m" not in data or "gain_m" not in data:
        raise ConfigError(f"{path}: needs offset_m (3 numbers) and gain_m (3x3 numbers)")
    try:
        offset = np.asarray(data["offset_m"], dtype=float).reshape(3)
        gain = np.asarray(data["gain_m"], dtype=float).reshape(3, 3)
    except (TypeError, ValueError):
        raise ConfigError(f"{path}: offset_m must be 3 numbers and gain_m 3x3 numbers") from None
    if not (np.all(np.isfinite(offset)) and np.all(np.isfinite(gain))):
        raise ConfigError(f"{path}: non-finite coefficients")
    if np.max(np.abs(offset)) > 0.05 or np.max(np.abs(gain)) > 0.5:
        raise ConfigError(f"{path}: coefficients implausibly large (|offset| <= 0.05 m, |gain| <= 0.5 m)")
    weight = data.get("functional_weight", 0.0)
    if isinstance(weight, bool) or not isinstance(weight, int | float) or not (np.isfinite(weight) and weight >= 0):
        raise ConfigError(f"{path}: functional_weight must be a number >= 0, got {weight!r}")
    provenance = (parse_provenance(f"{path}: provenance", data["provenance"])
                  if data.get("provenance") is not None else None)
    return FunctionalCalibration(offset, gain, float(weight), provenance)


def check_fitted_for(calibration: FunctionalCalibration | None, params: ScaledRigidParams, where: str) -> None:
    """A calibration applies only to the registration it was fitted on: same ``functional_weight``.

    Raises:
        ConfigError: a non-zero calibration fitted for another weight (refit it with that weight).
    """
    if calibration is None or calibration.is_identity:
        return
    if abs(calibration.functional_weight - params.functional_weight) > 1e-9:
        raise ConfigError(f"{where}: the functional point calibration was fitted for the registration's "
                          f"functional_weight {calibration.functional_weight:g}, the register settings use "
                          f"{params.functional_weight:g}; refit it with "
                          f"`python -m executive.tools.functional_calibration "
                          f"--functional-weight {params.functional_weight:g}`")


def register_category(observation: Any, category: Any, canonical_mesh: Any, functional_point_object: np.ndarray,
                      params: ScaledRigidParams, calibration: FunctionalCalibration | None) -> Registration:
    """The scaled rigid registration of a perception result with the category's calibration applied: what the
    ``Register`` leaf, ``regrasp register`` and the planning benchmark all use.

    Args:
        observation: the ObjectObservation to register.
        category: the CategoryConfig (its functional grasp).
        canonical_mesh, functional_point_object: the canonical mesh and functional point (loaded once by the
            caller: ``category.canonical()`` reads the mesh from disk).
        params: scaled rigid fit settings.
        calibration: the category's calibration (:func:`load_calibration`); None leaves the fit as it is.
    """
    from skills.register.scaled_rigid import register_observation

    reg = register_observation(observation, canonical_mesh, category.T_object_palm(), functional_point_object, params)
    return calibration.apply(reg) if calibration is not None else reg
