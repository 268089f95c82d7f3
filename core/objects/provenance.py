"""Provenance of a category's derived artifacts: the command, seed and instances each was computed from.

DESIGN.md §4: nothing under ``config/`` is computed from a test instance, and every derived artifact
records the instances it was computed from. A YAML artifact (``category.yaml``,
``functional_calibration.yaml``, the canonical copy's ``instance.yaml``) carries the record as a
``provenance:`` block; any other file (a mesh, an array, a network) as a sidecar
``<file>.provenance.yaml`` holding the block; a folder with an ``instance.yaml`` (``canonical/``) is
recorded by that file::

    provenance:
      command: python -m sim.objects.category_files   # what wrote the artifact
      seed: null                                       # that command's seed (null: it draws nothing)
      instances: [train/train_00, train/train_01]      # <split>/<folder> under the category's instances/
      parts:                                           # optional: what each part of the artifact came from
        perception: {command: ..., seed: ..., instances: [...]}

The artifact's ``instances`` are the union of its own and its parts' (checked here).
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from core.errors import ConfigError
from core.loader import check_keys, read_yaml
from core.objects.splits import SPLITS

KEY = "provenance"
SIDECAR_SUFFIX = ".provenance.yaml"
_REQUIRED = {"command", "seed", "instances"}
_OPTIONAL = {"parts"}
# files under a category folder that are not derived artifacts (descriptions, not data)
NOT_ARTIFACTS = ("ARTIFACTS.md",)


@dataclass(frozen=True)
class Provenance:
    """How one artifact (or one part of it) was made.

    ``instances`` are ``<split>/<folder name>`` relative to the category's ``instances/`` folder.
    """

    command: str
    seed: int | None
    instances: tuple[str, ...]
    parts: Mapping[str, Provenance] = field(default_factory=dict)

    def all_instances(self) -> set[str]:
        """Its own instances and every part's, recursively."""
        out = set(self.instances)
        for part in self.parts.values():
            out |= part.all_instances()
        return out

    def splits(self) -> set[str]:
        """The splits its instances come from (e.g. ``{"train", "validation"}``)."""
        return {name.split("/", 1)[0] for name in self.all_instances()}

    def as_dict(self) -> dict[str, Any]:
        """The YAML block (``instances`` sorted; parts in their order)."""
        out: dict[str, Any] = {"command": self.command, "seed": self.seed, "instances": sorted(self.instances)}
        if self.parts:
            out["parts"] = {k: v.as_dict() for k, v in self.parts.items()}
        return out


def instance_names(split: str, folders: list[Path] | tuple[Path, ...]) -> tuple[str, ...]:
    """``<split>/<folder name>`` of each folder, sorted."""
    return tuple(sorted(f"{split}/{Path(f).name}" for f in folders))


def parse_provenance(where: str, data: Any) -> Provenance:
    """Check a ``provenance:`` block and build the record.

    Raises:
        ConfigError: not a mapping, unknown or missing keys, a bad seed, an instance not named
            ``<split>/<name>`` with a known split, or parts' instances missing from the union.
    """
    data = check_keys(where, data, _REQUIRED, _OPTIONAL)
    command = data["command"]
    if not isinstance(command, str) or not command.strip():
        raise ConfigError(f"{where}.command: expected the command line that made it, got {command!r}")
    seed = data["seed"]
    if seed is not None and (isinstance(seed, bool) or not isinstance(seed, int)):
        raise ConfigError(f"{where}.seed: expected an integer or null, got {seed!r}")
    raw = data["instances"]
    if not isinstance(raw, list) or not all(isinstance(n, str) for n in raw):
        raise ConfigError(f"{where}.instances: expected a list of '<split>/<name>', got {raw!r}")
    for name in raw:
        split, _, rest = name.partition("/")
        if split not in SPLITS or not rest or "/" in rest:
            raise ConfigError(f"{where}.instances: {name!r} is not '<split>/<name>' with a split in {list(SPLITS)}")
    parts_raw = data.get("parts") or {}
    if not isinstance(parts_raw, dict):
        raise ConfigError(f"{where}.parts: expected a mapping of part name to a provenance block")
    parts = {str(k): parse_provenance(f"{where}.parts.{k}", v) for k, v in parts_raw.items()}
    record = Provenance(command.strip(), seed, tuple(raw), parts)
    lost = record.all_instances() - set(raw)
    if lost:
        raise ConfigError(f"{where}.instances: must list every part's instances too; missing {sorted(lost)}")
    return record


def record_path(artifact: Path) -> Path:
    """The file that holds ``artifact``'s provenance: itself (YAML), its instance.yaml (a folder), or its sidecar."""
    artifact = Path(artifact)
    if artifact.is_dir():
        return artifact / "instance.yaml"
    if artifact.suffix in (".yaml", ".yml"):
        return artifact
    return artifact.with_name(artifact.name + SIDECAR_SUFFIX)


def read_provenance(artifact: str | Path) -> Provenance:
    """The provenance of one artifact (a YAML file, an instance folder, or any file with a sidecar).

    Raises:
        ConfigError: no record (the message says where it belongs), or a malformed one.
    """
    path = record_path(Path(artifact))
    if not path.is_file():
        raise ConfigError(f"{artifact}: no provenance (expected a '{KEY}:' block in {path})")
    data = read_yaml(path, "artifact")
    if not isinstance(data, dict) or KEY not in data:
        raise ConfigError(f"{artifact}: no provenance (expected a '{KEY}:' block in {path})")
    return parse_provenance(f"{path}: {KEY}", data[KEY])


def category_artifacts(category_folder: str | Path) -> list[Path]:
    """The derived artifacts of one category folder: every file and instance folder outside ``instances/``,
    except descriptions (``ARTIFACTS.md``) and provenance sidecars; a folder with ``instance.yaml`` counts once."""
    root = Path(category_folder)
    out: list[Path] = []
    for path in sorted(root.iterdir()):
        if path.name == "instances" or path.name in NOT_ARTIFACTS or path.name.endswith(SIDECAR_SUFFIX):
            continue
        if path.is_dir() and not (path / "instance.yaml").is_file():
            out += category_artifacts(path)
        else:
            out.append(path)
    return out
