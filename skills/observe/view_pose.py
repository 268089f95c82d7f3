"""View pose of the paper (Sec. IV-D): present the object held in the left gripper to the camera.

The canonical pose f_o is the head camera's optical frame translated along its z by
``d = d_min + D = 0.5 m + 0.1 m``, with the gripper's approach vector (tool z, from pregrasp
to grasp) parallel to the camera z. We take it anti-parallel by default
(``approach_sign = -1``: the tool z points back at the camera), so the object, which lies
in front of the palm along +z, faces the camera and the palm is behind it; +1 gives the
literal reading (palm between camera and object). The roll about the camera axis is free.

Candidates around f_o (offsets in the camera frame, tilts of the approach axis, all rolls)
are sorted by their distance to f_o (offset [m] + ``tilt_weight_m_per_rad`` x tilt [rad],
ties broken by the roll change from the current gripper roll; f_o keeps the current roll and
the rolls are sampled from it); each one is IK'd for the
left arm and collision-checked, in that order, so the first feasible candidate is the
feasible pose closest to f_o. ``skip`` / ``exclude`` return other feasible poses (for a
retry when in-hand refinement failed at the first one).

The candidates of one position and approach axis (a *family*) differ only in their roll about
the tool z, which is the left arm's last joint alone when ``left_ee`` sits on its axis; for an
S-R-S arm one closed-form configuration then serves the whole family, chosen as
:mod:`skills.observe.families` explains, and each roll costs one collision check. The ranking
is the same as with one numeric IK per candidate (the fallback for other arms), which needs one
IK per candidate and reaches only the swivel its seed leads to.
"""

from __future__ import annotations

import math
import time
from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np

from core.errors import InvalidInput
from skills.kinematics.collision import AllowedContact, CollisionModel
from skills.kinematics.ik import IkParams, solve_ik
from skills.kinematics.model import FullConfig
from skills.observe.families import FamilySearch, roll_model, with_roll


@dataclass(frozen=True)
class ViewPoseParams:
    """Parameters of :func:`compute_view_pose`.

    Attributes:
        d_min_m: minimal sensing distance of the camera [m] (Kinect v2: 0.5).
        offset_m: extra distance D [m] (paper: 0.1).
        approach_sign: tool z = sign x camera z (-1: object faces the camera; see module doc).
        lateral_offsets_m: candidate offsets along camera x and y [m].
        depth_offsets_m: candidate offsets along camera z [m] (never closer than d_min).
        tilts_deg: candidate tilts of the approach axis from the camera axis [deg].
        tilt_azimuths: tilt directions per non-zero tilt.
        roll_step_deg: roll sampling about the approach axis [deg].
        tilt_weight_m_per_rad: converts tilt into the distance used for ranking [m/rad].
        max_seconds: compute budget; the search stops (not found) when it is spent; the budget unless the
            search is deterministic [s].
        max_evaluations: the budget of a deterministic search (the lockstep clock): it stops (not found)
            after this many candidates tried (``ViewPoseResult.candidates_tried``); the seconds are not
            looked at then. 900 is about what a search that never stops early tries in ``max_seconds``
            (median 935 on the training scenes, one otherwise idle core).
        ik: numeric IK parameters (few seeds: most candidates differ only slightly).
        family_search: one closed-form arm configuration per family, the rolls by the last
            joint (module doc); False (or an arm that is not S-R-S): one numeric IK per
            candidate. Either way the first feasible candidate in the ranking is returned.
    """

    d_min_m: float = 0.5
    offset_m: float = 0.1
    approach_sign: int = -1
    lateral_offsets_m: tuple[float, ...] = (0.0, 0.05, -0.05, 0.10, -0.10)
    depth_offsets_m: tuple[float, ...] = (0.0, 0.05, -0.05, 0.10)
    tilts_deg: tuple[float, ...] = (0.0, 15.0, 30.0)
    tilt_azimuths: int = 6
    roll_step_deg: float = 30.0
    tilt_weight_m_per_rad: float = 0.2
    max_seconds: float = 0.2
    max_evaluations: int = 900
    ik: IkParams = field(default_factory=lambda: IkParams(n_seeds=2, max_iters=20))
    family_search: bool = True

    def __post_init__(self) -> None:
        if self.approach_sign not in (-1, 1):
            raise InvalidInput(f"approach_sign must be -1 or 1, got {self.approach_sign}")
        if self.d_min_m <= 0 or self.offset_m < 0 or self.roll_step_deg <= 0 or self.tilt_azimuths < 1:
            raise InvalidInput("ViewPoseParams: d_min_m > 0, offset_m >= 0, roll_step_deg > 0, tilt_azimuths >= 1")
        if not self.max_seconds > 0 or self.max_evaluations < 1:
            raise InvalidInput(f"ViewPoseParams: max_seconds > 0 and max_evaluations >= 1, got {self.max_seconds}, "
                               f"{self.max_evaluations}")
        if self.d_min_m + self.offset_m + min(self.depth_offsets_m) < self.d_min_m - 1e-9:
            raise InvalidInput("ViewPoseParams: depth offsets would bring the object closer than d_min_m")

    @property
    def distance_m(self) -> float:
        """d = d_min + D [m]."""
        return self.d_min_m + self.offset_m


@dataclass(frozen=True)
class ViewPoseResult:
    """Result of the view pose search.

    Attributes:
        found: a feasible pose was found.
        T_world_ee: (4, 4) chosen ``left_ee`` pose (f_o itself when not found).
        q_left: (7,) left arm configuration [rad] (empty when not found).
        reason: empty on success.
        seconds: wall time [s].
        candidates_tried: candidates evaluated (after exclusions and the held-object pre-check).
        T_world_fo: (4, 4) the canonical pose f_o (roll from the current gripper).
        distance_to_fo: ranking distance of the chosen pose to f_o [m-equivalent].
        ik_solves: IK queries run (numeric per candidate, or closed-form per family).
    """

    found: bool
    T_world_ee: np.ndarray
    q_left: np.ndarray
    reason: str
    seconds: float
    candidates_tried: int
    T_world_fo: np.ndarray
    distance_to_fo: float = math.inf
    ik_solves: int = 0


def _candidates(p: ViewPoseParams, roll0: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Candidate parameters (M, 6) = (dx, dy, dz, tilt, azimuth, roll) sorted by cost, the costs
    (M,) and the family (M,) of each (same position and approach axis: all but the roll)."""
    rolls = roll0 + np.radians(np.arange(0.0, 360.0, p.roll_step_deg))  # f_o keeps the current roll
    tilts: list[tuple[float, float]] = []
    for t in p.tilts_deg:
        if t == 0.0:
            tilts.append((0.0, 0.0))
        else:
            tilts += [(math.radians(t), 2 * math.pi * k / p.tilt_azimuths) for k in range(p.tilt_azimuths)]
    lat = np.asarray(p.lateral_offsets_m, dtype=float)
    dep = np.asarray(p.depth_offsets_m, dtype=float)
    ta = np.array(tilts)
    ix, iy, iz, it, ir = (g.ravel() for g in np.meshgrid(np.arange(len(lat)), np.arange(len(lat)),
                                                          np.arange(len(dep)), np.arange(len(ta)),
                                                          np.arange(len(rolls)), indexing="ij"))
    c = np.stack([lat[ix], lat[iy], dep[iz], ta[it, 0], ta[it, 1], rolls[ir]], axis=1)  # (M, 6)
    droll = np.abs((c[:, 5] - roll0 + math.pi) % (2 * math.pi) - math.pi)  # tie-break: smaller turn
    cost = np.linalg.norm(c[:, :3], axis=1) + p.tilt_weight_m_per_rad * c[:, 3]
    order = np.lexsort((droll, np.round(cost, 6)))
    family = np.arange(len(c)) // len(rolls)  # the roll is the last (fastest) grid index
    return c[order], cost[order], family[order]


def _T_cam_ee_many(rows: np.ndarray, p: ViewPoseParams) -> np.ndarray:
    """``left_ee`` poses (N, 4, 4) in the camera frame of candidate rows (N, 6)."""
    rows = np.asarray(rows, dtype=float).reshape(-1, 6)
    R0 = np.diag([1.0, -1.0, -1.0]) if p.approach_sign < 0 else np.eye(3)  # tool z = sign * cam z
    c, s = np.cos(rows[:, 5]), np.sin(rows[:, 5])
    Rz = np.zeros((len(rows), 3, 3))
    Rz[:, 0, 0], Rz[:, 0, 1], Rz[:, 1, 0], Rz[:, 1, 1], Rz[:, 2, 2] = c, -s, s, c, 1.0
    tilt, az = rows[:, 3], rows[:, 4]
    K = np.zeros((len(rows), 3, 3))  # cross-product matrix of the tilt axis (cos az, sin az, 0)
    K[:, 0, 2], K[:, 1, 2], K[:, 2, 0], K[:, 2, 1] = np.sin(az), -np.cos(az), -np.sin(az), np.cos(az)
    R_tilt = np.eye(3) + np.sin(tilt)[:, None, None] * K + (1.0 - np.cos(tilt))[:, None, None] * (K @ K)
    T = np.zeros((len(rows), 4, 4))
    T[:, :3, :3] = R_tilt @ (R0 @ Rz)
    T[:, :3, 3] = np.stack([rows[:, 0], rows[:, 1], p.distance_m + rows[:, 2]], axis=1)
    T[:, 3, 3] = 1.0
    return T


def _T_cam_ee(row: np.ndarray, p: ViewPoseParams) -> np.ndarray:
    return _T_cam_ee_many(row, p)[0]


def _excluded(T: np.ndarray, exclude: Sequence[np.ndarray], radius_m: float, angle_rad: float) -> bool:
    for E in exclude:
        if np.linalg.norm(T[:3, 3] - E[:3, 3]) < radius_m:
            c = (np.trace(T[:3, :3].T @ E[:3, :3]) - 1.0) / 2.0
            if math.acos(min(1.0, max(-1.0, c))) < angle_rad:
                return True
    return False


def compute_view_pose(cm: CollisionModel, q_current: FullConfig, params: ViewPoseParams | None = None,
                      skip: int = 0, exclude: Sequence[np.ndarray] = (), exclude_radius_m: float = 0.03,
                      exclude_angle_deg: float = 20.0, allowed: Sequence[AllowedContact] = (),
                      rng: np.random.Generator | None = None, deterministic: bool = False) -> ViewPoseResult:
    """Find the feasible left-gripper pose closest to the canonical view pose f_o.

    Args:
        cm: collision model (with the held object set, if any).
        q_current: current full configuration: the camera pose, the right arm and the hands
            come from it; the left arm's joints seed the IK.
        params: search parameters.
        skip: return the (skip + 1)-th feasible pose in ranking order (0 = closest).
        exclude: ``left_ee`` poses (4, 4) already tried; candidates within ``exclude_radius_m``
            and ``exclude_angle_deg`` of one are skipped.
        exclude_radius_m / exclude_angle_deg: the exclusion neighbourhood [m] / [deg].
        allowed: allowed contacts for the collision checks.
        rng: random generator for IK seeds (default seeded: deterministic).
        deterministic: the budget is ``params.max_evaluations`` candidates, not ``params.max_seconds`` (the
            lockstep clock: the same inputs give the same pose, or the same failure, on any machine).

    Returns:
        ViewPoseResult (``found=False`` with a reason when no candidate is feasible in budget).
    """
    t0 = time.perf_counter()
    p = params or ViewPoseParams()
    if skip < 0:
        raise InvalidInput(f"skip must be >= 0, got {skip}")
    robot = cm.robot
    q_full = robot.full_q(q_current)
    ee = robot.default_frame("left")
    poses = robot.fk_many(q_full, ("camera", ee))
    T_world_cam, T_world_ee_now = poses["camera"], poses[ee]
    # current gripper roll about the approach axis, expressed like a candidate's roll
    R_cam_ee_now = T_world_cam[:3, :3].T @ T_world_ee_now[:3, :3]
    R0 = np.diag([1.0, -1.0, -1.0]) if p.approach_sign < 0 else np.eye(3)
    x_now = (R0.T @ R_cam_ee_now)[:, 0]
    roll0 = math.atan2(x_now[1], x_now[0])
    rows, costs, family = _candidates(p, roll0)
    T_fo = T_world_cam @ _T_cam_ee(np.array([0, 0, 0, 0, 0, roll0]), p)
    idx = robot.group_indices("left")
    q_seed = q_full[idx]
    rng = rng if rng is not None else np.random.default_rng(0)
    exclude = [np.asarray(E, dtype=float) for E in exclude]
    angle = math.radians(exclude_angle_deg)
    model = roll_model(cm, q_full) if p.family_search else None
    search = FamilySearch(cm, model, q_full, allowed) if model is not None else None
    solved: dict[int, tuple[np.ndarray, np.ndarray] | None] = {}  # family -> (q_arm, its R_world_ee)
    tried, feasible, solves = 0, 0, 0
    held = cm.held_object
    chunk = 64  # candidate poses and the held object's pre-check are computed this many at a time
    T_chunk, held_ok = np.zeros((0, 4, 4)), np.zeros(0, dtype=bool)
    for k, (cost, fam) in enumerate(zip(costs.tolist(), family.tolist(), strict=True)):
        spent = tried >= p.max_evaluations if deterministic else time.perf_counter() - t0 > p.max_seconds
        if spent:
            budget = f"{p.max_evaluations} candidates" if deterministic else f"{p.max_seconds:.2f} s"
            return ViewPoseResult(False, T_fo, np.zeros(0), f"no feasible view pose within {budget} "
                                  f"({tried} candidates tried)", time.perf_counter() - t0, tried, T_fo,
                                  ik_solves=solves + (search.solves if search else 0))
        if k % chunk == 0:
            T_chunk = T_world_cam @ _T_cam_ee_many(rows[k:k + chunk], p)
            held_ok = np.ones(len(T_chunk), dtype=bool)
            if held is not None and cm.params.held_vs_world:  # the object's place needs no IK
                centres = T_chunk[:, :3, :3] @ held[1] + T_chunk[:, :3, 3]
                held_ok = cm.world_clearance(centres, held[0]) >= cm.params.world_margin_m
        T = T_chunk[k % chunk]
        if not held_ok[k % chunk] or (exclude and _excluded(T, exclude, exclude_radius_m, angle)):
            continue
        tried += 1
        if search is None:  # one numeric IK per candidate
            solves += 1
            r = solve_ik(robot, "left", T, q_ref=q_seed, params=p.ik, rng=rng, q_full=q_full)
            if not r.found:
                continue
            q_seed = q_arm = r.q  # neighbouring candidates converge fast from a neighbouring solution
        else:
            if fam not in solved:
                solved[fam] = search.arm_for(T)
            base = solved[fam]
            turned = None if base is None else with_roll(base[0], base[1], T, search.model.arm)
            if turned is None:
                continue
            q_arm = turned
        if not cm.is_free(robot.with_arm(q_full, "left", q_arm), allowed):
            continue
        if feasible == skip:
            return ViewPoseResult(True, T, q_arm, "", time.perf_counter() - t0, tried, T_fo, float(cost),
                                  solves + (search.solves if search else 0))
        feasible += 1
    return ViewPoseResult(False, T_fo, np.zeros(0), f"no feasible view pose among {tried} candidates",
                          time.perf_counter() - t0, tried, T_fo, ik_solves=solves + (search.solves if search else 0))

