"""zenoh session configs from ``config/zenoh/*.json5`` (DESIGN.md §5 topology).

The driver is a router listening on ``tcp/127.0.0.1:<port>``; executives and monitors are clients
connecting to it. Multicast scouting is off, the transport lease is 1 s with 4 keep-alives, and
shared memory is on (used only when both ends share a host). A secure router (``dictionary_file``)
authenticates clients by user and password and applies ``config/zenoh/access_control.json5``
(drivers/access.py); its clients pass :class:`drivers.access.Credentials`.
"""

from __future__ import annotations

import json
import re
from pathlib import Path

import zenoh

from drivers.access import Credentials, access_control_json5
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


def _secure(conf: zenoh.Config, dictionary_file: str, robot: str) -> None:
    """Authenticate clients against ``dictionary_file`` and apply the access control for ``robot``."""
    if not Path(dictionary_file).is_file():
        raise ZenohConfigError(f"credentials file {dictionary_file} does not exist")
    text = access_control_json5(robot)
    try:
        acl = zenoh.Config.from_json5(text).get_json("access_control")
    except Exception as e:  # the json5 parser's message
        raise ZenohConfigError(f"access control config does not parse: {e}") from e
    _set(conf, "transport/auth/usrpwd/dictionary_file", str(Path(dictionary_file).resolve()))
    try:
        conf.insert_json5("access_control", acl)
    except Exception as e:
        raise ZenohConfigError(f"access control config refused by zenoh: {e}") from e


def router_config(endpoint: str, path: Path | None = None, lease_ms: int | None = None,
                  shm: bool = True, dictionary_file: str | None = None, robot: str | None = None) -> zenoh.Config:
    """Router config listening on ``endpoint`` only (e.g. ``loopback(port)``).

    Args:
        dictionary_file: a ``user:password`` file; set, the router admits only those users and
            applies ``config/zenoh/access_control.json5`` for ``robot`` (required with it).
    """
    conf = _load(path or ROUTER_JSON5)
    _set(conf, "mode", "router")
    _set(conf, "listen/endpoints", [_check_endpoint(endpoint)])
    _set(conf, "connect/endpoints", [])
    if dictionary_file is not None:
        if robot is None:
            raise ZenohConfigError("a secure router needs the robot name for its access control")
        _secure(conf, dictionary_file, robot)
    return _loopback_only(conf, shm, lease_ms)


def client_config(endpoint: str, path: Path | None = None, lease_ms: int | None = None,
                  shm: bool = True, credentials: Credentials | None = None) -> zenoh.Config:
    """Client config connecting to the driver's router at ``endpoint`` (as ``credentials``' user if given)."""
    conf = _load(path or CLIENT_JSON5)
    _set(conf, "mode", "client")
    _set(conf, "connect/endpoints", [_check_endpoint(endpoint)])
    _set(conf, "listen/endpoints", [])
    if credentials is not None:
        _set(conf, "transport/auth/usrpwd/user", credentials.user)
        try:
            conf.insert_json5("transport/auth/usrpwd/password", json.dumps(credentials.password))
        except Exception as e:  # never echo the password
            raise ZenohConfigError(f"zenoh refused the password of {credentials.user!r}: {type(e).__name__}") from e
    return _loopback_only(conf, shm, lease_ms)


def open_session(conf: zenoh.Config, what: str) -> zenoh.Session:
    """``zenoh.open`` with zenoh's error re-raised as ours (``what`` names the endpoint for the message)."""
    try:
        return zenoh.open(conf)
    except Exception as e:
        raise ZenohConfigError(f"cannot open zenoh session ({what}): {e}") from e
