"""Parameters and result of the handover pose generation (Algorithm 1).

Lengths in metres, angles in radians. Poses are 4x4 ``T_world_<frame>`` in the world frame.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from core.errors import InvalidInput
from core.loader import check_ranges
from skills.grasp.preshape import SupportivePreshape

HANDOVER_INFEASIBLE = "handover_infeasible"
# why grasps (first four) and handover candidates (the rest) were rejected
REJECT_KEYS = ("hands_too_close", "blocks_functional", "grasp_infeasible", "grasp_collision", "pregrasp_infeasible",
               "pregrasp_collision",
               "reach_left", "reach_right", "ik_left", "ik_right", "collision", "closed_hand_collision",
               "pregrasp_right", "costlier_grasp")


@dataclass(frozen=True)
class HandoverParams:
    """Settings of :func:`skills.plan_handover.algorithm.plan_handover`.

    Attributes:
        eps_rad: Eq. 2 epsilon: joint-limit proximity beyond which a joint costs nothing [rad].
        c_stop: early stop once the best cost is below this (Algorithm 1, line 1).
        n_transforms: rigid transforms T_j sampled per supportive grasp.
        box_min_world, box_max_world: box (world frame) in front of the chest where the
            midpoint of the two hands lands after T_j's translation [m].
        max_angle_rad: largest rotation angle of T_j (axis uniform on the sphere, angle
            uniform in [0, max]) [rad].
        max_grasps: supportive grasps tried at most (in the given order).
        ik_seeds, ik_iters: IK effort per handover query (seeds incl. the reference, DLS
            iterations).
        grasp_ik_seeds: IK seeds for the supportive grasp and pregrasp filter.
        right_contact_radius_m: right-hand spheres within this distance of the functional palm
            pose may touch observed points (the object), and right-arm spheres this close to it
            (the wrist) are not checked against the held object [m].
        left_contact_radius_m: left-hand spheres within this distance of the grasp centre may
            touch the object on the table (the gripper closes on it) [m].
        max_object_points: object surface points kept for the held-object check.
        n_local: replan only: transforms sampled close to identity before the global ones.
        local_translation_m, local_angle_rad: replan only: size of the local samples.
        object_up_tolerance_deg: when set (and the object pose is given), T_j's rotation turns the
            object upright: its z axis ends within this angle of world z, any yaw (the functional
            grasp is made for an upright object); None samples rotations as the paper does.
        min_hand_distance_m: supportive grasps whose centre lies closer than this to the functional
            palm position are skipped: the object moves in the gripper when it closes, and a
            supportive grasp next to the functional one then leaves no room for the right hand [m].
        palm_facing_world: with ``object_up_tolerance_deg``, a share (``palm_facing_fraction``) of the
            upright rotations take the yaw that turns the right palm's normal toward this world
            direction (+y: toward the robot's left, where the left hand holds the object from), within
            +-``palm_facing_spread_deg``; the rest keep a uniform yaw. None: all uniform.
        min_functional_distance_m: supportive grasps whose centre lies closer than this to the
            functional point (the trigger, the handle) are skipped: the right hand closes there, and a
            gripper next to it blocks the functional grasp or is pushed off by it [m].
        quality_weight: weight of a second cost component added to Eq. 2 (the paper leaves room for
            more): ``quality_weight * (1 - quality_i / max quality)`` of the supportive grasp q_i, so
            h* prefers a firm supportive grasp to a weaker one with joints slightly farther from their
            limits; 0 is the paper's cost alone. The total then lies in [0, 1 + quality_weight].
        centre_weight: weight of a third cost component, ``centre_weight * d_i / max d`` of the supportive
            grasp's distance d_i to the object's centroid (of ``object_points_world``): gravity's torque
            about the fingers grows with it, and the object turns in the gripper while it is carried;
            0 leaves it out.
        closed_hand_check: the behaviours pass the functional grasp's closed finger targets to the search
            (``right_hand_closed``): a candidate must also be collision-free with the right fingers closed
            around the handle, where the left gripper must not be (fingers that stop on it lose the object).
        closed_hand_fraction: where the check puts the fingers: this share of the way from the open to the
            closed targets (1: the targets, which lie past the handle; the can grasp's fingers stop on it at
            0.75-0.95 of the way, placed exactly on the canonical and training cans).
        left_hand_fingers: the behaviours pass the left fingers per supportive grasp (``left_hand``): the
            grasp and its pregrasp are checked with the fingers the grasp leaf comes down with (opened only as
            wide as the grasp needs, where the sampler says so); false: as measured at planning time (open).
        max_seconds: an anytime bound: once a feasible handover is found and this much time has passed, the
            search returns the best so far (``HandoverPlan.budget_hit``); a search that has found none goes on
            to its end. None: Algorithm 1's early stop (``c_stop``) only. The bound unless the search is
            deterministic [s].
        max_evaluations: the same bound for a deterministic search (the lockstep clock): once a feasible
            handover is found and this many candidates T_j have been taken (``HandoverPlan.n_candidates``, over
            all supportive grasps, each whether rejected by reach, IK or collision or costed), the search returns
            the best so far; None: no bound. The seconds are not looked at then.
        seed: seed of the transform sampler and the IK seeds.
    """

    eps_rad: float = 1.0
    c_stop: float = 0.1
    n_transforms: int = 24
    box_min_world: tuple[float, float, float] = (0.30, -0.15, 0.90)
    box_max_world: tuple[float, float, float] = (0.55, 0.15, 1.25)
    max_angle_rad: float = math.pi
    max_grasps: int = 40
    ik_seeds: int = 1
    ik_iters: int = 30
    grasp_ik_seeds: int = 6
    right_contact_radius_m: float = 0.12
    left_contact_radius_m: float = 0.12
    max_object_points: int = 200
    n_local: int = 16
    local_translation_m: float = 0.05
    local_angle_rad: float = math.radians(30.0)
    object_up_tolerance_deg: float | None = None
    min_hand_distance_m: float = 0.0
    min_functional_distance_m: float = 0.0
    palm_facing_world: tuple[float, float, float] | None = None
    palm_facing_fraction: float = 0.5
    palm_facing_spread_deg: float = 45.0
    quality_weight: float = 0.0
    centre_weight: float = 0.0
    closed_hand_check: bool = True
    closed_hand_fraction: float = 1.0
    left_hand_fingers: bool = True
    max_seconds: float | None = None
    max_evaluations: int | None = None
    seed: int = 0

    def __post_init__(self) -> None:
        check_ranges(self, non_negative=("min_hand_distance_m", "min_functional_distance_m", "quality_weight",
                                         "centre_weight"), fraction=("closed_hand_fraction",))
        if self.max_seconds is not None and not (self.max_seconds > 0 and math.isfinite(self.max_seconds)):
            raise InvalidInput(f"HandoverParams.max_seconds must be > 0 (or null), got {self.max_seconds}")
        if self.max_evaluations is not None and not int(self.max_evaluations) >= 1:
            raise InvalidInput(f"HandoverParams.max_evaluations must be >= 1 (or null), got {self.max_evaluations}")
        if not 0.0 <= self.palm_facing_fraction <= 1.0 or not 0.0 <= self.palm_facing_spread_deg <= 180.0:
            raise InvalidInput("HandoverParams.palm_facing_fraction must lie in [0, 1] and palm_facing_spread_deg "
                               f"in [0, 180], got {self.palm_facing_fraction}, {self.palm_facing_spread_deg}")
        if self.object_up_tolerance_deg is not None and not 0.0 <= self.object_up_tolerance_deg <= 180.0:
            raise InvalidInput(f"HandoverParams.object_up_tolerance_deg must lie in [0, 180], "
                               f"got {self.object_up_tolerance_deg}")
        if not (self.eps_rad > 0 and math.isfinite(self.eps_rad)):
            raise InvalidInput(f"HandoverParams.eps_rad must be > 0, got {self.eps_rad}")
        if not 0.0 <= self.c_stop <= 1.0:
            raise InvalidInput(f"HandoverParams.c_stop must lie in [0, 1], got {self.c_stop}")
        for name in ("n_transforms", "max_grasps", "ik_seeds", "ik_iters", "grasp_ik_seeds", "max_object_points"):
            if int(getattr(self, name)) < 1:
                raise InvalidInput(f"HandoverParams.{name} must be >= 1, got {getattr(self, name)}")
        if self.n_local < 0:
            raise InvalidInput(f"HandoverParams.n_local must be >= 0, got {self.n_local}")
        lo, hi = np.asarray(self.box_min_world, float), np.asarray(self.box_max_world, float)
        if lo.shape != (3,) or hi.shape != (3,) or not np.all(lo <= hi):
            raise InvalidInput(f"HandoverParams box must be two (3,) corners with min <= max, got {lo}, {hi}")
        if not 0.0 <= self.max_angle_rad <= math.pi or not 0.0 <= self.local_angle_rad <= math.pi:
            raise InvalidInput("HandoverParams angles must lie in [0, pi]")


@dataclass(frozen=True)
class HandoverPlan:
    """Result of Algorithm 1; ``found`` False comes with ``reason`` = ``handover_infeasible: ...``.

    Attributes:
        found: a feasible, collision-free handover configuration exists among the samples.
        q_star: (4, 4) ``left_ee`` pose at the handover, world (None when not found).
        f_star: (4, 4) ``right_palm_center`` pose at the handover, world.
        q_left: (7,) left arm joints at the handover [rad]. q_right: (7,) right arm joints.
        cost: Eq. 2 cost of (q_left, q_right) plus the supportive grasp's quality term (1.0 when not found).
        grasp_index: index into the input grasps of the supportive grasp used (-1: none).
        T_j: (4, 4) the world-frame rigid transform applied to the grasp, the functional grasp
            and the object: ``q_star = T_j q``, ``f_star = T_j f``.
        T_world_object_handover: (4, 4) object pose at the handover (``T_j T_world_object``)
            when the object pose was given.
        q_grasp_left: (7,) left arm joints at the chosen supportive grasp (on the table).
        q_pregrasp_left: (7,) left arm joints at its pregrasp.
        reason: empty on success.
        rejected: counts of rejected grasps/candidates by why (keys in ``REJECT_KEYS``).
        n_evaluated: handover candidates that reached the cost.
        seconds: wall-clock compute [s].
        budget_hit: the search stopped at its budget with the best handover so far (``HandoverParams.max_seconds``,
            or ``max_evaluations`` when deterministic).
        n_candidates: candidates T_j taken (the unit of ``HandoverParams.max_evaluations``).
    """

    found: bool
    q_star: np.ndarray | None
    f_star: np.ndarray | None
    q_left: np.ndarray | None
    q_right: np.ndarray | None
    cost: float
    grasp_index: int
    T_j: np.ndarray | None
    T_world_object_handover: np.ndarray | None
    q_grasp_left: np.ndarray | None
    q_pregrasp_left: np.ndarray | None
    reason: str
    rejected: dict[str, int] = field(default_factory=dict)
    n_evaluated: int = 0
    seconds: float = 0.0
    budget_hit: bool = False
    n_candidates: int = 0


def closed_hand_check_targets(params: HandoverParams, open_targets: Mapping[str, float],
                              closed_targets: Mapping[str, float]) -> dict[str, float] | None:
    """The right fingers' joints [rad] the handover search checks closed (``params.closed_hand_fraction`` of
    the way from ``open_targets`` to ``closed_targets``), or None with ``closed_hand_check`` off."""
    if not params.closed_hand_check:
        return None
    f = params.closed_hand_fraction
    return {j: float(open_targets.get(j, 0.0)) + f * (float(v) - float(open_targets.get(j, 0.0)))
            for j, v in closed_targets.items()}


def left_fingers(params: HandoverParams, model: Any, pad_thickness_m: float) -> SupportivePreshape | None:
    """The left fingers per supportive grasp the search checks (``params.left_hand_fingers``), or None."""
    if not params.left_hand_fingers:
        return None
    return SupportivePreshape(model, model.cfg.hand_preset("left", "open"), model.cfg.hand_preset("left", "closed"),
                              pad_thickness_m)
