"""Seeded faults that act inside the driver process (the stand-in's and the driver's own).

:class:`DriverFaults` is built from spec strings ``NAME[@trigger][:probability]`` and a seed; the
:class:`drivers.server.DriverServer` asks it at its trigger points. Each call of :meth:`DriverFaults.fire`
counts one event of that trigger and returns the faults that fire now. A spec without a probability
fires once, at an event drawn (seeded) from the first few events of its trigger (``slow_driver``:
at every event); with a probability ``p`` it fires at each event with probability ``p``. Every spec
has its own generator seeded from ``(seed, spec index)``, so the same seed fires the same faults at the
same trigger counts whatever the other specs do.

Trigger points (what the server counts):

- ``capture``: a capture query.
- ``goal``: an accepted motion goal; goal faults act at a seeded fraction of its duration (robot time).
- ``hand``: a hand command.
- ``result``: a motion result reply.
- ``grasp``: a left-hand command that closes the gripper.
- ``lift``: the first left-arm goal after the gripper closed.
- ``reply``: every query the driver handles (``slow_driver``).

``driver_crash`` and ``driver_freeze`` act on the whole process (``os._exit``, ``SIGSTOP``): serve in a
child process (:class:`drivers.serve.ServerProcess`) when injecting them. The complete list of faults,
skill faults included, with the causes the tree answers them with, is ``executive.faults.REGISTRY``.
"""

from __future__ import annotations

import json
import logging
import os
import signal
import threading
import time
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from core.errors import InvalidInput

log = logging.getLogger(__name__)

CRASH_EXIT_CODE = 86  # the exit code of an injected driver_crash
SLOW_DELAY_S = (0.2, 0.5)  # slow_driver: each query is handled this much later [s, wall]
GOAL_FRACTION = {"grasp_slip": (0.1, 0.3)}  # goal faults act in this part of the goal's duration
GOAL_FRACTION_DEFAULT = (0.2, 0.8)
TRIGGERS = ("capture", "goal", "hand", "result", "grasp", "lift", "reply")


@dataclass(frozen=True)
class DriverFaultKind:
    """One kind of driver-side fault.

    Attributes:
        where: ``driver`` (any robot driver could do it) or ``stand-in`` (the simulated world does it).
        triggers: trigger points it may act at; the first is the default.
        windows: per trigger, a spec without a probability fires at a seeded event in 1..window of it.
        repeat: a spec without a probability fires at every event instead.
        description: what happens, one line.
    """

    where: str
    triggers: tuple[str, ...]
    windows: tuple[int, ...]
    repeat: bool
    description: str


DRIVER_FAULTS: dict[str, DriverFaultKind] = {
    "camera_dropout": DriverFaultKind("stand-in", ("capture",), (2,), False,
                                      "a capture's depth image is all NaN (the sensor returned nothing)"),
    "object_displaced_on_grasp": DriverFaultKind("stand-in", ("grasp",), (1,), False,
                                                 "the object is pushed a few cm as the left gripper closes"),
    "grasp_slip": DriverFaultKind("stand-in", ("lift",), (1,), False,
                                  "the left fingers give way during the lift and the object slips out"),
    "motion_blocked": DriverFaultKind("driver", ("goal",), (3,), False, "a goal aborts mid-way (error 'blocked')"),
    "driver_crash": DriverFaultKind("driver", ("goal", "capture", "hand"), (3, 2, 3), False,
                                    "the driver process exits"),
    "driver_freeze": DriverFaultKind("driver", ("goal", "capture", "hand"), (3, 2, 3), False,
                                     "the driver process stops: no steps, no replies, its zenoh lease lapses"),
    "estop": DriverFaultKind("driver", ("goal",), (3,), False, "the e-stop engages mid-goal"),
    "slow_driver": DriverFaultKind("driver", ("reply",), (1,), True,
                                   f"every query is handled {SLOW_DELAY_S[0]}-{SLOW_DELAY_S[1]} s late"),
    "malformed_reply": DriverFaultKind("driver", ("capture", "goal", "result", "hand"), (2, 3, 3, 3), False,
                                       "one reply payload is garbage bytes"),
}


def split_spec(text: str) -> tuple[str, str, float | None]:
    """``NAME[@stage][:probability]`` -> (name, stage or '', probability or None).

    Raises:
        InvalidInput: the probability is not a number in [0, 1].
    """
    head, sep, probability_text = text.strip().partition(":")
    name, _, stage = head.partition("@")
    if not sep:
        return name, stage, None
    try:
        probability = float(probability_text)
    except ValueError as e:
        raise InvalidInput(f"fault {text!r}: probability must be a number in [0, 1]") from e
    if not 0.0 <= probability <= 1.0:
        raise InvalidInput(f"fault {text!r}: probability must be in [0, 1], got {probability}")
    return name, stage, probability


@dataclass(frozen=True)
class Fired:
    """One firing: the fault, its trigger, the trigger's event number, and seeded draws for its action.

    ``u`` is uniform in [0, 1) (the fraction of a goal's duration, the delay of a slow reply);
    ``seed`` seeds whatever else the action draws (a push direction, garbage bytes).
    """

    name: str
    trigger: str
    n: int
    u: float
    seed: int

    def garbage(self, size: int = 64) -> bytes:
        """Deterministic garbage bytes of this firing."""
        return np.random.default_rng(self.seed).bytes(size)

    @property
    def goal_fraction(self) -> float:
        """The fraction of its goal's duration at which a goal fault acts."""
        lo, hi = GOAL_FRACTION.get(self.name, GOAL_FRACTION_DEFAULT)
        return lo + self.u * (hi - lo)

    @property
    def delay_s(self) -> float:
        """slow_driver's delay of this query [s]."""
        return SLOW_DELAY_S[0] + self.u * (SLOW_DELAY_S[1] - SLOW_DELAY_S[0])


class _Armed:
    def __init__(self, name: str, trigger: str, probability: float | None, rng: np.random.Generator) -> None:
        kind = DRIVER_FAULTS[name]
        self.name, self.trigger, self.probability, self.rng = name, trigger, probability, rng
        self.once = probability is None and not kind.repeat
        window = kind.windows[kind.triggers.index(trigger)]
        self.at = int(rng.integers(1, window + 1)) if self.once else 0
        self.events = 0
        self.fired = 0

    def event(self) -> bool:
        self.events += 1
        if self.once:
            return self.events == self.at
        if self.probability is None:  # repeat
            return True
        return bool(self.rng.random() < self.probability)


class DriverFaults:
    """The seeded driver faults of one driver process (thread-safe).

    Args:
        specs: ``NAME[@trigger][:probability]`` strings of :data:`DRIVER_FAULTS` faults.
        seed: seeds every firing decision and every draw of the actions.
        log_path: append one JSON line per firing here (flushed before a crash or freeze acts).

    Raises:
        InvalidInput: an unknown fault (the valid ones are listed) or a trigger it does not act at.
    """

    def __init__(self, specs: Sequence[str], seed: int = 0, log_path: str | None = None) -> None:
        self.specs = tuple(specs)
        self.seed = int(seed)
        self.log_path = log_path
        self.log: list[dict[str, object]] = []
        self._lock = threading.Lock()
        self._armed: list[_Armed] = []
        for i, text in enumerate(self.specs):
            name, trigger, probability = split_spec(text)
            if name not in DRIVER_FAULTS:
                raise InvalidInput(f"unknown driver fault {name!r}; valid driver faults: {', '.join(DRIVER_FAULTS)}")
            kind = DRIVER_FAULTS[name]
            trigger = trigger or kind.triggers[0]
            if trigger not in kind.triggers:
                raise InvalidInput(f"fault {name!r} acts at {', '.join(kind.triggers)}, not {trigger!r}")
            self._armed.append(_Armed(name, trigger, probability, np.random.default_rng([self.seed, i])))

    def has(self, name: str) -> bool:
        """True when a spec of fault ``name`` is armed."""
        return any(a.name == name for a in self._armed)

    def schedule(self) -> dict[str, int]:
        """fault name -> the event number a once-spec fires at (0 for probabilistic/repeating specs)."""
        return {a.name: a.at for a in self._armed}

    def fire(self, trigger: str) -> list[Fired]:
        """Count one event of ``trigger``; the faults that fire at it."""
        if trigger not in TRIGGERS:
            raise ValueError(f"unknown trigger {trigger!r}; valid triggers: {', '.join(TRIGGERS)}")
        out: list[Fired] = []
        with self._lock:
            for a in self._armed:
                if a.trigger != trigger or not a.event():
                    continue
                a.fired += 1
                fired = Fired(a.name, trigger, a.events, float(a.rng.random()), int(a.rng.integers(1 << 31)))
                out.append(fired)
                if a.name != "slow_driver" or a.fired == 1:  # a slow driver logs its first delay only
                    self._record(fired)
        return out

    def _record(self, fired: Fired) -> None:
        entry: dict[str, object] = {"fault": fired.name, "trigger": fired.trigger, "n": fired.n,
                                    "wall_s": round(time.time(), 3)}
        self.log.append(entry)
        log.warning("injected fault %s at %s #%d", fired.name, fired.trigger, fired.n)
        if self.log_path:
            with open(self.log_path, "a") as f:  # closed (flushed to the OS) before a crash or a freeze
                f.write(json.dumps(entry) + "\n")

    @staticmethod
    def crash() -> None:
        """driver_crash: exit the driver process at once (no cleanup, like a segfault)."""
        log.warning("injected driver_crash: exiting with code %d", CRASH_EXIT_CODE)
        os._exit(CRASH_EXIT_CODE)

    @staticmethod
    def freeze() -> None:
        """driver_freeze: stop the whole driver process (its zenoh threads too, so its lease lapses)."""
        log.warning("injected driver_freeze: SIGSTOP to pid %d", os.getpid())
        os.kill(os.getpid(), signal.SIGSTOP)


def read_log(path: str) -> list[dict[str, object]]:
    """The firings a driver wrote to ``log_path`` (empty when none fired or the file is absent)."""
    try:
        with open(path) as f:
            return [json.loads(line) for line in f if line.strip()]
    except FileNotFoundError:
        return []
