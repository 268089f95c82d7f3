"""The one exception root of regrasp.

Expected failures (no grasp, infeasible handover) are *values* with a cause; exceptions are
for misuse and bad input. Every room derives its exceptions from :class:`RegraspError`.
"""

from __future__ import annotations

from typing import Any


class RegraspError(Exception):
    """Root of every exception regrasp raises on purpose."""


class InvalidInput(RegraspError):  # noqa: N818 - the CLI's 'bad input' class, named as DESIGN.md says
    """Bad input from a user or the network: a config, a mesh, a flag, a message.

    The CLI turns it into a one-line message on stderr and exit code 2.
    """


class ConfigError(InvalidInput):
    """A configuration file is missing, malformed, or has unknown or missing keys."""


class InstanceError(InvalidInput):
    """An object instance folder cannot be used (missing mesh, malformed YAML, empty/NaN mesh...)."""


def check_mapping(where: str, data: object, required: set[str] | frozenset[str],
                  optional: set[str] | frozenset[str] = frozenset(),
                  error: type[InvalidInput] = ConfigError) -> dict[str, Any]:
    """``data`` as a mapping that has every ``required`` key and no key outside ``required | optional``;
    else ``error`` whose message names ``where`` and the valid keys."""
    if not isinstance(data, dict):
        extra = f" (optional: {sorted(optional)})" if optional else ""
        raise error(f"{where}: expected a mapping with keys {sorted(required)}{extra}")
    unknown = set(data) - set(required) - set(optional)
    if unknown:
        raise error(f"{where}: unknown key(s) {sorted(unknown)}; valid keys: {sorted(set(required) | set(optional))}")
    missing = set(required) - set(data)
    if missing:
        raise error(f"{where}: missing key(s) {sorted(missing)}")
    return data
