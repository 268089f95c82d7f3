"""``regrasp bench planning``: compute of the three planning components on the paper's scenes.

Per category the 3 held-out instances x the paper's 3 yaws (``bench paper``'s scenes, object on
its side, scene seed as ``bench paper``'s first trial). Each scene is rendered once in the
stand-in's camera and goes through the runtime's own perception and registration (their time is
not part of the figures); then, on the registered mesh and the observed points, as the leaves do:

- ``supportive_grasp_sampling``: :func:`skills.sample.sample_supportive_grasps` (1 virtual camera,
  the category's gripper width range, the table as support);
- ``handover_pose_computation``: Algorithm 1 (:func:`skills.plan_handover.algorithm.plan_handover`)
  with the observed points as obstacles, from home;
- ``observation_pose_computation``: :func:`skills.observe.view_pose.compute_view_pose` holding the
  registered object in the left gripper at h*'s supportive grasp lifted by the leaf's lift, the
  table as the only obstacle (what ``Observe`` gets; the physics of the grasp is left out);
- ``carry_motion`` (no target): both arms from that view pose to h*, the left arm carrying the object
  (:func:`skills.motion.planner.plan_motion`, the held object set, as the Handover leaf
  moves it, the right arm to its pregrasp of f*): planning seconds and how far the held object travels
  against the direct distance between its two places (the object turns in the gripper on the way:
  the longer the way, the more).

Parameters come from ``config/trees/regrasp.yaml`` like in a run. The figures are each call's
own ``seconds`` (what the run JSON reports) and the calling thread's CPU seconds; median and p90
over the scenes per category and over all of them, against the issue's targets.
"""

from __future__ import annotations

import argparse
import json
import time
from pathlib import Path
from typing import Any

import numpy as np

from core.errors import InvalidInput
from core.failures import jsonable
from core.geometry import translation
from core.objects.instance import CATEGORIES
from skills.plan_handover.problem import registration_problem

HELP = ("compute of grasp sampling, handover pose and view pose on the paper's scenes (median, p90), and the "
        "carry from the view pose to h*")
TARGETS_S = {"supportive_grasp_sampling": 0.3, "handover_pose_computation": 0.3,
             "observation_pose_computation": 0.05}


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--category", default="all", help=f"all or one of {', '.join(CATEGORIES)}")
    parser.add_argument("--instance", nargs="*", default=None, metavar="NAME",
                        help="only these held-out instances (default all three of each category)")
    parser.add_argument("--yaws", type=float, nargs="*", default=None, help="override the paper's yaws [deg]")
    parser.add_argument("--repeat", type=int, default=1, help="timed repetitions per scene (default 1)")


def _stats(values: list[float]) -> dict[str, float]:
    if not values:
        return {"n": 0, "median": 0.0, "p90": 0.0, "max": 0.0}
    a = np.asarray(values, dtype=float)
    return {"n": int(len(a)), "median": round(float(np.median(a)), 4), "p90": round(float(np.percentile(a, 90)), 4),
            "max": round(float(a.max()), 4)}


def _timed(fn: Any) -> tuple[Any, float]:
    c0 = time.thread_time()
    out = fn()
    return out, time.thread_time() - c0


def prepare_scene(sim: Any, category: Any, folder: str, yaw_deg: float, seed: int, tree: Any) -> dict[str, Any] | None:
    """Render the scene and run perception + registration (the tree config's register settings); None when either
    fails."""
    from skills.perceive.geometric import perceive_geometric
    from skills.perceive.params import params_for_category
    from skills.register.calibration import load_calibration, register_category
    from skills.register.params import ScaledRigidParams

    sim.reset_scene({"category": category.name, "instance": folder, "yaw_deg": yaw_deg, "seed": seed})
    frame = sim.capture(sim.config.camera.name)
    canonical = category.canonical()
    mesh = canonical.load_mesh()
    params = params_for_category(category.name, category.extent_min_m, category.extent_max_m, seed=seed)
    obs = perceive_geometric(frame.depth, frame.K, frame.T_world_camera, mesh, params)
    if not obs.found:
        return None
    fit = tree.skill_params("register", ScaledRigidParams, seed=seed)
    reg = register_category(obs, category, mesh, canonical.functional_point, fit, load_calibration(category.folder))
    return {"observation": obs, "registration": reg} if reg.found else None


def plan_scene(kin: Any, robot: Any, tree: Any, category: Any, scene: dict[str, Any], seed: int) -> dict[str, Any]:
    """The three planning calls on one prepared scene, as the leaves make them."""
    from skills.grasp.params import LIFT_M
    from skills.kinematics.ik import solve_ik
    from skills.observe.view_pose import ViewPoseParams, compute_view_pose
    from skills.plan_handover.algorithm import plan_handover
    from skills.plan_handover.params import HandoverParams
    from skills.sample import SampleParams, sample_supportive_grasps

    obs, reg = scene["observation"], scene["registration"]
    rng = np.random.default_rng(seed)
    model, cm = kin
    row: dict[str, Any] = {}
    sp = tree.skill_params("sample", SampleParams, n_cameras=tree.n_cameras, width_min_m=category.gripper_width_min_m,
                           width_max_m=category.gripper_width_max_m, support_z_m=robot.table.top_z,
                           seed=int(rng.integers(1 << 30)))
    grasps, cpu = _timed(lambda: sample_supportive_grasps(reg.deformed_mesh, sp,
                                                          keep_out_world=reg.functional_point_world))
    row["supportive_grasp_sampling"] = {"seconds": grasps.seconds, "cpu_s": cpu, "found": grasps.found,
                                        "grasps": len(grasps.grasps), **grasps.details}
    if not grasps.found:
        return row
    cm.set_held_object(None)
    cm.set_static_points(obs.points_world)
    hp = tree.skill_params("plan_handover", HandoverParams, seed=int(rng.integers(1 << 30)))
    q_home = model.full_q(None)
    problem = registration_problem(reg, category, model, cm, hp, q_home, sp.finger_thickness_m, deterministic=False)
    plan, cpu = _timed(lambda: plan_handover(grasps.grasps, problem))
    row["handover_pose_computation"] = {"seconds": plan.seconds, "cpu_s": cpu, "found": plan.found,
                                        "n_evaluated": plan.n_evaluated, "cost": round(float(plan.cost), 4),
                                        "budget_hit": plan.budget_hit}
    if not plan.found:
        return row
    # the left gripper closed on h*'s supportive grasp, lifted; the right arm home
    grasp = grasps.grasps[plan.grasp_index]
    T_lift = grasp.T_world_grasp.copy()
    T_lift[2, 3] += LIFT_M
    q = model.with_arm(q_home, "left", plan.q_grasp_left)
    for joint, value in robot.hand_preset("left", "closed").items():
        q[model.index[joint]] = value
    lift = solve_ik(model, "left", T_lift, q_ref=plan.q_grasp_left, q_full=q)
    if not lift.found:
        row["observation_pose_computation"] = {"skipped": f"lift not reachable: {lift.reason}"}
        return row
    q = model.with_arm(q, "left", lift.q)
    v = np.asarray(reg.mesh_in_object_frame().vertices)
    centre = 0.5 * (v.min(axis=0) + v.max(axis=0))
    T_ee_object = np.linalg.inv(grasp.T_world_grasp) @ reg.T_world_object
    cm.set_static_points(None)
    cm.set_held_object(float(np.linalg.norm(v - centre, axis=1).max()), (T_ee_object @ np.append(centre, 1.0))[:3])
    vp = tree.skill_params("observe", ViewPoseParams)
    view_rng = np.random.default_rng(int(rng.integers(1 << 30)))
    view, cpu = _timed(lambda: compute_view_pose(cm, q, vp, rng=view_rng))
    cm.set_held_object(None)
    row["observation_pose_computation"] = {"seconds": view.seconds, "cpu_s": cpu, "found": view.found,
                                           "candidates_tried": view.candidates_tried,
                                           "ik_solves": getattr(view, "ik_solves", None),
                                           "distance_to_fo": view.distance_to_fo}
    if view.found:
        centre_ee = (T_ee_object @ np.append(centre, 1.0))[:3]
        cm.set_held_object(float(np.linalg.norm(v - centre, axis=1).max()), centre_ee)
        T_pre = plan.f_star @ translation(category.grasp.pregrasp_offset_m)
        q_view = model.with_arm(q, "left", view.q_left)
        q_handover = model.with_arm(q_view, "left", plan.q_left)
        pre = solve_ik(model, "right", T_pre, q_ref=plan.q_right, q_full=q_handover)
        if pre.found:
            q_goal = model.with_arm(q_handover, "right", pre.q)
            row["carry_motion"] = _carry(model, cm, tree, q_view, q_goal, centre_ee, int(rng.integers(1 << 30)))
        else:
            row["carry_motion"] = {"skipped": f"right pregrasp not reachable: {pre.reason}"}
        cm.set_held_object(None)
    return row


def _carry(model: Any, cm: Any, tree: Any, q_from: np.ndarray, q_to: np.ndarray, centre_ee: np.ndarray,
           seed: int) -> dict[str, Any]:
    """Both arms from ``q_from`` to ``q_to`` (the left carrying the object, the right to its pregrasp):
    planning seconds, the planner's method, the held object's travel along the path, along the straight
    joint-space segment and the direct distance between its two places [m], and the left gripper's turn along
    the path against its direct rotation [deg]. Then the Handover leaf's first choice: the left arm alone along
    the straight line and the shortest turn (``skills.robot.motion.straight_carry``): whether it is free, its
    travel and turn."""
    import pinocchio as pin

    from skills.motion.planner import PlannerParams, plan_motion
    from skills.robot.models import Kinematics
    from skills.robot.motion import straight_carry

    params = tree.skill_params("motion", PlannerParams)
    ee = model.cfg.frames["left_ee"]
    idx = np.concatenate([model.group_indices("left"), model.group_indices("right")])

    def poses(path: np.ndarray, columns: np.ndarray) -> list[np.ndarray]:
        q, out = q_from.copy(), []
        for a, b in zip(path[:-1], path[1:], strict=True):
            for t in np.linspace(0.0, 1.0, 10, endpoint=False):
                q[columns] = a + t * (b - a)
                out.append(model.fk(q, ee))
        q[columns] = path[-1]
        out.append(model.fk(q, ee))
        return out

    def travel(Ts: list[np.ndarray]) -> float:
        pts = np.array([T[:3, :3] @ centre_ee + T[:3, 3] for T in Ts])
        return float(np.linalg.norm(np.diff(pts, axis=0), axis=1).sum())

    def turn(Ts: list[np.ndarray]) -> float:
        return float(np.degrees(sum(np.linalg.norm(pin.log3(A[:3, :3].T @ B[:3, :3]))
                                    for A, B in zip(Ts[:-1], Ts[1:], strict=True))))

    ends = poses(np.stack([q_from[idx], q_to[idx]]), idx)
    res = plan_motion(cm, q_from, q_to, ("left_arm", "right_arm"), params, rng=np.random.default_rng(seed))
    out: dict[str, Any] = {"found": res.found, "seconds": res.seconds, "method": res.method, "reason": res.reason,
           "direct_m": float(np.linalg.norm(ends[-1][:3, :3] @ centre_ee + ends[-1][:3, 3]
                                            - ends[0][:3, :3] @ centre_ee - ends[0][:3, 3])),
           "direct_turn_deg": float(np.degrees(np.linalg.norm(pin.log3(ends[0][:3, :3].T @ ends[-1][:3, :3])))),
           "joint_straight_travel_m": travel(ends),
           "joint_distance_rad": float(np.linalg.norm(q_to[idx] - q_from[idx]))}
    if res.found:
        Ts = poses(res.path, idx)
        out["object_travel_m"], out["gripper_turn_deg"] = travel(Ts), turn(Ts)
    left = model.group_indices("left")
    start = dict(zip(model.joint_names, q_from.tolist(), strict=True))
    line = straight_carry(Kinematics(model, cm), start, "left", q_to[left])
    out["line"] = {"found": line.found, "reason": line.reason, "seconds": line.seconds}
    if line.found:
        Ts = poses(line.path, left)
        out["line"].update(object_travel_m=travel(Ts), gripper_turn_deg=turn(Ts))
    return out


def run_category(name: str, yaws: tuple[float, ...], seed: int, repeat: int, kin: Any, tree: Any,
                 only: list[str] | None = None) -> dict[str, Any]:
    from core.objects.category import load_category
    from executive.bench.paper import protocol_yaws
    from sim.backend import SimBackend

    category = load_category(name)
    robot = kin[0].cfg
    scenes: list[dict[str, Any]] = []
    folders = [f for f in category.instance_folders("test") if only is None or f.name in only]
    with SimBackend(seed=seed) as sim:
        for folder in folders:
            for yaw in yaws or protocol_yaws(name):
                scene_seed = seed + int(yaw) % 997  # bench paper's first trial
                t0 = time.perf_counter()
                prepared = prepare_scene(sim, category, str(folder), float(yaw), scene_seed, tree)
                scenes.append({"instance": folder.name, "yaw_deg": yaw, "seed": scene_seed, "prepared": prepared,
                               "prepare_s": round(time.perf_counter() - t0, 3)})
    for s in scenes:
        s["runs"] = []
        if s["prepared"] is None:
            continue
        for k in range(repeat):
            s["runs"].append(plan_scene(kin, robot, tree, category, s["prepared"], s["seed"] + 7919 * k))
        last = s["runs"][-1]
        print(f"{name} {s['instance']} yaw {s['yaw_deg']:+.0f}: " + ", ".join(
            f"{c} {last[c]['seconds']:.3f} s" for c in TARGETS_S if "seconds" in last.get(c, {})), flush=True)
    out: dict[str, Any] = {"scenes": [], "runtime": {}}
    for s in scenes:
        out["scenes"].append({k: s[k] for k in ("instance", "yaw_deg", "seed", "prepare_s", "runs")}
                             | {"prepared": s["prepared"] is not None})
    for c in TARGETS_S:
        secs = [r[c]["seconds"] for s in scenes for r in s["runs"] if "seconds" in r.get(c, {})]
        cpus = [r[c]["cpu_s"] for s in scenes for r in s["runs"] if "cpu_s" in r.get(c, {})]
        out["runtime"][c] = {"seconds": _stats(secs), "cpu_s": _stats(cpus)}
    out["carry_motion"] = carry_stats([r.get("carry_motion", {}) for s in scenes for r in s["runs"]])
    return out


def carry_stats(rows: list[dict[str, Any]]) -> dict[str, Any]:
    """How many carries were planned, their planning seconds, the held object's travel over the direct
    distance between its two places (along the planned path, and along the straight joint segment) and the
    gripper's turn over its direct rotation; and for the straight line (``line``): how often it was free,
    its travel and turn over the direct ones, and why it was refused."""
    tried = [r for r in rows if "found" in r]
    done = [r for r in tried if r["found"]]
    return {"planned": len(done), "of": len(tried), "skipped": sum(1 for r in rows if "skipped" in r),
            "straight": sum(1 for r in done if r["method"] == "straight"),
            "seconds": _stats([r["seconds"] for r in done]),
            "travel_over_direct": _stats([r["object_travel_m"] / max(r["direct_m"], 1e-9) for r in done]),
            "joint_straight_travel_over_direct": _stats([r["joint_straight_travel_m"] / max(r["direct_m"], 1e-9)
                                                         for r in tried]),
            "gripper_turn_over_direct": _stats([r["gripper_turn_deg"] / max(r["direct_turn_deg"], 1e-9) for r in done
                                                if "gripper_turn_deg" in r]),
            "line": {"free": sum(1 for r in tried if r.get("line", {}).get("found")), "of": len(tried),
                     "travel_over_direct": _stats([r["line"]["object_travel_m"] / max(r["direct_m"], 1e-9)
                                                   for r in tried if r.get("line", {}).get("found")]),
                     "gripper_turn_over_direct": _stats([r["line"]["gripper_turn_deg"] / max(r["direct_turn_deg"], 1e-9)
                                                         for r in tried if r.get("line", {}).get("found")]),
                     "why_not": sorted({r["line"]["reason"].split(":")[-1].strip() for r in tried
                                        if "line" in r and not r["line"]["found"]})}}


def run(args: argparse.Namespace) -> int:
    from core.robot_config import load_robot_config
    from executive.config import load_tree_config
    from skills.kinematics.collision import CollisionModel
    from skills.kinematics.model import RobotModel

    cats = list(CATEGORIES) if args.category == "all" else [args.category]
    if any(c not in CATEGORIES for c in cats):
        raise InvalidInput(f"--category {args.category}: valid: all, {', '.join(CATEGORIES)}")
    if args.repeat < 1:
        raise InvalidInput(f"--repeat must be >= 1, got {args.repeat}")
    if args.yaws is not None and not all(np.isfinite(args.yaws)):
        raise InvalidInput("--yaws must be finite numbers of degrees")
    if args.instance is not None:
        from core.objects.category import load_category

        names = {f.name for c in cats for f in load_category(c).instance_folders("test")}
        unknown = sorted(set(args.instance) - names)
        if unknown:
            raise InvalidInput(f"--instance {' '.join(unknown)}: not a held-out instance; "
                               f"valid: {', '.join(sorted(names))}")
    seed = int(getattr(args, "seed", 0) or 0)
    model = RobotModel.from_config(load_robot_config())
    kin = (model, CollisionModel(model))
    tree = load_tree_config()
    report: dict[str, Any] = {"targets_s": TARGETS_S, "categories": {}}
    for c in cats:
        report["categories"][c] = run_category(c, tuple(args.yaws or ()), seed, args.repeat, kin, tree.for_category(c),
                                                 args.instance)
    overall: dict[str, Any] = {}
    for comp in TARGETS_S:
        secs = [r[comp]["seconds"] for d in report["categories"].values() for s in d["scenes"] for r in s["runs"]
                if "seconds" in r.get(comp, {})]
        cpus = [r[comp]["cpu_s"] for d in report["categories"].values() for s in d["scenes"] for r in s["runs"]
                if "cpu_s" in r.get(comp, {})]
        st = _stats(secs)
        overall[comp] = {"seconds": st, "cpu_s": _stats(cpus), "target_s": TARGETS_S[comp],
                         "median_met": bool(st["n"]) and st["median"] <= TARGETS_S[comp],
                         "p90_met": bool(st["n"]) and st["p90"] <= TARGETS_S[comp]}
    report["overall"] = overall
    report["carry_motion"] = carry_stats([r.get("carry_motion", {}) for d in report["categories"].values()
                                          for s in d["scenes"] for r in s["runs"]])
    c = report["carry_motion"]
    t, j, s = c["travel_over_direct"], c["joint_straight_travel_over_direct"], c["seconds"]
    print(f"carry_motion: planned {c['planned']} of {c['of']} ({c['straight']} straight, {c['skipped']} skipped: no "
          f"pregrasp IK); held object's travel / "
          f"direct distance median {t['median']:.2f}, p90 {t['p90']:.2f}, max {t['max']:.2f} (straight joint segment: "
          f"median {j['median']:.2f}); planning seconds median {s['median']:.2f}, p90 {s['p90']:.2f}; the gripper's "
          f"turn / direct rotation median {c['gripper_turn_over_direct']['median']:.2f}")
    ln = c["line"]
    print(f"carry_motion line (left arm alone, straight line and shortest turn): free in {ln['free']} of {ln['of']}; "
          f"travel / direct median {ln['travel_over_direct']['median']:.2f}, turn / direct median "
          f"{ln['gripper_turn_over_direct']['median']:.2f}")
    for comp, o in overall.items():
        s = o["seconds"]
        print(f"{comp}: median {s['median']:.3f} s, p90 {s['p90']:.3f} s over {s['n']} "
              f"(target {o['target_s']} s: median {'met' if o['median_met'] else 'NOT met'}, "
              f"p90 {'met' if o['p90_met'] else 'NOT met'})")
    path = getattr(args, "json", None)
    if path:
        Path(path).write_text(json.dumps(jsonable(report, digits=5), indent=2) + "\n")
    return 0
