"""``regrasp register``: perceive and register one instance in the stand-in's camera (DESIGN.md §7).

Renders a partial view of the instance lying on the table (``sim.backend.SimBackend``),
runs the geometric perception and the scaled rigid registration on the depth image alone,
and reports the transferred functional point. Only afterwards is the stand-in's ground truth
read, to score the result: the functional point error against the instance's own annotation
and the Chamfer distance between the registered mesh and the instance's mesh at its true pose.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path
from typing import Any

import numpy as np

from core.errors import InvalidInput
from core.objects.instance import CATEGORIES

NAME = "register"
HELP = "perceive and register an instance in the stand-in camera; report the functional point error"
CHAMFER_POINTS = 5000


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--category", required=True, choices=CATEGORIES,
                        help="object category")
    parser.add_argument("--instance", required=True,
                        help="instance folder (DESIGN.md §4) or a held-out instance name of the category")
    parser.add_argument("--yaw", type=float, default=0.0, help="yaw of the lying object [deg] (default 0)")


def pose_error(T_estimate: np.ndarray, T_true: np.ndarray) -> dict[str, float]:
    """Translation [m] and rotation [deg] between an estimated and the true object frame."""
    d = np.linalg.inv(T_true) @ T_estimate
    cos = np.clip((np.trace(d[:3, :3]) - 1.0) / 2.0, -1.0, 1.0)
    return {"translation_error_m": float(np.linalg.norm(d[:3, 3])),
            "rotation_error_deg": float(np.degrees(np.arccos(cos)))}


def _write(path: str | None, result: dict[str, Any]) -> None:
    if path:
        Path(path).write_text(json.dumps(result, indent=2) + "\n")


def run(args: argparse.Namespace) -> int:
    from core.objects.category import load_category
    from core.objects.instance import load_instance
    from executive.config import load_tree_config
    from sim.backend import SimBackend
    from sim.scene import resolve_instance
    from skills.perceive.geometric import perceive_geometric
    from skills.perceive.params import params_for_category
    from skills.register.calibration import load_calibration, register_category
    from skills.register.metrics import chamfer_m
    from skills.register.params import ScaledRigidParams

    if not np.isfinite(args.yaw):
        raise InvalidInput(f"--yaw must be a finite number of degrees, got {args.yaw}")
    category = load_category(args.category)
    folder = resolve_instance(args.category, args.instance)
    instance = load_instance(folder)
    if instance.category != args.category:
        raise InvalidInput(f"instance {folder} is a {instance.category}, not a {args.category}")
    canonical = category.canonical()
    canonical_mesh = canonical.load_mesh()
    params = params_for_category(args.category, category.extent_min_m, category.extent_max_m, seed=args.seed)

    with SimBackend(seed=args.seed) as sim:
        sim.reset_scene({"category": args.category, "instance": str(folder), "yaw_deg": float(args.yaw),
                         "seed": int(args.seed)})
        frame = sim.capture(sim.config.camera.name)
        obs = perceive_geometric(frame.depth, frame.K, frame.T_world_camera, canonical_mesh, params)
        components = dict(obs.seconds)
        result: dict[str, Any] = {"category": args.category, "instance": instance.name, "seconds": None,
                                  "functional_point_error_m": None, "chamfer_m": None}
        if not obs.found:
            result.update(seconds=sum(components.values()), outcome="failure", components=components,
                          failure={"cause": obs.cause, "stage": "perceive", "message": obs.reason})
            _write(args.json, result)
            sys.stderr.write(f"regrasp register: {obs.cause}: {obs.reason}\n")
            return 1
        fit = load_tree_config().for_category(args.category).skill_params("register", ScaledRigidParams, seed=args.seed)
        reg = register_category(obs, category, canonical_mesh, canonical.functional_point,  # as the leaf does
                                fit, load_calibration(category.folder))
        components.update(reg.seconds)
        result["seconds"] = sum(components.values())
        result["components"] = components
        if not reg.found:
            result.update(outcome="failure",
                          failure={"cause": reg.cause, "stage": "register", "message": reg.reason})
            _write(args.json, result)
            sys.stderr.write(f"regrasp register: {reg.cause}: {reg.reason}\n")
            return 1
        truth = sim.evaluate(hold_s=0.0)  # ground truth, read only now, to score the result

    T_true = np.asarray(truth["T_world_object"], dtype=float)
    fp_true = np.asarray(truth["functional_point_world"], dtype=float)
    true_mesh = instance.load_mesh()
    true_mesh.apply_transform(T_true)
    result.update(
        functional_point_error_m=float(np.linalg.norm(reg.functional_point_world - fp_true)),
        chamfer_m=chamfer_m(reg.deformed_mesh, true_mesh, CHAMFER_POINTS, args.seed),
        outcome="success", scale=[float(s) for s in reg.scale],
        perception={"score": obs.score, "n_points": int(len(obs.points_world)),
                    **pose_error(obs.T_world_object, T_true)},
        registration={"score": reg.score, "residual_m": reg.residual_m, "reason": reg.reason,
                      **pose_error(reg.T_world_object, T_true)})
    _write(args.json, result)
    print(f"regrasp register: {args.category} {instance.name}: functional point error "
          f"{1000 * result['functional_point_error_m']:.1f} mm, chamfer {1000 * result['chamfer_m']:.1f} mm, "
          f"scale {np.round(reg.scale, 3).tolist()}, compute {result['seconds']:.2f} s")
    return 0
