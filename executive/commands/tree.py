"""``regrasp tree``: print the task tree, or draw it (``--render FILE``) — offline, no robot."""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import py_trees

from core.errors import InvalidInput
from executive.config import load_tree_config

NAME = "tree"
HELP = "show the task tree (offline): as text, or as a picture with --render FILE"
TREES = ("regrasp",)


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--tree", default="regrasp", help=f"task tree ({', '.join(TREES)})")
    parser.add_argument("--render", metavar="FILE", help="write a picture of the tree (.png/.svg/.pdf)")


def run(args: argparse.Namespace) -> int:
    if args.tree not in TREES:
        raise InvalidInput(f"unknown tree {args.tree!r}; valid trees: {', '.join(TREES)}")
    from trees.regrasp import create_regrasp_tree

    root = create_regrasp_tree(load_tree_config(tree=args.tree))
    print(py_trees.display.unicode_tree(root))
    if args.render:
        suffix = Path(args.render).suffix.lower()
        if suffix not in (".png", ".svg", ".pdf"):
            raise InvalidInput(f"--render FILE must end in .png, .svg or .pdf, got {args.render!r}")
        from executive.render import render_tree

        print(f"wrote {render_tree(root, args.render)}")
    if args.json:
        nodes = [{"name": n.name, "type": type(n).__name__, "children": [c.name for c in n.children]}
                 for n in root.iterate()]
        Path(args.json).write_text(json.dumps({"tree": args.tree, "nodes": nodes}, indent=1))
    return 0
