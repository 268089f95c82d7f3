"""Handover pose generation: Algorithm 1 of the paper.

Given supportive grasps Q and the functional grasp f (both at the object's current pose),
find h* = (q*, f*) = (T_j q_i, T_j f) minimising the joint-limit proximity cost (Eq. 2) of
both arms' IK solutions, among collision-free, kinematically feasible candidates:

1. c_min = 1, c_stop (default 0.1).
2. for each q_i in Q (in the given order; grasps whose grasp or pregrasp is infeasible or in
   collision are filtered out, lazily, when reached):
   a. sample transforms T_j (translation puts the hands' midpoint in a box in front of the
      chest, rotation about that midpoint with world axes);
   b. for each T_j: cheap reach check of both wrists, IK left then right, collision check
      (arms, hands, table and observed points, the held object on the left gripper); cost c;
      keep the best;
   c. early stop when c_min < c_stop.

The held object (its surface points, or its bounding sphere) moves rigidly with the left
gripper and is checked here against the right arm (except the wrist near the functional palm
pose) and the static world. The right hand is not checked against it: its pose relative to the
object is fixed by f. The collision model's own held sphere is not used, because it is checked
against every right-arm link and the functional hand's wrist lies inside the object's bounding
sphere. The robot and collision models are not thread-safe: give each worker its own.
"""

from __future__ import annotations

import math
import time
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any, Protocol

import numpy as np

from core.errors import InvalidInput
from skills.kinematics.collision import AllowedContact, CollisionModel
from skills.kinematics.ik import IkParams, reachable_many, solve_ik
from skills.kinematics.model import RobotModel
from skills.kinematics.srs_ik import BRANCHES, SrsArm, srs_arm, srs_ik
from skills.plan_handover.cost import joint_limit_proximity_cost
from skills.plan_handover.params import HANDOVER_INFEASIBLE, REJECT_KEYS, HandoverParams, HandoverPlan
from skills.plan_handover.transforms import sample_local_transforms, sample_transforms, upright_rotations


@dataclass
class _Search:
    """Everything one search shares (mutable: counters and the incumbent)."""

    robot: RobotModel
    collision: CollisionModel
    params: HandoverParams
    rng: np.random.Generator
    q_base: np.ndarray  # (31,) full configuration supplying the hands and the idle arm
    ik: IkParams
    ik_grasp: IkParams
    T_last_left: np.ndarray
    T_last_right: np.ndarray
    lower: np.ndarray  # (14,) left arm then right arm
    upper: np.ndarray
    rejected: dict[str, int]
    points: np.ndarray | None  # (P, 3) held-object points, world, at the current pose
    pad_m: float  # radius around each point (the bounding sphere's radius; 0 for surface points)
    points_ee: np.ndarray | None = None  # (P, 3) the same in the current grasp's left_ee frame
    n_evaluated: int = 0
    T_palm_pregrasp: np.ndarray | None = None  # (4, 4) right pregrasp in the functional palm frame, checked by IK
    srs: dict[str, SrsArm | None] = field(default_factory=dict)  # closed-form IK geometry per arm (None: DLS)
    right_closed: list[tuple[int, float]] = field(default_factory=list)  # (full-q index, closed target) per finger
    deadline: float = math.inf  # perf_counter time after which a search with an incumbent returns it
    max_candidates: float = math.inf  # candidates T_j after which a search with an incumbent returns it
    n_candidates: int = 0  # candidates T_j taken
    budget_hit: bool = False


def _xyz(T: np.ndarray) -> tuple[float, float, float]:
    return float(T[0, 3]), float(T[1, 3]), float(T[2, 3])


def _pose(T: Any, name: str) -> np.ndarray:
    T = np.asarray(T, dtype=float)
    if T.shape != (4, 4) or not np.all(np.isfinite(T)):
        raise InvalidInput(f"{name} must be a finite 4x4 pose, got shape {T.shape}")
    R = T[:3, :3]
    if not np.allclose(R.T @ R, np.eye(3), atol=1e-5) or np.linalg.det(R) < 0:
        raise InvalidInput(f"{name} has a rotation part that is not a rotation matrix")
    return T


def _offset(xyz: np.ndarray | Sequence[float] | None) -> np.ndarray | None:
    if xyz is None:
        return None
    T = np.eye(4)
    T[:3, 3] = np.asarray(xyz, dtype=float).reshape(3)
    return T


def _closed_right(robot: RobotModel, right_hand_closed: Mapping[str, float] | None) -> list[tuple[int, float]]:
    if not right_hand_closed:
        return []
    unknown = sorted(set(right_hand_closed) - set(robot.index))
    if unknown:
        raise InvalidInput(f"right_hand_closed names unknown joints {unknown}")
    return [(robot.index[j], float(v)) for j, v in right_hand_closed.items()]


class LeftFingers(Protocol):
    """The left fingers a supportive grasp comes down with (``skills.grasp.preshape.SupportivePreshape``);
    None keeps those of ``q_base``."""

    def approach(self, grasp: Any) -> Mapping[str, float] | None: ...


def _with_fingers(robot: RobotModel, q_full: np.ndarray, fingers: Mapping[str, float] | None) -> np.ndarray:
    if not fingers:
        return q_full
    q = q_full.copy()
    for joint, value in fingers.items():
        q[robot.index[joint]] = float(value)
    return q


def _closed_hand_free(s: _Search, q_full: np.ndarray, touch: Sequence[AllowedContact]) -> bool:
    """The candidate with the right fingers at their closed targets: they wrap around the handle, where no part
    of the left gripper may be (the fingers would stop on it instead of the object)."""
    if not s.right_closed:
        return True
    q = q_full.copy()
    for k, v in s.right_closed:
        q[k] = v
    return s.collision.is_free(q, touch)


def _search(pr: HandoverProblem, params: HandoverParams, t0: float) -> _Search:
    """The search state of ``pr`` with ``params``: :func:`_make_search`, the pregrasp offset and the closed fingers."""
    s = _make_search(pr.robot, pr.collision, params, pr.rng, pr.q_base, pr.object_radius_m, pr.object_center_world,
                     pr.object_points_world, t0, pr.deterministic)
    s.T_palm_pregrasp = _offset(pr.functional_pregrasp_offset_m)
    s.right_closed = _closed_right(pr.robot, pr.right_hand_closed)
    return s


def _make_search(robot: RobotModel, collision: CollisionModel, params: HandoverParams,
                 rng: np.random.Generator | None, q_base: np.ndarray | None, object_radius_m: float | None,
                 object_center_world: np.ndarray | None, object_points_world: np.ndarray | None,
                 t0: float, deterministic: bool = False) -> _Search:
    """The search's state; its budget is ``params.max_seconds`` from ``t0`` (``time.perf_counter``), or, when
    ``deterministic``, ``params.max_evaluations`` candidates."""
    q_full = robot.full_q(q_base)
    rng = rng if rng is not None else np.random.default_rng(params.seed)
    points, pad = None, 0.0
    if object_points_world is not None:
        points = np.asarray(object_points_world, dtype=float).reshape(-1, 3)
        if len(points) == 0 or not np.all(np.isfinite(points)):
            raise InvalidInput("object_points_world must be a non-empty finite (N, 3) array")
        if len(points) > params.max_object_points:
            points = points[rng.choice(len(points), params.max_object_points, replace=False)]
    elif object_radius_m is not None:
        if object_center_world is None or not object_radius_m > 0:
            raise InvalidInput("object_radius_m needs object_center_world and must be > 0")
        points = np.asarray(object_center_world, dtype=float).reshape(1, 3)
        if not np.all(np.isfinite(points)):
            raise InvalidInput("object_center_world must be finite")
        pad = float(object_radius_m)
    left, right = robot.group_indices("left"), robot.group_indices("right")
    return _Search(
        robot, collision, params, rng, q_full,
        IkParams(max_iters=params.ik_iters, n_seeds=params.ik_seeds),
        IkParams(max_iters=params.ik_iters, n_seeds=params.grasp_ik_seeds),
        robot.T_last_frame(q_full, "left", robot.default_frame("left")),
        robot.T_last_frame(q_full, "right", robot.default_frame("right")),
        np.concatenate([robot.lower[left], robot.lower[right]]),
        np.concatenate([robot.upper[left], robot.upper[right]]),
        dict.fromkeys(REJECT_KEYS, 0), points, pad,
        srs={arm: srs_arm(robot, arm, robot.default_frame(arm), q_full) for arm in ("left", "right")},
        deadline=t0 + params.max_seconds if params.max_seconds is not None and not deterministic else math.inf,
        max_candidates=params.max_evaluations if params.max_evaluations is not None and deterministic else math.inf)


def _held_points_collide(s: _Search, q_full: np.ndarray, T_world_ee: np.ndarray, T_world_palm: np.ndarray) -> bool:
    """The held object (surface points, or its bounding sphere as one padded point), rigid with
    ``left_ee``, against the right arm's spheres and the static world's EDT.

    The right hand is not checked: its pose relative to the object is fixed by the functional
    grasp f (the same for every T_j) and it is the hand that grasps the object. Right arm
    spheres within ``right_contact_radius_m`` of the palm (the wrist) are skipped for the
    same reason.
    """
    if s.points_ee is None:
        return False
    pts = s.points_ee @ T_world_ee[:3, :3].T + T_world_ee[:3, 3]  # (P, 3) world
    centres, radii = s.collision.sphere_centers(q_full)
    group = s.collision.spheres.group
    near_palm = np.linalg.norm(centres - T_world_palm[:3, 3], axis=1) <= s.params.right_contact_radius_m
    check = (group == "right_arm") & ~near_palm
    if check.any():
        d = np.linalg.norm(centres[check][:, None, :] - pts[None], axis=2) - radii[check][:, None] - s.pad_m
        if float(d.min()) < 0.0:
            return True
    field = s.collision.field
    return field is not None and float(field.distance(pts).min()) - s.pad_m < s.collision.params.world_margin_m


def _check_grasp(s: _Search, T_grasp: np.ndarray, T_pregrasp: np.ndarray,
                 fingers: Mapping[str, float] | None = None) -> tuple[np.ndarray, np.ndarray] | None:
    """Left arm IK + collision at the grasp (gripper may touch the object) and its pregrasp, the left fingers
    at ``fingers`` (as the grasp comes down; None: those of ``q_base``)."""
    q_home_left = s.q_base[s.robot.group_indices("left")]
    q_open = _with_fingers(s.robot, s.q_base, fingers)
    r = solve_ik(s.robot, "left", T_grasp, q_ref=q_home_left, params=s.ik_grasp, rng=s.rng, q_full=q_open)
    if not r.found:
        s.rejected["grasp_infeasible"] += 1
        return None
    touch = [AllowedContact("left_hand", _xyz(T_grasp), s.params.left_contact_radius_m)]
    if not s.collision.is_free(s.robot.with_arm(q_open, "left", r.q), touch):
        s.rejected["grasp_collision"] += 1
        return None
    rp = solve_ik(s.robot, "left", T_pregrasp, q_ref=r.q, params=s.ik_grasp, rng=s.rng, q_full=q_open)
    if not rp.found:
        s.rejected["pregrasp_infeasible"] += 1
        return None
    if not s.collision.is_free(s.robot.with_arm(q_open, "left", rp.q)):
        s.rejected["pregrasp_collision"] += 1
        return None
    return r.q, rp.q


@dataclass
class _Best:
    cost: float = math.inf
    T_j: np.ndarray | None = None
    q_left: np.ndarray | None = None
    q_right: np.ndarray | None = None
    index: int = -1
    T_q: np.ndarray | None = None
    T_f: np.ndarray | None = None


SWIVEL_GRID_RAD = np.linspace(-np.pi, np.pi, 36, endpoint=False)  # elbow positions tried by the closed form


def _nearest(qs: np.ndarray, ok: np.ndarray, q_ref: np.ndarray) -> np.ndarray | None:
    """The solution (7,) among ``qs[ok]`` nearest ``q_ref``, or None when there is none."""
    if not ok.any():
        return None
    qs = qs[ok]
    return qs[int(np.argmin(np.linalg.norm(qs - q_ref, axis=1)))]


def _arm_ik(s: _Search, arm: str, T_world_tool: np.ndarray, q_ref: np.ndarray, q_full: np.ndarray) -> np.ndarray | None:
    """The arm's IK solution (7,) nearest ``q_ref`` for the tool pose, or None: in closed form over a grid
    of elbow swivels when the arm is an S-R-S chain (exact, ~10x cheaper than iterating), else damped
    least squares."""
    arm_geometry = s.srs.get(arm)
    if arm_geometry is None:
        r = solve_ik(s.robot, arm, T_world_tool, q_ref=q_ref, params=s.ik, rng=s.rng, q_full=q_full)
        return r.q if r.found else None
    return _nearest(*srs_ik(arm_geometry, T_world_tool, SWIVEL_GRID_RAD), q_ref)


@dataclass
class _Solutions:
    """One arm's closed-form solutions of a batch of poses: ``qs[row[j]]``, ``ok[row[j]]`` for pose j."""

    row: np.ndarray  # (N,) row per pose (valid where the pose went to the solver)
    qs: np.ndarray  # (M, K, 7)
    ok: np.ndarray  # (M, K)


def _batch_ik(s: _Search, arm: str, T_world_tools: np.ndarray, which: np.ndarray) -> _Solutions | None:
    """The closed-form solutions of the poses ``T_world_tools[which]`` (N, 4, 4), all at once; None when the arm
    is not an S-R-S chain (then each pose is solved when reached)."""
    arm_geometry = s.srs.get(arm)
    if arm_geometry is None:
        return None
    k = len(SWIVEL_GRID_RAD) * BRANCHES
    if not which.any():
        return _Solutions(np.full(len(which), -1), np.zeros((0, k, 7)), np.zeros((0, k), dtype=bool))
    qs, ok = srs_ik(arm_geometry, T_world_tools[which], SWIVEL_GRID_RAD)
    return _Solutions(np.cumsum(which) - 1, qs, ok)


def _ik_of(s: _Search, arm: str, batch: _Solutions | None, j: int, T_world_tool: np.ndarray,
           q_ref: np.ndarray) -> np.ndarray | None:
    """Pose j's solution nearest ``q_ref``: from the batch, else solved now (:func:`_arm_ik`)."""
    if batch is None:
        return _arm_ik(s, arm, T_world_tool, q_ref, s.q_base)
    k = int(batch.row[j])
    return _nearest(batch.qs[k], batch.ok[k], q_ref)


def _search_transforms(s: _Search, index: int, T_q: np.ndarray, T_f: np.ndarray, transforms: np.ndarray,
                       best: _Best, q_ref: tuple[np.ndarray, np.ndarray], grasp_cost: float = 0.0) -> None:
    """Inner loop of Algorithm 1 for one supportive grasp: evaluate every T_j, update ``best``
    (``grasp_cost``: this grasp's share of the cost, added to Eq. 2). The reach checks and the closed-form
    IK of all T_j run as one batch first; then the candidates are taken in order."""
    if s.points is not None:  # the held object, rigid with this grasp's left_ee
        T_ee_world = np.linalg.inv(T_q)
        s.points_ee = s.points @ T_ee_world[:3, :3].T + T_ee_world[:3, 3]
    ref_left, ref_right = q_ref
    q_ws, f_ws = transforms @ T_q, transforms @ T_f  # (N, 4, 4) both hands' poses
    reach_left = reachable_many(s.robot, "left", q_ws, s.T_last_left, s.ik.reach_margin_m)
    reach_right = reachable_many(s.robot, "right", f_ws, s.T_last_right, s.ik.reach_margin_m)
    both = reach_left & reach_right
    batch_left = _batch_ik(s, "left", q_ws, both)
    solved_left = both.copy()  # the right arm is solved only where the left has a solution (else rejected first)
    if batch_left is not None:
        solved_left[both] = batch_left.ok.any(axis=1)
    batch_right = _batch_ik(s, "right", f_ws, solved_left)
    for j, T_j in enumerate(transforms):
        if best.T_j is not None and (s.n_candidates >= s.max_candidates or time.perf_counter() > s.deadline):
            s.budget_hit = True
            return
        s.n_candidates += 1
        q_w, f_w = q_ws[j], f_ws[j]
        if not reach_left[j]:
            s.rejected["reach_left"] += 1
            continue
        if not reach_right[j]:
            s.rejected["reach_right"] += 1
            continue
        ql = _ik_of(s, "left", batch_left, j, q_w, ref_left)
        if ql is None:
            s.rejected["ik_left"] += 1
            continue
        qr = _ik_of(s, "right", batch_right, j, f_w, ref_right)
        if qr is None:
            s.rejected["ik_right"] += 1
            continue
        q_full = s.robot.with_arm(s.robot.with_arm(s.q_base, "left", ql), "right", qr)
        touch = [AllowedContact("right_hand", _xyz(f_w), s.params.right_contact_radius_m)]
        if not s.collision.is_free(q_full, touch) or _held_points_collide(s, q_full, q_w, f_w):
            s.rejected["collision"] += 1
            continue
        if not _closed_hand_free(s, q_full, touch):
            s.rejected["closed_hand_collision"] += 1
            continue
        s.n_evaluated += 1
        c = grasp_cost + joint_limit_proximity_cost(np.concatenate([ql, qr]), s.lower, s.upper, s.params.eps_rad)
        if (c < best.cost or best.T_j is None) and s.T_palm_pregrasp is not None:
            # the right hand comes from its pregrasp: a new incumbent must reach that too
            q_pre = _arm_ik(s, "right", f_w @ s.T_palm_pregrasp, qr, q_full)
            if q_pre is None or not s.collision.is_free(s.robot.with_arm(q_full, "right", q_pre), touch):
                s.rejected["pregrasp_right"] += 1
                continue
        if c < best.cost or best.T_j is None:
            best.cost, best.T_j, best.q_left, best.q_right = c, T_j.copy(), ql, qr
            best.index, best.T_q, best.T_f = index, q_w, f_w
            ref_left, ref_right = ql, qr  # the next nearest solutions stay close to the incumbent


def _plan(s: _Search, t0: float, best: _Best, T_world_object: np.ndarray | None,
          grasp_joints: dict[int, tuple[np.ndarray, np.ndarray]], why_none: str) -> HandoverPlan:
    seconds = time.perf_counter() - t0
    rejected = {k: v for k, v in s.rejected.items() if v}
    if best.T_j is None:
        reason = f"{HANDOVER_INFEASIBLE}: {why_none}; rejected {rejected or 'nothing'}"
        return HandoverPlan(False, None, None, None, None, 1.0, -1, None, None, None, None, reason, rejected,
                            s.n_evaluated, seconds, n_candidates=s.n_candidates)
    T_obj = best.T_j @ T_world_object if T_world_object is not None else None
    q_grasp, q_pre = grasp_joints.get(best.index, (None, None))
    return HandoverPlan(True, best.T_q, best.T_f, best.q_left, best.q_right, best.cost, best.index, best.T_j, T_obj,
                        q_grasp, q_pre, "", rejected, s.n_evaluated, seconds, s.budget_hit, s.n_candidates)


def _upright(rng: np.random.Generator, params: HandoverParams, T_world_object: np.ndarray | None,
             T_world_functional: np.ndarray) -> np.ndarray | None:
    """Rotations that stand the object up (when asked for and its pose is known), else None; with
    ``params.palm_facing_world`` a share of them turn the right palm's normal toward that direction."""
    if params.object_up_tolerance_deg is None or T_world_object is None:
        return None
    tolerance = np.radians(params.object_up_tolerance_deg)
    facing = None
    if params.palm_facing_world is not None:
        facing = (T_world_functional[:3, 0], np.asarray(params.palm_facing_world, float),
                  np.radians(params.palm_facing_spread_deg), params.palm_facing_fraction)
    return upright_rotations(rng, params.n_transforms, T_world_object[:3, 2], tolerance, facing)


def _grasp_costs(grasps: Sequence[Any], weight: float, centre_weight: float = 0.0,
                 centre_world: np.ndarray | None = None) -> np.ndarray:
    """Per grasp ``weight * (1 - quality / best quality)`` (0 when the qualities are unknown) plus
    ``centre_weight * d / max d`` of its distance d to the object's centroid (0 without a centroid)."""
    q = np.array([float(getattr(g, "quality", 0.0)) for g in grasps])
    costs = np.zeros(len(grasps))
    if weight != 0.0 and q.size and np.all(np.isfinite(q)) and q.max() > 0.0:
        costs += weight * (1.0 - np.clip(q / q.max(), 0.0, 1.0))
    if centre_weight != 0.0 and centre_world is not None and len(grasps):
        d = np.array([float(np.linalg.norm(np.asarray(g.T_world_grasp)[:3, 3] - centre_world)) for g in grasps])
        if d.max() > 0.0:
            costs += centre_weight * d / d.max()
    return costs


def _grasp_poses(grasps: Sequence[Any]) -> list[tuple[np.ndarray, np.ndarray]]:
    out = []
    for k, g in enumerate(grasps):
        if not hasattr(g, "T_world_grasp") or not hasattr(g, "T_world_pregrasp"):
            raise InvalidInput(f"grasp {k} has no T_world_grasp/T_world_pregrasp (expected a SupportiveGrasp)")
        out.append((_pose(g.T_world_grasp, f"grasps[{k}].T_world_grasp"),
                    _pose(g.T_world_pregrasp, f"grasps[{k}].T_world_pregrasp")))
    return out


@dataclass(frozen=True)
class HandoverProblem:
    """What Algorithm 1 plans over, besides the supportive grasps: the functional grasp, the robot and the world,
    the held object and the search settings. The PlanHandover leaf and the planning bench build it from a
    registration with :func:`skills.plan_handover.problem.registration_problem`; Refine replaces the object's pose.

    Attributes:
        T_world_functional: (4, 4) functional grasp f: ``right_palm_center`` pose in the world
            at the object's current pose.
        robot: robot model (IK, FK). collision: collision model (table and observed points).
        params: search settings (None: the defaults). rng: random generator (default seeded from params.seed).
        T_world_object: (4, 4) current object pose; gives ``T_world_object_handover``.
        object_radius_m, object_center_world: bounding sphere of the object (radius [m],
            centre (3,) world, at the current pose) held by the left gripper during the
            handover check; None checks without a held object.
        q_base: full configuration (31,) supplying the hand joints (default home).
        object_points_world: (N, 3) object surface points (e.g. the deformed mesh's vertices)
            at the current pose, world [m]; when given they replace the bounding sphere: they
            move rigidly with the left gripper and are checked against the right arm's and
            hand's spheres (the right hand may touch near f) and the static world's EDT.
        functional_point_world: (3,) the functional point at the current pose [m]; with
            ``params.min_functional_distance_m`` > 0, grasps closer to it are skipped (:func:`plan_handover`).
        functional_pregrasp_offset_m: (3,) the right hand's pregrasp offset in the palm frame [m]
            (``FunctionalGrasp.pregrasp_offset_m``); when given, the chosen h* also reaches it.
        right_hand_closed: the right fingers' closed targets by joint name; when given, each candidate is
            also checked with the right fingers there (they close around the handle, where no part of the left
            gripper may be; ``closed_hand_check_targets``).
        left_hand: the left fingers per supportive grasp (``SupportivePreshape``): the grasp and its pregrasp
            are checked with the fingers it comes down with (the SupportiveGrasp leaf's preshape); None: the
            left fingers of ``q_base``. The handover candidates keep the fingers of ``q_base`` (at planning
            time: open, as the left hand opens at the handover to let go). :func:`plan_handover` only.
        deterministic: the budget is ``params.max_evaluations`` candidates, not ``params.max_seconds`` (the
            lockstep clock: the same inputs and seed give the same plan on any machine).
    """

    T_world_functional: np.ndarray
    robot: RobotModel
    collision: CollisionModel
    params: HandoverParams | None = None
    rng: np.random.Generator | None = None
    T_world_object: np.ndarray | None = None
    object_radius_m: float | None = None
    object_center_world: np.ndarray | None = None
    q_base: np.ndarray | None = None
    object_points_world: np.ndarray | None = None
    functional_point_world: np.ndarray | None = None
    functional_pregrasp_offset_m: np.ndarray | Sequence[float] | None = None
    right_hand_closed: Mapping[str, float] | None = None
    left_hand: LeftFingers | None = None
    deterministic: bool = False


def plan_handover(grasps: Sequence[Any], problem: HandoverProblem) -> HandoverPlan:
    """Algorithm 1: the best handover h* = (q*, f*) over supportive grasps and sampled T_j.

    Args:
        grasps: supportive grasps Q (``SupportiveGrasp``: ``T_world_grasp`` and
            ``T_world_pregrasp`` of ``left_ee``), world frame, at the object's current pose;
            tried in order (best quality first).
        problem: the functional grasp, robot, world, held object and settings (:class:`HandoverProblem`).

    Returns:
        HandoverPlan; ``found=False`` with reason ``handover_infeasible: ...`` and rejection
        counts when no candidate is feasible.

    Raises:
        InvalidInput: malformed poses or grasps.
    """
    t0 = time.perf_counter()
    pr = problem
    robot, params = pr.robot, pr.params or HandoverParams()
    T_f = _pose(pr.T_world_functional, "T_world_functional")
    T_obj = _pose(pr.T_world_object, "T_world_object") if pr.T_world_object is not None else None
    object_points_world, functional_point_world, left_hand = pr.object_points_world, pr.functional_point_world, \
        pr.left_hand
    poses = _grasp_poses(grasps)
    centroid = None if object_points_world is None else np.asarray(object_points_world, float).reshape(-1, 3).mean(0)
    grasp_costs = _grasp_costs(grasps, params.quality_weight, params.centre_weight, centroid)
    s = _search(pr, params, t0)
    best = _Best()
    grasp_joints: dict[int, tuple[np.ndarray, np.ndarray]] = {}
    box_lo, box_hi = np.asarray(params.box_min_world, float), np.asarray(params.box_max_world, float)
    q_right_ref = s.q_base[robot.group_indices("right")]
    for i, (T_q, T_pre) in enumerate(poses[: params.max_grasps]):
        if s.budget_hit:
            break
        if grasp_costs[i] >= best.cost:
            s.rejected["costlier_grasp"] += 1  # its quality term alone exceeds the incumbent's cost
            continue
        if np.linalg.norm(T_q[:3, 3] - T_f[:3, 3]) < params.min_hand_distance_m:
            s.rejected["hands_too_close"] += 1
            continue
        to_point = np.inf if functional_point_world is None else \
            float(np.linalg.norm(T_q[:3, 3] - np.asarray(functional_point_world, float)))
        if to_point < params.min_functional_distance_m:
            s.rejected["blocks_functional"] += 1
            continue
        fingers = None if left_hand is None else left_hand.approach(grasps[i])
        joints = _check_grasp(s, T_q, T_pre, fingers)
        if joints is None:
            continue
        grasp_joints[i] = joints
        m = 0.5 * (T_q[:3, 3] + T_f[:3, 3])
        transforms = sample_transforms(s.rng, params.n_transforms, m, box_lo, box_hi, params.max_angle_rad,
                                       _upright(s.rng, params, T_obj, T_f))
        ref = (best.q_left, best.q_right) if best.q_left is not None and best.q_right is not None \
            else (joints[0], q_right_ref)
        _search_transforms(s, i, T_q, T_f, transforms, best, ref, float(grasp_costs[i]))
        if best.cost < params.c_stop and best.T_j is not None:
            break  # early stop (Algorithm 1, step 3)
    why = "no supportive grasp is feasible" if not grasp_joints else "no sampled handover is feasible"
    return _plan(s, t0, best, T_obj, grasp_joints, why)


def replan_from_grasp(T_world_grasp: np.ndarray, problem: HandoverProblem, q_ref_left: np.ndarray | None = None,
                      q_ref_right: np.ndarray | None = None) -> HandoverPlan:
    """Algorithm 1 with the supportive grasp fixed (the object is already in the left hand).

    Searches only T_j: identity first, then ``n_local`` transforms near it, then
    ``n_transforms`` sampled in the chest box, with the same cost and early stop.
    ``grasp_index`` is 0 and ``q_grasp_left``/``q_pregrasp_left`` are None.

    Args:
        T_world_grasp: (4, 4) ``left_ee`` pose with the object in hand (e.g. q* or the
            current one), world.
        problem: as for :func:`plan_handover`, with the functional grasp consistent with ``T_world_grasp`` (e.g.
            f' = f* T_view), the object's pose, sphere and points at ``T_world_grasp`` and ``q_base`` with the
            left fingers as they hold the object; ``functional_point_world`` and ``left_hand`` are not used.
        q_ref_left, q_ref_right: (7,) IK references (e.g. the current arm joints) [rad].
    """
    t0 = time.perf_counter()
    pr = problem
    robot, params = pr.robot, pr.params or HandoverParams()
    T_q = _pose(T_world_grasp, "T_world_grasp")
    T_f = _pose(pr.T_world_functional, "T_world_functional")
    T_obj = _pose(pr.T_world_object, "T_world_object") if pr.T_world_object is not None else None
    s = _search(pr, params, t0)
    best = _Best()
    m = 0.5 * (T_q[:3, 3] + T_f[:3, 3])
    local = sample_local_transforms(s.rng, params.n_local, m, params.local_translation_m, params.local_angle_rad)
    wide = sample_transforms(s.rng, params.n_transforms, m, np.asarray(params.box_min_world, float),
                             np.asarray(params.box_max_world, float), params.max_angle_rad,
                             _upright(s.rng, params, T_obj, T_f))
    ref_l = q_ref_left if q_ref_left is not None else s.q_base[robot.group_indices("left")]
    ref_r = q_ref_right if q_ref_right is not None else s.q_base[robot.group_indices("right")]
    for batch in (local, wide):
        _search_transforms(s, 0, T_q, T_f, batch, best, (np.asarray(ref_l, float), np.asarray(ref_r, float)))
        if (best.cost < params.c_stop or s.budget_hit) and best.T_j is not None:
            break
    return _plan(s, t0, best, T_obj, {}, "no sampled handover around the held grasp is feasible")
