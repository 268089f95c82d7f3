"""Re-run the in-hand correction of a recorded run offline and score it against the stand-in's ground truth.

Run: ``.venv/bin/python -m executive.replay_in_hand --run runs/<time>-s<seed> --trace TRACE.jsonl --category C
--instance NAME [--min-correction-deg D --min-correction-m M]``, where the run was made with
``regrasp demo --debug-trace TRACE.jsonl`` (the trace is the only ground truth; this tool is a debugging
aid and nothing of it reaches the executive). For each Refine of the run it loads the view capture the run
record kept (``images/view_*_depth.npz``), the registered mesh (the canonical model scaled as the run's
registration) and the expected pose the leaf started from, runs
:func:`skills.refine.in_hand.refine_in_hand` with the tree config's parameters, and prints, in mm, how far
the functional point lies from the instance's true one for the expected pose (the grasp's estimate), for
the measured pose, and for what Refine goes on with under the given correction bounds (default: the tree
config's). One JSON line per Refine, then the medians.
"""

from __future__ import annotations

import argparse
import dataclasses
import json
from pathlib import Path
from typing import Any

import numpy as np
from scipy.spatial.transform import Rotation

from core.objects.category import load_category
from core.objects.instance import load_instance
from skills.refine.correction import applied_in_hand_pose
from skills.refine.in_hand import refine_in_hand
from skills.refine.params import InHandParams


def _pose(p: dict[str, Any]) -> np.ndarray:
    T = np.eye(4)
    T[:3, :3] = Rotation.from_quat(p["q"]).as_matrix()
    T[:3, 3] = p["p"]
    return T


def _point(T: np.ndarray, p: np.ndarray) -> np.ndarray:
    return np.asarray(T[:3, :3] @ p + T[:3, 3])


def replay(run: Path, trace: Path, category: str, instance: str, params: InHandParams) -> list[dict[str, Any]]:
    """One row per Refine estimate of ``run`` that has its view capture; errors in mm (see module doc)."""
    cat = load_category(category)
    folder = next((f for split in ("test", "train") for f in cat.instance_folders(split) if f.name == instance),
                  None)
    if folder is None:
        raise ValueError(f"no instance {instance!r} in category {category}")
    truth_point = load_instance(folder).functional_point
    canonical = cat.canonical().load_mesh()
    states = [s.get("state", s) | {"t": s["t"]} for s in map(json.loads, trace.read_text().splitlines())
              if "object" in s.get("state", s)]
    views = sorted((run / "images").glob("view_*_depth.npz"), key=lambda f: f.stat().st_mtime)
    events = [json.loads(line) for line in (run / "events.jsonl").read_text().splitlines()]
    rows: list[dict[str, Any]] = []
    mesh, point = None, None  # the latest registration's mesh and functional point in its object frame
    refines = 0
    for e in events:
        if e.get("kind") != "estimate":
            continue
        if e["stage"] == "register":
            mesh = canonical.copy()
            mesh.vertices = np.asarray(canonical.vertices) * np.asarray(e["scale"])
            point = _point(np.linalg.inv(np.asarray(e["T_world_object"])), np.asarray(e["functional_point_world"]))
        if e["stage"] != "refine" or "T_world_ee" not in e or point is None or refines >= len(views):
            continue
        capture = np.load(views[refines])
        refines += 1
        T_world_ee, expected = np.asarray(e["T_world_ee"]), np.asarray(e["T_world_object_expected"])
        result = refine_in_hand(capture["depth_mm"].astype(float) / 1000.0, capture["K"], capture["T_world_camera"],
                                T_world_ee, expected, mesh, params)
        applied, _ = applied_in_hand_pose(expected, result.T_world_object, result.rotation_deg, result.translation_m,
                                          params.min_correction_deg, params.min_correction_m)
        state = min(states, key=lambda s: abs(s["t"] - e["robot_t"]))
        true_point = _point(_pose(state["object"]), truth_point)
        rows.append({"view": views[refines - 1].name, "robot_t": e["robot_t"], "found": result.found,
                     "T_view_deg": round(result.rotation_deg, 2), "T_view_mm": round(1000 * result.translation_m, 2),
                     **{f"{k}_mm": round(1000 * float(np.linalg.norm(_point(T, point) - true_point)), 2)
                        for k, T in (("expected", expected), ("measured", result.T_world_object),
                                     ("applied", applied))}})
    return rows


def main(argv: list[str] | None = None) -> int:
    from executive.config import load_tree_config

    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--run", type=Path, required=True, help="a run record folder (runs/<time>-s<seed>)")
    parser.add_argument("--trace", type=Path, required=True, help="the run's --debug-trace file")
    parser.add_argument("--category", required=True)
    parser.add_argument("--instance", required=True, help="the instance's folder name, e.g. white")
    parser.add_argument("--min-correction-deg", type=float, default=None)
    parser.add_argument("--min-correction-m", type=float, default=None)
    args = parser.parse_args(argv)
    if not (args.run / "events.jsonl").is_file():
        parser.error(f"--run {args.run}: not a run record (no events.jsonl)")
    if not args.trace.is_file():
        parser.error(f"--trace {args.trace}: no such file")
    params = load_tree_config().skill_params("refine", InHandParams)
    over = {k: v for k, v in (("min_correction_deg", args.min_correction_deg),
                              ("min_correction_m", args.min_correction_m)) if v is not None}
    params = dataclasses.replace(params, **over)
    try:
        rows = replay(args.run, args.trace, args.category, args.instance, params)
    except (ValueError, KeyError, OSError) as exc:
        parser.error(str(exc))
    for row in rows:
        print(json.dumps(row))
    if rows:
        medians = {f"median_{k}_mm": round(float(np.median([r[f"{k}_mm"] for r in rows])), 2)
                   for k in ("expected", "measured", "applied")}
        print(json.dumps({"refines": len(rows), **medians}))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
