"""Seeded search for a category's canonical functional grasp in the stand-in.

``.venv/bin/python -m sim.objects.functional_search --category spray_bottle --trials 150 --seed 0``

Prints the best candidates (palm yaw/roll, palm offset from the functional point, finger targets)
as JSON lines; ``sim/objects/category_files.py`` holds the chosen one. A candidate is kept only if

1. the open hand keeps ``--clearance-mm`` from the object at the grasp pose and along the straight
   approach from the pregrasp (the left gripper that holds the object in a handover is compliant:
   a hand that runs into the object pushes it out of the grip), checked with PyBullet's closest
   points on the object's collision geometry, and
2. the scripted grasp is functional (DESIGN.md §4, judged by ``SimBackend.evaluate``) with the object
   held by a *soft* fixture (``--holder-force-n``, standing in for the supportive gripper) during the
   approach and the closing, released before the lift: on the canonical model and on training
   instances (the palm keeps its offset from each instance's functional point, as registration
   transfers it). Held-out instances are never used. ``--train N`` picks N training instances at random,
   ``--instances NAME ...`` names training or validation ones; finger targets are kept within the URDF's
   joint limits.

The best candidates are then re-run under palm-pose perturbations (+-4 mm, +-4 deg) on the canonical
model and ranked by how many stay functional.

Checks run the committed grasp, placed exactly, on one split and print one JSON line per trial and a
summary: ``--check-training`` (canonical model and training instances), ``--check-validation`` (the
validation instances: where the grasp is tuned and confirmed), ``--check-held-out`` (the test instances:
an evaluation, never an input). ``--check-perturbations N`` adds N palm-pose perturbations per instance
(the same N for every instance, seeded by ``--seed``); ``--offset-x-mm X ...`` runs variants of the
committed grasp with the palm centre X mm from the functional point along the palm normal. The summary
also tells, per finger joint, how often it closed fully (nothing stopped it) in trials the hand held and
in trials it dropped, at the close and when the hand squeezes again after the hold (as the executive
checks a hold), and how the grasp's ``hold_joints`` rule judges the trials (``hold_verdicts``: a held
trial where a hold joint closed fully at the re-squeeze is a false drop; a dropped one is caught).

    .venv/bin/python -m sim.objects.functional_search --category spray_bottle --check-validation \
        --check-perturbations 10 --seed 0 --offset-x-mm -60.9 -51.9
"""

from __future__ import annotations

import argparse
import json
import sys
from dataclasses import asdict, dataclass, replace
from pathlib import Path
from typing import Any

import numpy as np
import pybullet as pb
from scipy.spatial.transform import Rotation

from core.objects.category import CategoryConfig, load_category
from core.objects.instance import Instance, load_instance
from sim.backend import SimBackend
from sim.object_loader import quat_from_matrix
from sim.objects.category_files import GRASP, palm_rotation
from sim.scripted_ik import solve_arm_ik

# object pose of the trials (upright, in mid-air in front of the right arm)
OBJECT_XYZ = {"spray_bottle": (0.75, -0.1, 0.85), "watering_can": (0.60, -0.15, 0.80)}
HAND_PREFIX = ("right_hand", "right_thumb", "right_index", "right_middle", "right_ring", "right_little",
               "right_flange", "right_arm_link7")


@dataclass(frozen=True)
class Candidate:
    """One functional grasp: palm rotation (yaw about object z, then roll about the palm normal),
    palm centre offset from the functional point in the palm frame [m], finger targets [rad]."""

    yaw_deg: float
    roll_deg: float
    offset_m: tuple[float, float, float]
    closed: tuple[float, ...]

    def R_object_palm(self, category: str) -> np.ndarray:
        return palm_rotation(category, self.yaw_deg, self.roll_deg)

    def T_object_palm(self, category: str, point: np.ndarray) -> np.ndarray:
        T = np.eye(4)
        T[:3, :3] = self.R_object_palm(category)
        T[:3, 3] = np.asarray(point) + T[:3, :3] @ np.asarray(self.offset_m)
        return T


def _T(xyz: np.ndarray) -> np.ndarray:
    T = np.eye(4)
    T[:3, 3] = xyz
    return T


class Bench:
    """One stand-in reused for every trial."""

    def __init__(self, category: CategoryConfig, clearance_m: float, holder_force_n: float) -> None:
        self.cat = category
        self.backend = SimBackend()
        self.robot, self.client = self.backend.robot, self.backend.world.client
        self.clearance_m = clearance_m
        self.holder_force_n = holder_force_n
        self.hand_links = [i for n, i in self.robot.link_index.items() if n.startswith(HAND_PREFIX)]

    def close(self) -> None:
        self.backend.close()

    def within_limits(self, cand: Candidate) -> Candidate:
        """``cand`` with its finger targets clipped to the URDF limits (the driver rejects targets beyond them)."""
        cols = [self.robot.index_of(n) for n in self.cat.grasp.joints]
        closed = np.clip(np.asarray(cand.closed), self.robot.lower[cols], self.robot.upper[cols])
        return Candidate(cand.yaw_deg, cand.roll_deg, cand.offset_m, tuple(round(float(v), 3) for v in closed))

    def _place(self, inst: Instance) -> tuple[np.ndarray, int]:
        T_wo = _T(np.asarray(OBJECT_XYZ[self.cat.name]))
        obj = self.backend.place_object(inst, T_wo)
        T_com = T_wo @ obj.T_object_com
        fixture = pb.createConstraint(obj.body, -1, -1, -1, pb.JOINT_FIXED, [0, 0, 0], [0, 0, 0],
                                      T_com[:3, 3].tolist(), childFrameOrientation=quat_from_matrix(T_com[:3, :3]),
                                      physicsClientId=self.client)
        pb.changeConstraint(fixture, maxForce=self.holder_force_n, physicsClientId=self.client)
        return T_wo, fixture

    def _path(self, T_grasp: np.ndarray, n: int = 8) -> list[np.ndarray]:
        off = np.asarray(self.cat.grasp.pregrasp_offset_m, dtype=float)
        return [T_grasp @ _T((1.0 - a) * off) for a in np.linspace(0.0, 1.0, n)]

    def _ik_path(self, path: list[np.ndarray]) -> list[dict[str, float]] | None:
        out, seed = [], None
        for T in path:
            r = solve_arm_ik(self.robot, "right_arm", "right_palm_center", T, q_seed=seed)
            if not r.found:
                return None
            out.append(r.q)
            seed = r.q
        return out

    def clearance(self, inst: Instance, cand: Candidate) -> float:
        """Smallest distance [m] of the open hand to the object along the approach (no physics)."""
        self.robot.reset({**dict(self.robot.config.home), **self.cat.grasp.open_map()})
        T_wo, fixture = self._place(inst)
        pb.removeConstraint(fixture, physicsClientId=self.client)
        T_grasp = T_wo @ cand.T_object_palm(self.cat.name, inst.functional_point)
        qs = self._ik_path(self._path(T_grasp))
        if qs is None:
            return -np.inf
        body = self.backend.object.body  # type: ignore[union-attr]
        worst = np.inf
        for q in qs:
            self.robot.reset({**dict(self.robot.config.home), **self.cat.grasp.open_map(), **q})
            for c in pb.getClosestPoints(self.robot.body, body, 0.05, physicsClientId=self.client):
                if c[3] in self.hand_links:
                    worst = min(worst, float(c[8]))
        return worst

    def _drive(self, q_from: dict[str, float], q_to: dict[str, float], duration_s: float) -> None:
        h = self.backend.world.params.timestep_s
        steps = max(1, int(duration_s / h))
        for k in range(1, steps + 1):
            a = 0.5 - 0.5 * np.cos(np.pi * k / steps)
            self.robot.set_targets({n: q_from[n] + a * (q_to[n] - q_from[n]) for n in q_to})
            self.backend.step(h)

    def _stalled(self, closed: dict[str, float]) -> list[str]:
        """The right-hand joints that stopped short of ``closed`` [rad]: as the hand reported at its settle, or, if
        it has not settled yet, those farther than its ``reach_tol`` from their targets."""
        settled = self.backend.hand_settled("right")
        if settled is not None:
            return sorted(settled.stalled)
        q, _, _ = self.robot.state()
        tol = self.backend.hands["right"].params.reach_tol
        return sorted(n for n, v in closed.items() if abs(float(q[self.robot.index_of(n)]) - v) > tol)

    def trial(self, inst: Instance, cand: Candidate, perturb: np.ndarray | None = None) -> dict[str, Any]:
        """Approach (soft holder), close, release, lift 10 cm, hold 2 s: the stand-in's verdict, and the hand
        joints that stopped short of their closed targets at the close (``stalled``, holder still on) and when the
        hand squeezes again after the hold (``stalled_resqueeze``, as the executive checks a hold)."""
        cat = self.cat
        self.robot.reset({**dict(self.robot.config.home), **cat.grasp.open_map()})
        T_wo, fixture = self._place(inst)
        self.backend.step(0.2)
        T_grasp = T_wo @ cand.T_object_palm(cat.name, inst.functional_point)
        if perturb is not None:
            T_grasp = T_grasp @ perturb
        path = self._path(T_grasp)
        T_lift = T_grasp.copy()
        T_lift[2, 3] += 0.10
        qs = self._ik_path([*path, T_lift])
        if qs is None:
            return {"ik": False, "functional": False, "held": False, "tip_mm": np.inf, "palm_mm": np.inf,
                    "judged_mm": np.inf, "stalled": [], "stalled_resqueeze": []}
        q_now = {n: float(self.robot.targets()[self.robot.index_of(n)]) for n in qs[0]}
        self._drive(q_now, qs[0], 1.5)
        for a, b in zip(qs[:-2], qs[1:-1], strict=True):
            self._drive(a, b, 1.2 / (len(qs) - 2))
        self.backend.step(0.2)
        closed = dict(zip(cat.grasp.joints, cand.closed, strict=True))
        self.backend.command_hand("right", closed, cat.grasp.effort_map())
        self.backend.step(1.5)
        stalled = self._stalled(closed)
        pb.removeConstraint(fixture, physicsClientId=self.client)
        self.backend.step(0.3)
        self._drive(qs[-2], qs[-1], 1.5)
        r = self.backend.evaluate(hold_s=2.0)
        # the executive's hold check (verify_right_hold): squeeze again once the other hand is away; the joints
        # that stop short now hold something (the verdict above is already taken)
        self.backend.command_hand("right", closed, cat.grasp.effort_map())
        self.backend.step(1.0)
        return {"ik": True, "functional": bool(r["functional_success"]), "held": bool(r["grasp_success"]),
                "tip_mm": 1000 * r["index_tip_distance_m"], "palm_mm": 1000 * r["palm_distance_m"],
                "judged_mm": 1000 * r["functional_distance_m"], "stalled": stalled,
                "stalled_resqueeze": self._stalled(closed)}


# the search box per category: palm yaw [deg], roll [deg], offset of the palm centre from the functional
# point in the palm frame [m] (x: along the palm normal, z: along the fingers), finger targets [rad]
SEARCH_BOX: dict[str, dict[str, Any]] = {
    "spray_bottle": {"yaw_deg": (-45.0, 20.0), "roll_deg": (-15.0, 15.0),
                     "offset_m": ((-0.075, -0.035), (-0.06, -0.01), (-0.085, -0.035))},
    "watering_can": {"yaw_deg": (-10.0, 10.0), "roll_deg": (-10.0, 10.0),
                     "offset_m": ((-0.03, 0.0), (-0.03, 0.01), (-0.03, 0.01))},
}


def sample_candidate(category: str, base: Candidate, rng: np.random.Generator) -> Candidate:
    """A random candidate: pose uniform in ``SEARCH_BOX``, finger targets ``base`` +-0.3 rad."""
    box = SEARCH_BOX[category]
    off = [rng.uniform(lo, hi) for lo, hi in box["offset_m"]]
    closed = np.asarray(base.closed) + rng.uniform(-0.3, 0.3, len(base.closed))
    return Candidate(round(float(rng.uniform(*box["yaw_deg"])), 2), round(float(rng.uniform(*box["roll_deg"])), 2),
                     (round(float(off[0]), 4), round(float(off[1]), 4), round(float(off[2]), 4)),
                     tuple(round(float(v), 3) for v in closed))


def sample_local(base: Candidate, rng: np.random.Generator, offset_m: float, angle_deg: float,
                 finger_rad: float) -> Candidate:
    """A candidate near ``base``: offsets +-offset_m, yaw and roll +-angle_deg, finger targets +-finger_rad."""
    off = np.asarray(base.offset_m) + rng.uniform(-offset_m, offset_m, 3)
    closed = np.asarray(base.closed) + rng.uniform(-finger_rad, finger_rad, len(base.closed))
    return Candidate(round(float(base.yaw_deg + rng.uniform(-angle_deg, angle_deg)), 2),
                     round(float(base.roll_deg + rng.uniform(-angle_deg, angle_deg)), 2),
                     (round(float(off[0]), 4), round(float(off[1]), 4), round(float(off[2]), 4)),
                     tuple(round(float(v), 3) for v in closed))


def judged_mm(outcome: dict[str, Any]) -> float:
    """The distance the functional verdict is judged by (DESIGN.md §4; the category's ``success`` frame) [mm]."""
    return float(outcome["judged_mm"])


def perturbations(rng: np.random.Generator, n: int) -> list[np.ndarray]:
    """Palm-pose errors: +-4 mm along and +-4 deg about each axis (uniform)."""
    out = []
    for _ in range(n):
        T = np.eye(4)
        T[:3, :3] = Rotation.from_euler("xyz", rng.uniform(-4, 4, 3), degrees=True).as_matrix()
        T[:3, 3] = rng.uniform(-0.004, 0.004, 3)
        out.append(T)
    return out


def current(category: str) -> Candidate:
    """The grasp ``sim/objects/category_files.py`` writes now (the search starts from its finger targets)."""
    g = GRASP[category]
    return Candidate(float(g["yaw_deg"]), float(g["roll_deg"]), tuple(g["offset_m"]), tuple(g["closed"]))


def hold_joint_counts(rows: list[dict[str, Any]], joints: tuple[str, ...],
                      key: str = "stalled_resqueeze") -> dict[str, dict[str, int]]:
    """Per finger joint: in how many held and dropped trials it closed fully (is not in ``key``: ``stalled`` at
    the close, ``stalled_resqueeze`` when the hand squeezes again after the hold)."""
    held = [r for r in rows if r["held"]]
    dropped = [r for r in rows if r["ik"] and not r["held"]]
    return {j: {"closed_fully_held": sum(j not in r[key] for r in held), "held": len(held),
                "closed_fully_dropped": sum(j not in r[key] for r in dropped), "dropped": len(dropped)}
            for j in joints}


def hold_verdicts(rows: list[dict[str, Any]], hold_joints: tuple[str, ...]) -> dict[str, int]:
    """How the executive's rule "a hold joint closed fully at the re-squeeze: the hand holds nothing" judges the
    trials: ``false_drops`` of the ``held`` trials it would call lost, ``caught`` of the ``dropped`` ones."""
    def loose(r: dict[str, Any]) -> bool:
        return any(j not in r["stalled_resqueeze"] for j in hold_joints)

    held = [r for r in rows if r["held"]]
    dropped = [r for r in rows if r["ik"] and not r["held"]]
    return {"false_drops": sum(loose(r) for r in held), "held": len(held),
            "caught": sum(loose(r) for r in dropped), "dropped": len(dropped)}


def run_check(cat: CategoryConfig, folders: list[Path], args: argparse.Namespace) -> int:
    """The committed grasp (or its ``--offset-x-mm`` variants) on ``folders``: a JSON line per trial, a summary
    per variant."""
    base = current(cat.name)
    variants = ([replace(base, offset_m=(round(x / 1000.0, 4), *base.offset_m[1:])) for x in args.offset_x_mm]
                if args.offset_x_mm else [base])
    errors = perturbations(np.random.default_rng(args.seed), args.check_perturbations)
    bench = Bench(cat, args.clearance_mm / 1000.0, args.holder_force_n)
    try:
        for cand in variants:
            rows: list[dict[str, Any]] = []
            perturbed: list[dict[str, Any]] = []
            for folder in folders:
                inst = load_instance(folder)
                out = {**bench.trial(inst, cand), "clearance_mm": 1000 * bench.clearance(inst, cand)}
                rows.append(out)
                print(json.dumps({"offset_x_mm": round(1000 * cand.offset_m[0], 1), "instance": folder.name,
                                  **_rounded(out)}), flush=True)
                for k, T in enumerate(errors):
                    out = bench.trial(inst, cand, T)
                    perturbed.append(out)
                    print(json.dumps({"offset_x_mm": round(1000 * cand.offset_m[0], 1), "instance": folder.name,
                                      "perturbation": k, **_rounded(out)}), flush=True)
            judged = [judged_mm(r) for r in rows]
            counts = hold_joint_counts(rows + perturbed, cat.grasp.joints)
            at_close = hold_joint_counts(rows + perturbed, cat.grasp.joints, "stalled")
            summary: dict[str, Any] = {
                "offset_x_mm": round(1000 * cand.offset_m[0], 1),
                "functional": sum(bool(r["functional"]) for r in rows), "held": sum(bool(r["held"]) for r in rows),
                "of": len(rows),
                "judged_mm_median": round(float(np.median(judged)), 1), "judged_mm_max": round(float(max(judged)), 1),
                "clearance_mm_min": round(float(min(r["clearance_mm"] for r in rows)), 1)}
            if perturbed:
                summary.update(perturbed_functional=sum(bool(r["functional"]) for r in perturbed),
                               perturbed_held=sum(bool(r["held"]) for r in perturbed), perturbed_of=len(perturbed),
                               perturbed_judged_mm_median=round(float(np.median(
                                   [judged_mm(r) for r in perturbed])), 1))
            summary.update(hold_joints=list(cat.grasp.hold_joints),
                           hold_verdicts=hold_verdicts(rows + perturbed, cat.grasp.hold_joints),
                           closed_fully_resqueeze={j: c for j, c in counts.items()
                                                   if c["closed_fully_held"] or c["closed_fully_dropped"]},
                           closed_fully_at_close={j: c for j, c in at_close.items()
                                                  if c["closed_fully_held"] or c["closed_fully_dropped"]})
            print(json.dumps(summary), flush=True)
    finally:
        bench.close()
    return 0


def _rounded(out: dict[str, Any]) -> dict[str, Any]:
    return {k: round(float(v), 1) if isinstance(v, float) else v for k, v in out.items()}


def main(argv: list[str] | None = None) -> int:

    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--category", default="spray_bottle", choices=sorted(OBJECT_XYZ))
    ap.add_argument("--trials", type=int, default=150)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--train", type=int, default=3, help="training instances checked besides the canonical one")
    ap.add_argument("--instances", nargs="+", metavar="NAME",
                    help="search on these training or validation instances (folder names) instead of --train random "
                         "training ones")
    ap.add_argument("--clearance-mm", type=float, default=3.0)
    ap.add_argument("--holder-force-n", type=float, default=30.0)
    ap.add_argument("--keep", type=int, default=5, help="candidates re-run under perturbations")
    ap.add_argument("--perturbations", type=int, default=10)
    ap.add_argument("--local", action="store_true",
                    help="sample around the committed grasp (offsets +-8 mm, yaw/roll +-8 deg, fingers +-0.2 rad) "
                         "and rank the candidates functional on every instance by their worst judged distance "
                         "(index tip or palm to the functional point) instead of by clearance")
    check = ap.add_mutually_exclusive_group()
    check.add_argument("--check-held-out", action="store_true",
                       help="only run the committed grasp, placed exactly, on the held-out instances and print the "
                            "stand-in's verdicts (an evaluation: the search never sees them)")
    check.add_argument("--check-training", action="store_true",
                       help="only run the committed grasp, placed exactly, on the canonical model and every training "
                            "instance: the open hand's clearance and the stand-in's verdict per instance, then a "
                            "summary")
    check.add_argument("--check-validation", action="store_true",
                       help="only run the committed grasp, placed exactly, on every validation instance (as "
                            "--check-training): where the grasp's palm offset and hold joints are confirmed")
    ap.add_argument("--check-perturbations", type=int, default=0, metavar="N",
                    help="in a check, also run each instance under N palm-pose perturbations (+-4 mm, +-4 deg; "
                         "seeded by --seed, the same N for every instance)")
    ap.add_argument("--offset-x-mm", type=float, nargs="+", metavar="X",
                    help="in a check, run the committed grasp with the palm centre X mm from the functional point "
                         "along the palm normal instead (one variant per value)")
    args = ap.parse_args(argv)
    cat = load_category(args.category)
    if args.check_perturbations < 0:
        ap.error(f"--check-perturbations must be >= 0, got {args.check_perturbations}")
    if args.check_held_out or args.check_training or args.check_validation:
        folders = (cat.instance_folders("test") if args.check_held_out
                   else cat.instance_folders("validation") if args.check_validation
                   else [cat.canonical().folder, *cat.instance_folders("train")])
        return run_check(cat, folders, args)
    if args.offset_x_mm or args.check_perturbations:
        ap.error("--offset-x-mm and --check-perturbations apply to a check (--check-training, --check-validation, "
                 "--check-held-out)")
    rng = np.random.default_rng(args.seed)
    canonical = cat.canonical()
    train = [load_instance(f) for f in cat.instance_folders("train")]
    if args.instances:
        by_name = {i.folder.name: i for i in train}
        by_name.update({f.name: load_instance(f) for f in cat.instance_folders("validation")})
        unknown = sorted(set(args.instances) - set(by_name))
        if unknown:
            print(f"functional_search: no training or validation instance(s) {unknown}; valid: {sorted(by_name)}",
                  file=sys.stderr)
            return 2
        picks = [by_name[n] for n in args.instances]
    else:
        picks = [train[int(i)] for i in rng.choice(len(train), size=min(args.train, len(train)), replace=False)]
    base = current(args.category)
    bench = Bench(cat, args.clearance_mm / 1000.0, args.holder_force_n)
    found: list[tuple[int, float, Candidate, float, float]] = []
    try:
        for k in range(args.trials):
            if k == 0:
                cand = base
            elif args.local:
                cand = bench.within_limits(sample_local(base, rng, 0.008, 8.0, 0.2))
            else:
                cand = bench.within_limits(sample_candidate(args.category, base, rng))
            gap = min(bench.clearance(i, cand) for i in (canonical, *picks))
            if gap < bench.clearance_m:
                continue
            outcomes = []
            for inst in (canonical, *picks):
                out = bench.trial(inst, cand)
                outcomes.append(out)
                if not out["functional"]:
                    break
            n_ok = sum(bool(o["functional"]) for o in outcomes)
            line = {"trial": k, "clearance_mm": round(1000 * gap, 1), "functional": n_ok,
                    "of": 1 + len(picks), "tip_mm": [round(float(o["tip_mm"]), 1) for o in outcomes],
                    "palm_mm": [round(float(o["palm_mm"]), 1) for o in outcomes], **asdict(cand)}
            print(json.dumps(line), flush=True)
            if n_ok:
                worst = max(judged_mm(o) for o in outcomes)
                found.append((n_ok, worst if args.local else -gap, cand, gap, worst))
        found.sort(key=lambda t: (-t[0], t[1]))
        for n_ok, _, cand, gap, worst in found[: args.keep]:
            runs = [bench.trial(canonical, cand, P)
                    for P in perturbations(np.random.default_rng(args.seed + 1), args.perturbations)]
            kept = sum(bool(r["functional"]) for r in runs)
            print(json.dumps({"candidate": asdict(cand), "instances_functional": n_ok,
                              "clearance_mm": round(1000 * gap, 1), "worst_judged_mm": round(worst, 1),
                              "perturbed_judged_mm_median": round(float(np.median(
                                  [judged_mm(r) for r in runs])), 1),
                              "perturbations_functional": kept, "of": args.perturbations}), flush=True)
    finally:
        bench.close()
    return 0


if __name__ == "__main__":
    sys.exit(main())
