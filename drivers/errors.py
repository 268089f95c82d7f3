"""Exceptions of the driver room; every one derives from :class:`DriverError`.

zenoh and rosbags errors are re-raised as these at the boundary (``raise ... from e``).
"""

from __future__ import annotations

from core.errors import InvalidInput, RegraspError

ESTOP_PREFIX = "e-stop active"  # the driver's reply_err reasons of e-stop refusals start with this


class DriverError(RegraspError):
    """Root of every error the driver room raises on purpose."""


class DriverLost(DriverError):  # noqa: N818 - names fixed by the protocol brief
    """The driver's liveliness token disappeared, or a query got no reply at all."""


class DriverTimeout(DriverError):  # noqa: N818 - names fixed by the protocol brief
    """The driver is alive but did not answer within the allowed time."""


class GoalRejected(DriverError):  # noqa: N818 - names fixed by the protocol brief
    """The driver refused a goal or command; ``reason`` says why (one line)."""

    def __init__(self, reason: str) -> None:
        super().__init__(reason)
        self.reason = reason


class EStopActive(DriverError):  # noqa: N818 - names fixed by the protocol brief
    """The emergency stop is engaged: motion is refused until ``reset``."""


class DecodeError(DriverError, InvalidInput):
    """A payload on the wire is not the message its key promises (malformed CDR or JSON)."""


class ZenohConfigError(DriverError, InvalidInput):
    """A zenoh json5 config file or endpoint is unusable."""
