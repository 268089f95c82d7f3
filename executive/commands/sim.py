"""``regrasp sim``: serve the PyBullet stand-in over zenoh until SIGINT/SIGTERM (DESIGN.md §5, §7)."""

from __future__ import annotations

import argparse
import sys

from drivers.serve import ServeSpec, serve_until_signal
from drivers.server_params import ServerParams
from drivers.zconfig import DEFAULT_PORT, loopback
from skills.errors import InvalidInput

NAME = "sim"
HELP = "serve the PyBullet stand-in (router on tcp/127.0.0.1:PORT) until interrupted"
SIM_BACKEND = "sim.backend:SimBackend"
DEFAULT_INSTANCE = {"spray_bottle": "white", "watering_can": "dark_green"}


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--category", default="spray_bottle", choices=sorted(DEFAULT_INSTANCE),
                        help="object category (default spray_bottle)")
    parser.add_argument("--instance", default=None,
                        help="instance folder or held-out instance name (default white / dark_green)")
    parser.add_argument("--yaw", type=float, default=0.0, help="yaw of the lying object [deg] (default 0)")
    parser.add_argument("--port", type=int, default=DEFAULT_PORT, help=f"loopback port (default {DEFAULT_PORT})")
    parser.add_argument("--listen", default=None, metavar="ENDPOINT",
                        help="listen here instead of loopback, e.g. tcp/0.0.0.0:7447 (reachable from other hosts)")
    parser.add_argument("--gui", action="store_true", help="show the PyBullet window (steps at real time)")
    parser.add_argument("--rtf", type=float, default=None,
                        help="real-time factor while something moves (default: as fast as possible; 1 with --gui)")
    parser.add_argument("--no-shm", action="store_true", help="send images as plain bytes, not shared memory")


def run(args: argparse.Namespace) -> int:
    if not 0 < args.port < 65536:
        raise InvalidInput(f"--port {args.port} outside 1..65535")
    if args.rtf is not None and not args.rtf > 0:
        raise InvalidInput(f"--rtf must be > 0, got {args.rtf}")
    listen = args.listen or loopback(args.port)
    rtf = args.rtf if args.rtf is not None else (1.0 if args.gui else None)
    from sim.world import TIMESTEP_S  # one driver step = one physics substep

    try:
        params = ServerParams(dt_s=TIMESTEP_S, busy_rtf=rtf, shm=not args.no_shm)
    except ValueError as e:
        raise InvalidInput(str(e)) from e
    scene = {"category": args.category, "instance": args.instance or DEFAULT_INSTANCE[args.category],
             "yaw_deg": float(args.yaw), "seed": int(args.seed)}
    spec = ServeSpec(backend=SIM_BACKEND, backend_kwargs={"gui": bool(args.gui), "seed": int(args.seed)},
                     port=args.port, listen=listen, params=params, scene=scene)
    sys.stderr.write(f"regrasp sim: loading {scene['category']} {scene['instance']!r} "
                     f"(yaw {scene['yaw_deg']:g} deg, seed {scene['seed']})\n")
    def announce() -> None:
        sys.stderr.write(f"regrasp sim: serving on {listen}\n")
        sys.stderr.flush()

    serve_until_signal(spec, on_ready=announce)
    sys.stderr.write("regrasp sim: stopped\n")
    return 0
