"""``regrasp bench kinematics``: timing figures of the kinematics, motion and view-pose rooms on this machine.

Prints JSON (``--json FILE`` writes it too): wall-clock and process CPU seconds, medians over repetitions.
Scenarios are fixed and seeded; nothing is hard-coded but the scene (the table of ``robot.yaml`` and a post of points).
"""

from __future__ import annotations

import argparse
import time
from collections.abc import Callable
from typing import Any

import numpy as np

from core.robot_config import load_robot_config
from executive.bench import emit
from skills.kinematics.collision import CollisionModel, CollisionParams
from skills.kinematics.distance_field import GridSpec
from skills.kinematics.ik import solve_ik
from skills.kinematics.model import RobotModel
from skills.motion.planner import plan_motion
from skills.motion.timing import time_path
from skills.observe.view_pose import ViewPoseParams, compute_view_pose

HELP = "IK, collision, planning, timing and view-pose figures of this machine (seconds, medians)"


def _down(p: list[float]) -> np.ndarray:
    T = np.eye(4)
    T[:3, :3] = np.diag([1.0, -1.0, -1.0])
    T[:3, 3] = p
    return T


def _timed(fn: Callable[[], Any], n: int) -> tuple[float, float, Any]:
    """Median wall and CPU seconds of n calls, and the last result."""
    wall, cpu, out = [], [], None
    for _ in range(n):
        w, c = time.perf_counter(), time.process_time()
        out = fn()
        wall.append(time.perf_counter() - w)
        cpu.append(time.process_time() - c)
    return float(np.median(wall)), float(np.median(cpu)), out


def measure(seed: int) -> dict[str, Any]:
    """All figures as a dict (seconds unless named otherwise)."""
    rng = np.random.default_rng(seed)
    cfg = load_robot_config()
    robot = RobotModel.from_config(cfg)
    out: dict[str, Any] = {}
    # IK: FK of random configurations, solved from home
    ok_s: list[float] = []
    fail_s: list[float] = []
    for _ in range(300):
        arm = "left" if rng.random() < 0.5 else "right"
        idx = robot.group_indices(arm)
        q = robot.home.copy()
        q[idx] = rng.uniform(robot.lower[idx], robot.upper[idx])
        r = solve_ik(robot, arm, robot.fk(q, robot.default_frame(arm)), rng=rng)
        (ok_s if r.found else fail_s).append(r.seconds)
    out["ik"] = {"trials": 300, "found": len(ok_s), "found_median_s": float(np.median(ok_s)),
                 "not_found_median_s": float(np.median(fail_s)) if fail_s else None}
    # collision checks and the EDT of the default grid
    w, c, cm = _timed(lambda: CollisionModel(robot), 3)
    out["edt_default_grid"] = {"shape": list(CollisionParams().grid.shape), "build_wall_s": w, "build_cpu_s": c}
    qs = [rng.uniform(robot.lower, robot.upper) for _ in range(3000)]
    free = [q for q in qs if cm.is_free(q)][:1000]
    w0, c0 = time.perf_counter(), time.process_time()
    for q in free:
        cm.check(q)
    out["collision_check_free_random"] = {"n": len(free), "per_check_wall_s": (time.perf_counter() - w0) / len(free),
                                          "per_check_cpu_s": (time.process_time() - c0) / len(free)}
    # planning around a post of points (left arm) and its timing
    post_cm = CollisionModel(robot, params=CollisionParams(grid=GridSpec((0.2, -0.5, 0.7), (0.9, 0.7, 1.3), 0.01)))
    post_cm.set_static_points(np.mgrid[0.50:0.60:0.01, 0.15:0.20:0.01, 0.75:1.05:0.01].reshape(3, -1).T)
    qa = robot.with_arm(robot.home, "left", solve_ik(robot, "left", _down([0.55, 0.40, 0.95])).q)
    qb = robot.with_arm(robot.home, "left", solve_ik(robot, "left", _down([0.55, -0.05, 0.95])).q)
    plans, plan_cpu = [], []
    for _ in range(5):
        c0 = time.process_time()
        plans.append(plan_motion(post_cm, qa, qb, ("left_arm",), rng=rng))
        plan_cpu.append(time.process_time() - c0)
    out["plan_around_post"] = {"runs": 5, "found": sum(p.found for p in plans),
                               "seconds_median": float(np.median([p.seconds for p in plans])),
                               "cpu_s_median": float(np.median(plan_cpu)),
                               "waypoints_median": float(np.median([len(p.path) for p in plans]))}
    best = next(p for p in plans if p.found)
    w, c, timed = _timed(lambda: time_path(best.path, best.joint_names, cfg.limits), 5)
    out["ruckig_timing"] = {"waypoints": len(best.path), "wall_s": w, "cpu_s": c,
                            "trajectory_duration_s": timed.trajectory.duration_s}
    # view pose: holding an object after a top grasp; the closed-form family search and the
    # numeric IK per candidate
    q_hold = robot.with_arm(robot.home, "left", solve_ik(robot, "left", _down([0.55, 0.2, 0.85])).q)
    vp: dict[str, Any] = {}
    for name, held in (("no_held_object", None), ("held_sphere_8cm", 0.08)):
        vcm = CollisionModel(robot)
        if held is not None:
            vcm.set_held_object(held, np.array([0.0, 0.0, 0.03]))
        for method, params in (("family_search", ViewPoseParams()), ("ik_per_candidate",
                                                                     ViewPoseParams(family_search=False))):
            compute_view_pose(vcm, q_hold, params)

            def once(model: CollisionModel = vcm, p: ViewPoseParams = params) -> Any:
                return compute_view_pose(model, q_hold, p)

            w, c, res = _timed(once, 10)
            vp.setdefault(name, {})[method] = {"found": res.found, "wall_s_median": w, "cpu_s_median": c,
                                               "candidates_tried": res.candidates_tried, "ik_solves": res.ik_solves,
                                               "distance_to_fo": res.distance_to_fo}
    out["view_pose"] = vp
    return out


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """No flags beyond the common ``--seed`` and ``--json``."""


def run(args: argparse.Namespace) -> int:
    """``regrasp bench kinematics``: print (and write) the figures of :func:`measure`."""
    emit(measure(int(getattr(args, "seed", 0) or 0)), getattr(args, "json", None))
    return 0
