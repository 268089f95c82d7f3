"""zenoh session configs from ``config/zenoh/*.json5`` (DESIGN.md §5 topology).

The driver is a router listening on ``tcp/127.0.0.1:<port>``; executives and monitors are clients
connecting to it. Multicast scouting is off, the transport lease is 1 s with 4 keep-alives, and
shared memory is on (used only when both ends share a host).
"""

from __future__ import annotations

import json
import re
from pathlib import Path

import zenoh

from drivers.errors import ZenohConfigError

ZENOH_DIR = Path(__file__).resolve().parents[1] / "config" / "zenoh"
ROUTER_JSON5 = ZENOH_DIR / "router.json5"
CLIENT_JSON5 = ZENOH_DIR / "client.json5"
DEFAULT_PORT = 7447
_ENDPOINT = re.compile(r"^(tcp|udp|tls|quic|unixsock-stream|ws)/\S+$")


def loopback(port: int) -> str:
    """The loopback TCP endpoint of ``port``."""
    if not 0 < int(port) < 65536:
        raise ZenohConfigError(f"port {port} outside 1..65535")
    return f"tcp/127.0.0.1:{int(port)}"


def _check_endpoint(endpoint: str) -> str:
    if not _ENDPOINT.match(endpoint):
        raise ZenohConfigError(f"endpoint {endpoint!r} is not a zenoh locator such as tcp/127.0.0.1:7447")
    return endpoint


def _load(path: Path) -> zenoh.Config:
    try:
        return zenoh.Config.from_file(str(path))
    except Exception as e:  # zenoh raises ZError with the json5 parser's message
        raise ZenohConfigError(f"cannot load zenoh config {path}: {e}") from e


def _set(conf: zenoh.Config, key: str, value: object) -> None:
    try:
        conf.insert_json5(key, json.dumps(value))
    except Exception as e:
        raise ZenohConfigError(f"zenoh config {key} = {value!r} refused: {e}") from e


def _set_lease(conf: zenoh.Config, lease_ms: int | None) -> None:
    if lease_ms is not None:
        if lease_ms < 100:
            raise ZenohConfigError(f"lease {lease_ms} ms is shorter than 100 ms")
        _set(conf, "transport/link/tx/lease", int(lease_ms))


def _loopback_only(conf: zenoh.Config, shm: bool, lease_ms: int | None) -> zenoh.Config:
    """Settings every regrasp session shares: no scouting, the SHM switch, the lease."""
    _set(conf, "scouting/multicast/enabled", False)
    _set(conf, "scouting/gossip/enabled", False)
    _set(conf, "transport/shared_memory/enabled", bool(shm))
    _set_lease(conf, lease_ms)
    return conf


def router_config(endpoint: str, path: Path | None = None, lease_ms: int | None = None,
                  shm: bool = True) -> zenoh.Config:
    """Router config listening on ``endpoint`` only (e.g. ``loopback(port)``)."""
    conf = _load(path or ROUTER_JSON5)
    _set(conf, "mode", "router")
    _set(conf, "listen/endpoints", [_check_endpoint(endpoint)])
    _set(conf, "connect/endpoints", [])
    return _loopback_only(conf, shm, lease_ms)


def client_config(endpoint: str, path: Path | None = None, lease_ms: int | None = None,
                  shm: bool = True) -> zenoh.Config:
    """Client config connecting to the driver's router at ``endpoint``."""
    conf = _load(path or CLIENT_JSON5)
    _set(conf, "mode", "client")
    _set(conf, "connect/endpoints", [_check_endpoint(endpoint)])
    _set(conf, "listen/endpoints", [])
    return _loopback_only(conf, shm, lease_ms)


def open_session(conf: zenoh.Config, what: str) -> zenoh.Session:
    """``zenoh.open`` with zenoh's error re-raised as ours (``what`` names the endpoint for the message)."""
    try:
        return zenoh.open(conf)
    except Exception as e:
        raise ZenohConfigError(f"cannot open zenoh session ({what}): {e}") from e
