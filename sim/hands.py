"""Force-limited finger control with settle detection (fingers stall on contact).

A hand command sets per-joint goal positions and effort caps. Each physics step the
commanded target moves toward the goal at the joint's velocity limit and the motor pushes
with at most the cap, so a finger that meets the object stops there and presses with at most
its cap. The command has settled once every finger's speed stayed below ``still_speed`` for
``still_time_s`` (reached the goal, or stalled on contact).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from drivers.types import HandResult, JointStateData
from sim.robot import SimRobot

SUPPORTIVE_RELEASE_LAG_RAD = 0.005  # the left (supportive) gripper closes on where a finger's contact moved away


@dataclass(frozen=True)
class HandParams:
    """Settle detection and the grip that follows it.

    still_speed [rad/s] and still_time_s [s]: how still the fingers must stay to settle;
    reach_tol [rad]: a joint farther than this from its goal has stalled; timeout_s [s]: give
    up waiting; squeeze_rad [rad]: a stalled joint then holds a target this far past where
    it stopped (not the far goal), so opposing fingers centre the object instead of pushing
    it around with equal torques (a neutral equilibrium), still pressing at most max_efforts;
    stall_lag_rad [rad]: a joint whose measured position lags its ramping target by more than
    this has met something: its target is frozen there (at squeeze_rad past the contact);
    release_lag_rad [rad]: while the command runs, a frozen joint that comes within this of its
    frozen target presses on nothing any more (the object moved away from it, pushed by the
    other fingers): it closes on toward the goal, as a force-limited finger does, until it meets
    something again; 0 keeps a frozen joint where it stopped (``SUPPORTIVE_RELEASE_LAG_RAD``: the
    stand-in's supportive gripper; the right hand's functional grasps were tuned with 0).
    """

    still_speed: float = 0.05
    still_time_s: float = 0.15
    reach_tol: float = 0.02
    timeout_s: float = 4.0
    squeeze_rad: float = 0.03
    stall_lag_rad: float = 0.02
    release_lag_rad: float = 0.0


class HandController:
    """One hand (``left`` or ``right``) of :class:`SimRobot`."""

    def __init__(self, robot: SimRobot, side: str, params: HandParams | None = None) -> None:
        if side not in ("left", "right"):
            raise ValueError(f"side must be 'left' or 'right', got {side!r}")
        self.robot = robot
        self.side = side
        self.params = params if params is not None else HandParams()
        self.joints = robot.config.groups[f"{side}_hand"]
        self.cols = [robot.index_of(n) for n in self.joints]
        self.vmax = np.array([robot.config.limits[n].velocity for n in self.joints])
        self._goal = robot.targets()[self.cols]
        self._active = False
        self._still_s = 0.0
        self._elapsed_s = 0.0
        self._result: HandResult | None = None
        self._latched: set[int] = set()  # hand-joint columns that met something during this command

    def command(self, positions: dict[str, float], max_efforts: dict[str, float], stamp_s: float) -> None:
        """Start moving toward ``positions`` [rad] with effort caps ``max_efforts`` [N m].

        Raises:
            ValueError: a joint not of this hand, or a negative / non-finite value.
        """
        unknown = (set(positions) | set(max_efforts)) - set(self.joints)
        if unknown:
            raise ValueError(f"{self.side} hand has no joint(s) {sorted(unknown)}; valid: {list(self.joints)}")
        for v in list(positions.values()) + list(max_efforts.values()):
            if not np.isfinite(v):
                raise ValueError(f"{self.side} hand command has a non-finite value {v}")
        if any(v < 0 for v in max_efforts.values()):
            raise ValueError(f"{self.side} hand max_efforts must be >= 0 N m")
        goal = self.robot.targets()[self.cols]
        for k, n in enumerate(self.joints):
            if n in positions:
                goal[k] = np.clip(positions[n], self.robot.lower[self.cols[k]], self.robot.upper[self.cols[k]])
        self._goal = goal
        self.robot.set_targets({}, forces={n: float(max_efforts[n]) for n in max_efforts})
        self._latched = set()
        self._active = True
        self._still_s = 0.0
        self._elapsed_s = 0.0
        self._result = None

    def step(self, dt_s: float, stamp_s: float) -> None:
        """Advance the command by one physics step of ``dt_s`` [s]."""
        if not self._active:
            return
        target = self.robot.targets()[self.cols]
        q, dq, _ = self.robot.state()
        qh = q[self.cols]
        delta = np.clip(self._goal - target, -self.vmax * dt_s, self.vmax * dt_s)
        new_target = target + delta
        for k in range(len(self.joints)):
            if k in self._latched:
                if self.params.release_lag_rad <= 0.0 or abs(target[k] - qh[k]) >= self.params.release_lag_rad:
                    new_target[k] = target[k]  # still pressing on what it met
                    continue
                # what it met moved away (nothing holds it back from the squeeze target): close on from there, as
                # a force-limited finger does
                self._latched.discard(k)
            lag = target[k] - qh[k]
            if abs(lag) > self.params.stall_lag_rad and np.sign(lag) == np.sign(self._goal[k] - qh[k]):
                self._latched.add(k)  # met something: press just past where the finger stopped
                new_target[k] = qh[k] + np.sign(lag) * self.params.squeeze_rad
        self.robot.set_targets({n: float(new_target[k]) for k, n in enumerate(self.joints)})
        self._elapsed_s += dt_s
        ramp_done = all(k in self._latched or abs(self._goal[k] - new_target[k]) < 1e-9
                        for k in range(len(self.joints)))
        if np.all(np.abs(dq[self.cols]) < self.params.still_speed) and (ramp_done or self._elapsed_s > 0.3):
            self._still_s += dt_s
        else:
            self._still_s = 0.0
        if self._still_s >= self.params.still_time_s or self._elapsed_s >= self.params.timeout_s:
            self._finish(q, dq, stamp_s, settled=self._still_s >= self.params.still_time_s)

    def _finish(self, q: np.ndarray, dq: np.ndarray, stamp_s: float, settled: bool) -> None:
        _, _, tau = self.robot.state()
        stalled = tuple(n for k, n in enumerate(self.joints) if k in self._latched
                        or abs(q[self.cols[k]] - self._goal[k]) > self.params.reach_tol)
        state = JointStateData(self.joints, q[self.cols].copy(), dq[self.cols].copy(), tau[self.cols].copy(),
                               stamp_s)
        self._result = HandResult(state=state, stalled=stalled, settled=settled)
        self._active = False
        # keep pressing under the effort cap, stiffly around the contact (see HandParams.squeeze_rad)
        target = self.robot.targets()[self.cols]
        hold: dict[str, float] = {}
        for k, n in enumerate(self.joints):
            q_k = float(q[self.cols[k]])
            gap = float(self._goal[k]) - q_k
            if k in self._latched:
                hold[n] = float(target[k])
            elif n in stalled:
                hold[n] = q_k + float(np.sign(gap)) * min(abs(gap), self.params.squeeze_rad)
            else:
                hold[n] = float(self._goal[k])
        self.robot.set_targets(hold)

    def settled(self) -> HandResult | None:
        """The final state once the last command settled, else None."""
        return self._result

    def reset(self) -> None:
        """Forget any command (scene reset)."""
        self._goal = self.robot.targets()[self.cols]
        self._active = False
        self._result = None
