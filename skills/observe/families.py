"""Arm configurations of the view-pose candidates, one family at a time (closed-form S-R-S IK).

A *family* is the set of view-pose candidates with one position and one approach axis: they
differ only in the roll about the tool z. When ``left_ee`` sits on the left arm's last joint
axis, a roll is that joint alone, so one arm configuration serves the whole family; when the
arm is an S-R-S arm (:mod:`skills.kinematics.srs_ik`), every configuration of the family is
known in closed form along the elbow swivel. :class:`FamilySearch` picks, per family, a
configuration without a contact that the roll cannot change:

- contacts the last joint cannot change are those between bodies it does not move: the arm up
  to its last link when that link is round about the axis, the other arm, the torso;
- with round links 1-6, the Euler branches of one elbow position are one arm (one is kept);
- a wrist folded onto the forearm (their two round links touching) only gets worse as the wrist
  bends further (joint 6), so every configuration bent at least as far as one seen folded is
  skipped without a check; and without allowed contacts, so is every configuration whose fixed
  spheres reach into the static world (the collision check's own world test);
- the remaining ones are checked in full, the largest world clearance first, a few at most.

Each roll of the family is then the chosen configuration with the last joint turned.
"""

from __future__ import annotations

import math
import re
import weakref
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from skills.kinematics.collision import AllowedContact, CollisionModel
from skills.kinematics.srs_ik import BRANCHES, SrsArm, srs_arm, srs_ik

SWIVEL_GRID_RAD = np.radians(np.arange(-180.0, 180.0, 10.0))  # elbow swivel angles tried per family
ARM_CHECKS = 6  # full collision checks per family at most
_WORLD_CONTACT = re.compile(r"^world: (\S+) \(")
_SELF_CONTACT = re.compile(r"^self: (\S+) vs (\S+)$")


@dataclass(frozen=True)
class RollModel:
    """How the left arm's last joint turns ``left_ee`` about its z, and what it leaves in place.

    Attributes:
        arm: the left arm's S-R-S geometry with ``left_ee`` as its tool.
        fixed_links: links whose collision geometry the last joint leaves where it is.
        round_joints: the links of joints 1-6 are round about their joint axes, so the branches
            of one elbow position are one and the same arm (:func:`one_per_elbow`).
        fold_links: the forearm (joint 5's link) and the round link on joint 7: their relative
            pose is the wrist bend (joint 6) alone and they only come closer as it grows.
        fixed_spheres: (K,) which of the collision model's spheres lie on ``fixed_links``.
    """

    arm: SrsArm
    fixed_links: frozenset[str]
    round_joints: bool
    fold_links: frozenset[str] | None
    fixed_spheres: np.ndarray


_MODELS: weakref.WeakKeyDictionary[CollisionModel, RollModel | None] = weakref.WeakKeyDictionary()


def _round_about_z(kind: str, T_joint_geom: np.ndarray) -> bool:
    """A cylinder along its joint's z axis or a sphere on it looks the same at any joint angle."""
    on_axis = bool(np.linalg.norm(T_joint_geom[:2, 3]) < 1e-9)
    if kind == "sphere":
        return on_axis
    return kind == "cylinder" and on_axis and abs(abs(float(T_joint_geom[2, 2])) - 1.0) < 1e-9


def roll_model(cm: CollisionModel, q_full: np.ndarray) -> RollModel | None:
    """The roll model of ``cm``'s robot (cached per collision model), or None when the left arm
    is not an S-R-S arm or ``left_ee`` is not on its last joint's axis."""
    if cm in _MODELS:
        return _MODELS[cm]
    robot = cm.robot
    chain = robot.chains["left"]
    arm = srs_arm(robot, "left", robot.default_frame("left"), q_full)
    model = None
    if arm is not None and np.linalg.norm(arm.T_last_tool[:2, 3]) < 1e-9 and abs(arm.T_last_tool[2, 2] - 1.0) < 1e-9:
        joint_ids = [robot.model.getJointId(j) for j in chain.joint_names]

        def moved(joint_id: int) -> bool:  # the last joint or below it
            while joint_id > 0:
                if joint_id == joint_ids[-1]:
                    return True
                joint_id = robot.model.parents[joint_id]
            return False

        fixed: dict[str, bool] = {}
        round_link: dict[str, bool] = {}
        joints_of: dict[str, set[int]] = {}
        for g in cm.geoms:
            is_round = _round_about_z(g.kind, g.T_joint_geom)
            fixed[g.link] = fixed.get(g.link, True) and (not moved(g.joint_id) or (g.joint_id == joint_ids[-1]
                                                                                  and is_round))
            round_link[g.link] = round_link.get(g.link, True) and is_round
            joints_of.setdefault(g.link, set()).add(g.joint_id)

        def round_links_on(joint_id: int) -> list[str]:
            return [k for k, js in joints_of.items() if js == {joint_id} and round_link[k]]

        round_joints = all(round_links_on(joint_ids[i]) and not any(
            joint_ids[i] in js and not round_link[k] for k, js in joints_of.items()) for i in range(6))
        forearm, wrist = round_links_on(joint_ids[4]), round_links_on(joint_ids[6])
        fold = frozenset((forearm[0], wrist[0])) if len(forearm) == 1 and len(wrist) == 1 else None
        fixed_links = frozenset(k for k, f in fixed.items() if f)
        model = RollModel(arm, fixed_links, round_joints, fold,
                          np.array([cm.geoms[g].link in fixed_links for g in cm.spheres.geom], dtype=bool))
    _MODELS[cm] = model
    return model


def contact_fixed(reason: str, model: RollModel) -> bool:
    """The reported contact is between bodies the last joint does not move (every roll of the
    same arm configuration has it). Report formats not known here count as moved."""
    m = _WORLD_CONTACT.match(reason)
    if m:
        return m.group(1) in model.fixed_links
    m = _SELF_CONTACT.match(reason)
    return m is not None and m.group(1) in model.fixed_links and m.group(2) in model.fixed_links


def folded(reason: str, model: RollModel) -> bool:
    """The reported contact is the wrist folded onto the forearm (``RollModel.fold_links``)."""
    m = _SELF_CONTACT.match(reason)
    return m is not None and model.fold_links is not None and frozenset(m.groups()) == model.fold_links


def one_per_elbow(qs: np.ndarray, ok: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """One solution (P, 7) per elbow position of :func:`srs_ik` over a uniform full-turn swivel
    grid of even size P, and whether it exists (P,). With round links the Euler branches of the
    shoulder and the wrist move no geometry, and the bent-back elbow at psi is the elbow at
    psi + pi, so the branches of psi_k and psi_(k + P/2) are one arm; the first within the limits
    stands for it."""
    n = len(qs) // BRANCHES
    q = qs.reshape(n, 2, BRANCHES // 2, 7)
    good = ok.reshape(n, 2, BRANCHES // 2)
    shifted = (np.arange(n) + n // 2) % n
    alias_q = np.concatenate([q[:, 0], q[shifted, 1]], axis=1)  # (P, BRANCHES, 7)
    alias_ok = np.concatenate([good[:, 0], good[shifted, 1]], axis=1)  # (P, BRANCHES)
    first = np.argmax(alias_ok, axis=1)
    return alias_q[np.arange(n), first], np.asarray(alias_ok.any(axis=1), dtype=bool)


def with_roll(q_arm: np.ndarray, R_world_ee: np.ndarray, T_target: np.ndarray, arm: SrsArm) -> np.ndarray | None:
    """``q_arm`` (7,) with the last joint turned so that ``left_ee`` (at rotation ``R_world_ee``)
    takes the target's roll (its z axis already matches), or None outside the joint's limits."""
    M = R_world_ee.T @ T_target[:3, :3]  # Rz(delta)
    q7 = float(q_arm[-1]) + math.atan2(M[1, 0], M[0, 0])
    for q7_try in (q7, q7 - 2 * math.pi, q7 + 2 * math.pi):
        if arm.lower[-1] <= q7_try <= arm.upper[-1]:
            out = q_arm.copy()
            out[-1] = q7_try
            return out
    return None


class FamilySearch:
    """Arm configurations per family for one view-pose search (see the module doc).

    Args:
        cm: the collision model (held object set). model: its roll model.
        q_full: (31,) the current configuration (everything but the left arm stays).
        allowed: allowed contacts of the checks.
    """

    def __init__(self, cm: CollisionModel, model: RollModel, q_full: np.ndarray,
                 allowed: Sequence[AllowedContact] = ()) -> None:
        self.cm, self.model, self.q_full, self.allowed = cm, model, q_full, tuple(allowed)
        self.fold_min = math.inf  # smallest wrist bend |q6| seen folded [rad]
        self.solves = 0  # families solved
        self.checks = 0  # full collision checks made

    def arm_for(self, T_world_ee: np.ndarray) -> tuple[np.ndarray, np.ndarray] | None:
        """A configuration (7,) of ``T_world_ee``'s family without a contact that its roll cannot
        change, and ``T_world_ee``'s rotation (3, 3) it was solved for; None when none is found."""
        cm, model, robot = self.cm, self.model, self.cm.robot
        self.solves += 1
        qs, ok = srs_ik(model.arm, T_world_ee, SWIVEL_GRID_RAD)
        if model.round_joints:
            qs, ok = one_per_elbow(qs, ok)
        qs = qs[ok]
        bend = np.abs(qs[:, 5])
        qs, bend = qs[bend < self.fold_min], bend[bend < self.fold_min]
        if self.allowed:
            order = np.argsort(bend, kind="stable")
        else:
            mask = model.fixed_spheres
            centres = [cm.sphere_centers(robot.with_arm(self.q_full, "left", q_arm))[0][mask] for q_arm in qs]
            radii = cm.spheres.radius[mask]
            clearance = (cm.world_clearance(np.concatenate(centres), np.tile(radii, len(qs))).reshape(len(qs), -1)
                         .min(axis=1) if len(qs) else np.zeros(0))
            keep = np.flatnonzero(clearance >= cm.params.world_margin_m)
            order = keep[np.argsort(-clearance[keep], kind="stable")]
        checks = 0
        for i in order:
            if bend[i] >= self.fold_min:
                continue
            if checks >= ARM_CHECKS:
                break
            checks += 1
            self.checks += 1
            check = cm.check(robot.with_arm(self.q_full, "left", qs[i]), self.allowed)
            if check.free or not contact_fixed(check.reason, model):
                return qs[i], T_world_ee[:3, :3].copy()
            if folded(check.reason, model):
                self.fold_min = min(self.fold_min, float(bend[i]))
        return None
