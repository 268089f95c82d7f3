"""Render the training, validation and test sets as one PNG grid (matplotlib, offscreen).

Run: ``.venv/bin/python -m sim.objects.render_grid [--out docs/objects.png]``. One row block per
category and split; each cell is the instance mesh in its colour, seen from the front-left,
with the functional point drawn as a red dot.
"""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import Any

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from mpl_toolkits.mplot3d.art3d import Poly3DCollection  # noqa: E402

from core.objects.instance import CATEGORIES, Instance, load_instance  # noqa: E402
from core.objects.splits import SPLITS  # noqa: E402

ROOT = Path(__file__).resolve().parents[2]
COLUMNS = 8


def _instances(category_root: Path, split: str) -> list[Instance]:
    folders = sorted(p for p in (category_root / "instances" / split).iterdir() if p.is_dir())
    return [load_instance(f) for f in folders]


def _draw(ax: Any, inst: Instance, span_m: float) -> None:  # ax: mpl_toolkits Axes3D
    mesh = inst.load_mesh()
    light = np.array([0.3, -0.5, 0.8]) / np.linalg.norm([0.3, -0.5, 0.8])
    shade = 0.45 + 0.55 * np.clip(mesh.face_normals @ light, 0.0, 1.0)
    colours = np.clip(np.asarray(inst.color_rgba[:3])[None, :] * shade[:, None], 0.0, 1.0)
    poly = Poly3DCollection(mesh.triangles, facecolors=colours, edgecolors="none")
    ax.add_collection3d(poly)
    c = np.array([0.0, 0.0, span_m / 2.0])
    for setter, lo, hi in ((ax.set_xlim, c[0] - span_m / 2, c[0] + span_m / 2),
                           (ax.set_ylim, -span_m / 2, span_m / 2), (ax.set_zlim, 0.0, span_m)):
        setter(lo, hi)
    ax.set_box_aspect((1, 1, 1), zoom=1.5)
    p = inst.functional_point
    ax.scatter([p[0]], [p[1]], [p[2]], color="red", s=8, depthshade=False)
    ax.view_init(elev=15, azim=-60)
    ax.set_axis_off()
    ax.set_title(f"{inst.name}\n{mesh.extents[2] * 100:.0f} cm", fontsize=7)


def render(out: Path) -> Path:
    """Draw every committed instance of both categories into ``out`` (PNG); returns the path."""
    blocks: list[tuple[str, list[Instance]]] = []
    for category in CATEGORIES:
        root = ROOT / "config" / "categories" / category
        for split in SPLITS:
            blocks.append((f"{category} / {split}", _instances(root, split)))
    rows = sum(-(-len(b) // COLUMNS) for _, b in blocks)
    fig = plt.figure(figsize=(COLUMNS * 1.4, rows * 1.75 + 0.3 * len(blocks)))
    grid = fig.add_gridspec(rows, COLUMNS, hspace=0.5, wspace=0.0)
    row = 0
    for label, insts in blocks:
        for k, inst in enumerate(insts):
            ax = fig.add_subplot(grid[row + k // COLUMNS, k % COLUMNS], projection="3d")
            _draw(ax, inst, float(max(inst.load_mesh().extents)))
            if k == 0:
                ax.text2D(-0.3, 1.25, label, transform=ax.transAxes, fontsize=9, weight="bold")
        row += -(-len(insts) // COLUMNS)
    out.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(out, dpi=110, bbox_inches="tight")
    plt.close(fig)
    return out


def main(argv: list[str] | None = None) -> int:
    """Command-line entry."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=ROOT / "docs" / "objects.png")
    print(f"wrote {render(parser.parse_args(argv).out)}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
