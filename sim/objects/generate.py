"""Regenerate the committed instance folders of both categories, byte-identically.

Run: ``.venv/bin/python -m sim.objects.generate [--out config/categories]``. Writes
``<out>/<category>/instances/{train,test}/<name>/`` (mesh.obj + instance.yaml) and copies the
canonical instance to ``<out>/<category>/canonical/``. Seeds are fixed in
:mod:`sim.objects.splits`; the same code gives the same bytes.
"""

from __future__ import annotations

import argparse
import shutil
from pathlib import Path

from sim.objects.splits import GENERATORS, SplitEntry, build_splits, canonical_name
from skills.objects.instance import CATEGORIES, write_instance

DEFAULT_OUT = Path(__file__).resolve().parents[2] / "config" / "categories"


def write_entry(entry: SplitEntry, folder: Path, split: str | None = None) -> Path:
    """Build the instance of ``entry`` and write its folder (mesh.obj + instance.yaml)."""
    gen = GENERATORS[entry.category]
    obj = gen.build(entry.params)
    return write_instance(
        folder, obj.mesh, entry.category, obj.mass_kg, obj.functional_point, obj.functional_axis,
        name=entry.name, color_rgba=[float(c) for c in entry.color_rgba], split=split or entry.split,
        params=entry.params.as_dict(),
        source=f"python -m sim.objects.generate (sim.objects.{gen.__name__.split('.')[-1]}, splits seeds fixed)",
    )


def generate_category(category: str, out: Path) -> list[Path]:
    """Write every instance and the canonical copy of ``category`` under ``out``; returns the folders."""
    root = out / category
    entries = build_splits(category)
    for split in ("train", "test"):
        shutil.rmtree(root / "instances" / split, ignore_errors=True)
    folders = [write_entry(e, root / "instances" / e.split / e.name) for e in entries]
    canonical = canonical_name(category, entries)
    shutil.rmtree(root / "canonical", ignore_errors=True)
    entry = next(e for e in entries if e.name == canonical)
    folders.append(write_entry(entry, root / "canonical", split="canonical"))
    return folders


def main(argv: list[str] | None = None) -> int:
    """Command-line entry: regenerate both categories."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=DEFAULT_OUT, help="categories folder (default config/categories)")
    args = parser.parse_args(argv)
    for category in CATEGORIES:
        folders = generate_category(category, args.out)
        print(f"{category}: wrote {len(folders)} folders under {args.out / category}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
