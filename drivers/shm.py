"""zenoh shared memory for large payloads (images) when both ends share a host.

zenoh sends an SHM buffer by reference to a local peer with SHM enabled and copies it into the
message otherwise, so the sender need not know where the receiver runs. If the SHM API is not
available (platform, build), :class:`ShmPool` degrades to plain bytes.
"""

from __future__ import annotations

import logging

import zenoh

log = logging.getLogger(__name__)


class ShmPool:
    """A zenoh SHM provider; :meth:`wrap` returns an SHM buffer holding ``data`` or ``data`` itself."""

    def __init__(self, pool_bytes: int, enabled: bool = True) -> None:
        self._provider = None
        self.reason = "disabled"
        if enabled:
            try:
                self._provider = zenoh.shm.ShmProvider.default_backend(pool_bytes)
                self.reason = ""
            except Exception as e:  # no POSIX shm, sandbox, unstable API missing
                self.reason = f"zenoh shared memory unavailable: {e}"
                log.warning(self.reason)

    @property
    def available(self) -> bool:
        return self._provider is not None

    def wrap(self, data: bytes) -> bytes | zenoh.shm.ZShmMut:
        """``data`` copied into shared memory, or ``data`` unchanged when SHM is off or full."""
        if self._provider is None:
            return data
        try:
            policy = zenoh.shm.GarbageCollect(zenoh.shm.Defragment())
            buf = self._provider.alloc(len(data), policy)
        except Exception as e:  # pool exhausted by receivers still holding frames
            log.debug("shm alloc of %d bytes failed (%s); sending bytes", len(data), e)
            return data
        buf[:] = data
        return buf
