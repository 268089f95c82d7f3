"""The one strict YAML-to-frozen-dataclass loader, its key check and its range checks.

Every config, instance and artifact file is read through :func:`read_yaml` (a missing file or malformed YAML is
one line naming the file), its mappings checked by :func:`check_keys` (unknown keys rejected with the valid ones),
and parameter dataclasses built by :func:`build_dataclass` and validated in ``__post_init__`` by
:func:`check_ranges`.
"""

from __future__ import annotations

import dataclasses
import math
import numbers
import typing
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any, TypeVar

import yaml

from core.errors import ConfigError, InvalidInput

T = TypeVar("T")


def read_yaml(path: str | Path, what: str = "config", error: type[InvalidInput] = ConfigError) -> Any:
    """The parsed YAML of ``path``; ``error`` with one line naming the file when it cannot be read or parsed."""
    path = Path(path)
    try:
        return yaml.safe_load(path.read_text())
    except OSError as e:
        raise error(f"cannot read {what} {path}: {e.strerror}") from None
    except yaml.YAMLError as e:
        raise error(f"{path}: malformed YAML: {str(e).splitlines()[0]}") from None


def check_keys(where: str, data: object, required: set[str] | frozenset[str],
               optional: set[str] | frozenset[str] = frozenset(),
               error: type[InvalidInput] = ConfigError) -> dict[str, Any]:
    """``data`` as a mapping that has every ``required`` key and no key outside ``required | optional``;
    else ``error`` whose message names ``where`` and the valid keys."""
    if not isinstance(data, dict):
        extra = f" (optional: {sorted(optional)})" if optional else ""
        raise error(f"{where}: expected a mapping with keys {sorted(required)}{extra}, got {type(data).__name__}")
    unknown = set(data) - set(required) - set(optional)
    if unknown:
        raise error(f"{where}: unknown key(s) {sorted(unknown)}; valid keys: {sorted(set(required) | set(optional))}")
    missing = set(required) - set(data)
    if missing:
        raise error(f"{where}: missing key(s) {sorted(missing)}")
    return data


def build_dataclass(cls: type[T], data: Any, section: str) -> T:
    """Construct the dataclass ``cls`` from a mapping: unknown keys raise ConfigError listing the valid ones, a
    field whose type is a dataclass is built from its nested mapping, and the class's own checks (TypeError,
    ValueError, InvalidInput) come back as ConfigError prefixed with ``section``."""
    if not isinstance(data, dict):
        raise ConfigError(f"{section}: expected a mapping, got {type(data).__name__}")
    valid = {f.name: f for f in dataclasses.fields(cls)}  # type: ignore[arg-type]
    unknown = sorted(set(data) - set(valid))
    if unknown:
        raise ConfigError(f"{section}: unknown key(s) {unknown}; valid keys: {sorted(valid)}")
    hints = typing.get_type_hints(cls)
    kwargs = {}
    for name, value in data.items():
        kind = hints.get(name)
        if isinstance(kind, type) and dataclasses.is_dataclass(kind) and isinstance(value, dict):
            value = build_dataclass(kind, value, f"{section}.{name}")
        kwargs[name] = value
    try:
        return cls(**kwargs)
    except (TypeError, ValueError, InvalidInput) as e:
        raise ConfigError(f"{section}: {e}") from e


@dataclass(frozen=True)
class Range:
    """An allowed interval of a parameter: ``lo``/``hi`` (None: unbounded), open or closed at each end, and
    optionally integers only."""

    lo: float | None = None
    hi: float | None = None
    lo_open: bool = False
    hi_open: bool = False
    integer: bool = False

    def contains(self, value: Any) -> bool:
        """``value`` is a finite number (an integer where ``integer``) within the interval."""
        if isinstance(value, bool) or not isinstance(value, numbers.Real):
            return False
        if self.integer and not isinstance(value, numbers.Integral):
            return False
        value = float(value)
        if not math.isfinite(value):
            return False
        if self.lo is not None and (value <= self.lo if self.lo_open else value < self.lo):
            return False
        return not (self.hi is not None and (value >= self.hi if self.hi_open else value > self.hi))

    def describe(self) -> str:
        """The interval in words, e.g. ``a number in (0, 1]``."""
        kind = "an integer" if self.integer else "a number"
        if self.lo is not None and self.hi is not None:
            return (f"{kind} in {'(' if self.lo_open else '['}{self.lo:g}, {self.hi:g}"
                    f"{')' if self.hi_open else ']'}")
        if self.lo is not None:
            return f"{kind} {'>' if self.lo_open else '>='} {self.lo:g}"
        if self.hi is not None:
            return f"{kind} {'<' if self.hi_open else '<='} {self.hi:g}"
        return kind


POSITIVE = Range(0.0, lo_open=True)
NON_NEGATIVE = Range(0.0)
FRACTION = Range(0.0, 1.0)
SHARE = Range(0.0, 1.0, lo_open=True)  # a share of a limit: (0, 1]
POSITIVE_INT = Range(1, integer=True)
COUNT = Range(0, integer=True)


def check_ranges(params: Any, ranges: Mapping[str, Range] | None = None,
                 error: type[Exception] = InvalidInput, **by_range: tuple[str, ...]) -> None:
    """Raise ``error`` naming the first field of ``params`` outside its range: ``ranges`` maps a field to its
    :class:`Range`; ``by_range`` names the fields of the common ranges (``positive``, ``non_negative``,
    ``fraction``, ``share``, ``positive_int``, ``count``), e.g. ``check_ranges(self, positive=("voxel_m",))``."""
    common = {"positive": POSITIVE, "non_negative": NON_NEGATIVE, "fraction": FRACTION, "share": SHARE,
              "positive_int": POSITIVE_INT, "count": COUNT}
    spec = list((ranges or {}).items())
    for kind, names in by_range.items():
        if kind not in common:
            raise TypeError(f"check_ranges: unknown range {kind!r}; valid: {', '.join(common)}")
        spec += [(n, common[kind]) for n in names]
    owner = type(params).__name__
    for name, allowed in spec:
        value = getattr(params, name)
        if not allowed.contains(value):
            raise error(f"{owner}.{name} must be {allowed.describe()}, got {value!r}")
