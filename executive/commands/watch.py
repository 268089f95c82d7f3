"""``regrasp watch``: the live tree of a running executive, from another process or machine.

Subscribes (as a zenoh client of the robot's router) to ``bt/snapshot`` with history, so the
last snapshot arrives at once, and to the executive's liveliness token; draws the tree with
rich, or with ``--once --json F`` writes one snapshot and exits. Read-only: it declares no
publisher and sends no query of its own (its advanced subscriber asks the snapshot cache). On a
secure router (``regrasp sim --secure``) it connects as ``--user monitor --password-file F``,
whose access control allows exactly this.
"""

from __future__ import annotations

import argparse
import json
import queue
import sys
import time
from pathlib import Path
from typing import Any

from core.errors import InvalidInput
from executive.commands.run import DEFAULT_PORT

NAME = "watch"
HELP = "show the live tree of a running executive (read-only, over zenoh)"
_STATUS_STYLE = {"RUNNING": "bold yellow", "SUCCESS": "green", "FAILURE": "bold red", "INVALID": "dim"}


def add_arguments(parser: argparse.ArgumentParser) -> None:
    where = parser.add_mutually_exclusive_group()
    where.add_argument("--port", type=int, default=None,
                       help=f"robot router on tcp/127.0.0.1:PORT (default {DEFAULT_PORT})")
    where.add_argument("--connect", metavar="ENDPOINT", help="the robot's router, e.g. tcp/10.0.0.2:7447")
    parser.add_argument("--once", action="store_true", help="take one snapshot (write it with --json) and exit")
    parser.add_argument("--timeout", type=float, default=10.0, help="wait this long for a snapshot [s] (default 10)")
    from executive.commands.run import add_credential_arguments

    add_credential_arguments(parser, "monitor")


def _endpoint(args: argparse.Namespace) -> str:
    from executive.commands.run import endpoint

    return endpoint(argparse.Namespace(connect=args.connect, port=args.port))


def render(snapshot: dict[str, Any]) -> Any:
    """A rich Tree of the snapshot, with the skill timings and the last failure."""
    from rich.console import Group
    from rich.text import Text
    from rich.tree import Tree

    by_id = {n["id"]: n for n in snapshot["nodes"]}

    def label(n: dict[str, Any]) -> Text:
        text = Text(f"{n['name']} ", style=_STATUS_STYLE.get(n["status"], ""))
        text.append(f"[{n['status']}]", style=_STATUS_STYLE.get(n["status"], ""))
        if n["feedback"]:
            text.append(f"  {n['feedback']}", style="dim")
        return text

    def add(branch: Any, node_id: int) -> None:
        node = branch.add(label(by_id[node_id]))
        for child in by_id[node_id]["children"]:
            add(node, child)

    root = by_id[snapshot["root"]]
    tree = Tree(label(root))
    for child in root["children"]:
        add(tree, child)
    stages = snapshot["blackboard"]["stages"]
    timing = Text("  ".join(f"{k} {v['seconds']:.2f}s x{v['attempts']}" for k, v in stages.items()) or "no stage yet")
    parts: list[Any] = [tree, timing]
    if snapshot.get("failure"):
        f = snapshot["failure"]
        parts.append(Text(f"last failure: {f['cause']} at {f['stage']}: {f['message']}", style="red"))
    return Group(*parts)


def run(args: argparse.Namespace) -> int:
    import zenoh
    import zenoh.ext

    from core.robot_config import load_robot_config
    from drivers.errors import ZenohConfigError
    from drivers.keys import Keys
    from drivers.zconfig import client_config, open_session

    if args.timeout <= 0:
        raise InvalidInput(f"--timeout must be positive, got {args.timeout}")
    keys = Keys(load_robot_config().name)
    snapshots: queue.Queue[dict[str, Any]] = queue.Queue()
    alive = {"executive": False, "seen": False}

    def on_snapshot(sample: zenoh.Sample) -> None:
        try:
            snapshots.put(json.loads(sample.payload.to_bytes()))
        except ValueError:  # a malformed snapshot is skipped, never fatal
            pass

    def on_token(sample: zenoh.Sample) -> None:
        alive["executive"] = sample.kind == zenoh.SampleKind.PUT
        alive["seen"] = alive["seen"] or alive["executive"]

    from executive.commands.run import credentials

    where = _endpoint(args)  # a malformed endpoint is bad input (exit 2)
    creds = credentials(args)  # a missing or malformed password file too
    conf = client_config(where, credentials=creds)
    try:
        session = open_session(conf, f"monitor of {where}")
    except ZenohConfigError as e:  # well-formed but nobody there (or the router refused the user)
        who = f" as {creds.user!r} (or the password is wrong)" if creds else ""
        sys.stderr.write(f"regrasp watch: no robot router reachable at {where}{who}: {str(e).splitlines()[0]}\n")
        return 1
    try:
        sub = zenoh.ext.declare_advanced_subscriber(
            session, keys.bt_snapshot, on_snapshot,
            history=zenoh.ext.HistoryConfig(detect_late_publishers=True, max_samples=1))
        token_sub = session.liveliness().declare_subscriber(keys.alive_executive, on_token, history=True)
        try:
            return _once(args, snapshots) if args.once else _live(args, snapshots, alive)
        finally:
            token_sub.undeclare()
            sub.undeclare()
    finally:
        session.close()


def _once(args: argparse.Namespace, snapshots: queue.Queue[dict[str, Any]]) -> int:
    try:
        snapshot = snapshots.get(timeout=args.timeout)
    except queue.Empty:
        sys.stderr.write(f"regrasp watch: no tree snapshot within {args.timeout} s (is an executive running?)\n")
        return 1
    if args.json:
        Path(args.json).write_text(json.dumps(snapshot, indent=1))
    else:
        from rich.console import Console

        Console().print(render(snapshot))
    return 0


def _live(args: argparse.Namespace, snapshots: queue.Queue[dict[str, Any]], alive: dict[str, bool]) -> int:
    from rich.console import Console
    from rich.live import Live
    from rich.text import Text

    console = Console()
    deadline = time.monotonic() + args.timeout
    last: dict[str, Any] | None = None
    with Live(Text("waiting for a tree snapshot ..."), console=console, refresh_per_second=8) as live:
        while True:
            try:
                last = snapshots.get(timeout=0.25)
                live.update(render(last))
            except queue.Empty:
                pass
            if last is None and time.monotonic() > deadline:
                live.update(Text(f"no tree snapshot within {args.timeout} s", style="red"))
                return 1
            if alive["seen"] and not alive["executive"]:
                live.update(Text("the executive's liveliness token went away", style="bold red")
                            if last is None else _gone(render(last)))
                return 0 if last is not None else 1


def _gone(view: Any) -> Any:
    from rich.console import Group
    from rich.text import Text

    return Group(view, Text("the executive has gone (liveliness token lost)", style="bold red"))
