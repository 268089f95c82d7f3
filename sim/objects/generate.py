"""Regenerate the committed instance folders of both categories, byte-identically.

Run: ``.venv/bin/python -m sim.objects.generate [--out config/categories]``. Writes
``<out>/<category>/instances/{train,validation,test}/<name>/`` (mesh.obj + instance.yaml) and copies
the canonical instance to ``<out>/<category>/canonical/``, whose instance.yaml records the training
instances it was chosen from (``provenance:``, :mod:`core.objects.provenance`). Seeds are fixed in
:mod:`sim.objects.splits`; the same code gives the same bytes.
"""

from __future__ import annotations

import argparse
import shutil
from pathlib import Path

from core.objects.instance import CATEGORIES, write_instance
from core.objects.provenance import Provenance
from core.objects.splits import SPLITS
from sim.objects.splits import GENERATORS, SplitEntry, build_splits, canonical_candidates, canonical_name, seed_of

DEFAULT_OUT = Path(__file__).resolve().parents[2] / "config" / "categories"


COMMAND = "python -m sim.objects.generate"


def write_entry(entry: SplitEntry, folder: Path, split: str | None = None,
                provenance: Provenance | None = None) -> Path:
    """Build the instance of ``entry`` and write its folder (mesh.obj + instance.yaml)."""
    gen = GENERATORS[entry.category]
    obj = gen.build(entry.params)
    extra = {"provenance": provenance.as_dict()} if provenance is not None else {}
    return write_instance(
        folder, obj.mesh, entry.category, obj.mass_kg, obj.functional_point, obj.functional_axis,
        name=entry.name, color_rgba=[float(c) for c in entry.color_rgba], split=split or entry.split,
        params=entry.params.as_dict(),
        source=f"{COMMAND} (sim.objects.{gen.__name__.split('.')[-1]}, splits seeds fixed)", **extra,
    )


def canonical_provenance(category: str, entries: list[SplitEntry]) -> Provenance:
    """The canonical copy is chosen from the training instances (``canonical_candidates``) by their parameters."""
    return Provenance(COMMAND, seed_of("train", category),
                      tuple(sorted(f"train/{e.name}" for e in canonical_candidates(category, entries))))


def generate_category(category: str, out: Path) -> list[Path]:
    """Write every instance and the canonical copy of ``category`` under ``out``; returns the folders."""
    root = out / category
    entries = build_splits(category)
    for split in SPLITS:
        shutil.rmtree(root / "instances" / split, ignore_errors=True)
    folders = [write_entry(e, root / "instances" / e.split / e.name) for e in entries]
    canonical = canonical_name(category, entries)
    shutil.rmtree(root / "canonical", ignore_errors=True)
    entry = next(e for e in entries if e.name == canonical)
    folders.append(write_entry(entry, root / "canonical", split="canonical",
                               provenance=canonical_provenance(category, entries)))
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
