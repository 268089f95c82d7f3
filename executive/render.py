"""Draw a py_trees tree as a PNG/SVG picture with matplotlib (no graphviz needed)."""

from __future__ import annotations

from pathlib import Path

import py_trees

from trees.idioms import Guard, RetryOnCause

_STYLE = {
    "Sequence": ("#ffb86c", "→"),
    "Selector": ("#8be9fd", "?"),
    "RetryOnCause": ("#bd93f9", "↻"),
    "Guard": ("#ff5555", "!"),
    "Leaf": ("#50fa7b", ""),
}


def _kind(node: py_trees.behaviour.Behaviour) -> str:
    if isinstance(node, RetryOnCause):
        return "RetryOnCause"
    if isinstance(node, Guard):
        return "Guard"
    if isinstance(node, py_trees.composites.Sequence):
        return "Sequence"
    if isinstance(node, py_trees.composites.Selector):
        return "Selector"
    return "Leaf"


def _label(node: py_trees.behaviour.Behaviour) -> str:
    kind = _kind(node)
    symbol = _STYLE[kind][1]
    text = f"{symbol} {node.name}".strip()
    if isinstance(node, RetryOnCause):
        causes = "\n".join(sorted(node.causes))
        text += f" (x{node.max_attempts})\n{causes}"
    return text


def render_tree(root: py_trees.behaviour.Behaviour, path: str | Path) -> Path:
    """Write a picture of ``root`` to ``path`` (format from the suffix: .png, .svg, .pdf)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    positions: dict[int, tuple[float, float]] = {}
    next_x = [0.0]

    def layout(node: py_trees.behaviour.Behaviour, depth: int) -> float:
        if not node.children:
            x = next_x[0]
            next_x[0] += 1.0
        else:
            xs = [layout(child, depth + 1) for child in node.children]
            x = (min(xs) + max(xs)) / 2.0
        positions[id(node)] = (x, -float(depth))
        return x

    layout(root, 0)
    nodes = list(root.iterate())
    depth = max(-y for _, y in positions.values()) + 1
    fig, ax = plt.subplots(figsize=(max(8.0, 1.7 * next_x[0]), 1.6 * depth + 1))
    for node in nodes:
        x, y = positions[id(node)]
        for child in node.children:
            cx, cy = positions[id(child)]
            ax.plot([x, cx], [y - 0.15, cy + 0.15], color="#666666", lw=1, zorder=1)
    for node in nodes:
        x, y = positions[id(node)]
        color = _STYLE[_kind(node)][0]
        ax.text(x, y, _label(node), ha="center", va="center", fontsize=7, zorder=2,
                bbox={"boxstyle": "round,pad=0.3", "fc": color, "ec": "#333333"})
    ax.set_xlim(-0.8, next_x[0] - 0.2)
    ax.set_ylim(-depth + 0.4, 0.6)
    ax.axis("off")
    fig.tight_layout()
    out = Path(path)
    out.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(out, dpi=110)
    plt.close(fig)
    return out
