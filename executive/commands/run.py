"""``regrasp run``: run a task tree against whatever driver is live (hardware or ``regrasp sim``)."""

from __future__ import annotations

import argparse
import json
from pathlib import Path
from typing import Any

from core.errors import InvalidInput
from core.objects.instance import CATEGORIES

NAME = "run"
HELP = "run a task tree against a live driver over zenoh"
DEFAULT_PORT = 7447


def add_run_arguments(parser: argparse.ArgumentParser) -> None:
    """Flags shared by ``run`` and ``demo``."""
    parser.add_argument("--tree", default="regrasp", help="task tree to run (default regrasp)")
    parser.add_argument("--category", default="spray_bottle", help=f"object category ({', '.join(CATEGORIES)})")
    parser.add_argument("--inject", action="extend", nargs="+", default=[], metavar="FAULT",
                        help="inject faults NAME[@stage][:probability] (several, or the flag repeated)")
    parser.add_argument("--record-dir", default="runs", help="parent folder of the run record ('' for none)")
    parser.add_argument("--quiet", action="store_true", help="no progress on the terminal")


def add_arguments(parser: argparse.ArgumentParser) -> None:
    add_run_arguments(parser)
    where = parser.add_mutually_exclusive_group()
    where.add_argument("--port", type=int, default=None, help=f"driver on tcp/127.0.0.1:PORT (default {DEFAULT_PORT})")
    where.add_argument("--connect", metavar="ENDPOINT", help="driver's zenoh endpoint, e.g. tcp/10.0.0.2:7447")
    add_credential_arguments(parser, "executive")


def add_credential_arguments(parser: argparse.ArgumentParser, user: str) -> None:
    """``--user`` / ``--password-file`` for a secure router (``regrasp sim --secure``)."""
    parser.add_argument("--user", default=None, help=f"zenoh user on a secure router (e.g. {user})")
    parser.add_argument("--password-file", default=None, metavar="FILE",
                        help="file holding the user's password on one line (with --user)")


def credentials(args: argparse.Namespace) -> Any:
    """The ``--user``/``--password-file`` pair as drivers.access.Credentials, or None (bad files: exit 2)."""
    from drivers.access import credentials_from_files

    return credentials_from_files(getattr(args, "user", None), getattr(args, "password_file", None))


def check_common(args: argparse.Namespace) -> None:
    if args.category not in CATEGORIES:
        raise InvalidInput(f"unknown category {args.category!r}; valid categories: {', '.join(CATEGORIES)}")
    if args.tree != "regrasp":
        raise InvalidInput(f"unknown tree {args.tree!r}; valid trees: regrasp")


def make_injector(args: argparse.Namespace) -> Any:
    if not args.inject:
        return None
    from executive.faults import FaultInjector

    return FaultInjector.from_specs(args.inject, seed=args.seed)


def endpoint(args: argparse.Namespace) -> str:
    if args.connect:
        if not args.connect.startswith(("tcp/", "udp/", "tls/", "quic/", "unixsock-stream/")):
            raise InvalidInput(f"--connect ENDPOINT must look like tcp/HOST:PORT, got {args.connect!r}")
        return str(args.connect)
    port = DEFAULT_PORT if args.port is None else args.port
    if not 0 < port < 65536:
        raise InvalidInput(f"--port must be in 1..65535, got {port}")
    return f"tcp/127.0.0.1:{port}"


def finish(args: argparse.Namespace, result: dict[str, Any]) -> int:
    if args.json:
        Path(args.json).write_text(json.dumps(result, indent=1))
    return 0 if result["outcome"] == "success" else 1


def run(args: argparse.Namespace) -> int:
    from executive.session import RunOptions, run_task

    check_common(args)
    injector = make_injector(args)
    if injector is not None and injector.driver_specs():  # they act in the driver process, not here
        raise InvalidInput(f"{', '.join(injector.driver_specs())} act in the driver: pass them to the driver "
                           "(regrasp sim --inject ...) or use regrasp demo")
    options = RunOptions(connect=endpoint(args), category=args.category, tree=args.tree, seed=args.seed,
                         record_dir=args.record_dir or None, quiet=args.quiet, injector=injector,
                         credentials=credentials(args))
    return finish(args, run_task(options))
