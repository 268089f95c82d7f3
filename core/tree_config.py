"""The task tree's configuration type: executive-level knobs and per-skill parameter overrides.

Loaded from ``config/trees/<tree>.yaml`` by :func:`executive.config.load_tree_config`; the trees build from it and
the leaves read their parameters from it, so it lives below both.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field
from typing import Any, TypeVar

from core.errors import ConfigError
from core.loader import build_dataclass, check_ranges
from core.objects.instance import CATEGORIES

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
        check_ranges(self, error=ConfigError, positive_int=tuple(f.name for f in dataclasses.fields(self)))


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
        check_ranges(self, error=ConfigError, positive=("tick_hz", "timeout_s"), positive_int=("workers",))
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
