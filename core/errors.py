"""The one exception root of regrasp.

Expected failures (no grasp, infeasible handover) are *values* with a cause; exceptions are
for misuse and bad input. Every room derives its exceptions from :class:`RegraspError`.
"""

from __future__ import annotations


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
