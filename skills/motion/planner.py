"""Joint-space motion planning of one or both arms with OMPL RRT-Connect against CollisionModel.

Recipe (``plan_motion``):
1. start and goal must be collision-free;
2. the straight joint-space segment is tried first (checked at the fine resolution);
3. else OMPL RRT-Connect searches with edges checked at ``search_resolution_m`` of Cartesian
   motion, the solution is shortcut by OMPL's PathSimplifier (reduceVertices,
   partialShortcutPath, reduceVertices; bounded attempts);
4. every edge of the result is re-checked at ``cartesian_resolution_m`` (default 1 cm of
   motion of any robot point, see :mod:`skills.motion.resolution`); if one fails, the search
   is repeated once with the fine resolution.
The joints not planned keep their ``q_start`` values throughout.

Reproducibility: every search draws its own seed from the caller's generator and re-seeds OMPL's
process-wide seed generator with it before it builds its planner, sampler and simplifier (each
takes its random stream from that generator when it is made), all under one lock, so the same
``rng`` gives the same path whatever planned before in the process or beside it in another
thread. The search stops after ``timeout_s`` of wall time, or, with ``deterministic=True``, after
``max_checks`` state validity checks: then the same seed gives the same path on any machine
under any load.
"""

from __future__ import annotations

import math
import threading
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np
from ompl import base as ob
from ompl import geometric as og
from ompl import util as ou

from core.errors import InvalidInput
from skills.kinematics.collision import AllowedContact, CollisionModel
from skills.kinematics.model import FullConfig
from skills.motion.resolution import edge_free, joint_resolution

ou.setLogLevel(ou.LogLevel.LOG_ERROR)


@dataclass(frozen=True)
class PlannerParams:
    """Parameters of :func:`plan_motion`.

    Attributes:
        timeout_s: OMPL search time limit per attempt [s] (the budget unless ``deterministic``).
        max_checks: the search's budget per attempt with ``deterministic=True``: state validity
            checks, compared with the count at each RRT-Connect iteration (so one iteration's
            connection attempt may run past it). 2500 is ``timeout_s`` at the ~1300 checks/s of
            both arms' RRT-Connect carrying the object from the view pose to h* on the training
            scenes (one otherwise idle core).
        shortcut_steps: attempts of OMPL's PathSimplifier.reduceVertices and then of
            partialShortcutPath (bounded work; 0 disables shortcutting).
        simplify_s: extra time for OMPL's full ``simplify`` on top [s] (0: skip; it can overrun
            its budget with a Python validity checker). Not with ``deterministic=True``.
        simplify_checks: with ``deterministic=True``, OMPL's full ``simplify`` on top, until this
            many validity checks (compared between its steps; 0: skip).
        cartesian_resolution_m: final edge check: max motion of any robot point between checks [m].
        search_resolution_m: same during the RRT-Connect search [m] (>= the final one).
        range_rad: RRT-Connect extension length [rad] (0: OMPL's default).
        held_extent_m: reach of a held object beyond the last joint [m] (enlarges the lever arms;
            the sphere of ``CollisionModel.set_held_object`` is included automatically).
        fix_start_rad: if > 0 and the start collides (e.g. a freshly grasped object touching
            the table), plan from the nearest of ``fix_start_samples`` random states within this
            L-inf joint distance that is free (MoveIt's "fix start state"); the short escape
            edge start -> fixed state is NOT collision-checked. 0 = fail instead.
        fix_start_samples: random states tried when fixing the start.
    """

    timeout_s: float = 2.0
    max_checks: int = 2500
    shortcut_steps: int = 40
    simplify_s: float = 0.0
    simplify_checks: int = 0
    cartesian_resolution_m: float = 0.01
    search_resolution_m: float = 0.03
    range_rad: float = 0.6
    held_extent_m: float = 0.0
    fix_start_rad: float = 0.0
    fix_start_samples: int = 200

    def __post_init__(self) -> None:
        if self.timeout_s <= 0 or self.simplify_s < 0 or self.cartesian_resolution_m <= 0 or self.shortcut_steps < 0:
            raise InvalidInput("PlannerParams: timeout_s > 0, simplify_s >= 0, shortcut_steps >= 0, "
                               "cartesian_resolution_m > 0")
        if self.max_checks < 1 or self.simplify_checks < 0:
            raise InvalidInput(f"PlannerParams: max_checks >= 1, simplify_checks >= 0, got {self.max_checks}, "
                               f"{self.simplify_checks}")
        if self.fix_start_rad < 0 or self.fix_start_samples < 1:
            raise InvalidInput("PlannerParams: fix_start_rad >= 0, fix_start_samples >= 1")
        if self.search_resolution_m < self.cartesian_resolution_m or self.range_rad < 0:
            raise InvalidInput("PlannerParams: search_resolution_m >= cartesian_resolution_m, range_rad >= 0")


@dataclass(frozen=True)
class PlanResult:
    """A planned joint path.

    Attributes:
        found: a collision-free path exists in ``path``.
        path: (N, J) waypoints [rad] over ``joint_names`` (N >= 2; start first, goal last).
        joint_names: the planned joints (group order).
        reason: empty on success, else why.
        seconds: wall time [s].
        method: ``straight`` or ``rrt_connect``.
        resolution_rad: the joint-space L2 step the path was verified at [rad].
        checks: state validity checks of the OMPL searches and their simplification (0 without).
    """

    found: bool
    path: np.ndarray
    joint_names: tuple[str, ...]
    reason: str
    seconds: float
    method: str = ""
    resolution_rad: float = 0.0
    checks: int = 0


def _groups_to_joints(cm: CollisionModel, groups: Sequence[str]) -> tuple[tuple[str, ...], np.ndarray, list[str]]:
    robot = cm.robot
    names: list[str] = []
    arms: list[str] = []
    for g in groups:
        g = f"{g}_arm" if g in ("left", "right") else g
        if g not in ("left_arm", "right_arm"):
            raise InvalidInput(f"can plan only arm groups; got {g!r}; valid: left_arm, right_arm")
        names += list(robot.cfg.groups[g])
        arms.append(g.removesuffix("_arm"))
    if len(set(names)) != len(names) or not names:
        raise InvalidInput(f"groups must be distinct and non-empty, got {list(groups)}")
    return tuple(names), np.array([robot.index[n] for n in names]), arms


def plan_motion(cm: CollisionModel, q_start: FullConfig, q_goal: FullConfig,
                groups: Sequence[str] = ("left_arm",), params: PlannerParams | None = None,
                allowed: Sequence[AllowedContact] = (), rng: np.random.Generator | None = None,
                deterministic: bool = False) -> PlanResult:
    """Plan a collision-free joint path for ``groups`` from ``q_start`` to ``q_goal``.

    Args:
        cm: collision model (static world, held object already set).
        q_start: full configuration (dict or (31,)); fixes the joints not planned.
        q_goal: full configuration; only the planned joints are used.
        groups: ``left_arm`` and/or ``right_arm`` (``left`` / ``right`` accepted).
        params: planner parameters.
        allowed: allowed contacts during the whole motion (e.g. a hand on the object).
        rng: the start fix's samples and each search's OMPL seed (default seeded with 0).
        deterministic: stop each search after ``params.max_checks`` validity checks instead of
            ``params.timeout_s`` (the lockstep clock: the same seed gives the same path).

    Returns:
        PlanResult; ``found=False`` with a reason when start/goal collide or no path is found.
    """
    t0 = time.perf_counter()
    params = params or PlannerParams()
    robot = cm.robot
    names, idx, arms = _groups_to_joints(cm, groups)
    qs_full = robot.full_q(q_start)
    qg_full = robot.full_q(q_goal)
    a, b = qs_full[idx], qg_full[idx]
    empty = np.zeros((0, len(names)))
    checks = 0  # validity checks of the OMPL searches

    def fail(why: str, method: str = "") -> PlanResult:
        return PlanResult(False, empty, names, why, time.perf_counter() - t0, method, checks=checks)

    lo, hi = robot.lower[idx], robot.upper[idx]
    for label, q in (("start", a), ("goal", b)):
        if np.any(q < lo - 1e-9) or np.any(q > hi + 1e-9):
            return fail(f"{label} outside the joint limits")
    fine = joint_resolution(cm, arms, params.cartesian_resolution_m, params.held_extent_m)
    rng = rng if rng is not None else np.random.default_rng(0)
    q_full = qs_full.copy()
    q_full[idx] = b
    res = cm.check(q_full, allowed)
    if not res.free:
        return fail(f"goal in collision: {res.reason}")
    escape: list[np.ndarray] = []
    res = cm.check(qs_full, allowed)
    if not res.free:
        fixed = _fix_start(cm, qs_full, idx, lo, hi, params, allowed, rng)
        if fixed is None:
            return fail(f"start in collision: {res.reason}")
        escape, a = [a], fixed
    ok, _ = edge_free(cm, qs_full, idx, a, b, fine, allowed)
    if ok:
        return PlanResult(True, np.stack([*escape, a, b]), names, "", time.perf_counter() - t0, "straight", fine)
    seed = int(rng.integers(1, 2**31 - 1))
    coarse = joint_resolution(cm, arms, params.search_resolution_m, params.held_extent_m)
    why = ""
    for attempt, res_rad in enumerate((coarse, fine)):
        path, why, n = _rrt_connect(cm, qs_full, idx, a, b, lo, hi, res_rad, params, allowed, seed + attempt,
                                    deterministic)
        checks += n
        if path is None:
            continue
        bad = ""
        for k in range(len(path) - 1):
            ok, why_edge = edge_free(cm, qs_full, idx, path[k], path[k + 1], fine, allowed)
            if not ok:
                bad = f"edge {k}: {why_edge}"
                break
        if not bad:
            return PlanResult(True, np.concatenate([np.array(escape).reshape(-1, len(names)), path]), names, "",
                              time.perf_counter() - t0, "rrt_connect", fine, checks)
        why = f"path failed the fine check ({bad})"
        if math.isclose(res_rad, fine):
            break
    return fail(why or "no path found", "rrt_connect")


def _fix_start(cm: CollisionModel, q_full: np.ndarray, idx: np.ndarray, lo: np.ndarray, hi: np.ndarray,
               params: PlannerParams, allowed: Sequence[AllowedContact], rng: np.random.Generator) -> np.ndarray | None:
    """The free state nearest to the (colliding) start among random samples in its L-inf box."""
    if params.fix_start_rad <= 0:
        return None
    a = q_full[idx]
    samples = a + rng.uniform(-params.fix_start_rad, params.fix_start_rad, (params.fix_start_samples, len(idx)))
    samples = np.clip(samples, lo, hi)
    q = q_full.copy()
    for s in samples[np.argsort(np.linalg.norm(samples - a, axis=1))]:
        q[idx] = s
        if cm.is_free(q, allowed):
            return s
    return None


_OMPL_SEEDING = threading.Lock()  # OMPL's seed generator is process-wide: one search at a time draws from it


def _reseed_ompl(seed: int) -> None:
    """Restart OMPL's process-wide seed generator at ``seed``: every ``ompl::RNG`` made afterwards (the
    state sampler's, the path simplifier's, any other) takes its stream from it in the order they are
    made. OMPL logs an error for any re-seed after its first random number (it cannot know that the
    caller re-seeds before each search on purpose), so its log is off meanwhile."""
    ou.setLogLevel(ou.LogLevel.LOG_NONE)
    try:
        ou.RNG.setSeed(seed)
    finally:
        ou.setLogLevel(ou.LogLevel.LOG_ERROR)


STALLED_CALLS = 100  # termination tests in a row without a new validity check that end a counted search


def _checks_spent(count: list[int], budget: int) -> Callable[[], bool]:
    """A termination test on work: ``budget`` more validity checks (``count[0]``) than when it was made, or
    ``STALLED_CALLS`` tests in a row without a new check. The second is what a timer does for a goal OMPL finds
    invalid: RRT-Connect then waits for goal samples (10 ms sleeps between tests) that never come; every
    iteration of its search makes at least one check."""
    end = count[0] + budget
    last, stalled = count[0], 0

    def spent() -> bool:
        nonlocal last, stalled
        stalled = stalled + 1 if count[0] == last else 0
        last = count[0]
        return count[0] >= end or stalled >= STALLED_CALLS

    return spent


def _rrt_connect(cm: CollisionModel, q_full: np.ndarray, idx: np.ndarray, a: np.ndarray, b: np.ndarray,
                 lo: np.ndarray, hi: np.ndarray, resolution_rad: float, params: PlannerParams,
                 allowed: Sequence[AllowedContact], seed: int,
                 deterministic: bool = False) -> tuple[np.ndarray | None, str, int]:
    """One OMPL RRT-Connect search and simplification from ``seed``; returns the waypoints (N, J) or None,
    why not, and the validity checks it made.

    The whole search holds the seeding lock: OMPL's sampler is made inside ``solve``, and the stream of
    each random generator is fixed when it is made."""
    n = len(idx)
    q = q_full.copy()
    count = [0]

    def valid(state: ob.State) -> bool:
        count[0] += 1
        for i in range(n):
            q[idx[i]] = state[i]
        return cm.is_free(q, allowed)

    with _OMPL_SEEDING:
        _reseed_ompl(seed)
        space = ob.RealVectorStateSpace(n)
        bounds = ob.RealVectorBounds(n)
        for i in range(n):
            bounds.setLow(i, float(lo[i]))
            bounds.setHigh(i, float(hi[i]))
        space.setBounds(bounds)
        ss = og.SimpleSetup(space)
        ss.setStateValidityChecker(valid)
        si = ss.getSpaceInformation()
        si.setStateValidityCheckingResolution(resolution_rad / space.getMaximumExtent())
        start, goal = si.allocState(), si.allocState()
        a_in, b_in = np.clip(a, lo, hi), np.clip(b, lo, hi)  # within OMPL's bounds (the checks allow 1e-9 out)
        for i in range(n):
            start[i] = float(a_in[i])
            goal[i] = float(b_in[i])
        ss.setStartAndGoalStates(start, goal)
        planner = og.RRTConnect(si)
        if params.range_rad > 0:
            planner.setRange(params.range_rad)
        ss.setPlanner(planner)
        if deterministic:
            status = ss.solve(ob.PlannerTerminationCondition(_checks_spent(count, params.max_checks)))
            budget = f"{params.max_checks} validity checks"
        else:
            status = ss.solve(params.timeout_s)
            budget = f"{params.timeout_s:.1f} s"
        if not ss.haveExactSolutionPath():
            return None, f"RRT-Connect found no path in {budget} ({status})", count[0]
        path = ss.getSolutionPath()
        if params.shortcut_steps > 0:
            simplifier = ss.getPathSimplifier()
            simplifier.reduceVertices(path, params.shortcut_steps, max(1, params.shortcut_steps // 4))
            simplifier.partialShortcutPath(path, params.shortcut_steps, max(1, params.shortcut_steps // 4))
            simplifier.reduceVertices(path, params.shortcut_steps, max(1, params.shortcut_steps // 4))
        if deterministic and params.simplify_checks > 0:
            ss.simplifySolution(ob.PlannerTerminationCondition(_checks_spent(count, params.simplify_checks)))
            path = ss.getSolutionPath()
        elif not deterministic and params.simplify_s > 0:
            ss.simplifySolution(params.simplify_s)
            path = ss.getSolutionPath()
        out = np.array([[path.getState(k)[i] for i in range(n)] for k in range(path.getStateCount())])
    out[0], out[-1] = a, b
    return out, "", count[0]
