"""Tree configuration: YAML into frozen dataclasses; unknown keys are rejected with the valid ones."""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, TypeVar

import yaml

from skills.errors import ConfigError
from skills.kinematics.robot_config import CONFIG_DIR
from skills.objects.instance import CATEGORIES

T = TypeVar("T")


@dataclass(frozen=True)
class Attempts:
    """Attempt bounds of the retry branches (each >= 1)."""

    replan: int = 2
    perceive: int = 3
    planning: int = 2
    view: int = 3
    handover: int = 3

    def __post_init__(self) -> None:
        for f in dataclasses.fields(self):
            if int(getattr(self, f.name)) < 1:
                raise ConfigError(f"attempts.{f.name} must be >= 1, got {getattr(self, f.name)}")


@dataclass(frozen=True)
class TreeConfig:
    """Executive-level knobs of a task tree.

    Attributes:
        tick_hz: tick rate [Hz].
        timeout_s: wall-clock bound of one run [s].
        workers: worker threads of the skill pool.
        attempts: bounds of the retry branches.
        n_cameras: virtual cameras of the first supportive-grasp sampling.
        n_cameras_step: cameras added per planning retry.
        direct: try the direct functional grasp from the table first.
        skills: per-skill parameter overrides {skill: {param: value}}.
        categories: per-category overrides on top of ``skills`` {category: {skill: {param: value}}}
            (a category's shape decides some settings, e.g. which supportive grasps hold it); applied
            by :meth:`for_category`.
    """

    tick_hz: float = 20.0
    timeout_s: float = 900.0
    workers: int = 2
    attempts: Attempts = field(default_factory=Attempts)
    n_cameras: int = 1
    n_cameras_step: int = 2
    direct: bool = True
    skills: dict[str, dict[str, Any]] = field(default_factory=dict)
    categories: dict[str, dict[str, dict[str, Any]]] = field(default_factory=dict)

    def __post_init__(self) -> None:
        if not self.tick_hz > 0:
            raise ConfigError(f"tick_hz must be positive, got {self.tick_hz}")
        if not self.timeout_s > 0:
            raise ConfigError(f"timeout_s must be positive, got {self.timeout_s}")
        if self.workers < 1:
            raise ConfigError(f"workers must be >= 1, got {self.workers}")
        _mapping(self.categories, "categories")
        for where, overrides in self.override_sections():
            for skill, values in _mapping(overrides, where).items():
                _mapping(values, f"{where}.{skill}")
        unknown = sorted(set(self.categories) - set(CATEGORIES))
        if unknown:
            raise ConfigError(f"categories: unknown categor{'y' if len(unknown) == 1 else 'ies'} {unknown}; "
                              f"valid: {', '.join(CATEGORIES)}")

    def override_sections(self) -> list[tuple[str, Any]]:
        """``(name, {skill: {param: value}})`` of ``skills`` and of each category's overrides."""
        return [("skills", self.skills), *((f"categories.{c}", o) for c, o in self.categories.items())]

    def for_category(self, category: str) -> TreeConfig:
        """This config with ``categories[category]``'s overrides merged into ``skills`` (per parameter)."""
        extra = self.categories.get(category, {})
        if not extra:
            return self
        merged = {skill: dict(values) for skill, values in self.skills.items()}
        for skill, values in extra.items():
            merged.setdefault(skill, {}).update(values)
        return dataclasses.replace(self, skills=merged)

    def skill_params(self, skill: str, params_type: type[T], **defaults: Any) -> T:
        """Build ``params_type`` (a frozen dataclass) from defaults plus this config's overrides."""
        return build_dataclass(params_type, {**defaults, **self.skills.get(skill, {})}, f"skills.{skill}")


def _mapping(value: Any, where: str) -> dict[str, Any]:
    if not isinstance(value, dict):
        raise ConfigError(f"{where}: expected a mapping, got {type(value).__name__}")
    return value


def build_dataclass(cls: type[T], data: Any, section: str) -> T:
    """Construct dataclass ``cls`` from a mapping; unknown keys raise ConfigError listing the valid ones."""
    if not isinstance(data, dict):
        raise ConfigError(f"{section}: expected a mapping, got {type(data).__name__}")
    valid = {f.name: f for f in dataclasses.fields(cls)}  # type: ignore[arg-type]
    unknown = sorted(set(data) - set(valid))
    if unknown:
        raise ConfigError(f"{section}: unknown key(s) {unknown}; valid keys: {sorted(valid)}")
    kwargs = {}
    for name, value in data.items():
        f = valid[name]
        if isinstance(f.type, type) and dataclasses.is_dataclass(f.type) and isinstance(value, dict):
            value = build_dataclass(f.type, value, f"{section}.{name}")
        elif name == "attempts" and isinstance(value, dict):
            value = build_dataclass(Attempts, value, f"{section}.attempts")
        kwargs[name] = value
    try:
        return cls(**kwargs)
    except (TypeError, ValueError) as e:
        raise ConfigError(f"{section}: {e}") from e


def load_tree_config(path: str | Path | None = None, tree: str = "regrasp") -> TreeConfig:
    """Load ``config/trees/<tree>.yaml`` (or ``path``) into a TreeConfig."""
    path = Path(path) if path is not None else CONFIG_DIR / "trees" / f"{tree}.yaml"
    try:
        data = yaml.safe_load(path.read_text()) or {}
    except OSError as e:
        raise ConfigError(f"cannot read tree config {path}: {e.strerror}") from e
    except yaml.YAMLError as e:
        raise ConfigError(f"malformed YAML in {path}: {str(e).splitlines()[0]}") from e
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
    from skills.objects.category import load_category
    from skills.register.calibration import check_fitted_for, load_calibration
    from skills.register.params import ScaledRigidParams

    for name in CATEGORIES:
        params = cfg.for_category(name).skill_params("register", ScaledRigidParams)
        check_fitted_for(load_calibration(load_category(name).folder), params, f"{where}: {name}")


def skill_param_types() -> dict[str, type]:
    """The parameter dataclass that each ``skills`` section overrides (imported on demand: leaves import the
    executive)."""
    from skills.grasp.behaviour import SupportiveGraspParams
    from skills.handover.behaviour import HandoverLeafParams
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
