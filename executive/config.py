"""Loading the tree configuration: ``config/trees/<tree>.yaml`` into a :class:`core.tree_config.TreeConfig`, its skill
sections checked against the skills' parameter types and its calibrations against the category files."""

from __future__ import annotations

import dataclasses
from pathlib import Path
from typing import TypeVar

from core.errors import ConfigError
from core.loader import build_dataclass, read_yaml
from core.objects.instance import CATEGORIES
from core.robot_config import CONFIG_DIR
from core.tree_config import TreeConfig

T = TypeVar("T")


def load_tree_config(path: str | Path | None = None, tree: str = "regrasp") -> TreeConfig:
    """Load ``config/trees/<tree>.yaml`` (or ``path``) into a TreeConfig."""
    path = Path(path) if path is not None else CONFIG_DIR / "trees" / f"{tree}.yaml"
    data = read_yaml(path, "tree config") or {}
    cfg = build_dataclass(TreeConfig, data, str(path))
    check_skill_keys(cfg, str(path))
    check_calibrations(cfg, str(path))
    return cfg


def check_calibrations(cfg: TreeConfig, where: str) -> None:
    """Each category's functional point calibration was fitted for the registration settings this config gives
    that category (:func:`skills.register.calibration.check_fitted_for`).

    Raises:
        ConfigError: a calibration fitted for other settings.
    """
    from core.objects.category import load_category
    from skills.register.calibration import check_fitted_for, load_calibration
    from skills.register.params import ScaledRigidParams

    for name in CATEGORIES:
        params = cfg.for_category(name).skill_params("register", ScaledRigidParams)
        check_fitted_for(load_calibration(load_category(name).folder), params, f"{where}: {name}")


def skill_param_types() -> dict[str, type]:
    """The parameter dataclass that each ``skills`` section overrides (imported on demand: leaves import the
    executive)."""
    from skills.grasp.params import SupportiveGraspParams
    from skills.handover.params import HandoverLeafParams
    from skills.motion.planner import PlannerParams
    from skills.observe.view_pose import ViewPoseParams
    from skills.perceive.params import PerceiveParams
    from skills.plan_handover.params import HandoverParams
    from skills.refine.params import InHandParams
    from skills.register.params import ScaledRigidParams
    from skills.sample.params import SampleParams

    return {"perceive": PerceiveParams, "register": ScaledRigidParams, "sample": SampleParams,
            "plan_handover": HandoverParams, "grasp": SupportiveGraspParams, "observe": ViewPoseParams,
            "refine": InHandParams, "handover": HandoverLeafParams, "motion": PlannerParams}


def check_skill_keys(cfg: TreeConfig, where: str) -> None:
    """Every skill override names a known skill and fields of its parameter dataclass (checked at load, so a
    typo is bad input before the run starts rather than a failure when the skill first runs).

    Raises:
        ConfigError: an unknown skill or parameter, with the valid ones.
    """
    types = skill_param_types()
    for section, overrides in cfg.override_sections():
        for skill, values in overrides.items():
            params_type = types.get(skill)
            if params_type is None:
                raise ConfigError(f"{where}: {section}: unknown skill {skill!r}; valid skills: {', '.join(types)}")
            valid = sorted(f.name for f in dataclasses.fields(params_type))
            unknown = sorted(set(values) - set(valid))
            if unknown:
                raise ConfigError(f"{where}: {section}.{skill}: unknown key(s) {unknown}; valid keys: {valid}")
