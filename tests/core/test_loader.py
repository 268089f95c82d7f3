"""The foundation's strict loader: YAML read errors, key checks, nested dataclasses, range checks."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import pytest

from core.errors import ConfigError, InvalidInput
from core.loader import POSITIVE, Range, build_dataclass, check_keys, check_ranges, read_yaml


@dataclass(frozen=True)
class Inner:
    n: int = 1

    def __post_init__(self) -> None:
        check_ranges(self, positive_int=("n",))


@dataclass(frozen=True)
class Outer:
    speed: float = 0.5
    inner: Inner = field(default_factory=Inner)

    def __post_init__(self) -> None:
        check_ranges(self, share=("speed",))


def test_read_yaml_names_the_file_in_one_line(tmp_path) -> None:
    bad = tmp_path / "bad.yaml"
    bad.write_text("a: [1, 2\n")
    with pytest.raises(ConfigError, match=r"bad.yaml: malformed YAML") as err:
        read_yaml(bad)
    assert "\n" not in str(err.value)
    with pytest.raises(ConfigError, match=r"cannot read tree config .*missing.yaml"):
        read_yaml(tmp_path / "missing.yaml", "tree config")
    good = tmp_path / "good.yaml"
    good.write_text("a: [1, 2]\n")
    assert read_yaml(good) == {"a": [1, 2]}


def test_check_keys_lists_the_valid_keys() -> None:
    assert check_keys("x", {"a": 1}, {"a"}, {"b"}) == {"a": 1}
    with pytest.raises(ConfigError, match=r"x: unknown key\(s\) \['c'\]; valid keys: \['a', 'b'\]"):
        check_keys("x", {"a": 1, "c": 2}, {"a"}, {"b"})
    with pytest.raises(ConfigError, match=r"x: missing key\(s\) \['a'\]"):
        check_keys("x", {"b": 1}, {"a"}, {"b"})
    with pytest.raises(InvalidInput, match=r"expected a mapping"):
        check_keys("x", [1], {"a"}, error=InvalidInput)


def test_build_dataclass_builds_nested_sections_and_prefixes_errors() -> None:
    built = build_dataclass(Outer, {"speed": 1.0, "inner": {"n": 3}}, "skills.thing")
    assert built == Outer(1.0, Inner(3))
    with pytest.raises(ConfigError, match=r"skills.thing: unknown key\(s\) \['sped'\]; valid keys: \['inner', "):
        build_dataclass(Outer, {"sped": 1.0}, "skills.thing")
    with pytest.raises(ConfigError, match=r"skills.thing.inner: Inner.n must be an integer >= 1, got 0"):
        build_dataclass(Outer, {"inner": {"n": 0}}, "skills.thing")
    with pytest.raises(ConfigError, match=r"skills.thing: Outer.speed must be a number in \(0, 1\], got 0.0"):
        build_dataclass(Outer, {"speed": 0.0}, "skills.thing")


@pytest.mark.parametrize(("value", "ok"), [(0.5, True), (1, True), (np.float64(0.2), True), (0.0, False),
                                           (-1.0, False), (float("nan"), False), (float("inf"), False),
                                           (True, False), ("0.5", False)])
def test_positive_range(value: object, ok: bool) -> None:
    assert POSITIVE.contains(value) is ok


def test_integer_and_closed_ranges() -> None:
    assert Range(1, integer=True).contains(np.int64(3))
    assert not Range(1, integer=True).contains(2.0)
    assert Range(0.0, 0.1).contains(0.1) and not Range(0.0, 0.1, hi_open=True).contains(0.1)
    assert Range(0.0, 0.1).describe() == "a number in [0, 0.1]"
    with pytest.raises(TypeError, match="unknown range 'postive'"):
        check_ranges(Inner(), postive=("n",))
