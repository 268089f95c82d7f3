"""``regrasp bench <name>``: dispatch to ``executive/bench/<name>.py`` (DESIGN.md §8).

Each benchmark module provides ``HELP`` (optional), ``add_arguments(parser)`` and
``run(args) -> int``; modules are discovered, so a new benchmark is one new file.
"""

from __future__ import annotations

import argparse
import importlib
import pkgutil
from types import ModuleType

from core.errors import InvalidInput

NAME = "bench"
HELP = "run a benchmark (`regrasp bench --help` lists them)"


def bench_modules() -> dict[str, ModuleType]:
    """name -> module of every ``executive/bench/<name>.py`` (names starting with ``_`` skipped)."""
    import executive.bench as pkg

    out = {}
    for info in sorted(pkgutil.iter_modules(pkg.__path__), key=lambda i: i.name):
        if not info.name.startswith("_"):
            out[info.name] = importlib.import_module(f"executive.bench.{info.name}")
    return out


def add_arguments(parser: argparse.ArgumentParser) -> None:
    sub = parser.add_subparsers(dest="bench", metavar="NAME", parser_class=type(parser))
    for name, mod in bench_modules().items():
        help_text = getattr(mod, "HELP", f"the {name} benchmark")
        p = sub.add_parser(name, help=help_text, description=help_text)
        # repeat the common flags so `regrasp bench NAME --json F` works as well as before NAME
        p.add_argument("--seed", type=int, default=argparse.SUPPRESS, help="seed of every random choice")
        p.add_argument("--json", metavar="FILE", default=argparse.SUPPRESS, help="write the result here")
        mod.add_arguments(p)


def run(args: argparse.Namespace) -> int:
    mods = bench_modules()
    if getattr(args, "bench", None) is None:
        raise InvalidInput(f"bench needs a benchmark name; valid: {', '.join(mods)}")
    return int(mods[args.bench].run(args))
