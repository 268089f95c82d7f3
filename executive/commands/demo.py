"""``regrasp demo``: start the stand-in in a child process on loopback and regrasp over zenoh."""

from __future__ import annotations

import argparse
import signal
import socket
import subprocess
import sys
import time
from pathlib import Path

from core.errors import InvalidInput
from executive.commands.run import add_run_arguments, check_common, finish, make_injector
from executive.commands.sim import add_clock_argument, default_instance, stand_in_clock

NAME = "demo"
HELP = "regrasp a held-out object in the PyBullet stand-in (a child process) over zenoh"


def add_arguments(parser: argparse.ArgumentParser) -> None:
    add_run_arguments(parser)
    parser.add_argument("--instance", default=None,
                        help="instance folder, or a test or validation instance name (default: white / light_green)")
    parser.add_argument("--yaw", type=float, default=0.0, help="yaw of the lying object [deg] (default 0)")
    parser.add_argument("--gui", action="store_true", help="show the PyBullet window")
    add_clock_argument(parser)
    parser.add_argument("--debug-trace", default=None, metavar="FILE",
                        help="debugging only: the stand-in writes its ground truth (object pose, contacts) as JSONL")
    parser.add_argument("--debug-trace-images", action="store_true",
                        help="with --debug-trace: a third-person image at each hand command and trajectory start")


def free_port() -> int:
    """A free TCP port on loopback (the OS picks it)."""
    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as s:
        s.bind(("127.0.0.1", 0))
        return int(s.getsockname()[1])


def start_stand_in(category: str, instance: str, yaw_deg: float, seed: int, port: int, gui: bool,
                   extra: list[str] | None = None) -> subprocess.Popen[bytes]:
    """Start ``regrasp sim`` in a child process (its own interpreter: never a fork)."""
    cmd = [sys.executable, "-m", "executive.cli", "sim", "--category", category, "--instance", instance,
           "--yaw", str(yaw_deg), "--seed", str(seed), "--port", str(port), *(extra or [])]
    if gui:
        cmd.append("--gui")
    return subprocess.Popen(cmd, cwd=Path(__file__).resolve().parents[2])


def wait_listening(proc: subprocess.Popen[bytes], port: int, timeout_s: float) -> int | None:
    """Wait until the stand-in's router accepts TCP on ``port``; its exit code if it died first."""
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        code = proc.poll()
        if code is not None:
            return code
        try:
            with socket.create_connection(("127.0.0.1", port), timeout=0.2):
                return None
        except OSError:
            time.sleep(0.1)
    return None


def stop_stand_in(proc: subprocess.Popen[bytes]) -> None:
    if proc.poll() is None:
        proc.send_signal(signal.SIGCONT)  # a frozen stand-in (injected driver_freeze) must run to stop
        proc.terminate()
        try:
            proc.wait(timeout=10)
        except subprocess.TimeoutExpired:
            proc.kill()
            proc.wait()


def run(args: argparse.Namespace) -> int:
    from executive.session import RunOptions, run_task

    check_common(args)
    instance = args.instance or default_instance(args.category)
    if args.instance and ("/" in args.instance or Path(args.instance).exists()) and not Path(args.instance).is_dir():
        raise InvalidInput(f"--instance {args.instance!r}: no such folder")
    injector = make_injector(args)
    port = free_port()
    sim_faults = injector.sim_args() if injector is not None else []
    sim_faults += ["--clock", stand_in_clock(args)]
    if args.debug_trace:
        sim_faults += ["--debug-trace", str(Path(args.debug_trace).resolve())]
        if args.debug_trace_images:
            sim_faults.append("--debug-trace-images")
    proc = start_stand_in(args.category, instance, args.yaw, args.seed, port, args.gui, sim_faults)
    try:
        code = wait_listening(proc, port, timeout_s=120.0)
        if code is not None:
            if code == 2:
                raise InvalidInput("the stand-in rejected its input (see its message above)")
            sys.stderr.write(f"regrasp demo: the stand-in exited with code {code} before serving\n")
            return 1
        options = RunOptions(connect=f"tcp/127.0.0.1:{port}", category=args.category, seed=args.seed,
                             record_dir=args.record_dir or None, quiet=args.quiet, injector=injector)
        result = run_task(options)
    finally:
        stop_stand_in(proc)
    return finish(args, result)
