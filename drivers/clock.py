"""The stand-in's clocks (DESIGN.md §5): how robot time relates to wall time.

- ``lockstep``: robot time advances only while the robot has something to do (a trajectory, a hand
  command, a bounded settle of the scene after it) and stands still while the executive computes, the
  way a synchronous simulator steps; with deterministic budgets the same seed gives the same run.
- ``realtime``: robot time follows the wall clock (1x), as on hardware.
- ``fast``: the robot steps as fast as it can while something moves and at 1x wall clock otherwise.

Hardware always runs ``realtime``. The driver says which clock it runs in ``safety/state``.
"""

from __future__ import annotations

LOCKSTEP, REALTIME, FAST = "lockstep", "realtime", "fast"
CLOCKS = (LOCKSTEP, REALTIME, FAST)


def check_clock(name: str) -> str:
    """``name`` if it is a clock, else ValueError with the valid ones."""
    if name not in CLOCKS:
        raise ValueError(f"unknown clock {name!r}; valid: {', '.join(CLOCKS)}")
    return name
