"""Fit a category's functional point calibration (``skills.register.calibration``) on its training instances.

Every training instance lies on its side in the stand-in at the benchmark's three yaws; its depth image
is perceived and registered exactly as at run time (``perceive_geometric``, ``register_observation``,
seeded); the residual of the instance's own annotated functional point in the registered object frame,
``r = R^T (f_true - t) - s * f0``, is the target. Views whose registration failed (residual over
``OUTLIER_M``: a flipped fit) are left out. Candidate models - none, a constant offset, and the linear
``offset + gain @ (s - 1)`` with a few ridge weights - are compared by leave-one-instance-out error
(median over the views), each only with enough training instances left (``MIN_INSTANCES``); the best
is written to ``config/categories/<category>/functional_calibration.yaml``
with the command, seed, figures and a ``provenance:`` block naming the training instances whose views
were fitted (:mod:`core.objects.provenance`). Held-out instances are never used.

    python -m executive.tools.functional_calibration --category spray_bottle --seed 0

``--check-validation`` writes nothing: it scores the committed file and every candidate model (refitted on
the training views of this run) on the validation instances' views, registered the same way.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path
from typing import Any

import numpy as np
import yaml

from core.objects.instance import CATEGORIES
from core.objects.provenance import Provenance
from executive.bench.paper import protocol_yaws
from skills.register.calibration import FILE_NAME

OUTLIER_M = 0.04
RIDGE = (0.01, 0.1)
MIN_INSTANCES = {"offset": 3, "linear": 8}  # the linear model has 4 coefficients per axis: 2 instances each


def residuals(category: str, seed: int, functional_weight: float = 0.0, split: str = "train") -> list[dict[str, Any]]:
    """One row per view of the ``split`` instances: instance name, yaw, registered scale and residual [m] (or None).

    ``functional_weight``: the registration's weight of the model points near the functional point
    (``ScaledRigidParams.functional_weight``; the run's value is the tree config's ``register`` setting).
    """
    from core.objects.category import load_category
    from core.objects.instance import load_instance
    from sim.backend import SimBackend
    from skills.perceive.geometric import perceive_geometric
    from skills.perceive.params import params_for_category
    from skills.register.params import ScaledRigidParams
    from skills.register.scaled_rigid import register_observation

    cat = load_category(category)
    canonical = cat.canonical()
    mesh = canonical.load_mesh()
    f0 = np.asarray(canonical.functional_point, dtype=float)
    params = params_for_category(category, cat.extent_min_m, cat.extent_max_m, seed=seed)
    rows: list[dict[str, Any]] = []
    with SimBackend(seed=seed) as sim:
        for folder in cat.instance_folders(split):
            inst = load_instance(folder)
            for yaw in protocol_yaws(category):
                sim.reset_scene({"category": category, "instance": str(folder), "yaw_deg": yaw, "seed": seed})
                frame = sim.capture(sim.config.camera.name)
                obs = perceive_geometric(frame.depth, frame.K, frame.T_world_camera, mesh, params)
                row: dict[str, Any] = {"instance": inst.name, "yaw_deg": yaw, "scale": None, "residual": None}
                if obs.found:
                    reg = register_observation(obs, mesh, cat.T_object_palm(), f0,
                                               ScaledRigidParams(seed=seed, functional_weight=functional_weight))
                    if reg.found:
                        f_true = np.asarray(sim.evaluate(hold_s=0.0)["functional_point_world"], dtype=float)
                        R, t = reg.T_world_object[:3, :3], reg.T_world_object[:3, 3]
                        row.update(scale=np.asarray(reg.scale, dtype=float),
                                   residual=R.T @ (f_true - t) - reg.scale * f0)
                rows.append(row)
    return rows


def _features(scale: np.ndarray, model: str) -> np.ndarray:
    return np.ones(1) if model == "offset" else np.concatenate([[1.0], scale - 1.0])


def fit(rows: list[dict[str, Any]], model: str, ridge: float) -> tuple[np.ndarray, np.ndarray]:
    """(offset (3,), gain (3, 3)) of ``model`` ('none', 'offset', 'linear') by ridge least squares."""
    if model == "none" or not rows:
        return np.zeros(3), np.zeros((3, 3))
    X = np.array([_features(r["scale"], model) for r in rows])
    Y = np.array([r["residual"] for r in rows])
    L = ridge * np.eye(X.shape[1])
    L[0, 0] = 0.0  # the offset is not shrunk
    W = np.linalg.solve(X.T @ X + L, X.T @ Y)
    gain = W[1:].T if model == "linear" else np.zeros((3, 3))
    return W[0], gain


def leave_one_instance_out(rows: list[dict[str, Any]], model: str, ridge: float) -> np.ndarray:
    """Errors [m] of each view's residual predicted by a model fitted without its instance."""
    errors = []
    for name in sorted({r["instance"] for r in rows}):
        offset, gain = fit([r for r in rows if r["instance"] != name], model, ridge)
        errors += [float(np.linalg.norm(r["residual"] - offset - gain @ (r["scale"] - 1.0)))
                   for r in rows if r["instance"] == name]
    return np.asarray(errors)


def error_mm(rows: list[dict[str, Any]], offset: np.ndarray, gain: np.ndarray) -> dict[str, float]:
    """Median and mean [mm] of the functional point error over ``rows`` once corrected by (offset, gain)."""
    e = [float(np.linalg.norm(r["residual"] - offset - gain @ (r["scale"] - 1.0))) for r in rows]
    return {"median_mm": round(1000 * float(np.median(e)), 1), "mean_mm": round(1000 * float(np.mean(e)), 1)}


def check_validation(category: str, seed: int, functional_weight: float) -> dict[str, Any]:
    """The committed calibration and every candidate model (fitted on this run's training views) scored on the
    validation views: the functional point error after the correction. Writes nothing."""
    from core.objects.category import load_category
    from skills.register.calibration import load_calibration

    committed = load_calibration(load_category(category).folder)
    train = [r for r in residuals(category, seed, functional_weight, "train")
             if r["residual"] is not None and np.linalg.norm(r["residual"]) < OUTLIER_M]
    rows = residuals(category, seed, functional_weight, "validation")
    good = [r for r in rows if r["residual"] is not None and np.linalg.norm(r["residual"]) < OUTLIER_M]
    out: dict[str, Any] = {
        "validation_views": len(rows), "used": len(good),
        "left_out": [f"{r['instance']} yaw {r['yaw_deg']:g}" for r in rows if all(r is not g for g in good)],
        "training_views_used": len(train), "training_instances": len({r["instance"] for r in train})}
    if committed is not None:
        out["committed"] = error_mm(good, committed.offset_m, committed.gain_m)
    candidates = [("none", 0.0), ("offset", 0.0)] + [("linear", lam) for lam in RIDGE]
    out["refitted"] = {f"{m}{'' if m != 'linear' else f' ridge {lam}'}": error_mm(good, *fit(train, m, lam))
                       for m, lam in candidates}
    return out


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m executive.tools.functional_calibration",
                                     description="fit the functional point calibration on the training instances")
    parser.add_argument("--category", required=True, choices=CATEGORIES)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--functional-weight", type=float, default=0.0,
                        help="the registration's functional_weight, as the tree config sets it for the category "
                             "(default 0: unweighted)")
    parser.add_argument("--check-validation", action="store_true",
                        help="write nothing: score the committed calibration and each candidate model (fitted on the "
                             "training views) on the validation instances' views")
    args = parser.parse_args(argv)
    if not (np.isfinite(args.functional_weight) and args.functional_weight >= 0.0):
        parser.error(f"--functional-weight must be a finite number >= 0, got {args.functional_weight}")
    if args.check_validation:
        print(json.dumps(check_validation(args.category, args.seed, args.functional_weight)))
        return 0
    rows = residuals(args.category, args.seed, args.functional_weight)
    good = [r for r in rows if r["residual"] is not None and np.linalg.norm(r["residual"]) < OUTLIER_M]
    n_instances = len({r["instance"] for r in good})
    candidates = [("none", 0.0), ("offset", 0.0)] + [("linear", lam) for lam in RIDGE]
    scores = {(m, lam): leave_one_instance_out(good, m, lam) for m, lam in candidates}
    allowed = [c for c in candidates if n_instances >= MIN_INSTANCES.get(c[0], 0)]
    (model, ridge) = min(allowed, key=lambda c: float(np.median(scores[c])))
    offset, gain = fit(good, model, ridge)
    figures = {f"{m}{'' if m != 'linear' else f' ridge {lam}'}": {
        "loo_median_mm": round(1000 * float(np.median(e)), 1), "loo_mean_mm": round(1000 * float(np.mean(e)), 1)}
        for (m, lam), e in scores.items()}
    out = Path("config/categories") / args.category / FILE_NAME
    made_by = (f"python -m executive.tools.functional_calibration --category {args.category} --seed {args.seed}"
               + (f" --functional-weight {args.functional_weight:g}" if args.functional_weight else ""))
    provenance = Provenance(made_by, args.seed, tuple(sorted({f"train/{r['instance']}" for r in rows})))
    doc = {
        "made_by": made_by,
        "model": model if model != "linear" else f"linear, ridge {ridge}",
        "views": {"train_views": len(rows), "used": len(good), "instances": n_instances,
                  "left_out": [f"{r['instance']} yaw {r['yaw_deg']:g}" for r in rows if all(r is not g for g in good)]},
        "leave_one_instance_out": figures,
        "functional_weight": float(args.functional_weight),
        "offset_m": [round(float(v), 6) for v in offset],
        "gain_m": [[round(float(v), 6) for v in row] for row in gain],
        "provenance": provenance.as_dict(),
    }
    out.write_text("# functional point calibration of the scaled rigid registration "
                   "(skills/register/calibration.py)\n" + yaml.safe_dump(doc, sort_keys=False))
    print(yaml.safe_dump(doc, sort_keys=False))
    print(f"wrote {out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
