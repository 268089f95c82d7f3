"""The ``regrasp`` command line (DESIGN.md §7).

Every command module in :mod:`executive.commands` provides ``NAME``, ``HELP``,
``add_arguments(parser)`` and ``run(args) -> int``; they are discovered at start-up so
that each command lives in its own file. Every command takes ``--seed`` and ``--json``.

Exit codes: 0 success, 1 task failure, 2 bad input (one line on stderr, no traceback).
"""

from __future__ import annotations

import argparse
import importlib
import os
import pkgutil
import sys
import threading
from collections.abc import Sequence
from types import ModuleType

from core.errors import InvalidInput

EXIT_OK, EXIT_TASK_FAILURE, EXIT_BAD_INPUT = 0, 1, 2


class _Parser(argparse.ArgumentParser):
    """argparse that reports bad flags as one line and exit code 2."""

    def error(self, message: str) -> None:  # type: ignore[override]
        sys.stderr.write(f"regrasp: error: {message}\n")
        raise SystemExit(EXIT_BAD_INPUT)


def _command_modules() -> list[ModuleType]:
    import executive.commands as pkg

    mods = []
    for info in sorted(pkgutil.iter_modules(pkg.__path__), key=lambda i: i.name):
        if not info.name.startswith("_"):
            mods.append(importlib.import_module(f"executive.commands.{info.name}"))
    return mods


def build_parser() -> tuple[argparse.ArgumentParser, dict[str, ModuleType]]:
    parser = _Parser(prog="regrasp", description="Bimanual functional regrasping executive.")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=_Parser)
    commands: dict[str, ModuleType] = {}
    for mod in _command_modules():
        p = sub.add_parser(mod.NAME, help=mod.HELP, description=mod.HELP)
        p.add_argument("--seed", type=int, default=0, help="seed of every random choice (default 0)")
        p.add_argument("--json", metavar="FILE", default=None, help="write the machine-readable result here")
        mod.add_arguments(p)
        commands[mod.NAME] = mod
    return parser, commands


def main(argv: Sequence[str] | None = None) -> int:
    parser, commands = build_parser()
    args = parser.parse_args(argv)
    if args.command is None:
        parser.print_help()
        return EXIT_BAD_INPUT
    try:
        return int(commands[args.command].run(args))
    except InvalidInput as e:
        sys.stderr.write(f"regrasp {args.command}: error: {e}\n")
        return EXIT_BAD_INPUT
    except KeyboardInterrupt:
        sys.stderr.write(f"regrasp {args.command}: interrupted\n")
        return EXIT_TASK_FAILURE


def entry() -> None:
    """The ``regrasp`` command: :func:`main`, then exit with its code. Where a run ended with skill work still
    running in a worker thread (the driver was lost mid-computation; numpy cannot be interrupted), the process
    exits at once instead of waiting for that thread at interpreter shutdown."""
    code = main()
    left = [t for t in threading.enumerate() if t is not threading.main_thread() and t.is_alive() and not t.daemon]
    if left:
        sys.stdout.flush()
        sys.stderr.flush()
        os._exit(code)
    raise SystemExit(code)


if __name__ == "__main__":
    entry()
