"""``regrasp sim``: serve the PyBullet stand-in over zenoh until SIGINT/SIGTERM (DESIGN.md §5, §7).

``--secure`` makes the router admit only the users ``driver``, ``executive`` and ``monitor`` with
their passwords and apply ``config/zenoh/access_control.json5`` (the monitor may only watch).
Without ``--credentials FILE`` fresh random passwords are written under
``runs/zenoh-credentials-<time>/`` (one ``<user>.password`` file per user for ``--password-file``).
"""

from __future__ import annotations

import argparse
import os
import sys
import time
from pathlib import Path

from core.errors import InvalidInput
from core.objects.instance import CATEGORIES
from drivers.serve import ServeSpec, serve_until_signal
from drivers.server_params import ServerParams
from drivers.zconfig import DEFAULT_PORT, loopback

NAME = "sim"
HELP = "serve the PyBullet stand-in (router on tcp/127.0.0.1:PORT) until interrupted"
SIM_BACKEND = "sim.backend:SimBackend"
# the demo's held-out instances: the committed can grasp, placed exactly, is not functional on dark_green
# (`python -m sim.objects.functional_search --category watering_can --check-held-out`), light_green it is


def default_instance(category: str) -> str:
    """The instance shown without ``--instance``: the category's ``demo_instance`` (``category.yaml``)."""
    from core.objects.category import load_category

    return load_category(category).default_instance()


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--category", default="spray_bottle", choices=CATEGORIES,
                        help="object category (default spray_bottle)")
    parser.add_argument("--instance", default=None,
                        help="instance folder, or a test or validation instance name (default white / light_green)")
    parser.add_argument("--yaw", type=float, default=0.0, help="yaw of the lying object [deg] (default 0)")
    parser.add_argument("--port", type=int, default=DEFAULT_PORT, help=f"loopback port (default {DEFAULT_PORT})")
    parser.add_argument("--listen", default=None, metavar="ENDPOINT",
                        help="listen here instead of loopback, e.g. tcp/0.0.0.0:7447 (reachable from other hosts)")
    parser.add_argument("--gui", action="store_true", help="show the PyBullet window (steps at real time)")
    add_clock_argument(parser)
    parser.add_argument("--rtf", type=float, default=None,
                        help="real-time factor while something moves (default: as fast as possible; 1 with --gui)")
    parser.add_argument("--no-shm", action="store_true", help="send images as plain bytes, not shared memory")
    parser.add_argument("--inject", action="extend", nargs="+", default=[], metavar="FAULT",
                        help="inject driver/stand-in faults NAME[@trigger][:probability], seeded by --seed")
    parser.add_argument("--debug-trace", default=None, metavar="FILE",
                        help="debugging only: write the stand-in's ground truth (object pose, contacts) as JSONL")
    parser.add_argument("--debug-trace-images", action="store_true",
                        help="with --debug-trace: a third-person image at each hand command and trajectory start")
    parser.add_argument("--secure", action="store_true",
                        help="admit only known users and apply config/zenoh/access_control.json5")
    parser.add_argument("--credentials", default=None, metavar="FILE",
                        help="with --secure: the lab's user:password file (default: fresh passwords under runs/)")


def add_clock_argument(parser: argparse.ArgumentParser) -> None:
    """``--clock`` of the stand-in (drivers/clock.py), shared by ``sim`` and ``demo``."""
    from drivers.clock import CLOCKS

    parser.add_argument("--clock", choices=CLOCKS, default=None,
                        help="lockstep: robot time advances only while the robot has something to do (the same "
                             "seed gives the same run; the default); realtime: 1x wall clock, as hardware (the "
                             "default with --gui); fast: flat out while something moves, 1x otherwise")


def stand_in_clock(args: argparse.Namespace) -> str:
    """The clock the stand-in runs: ``--clock``, else realtime with a window and lockstep without."""
    from drivers.clock import LOCKSTEP, REALTIME

    return str(args.clock) if args.clock else (REALTIME if args.gui else LOCKSTEP)


def secure_credentials(args: argparse.Namespace) -> str | None:
    """The router's user:password file: the lab's ``--credentials``, freshly generated, or None (open)."""
    from drivers.access import generate_credentials, load_dictionary

    if args.credentials is not None and not args.secure:
        raise InvalidInput("--credentials FILE needs --secure")
    if not args.secure:
        return None
    if args.credentials is not None:
        load_dictionary(args.credentials)  # checked here: a bad file is bad input (exit 2)
        return str(args.credentials)
    folder = Path("runs") / f"zenoh-credentials-{time.strftime('%Y%m%d-%H%M%S')}-{os.getpid()}"
    dictionary = generate_credentials(folder)
    sys.stderr.write(f"regrasp sim: secure router; fresh passwords in {folder}/ (readable by you only): "
                     f"regrasp run --user executive --password-file {folder}/executive.password, "
                     f"regrasp watch --user monitor --password-file {folder}/monitor.password\n")
    return str(dictionary)


def driver_faults(texts: list[str]) -> tuple[str, ...]:
    """The ``--inject`` specs, checked (unknown names and skill faults are bad input)."""
    if not texts:
        return ()
    from executive.faults import FaultSpec

    specs = [FaultSpec.parse(t) for t in texts]
    skill = [s.name for s in specs if s.where == "skill"]
    if skill:
        raise InvalidInput(f"{', '.join(skill)} act in the executive's skills: pass them to regrasp run or demo")
    return tuple(s.text for s in specs)


def run(args: argparse.Namespace) -> int:
    if not 0 < args.port < 65536:
        raise InvalidInput(f"--port {args.port} outside 1..65535")
    if args.rtf is not None and not args.rtf > 0:
        raise InvalidInput(f"--rtf must be > 0, got {args.rtf}")
    listen = args.listen or loopback(args.port)
    rtf = args.rtf if args.rtf is not None else (1.0 if args.gui else None)
    credentials_file = secure_credentials(args)
    from sim.world import TIMESTEP_S  # one driver step = one physics substep

    try:
        params = ServerParams(dt_s=TIMESTEP_S, busy_rtf=rtf, shm=not args.no_shm, credentials_file=credentials_file,
                              clock=stand_in_clock(args))
    except ValueError as e:
        raise InvalidInput(str(e)) from e
    scene = {"category": args.category, "instance": args.instance or default_instance(args.category),
             "yaw_deg": float(args.yaw), "seed": int(args.seed)}
    spec = ServeSpec(backend=SIM_BACKEND, backend_kwargs={"gui": bool(args.gui), "seed": int(args.seed),
                                                             "debug_trace": args.debug_trace,
                                                             "debug_trace_images": bool(args.debug_trace_images)},
                     port=args.port, listen=listen, params=params, scene=scene, faults=driver_faults(args.inject),
                     fault_seed=int(args.seed))
    sys.stderr.write(f"regrasp sim: loading {scene['category']} {scene['instance']!r} "
                     f"(yaw {scene['yaw_deg']:g} deg, seed {scene['seed']}, {params.clock} clock)\n")
    def announce() -> None:
        sys.stderr.write(f"regrasp sim: serving on {listen}\n")
        sys.stderr.flush()

    serve_until_signal(spec, on_ready=announce)
    sys.stderr.write("regrasp sim: stopped\n")
    return 0
