"""``regrasp bench paper``: the paper's protocol in the stand-in (Table I and Table II).

Per category: the 3 held-out instances x 3 yaws (spray -45/0/+45 deg, can -30/0/+30 deg) x
``--trials``, the object lying on its side. One stand-in per category serves every trial; the
scene is reset between trials (``sim/reset``). Success is judged by the stand-in's ground
truth after each run has ended.
"""

from __future__ import annotations

import argparse
import json
import statistics
from pathlib import Path
from typing import Any

from skills.errors import InvalidInput
from skills.objects.instance import CATEGORIES, load_instance

HELP = "the paper's protocol: Table I (success) and Table II (runtime) in the stand-in"
YAWS_DEG = {"spray_bottle": (-45.0, 0.0, 45.0), "watering_can": (-30.0, 0.0, 30.0)}
COMPONENT_ROWS = (
    ("segmentation", "Semantic Segmentation"),
    ("pose_estimation_icp", "Pose Estimation + ICP"),
    ("mesh_registration", "Mesh Registration"),
    ("supportive_grasp_sampling", "Supportive Grasp Sampling"),
    ("handover_pose_computation", "Handover Pose Computation"),
    ("observation_pose_computation", "Observation Pose Computation"),
    ("in_hand_pose_correction", "In-Hand Pose Correction (ICP)"),
    ("complete_pipeline", "Complete Pipeline"),
)


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--category", default="all", help=f"all or one of {', '.join(CATEGORIES)}")
    parser.add_argument("--trials", type=int, default=3, help="trials per instance and yaw (default 3)")
    parser.add_argument("--instances", metavar="DIR", default=None,
                        help="run the instance folders under DIR instead of the held-out test set")
    parser.add_argument("--yaws", type=float, nargs="*", default=None, help="override the yaws [deg]")
    parser.add_argument("--markdown", metavar="FILE", default=None, help="write Tables I and II as Markdown")
    parser.add_argument("--figure", metavar="FILE", default=None, help="write a PNG figure of the results")
    parser.add_argument("--record-dir", default="", help="keep each trial's run record under this folder")


def _instances(args: argparse.Namespace, category: str) -> list[tuple[str, str]]:
    """(name, folder) of the instances to run for ``category``."""
    if args.instances:
        root = Path(args.instances)
        if not root.is_dir():
            raise InvalidInput(f"--instances {root}: no such folder")
        out = []
        for folder in sorted(p for p in root.iterdir() if p.is_dir()):
            inst = load_instance(folder, check_mesh=False)
            if inst.category == category:
                out.append((inst.name, str(folder)))
        return out
    from skills.objects.category import load_category

    return [(f.name, str(f)) for f in load_category(category).instance_folders("test")]


def _stats(values: list[float]) -> dict[str, float]:
    if not values:
        return {"mean": 0.0, "std": 0.0, "median": 0.0}
    return {"mean": round(statistics.fmean(values), 4),
            "std": round(statistics.pstdev(values), 4) if len(values) > 1 else 0.0,
            "median": round(statistics.median(values), 4)}


def run_category(category: str, instances: list[tuple[str, str]], yaws: tuple[float, ...], trials: int,
                 seed: int, record_dir: str | None) -> dict[str, Any]:
    """Run every trial of one category against one stand-in; returns its part of the JSON."""
    from drivers.client import RobotClient
    from executive.commands.demo import free_port, start_stand_in, stop_stand_in, wait_listening
    from executive.session import RunOptions, run_task
    from skills.kinematics.robot_config import load_robot_config

    robot = load_robot_config()
    port = free_port()
    proc = start_stand_in(category, instances[0][1], yaws[0], seed, port, gui=False)
    per_instance: dict[str, dict[str, Any]] = {}
    components: dict[str, list[float]] = {}
    causes: dict[str, int] = {}
    try:
        code = wait_listening(proc, port, timeout_s=180.0)
        if code is not None:
            raise InvalidInput(f"the stand-in for {category} exited with code {code}")
        connect = f"tcp/127.0.0.1:{port}"
        for name, folder in instances:
            row = per_instance.setdefault(name, {"trials": 0, "grasp": 0, "functional": 0, "runs": []})
            for yaw in yaws:
                for trial in range(trials):
                    trial_seed = seed + 1000 * trial + int(yaw) % 997
                    with RobotClient(robot, connect=connect, wait_driver_s=20.0) as client:
                        client.reset_scene({"category": category, "instance": folder, "yaw_deg": yaw,
                                            "seed": trial_seed})
                    result = run_task(RunOptions(connect=connect, category=category, seed=trial_seed,
                                                 record_dir=record_dir, quiet=True), robot)
                    row["trials"] += 1
                    row["grasp"] += int(bool(result["grasp_success"]))
                    row["functional"] += int(bool(result["functional_success"]))
                    cause = result["failure"]["cause"] if result["failure"] else "none"
                    causes[cause] = causes.get(cause, 0) + 1
                    evaluation = result["metrics"].get("evaluation") or {}
                    row["runs"].append({"yaw_deg": yaw, "seed": trial_seed, "outcome": result["outcome"],
                                        "functional": result["functional_success"], "grasp": result["grasp_success"],
                                        "cause": cause, "stage": (result["failure"] or {}).get("stage"),
                                        "message": (result["failure"] or {}).get("message"),
                                        "functional_distance_m": evaluation.get("functional_distance_m"),
                                        "record": result.get("record")})
                    for key, value in result["components"].items():
                        components.setdefault(key, []).append(float(value))
                    print(f"{category} {name} yaw {yaw:+.0f} trial {trial}: {result['outcome']} "
                          f"functional={result['functional_success']} grasp={result['grasp_success']} cause={cause}",
                          flush=True)
    finally:
        stop_stand_in(proc)
    total = {k: sum(r[k] for r in per_instance.values()) for k in ("trials", "grasp", "functional")}
    return {"instances": per_instance, "overall": total, "causes": causes,
            "runtime": {k: _stats(v) for k, v in components.items()}}


def _pct(overall: dict[str, int], key: str) -> str:
    return f"{100.0 * overall[key] / overall['trials']:.0f}%" if overall["trials"] else "-"


def markdown(report: dict[str, Any]) -> str:
    lines = ["Table I: regrasping success (stand-in)", "",
             "| Category | Object | Func. Grasp | Grasp | Trials |", "|---|---|---|---|---|"]
    for cat, data in report["categories"].items():
        for name, row in data["instances"].items():
            lines.append(f"| {cat} | {name} | {row['functional']} | {row['grasp']} | {row['trials']} |")
        o = data["overall"]
        lines.append(f"| {cat} | **overall** | {o['functional']} ({_pct(o, 'functional')}) | {o['grasp']} "
                     f"({_pct(o, 'grasp')}) | {o['trials']} |")
    lines += ["", "Table II: runtime [s] per pipeline component (mean ± std)", "",
              "| Component | " + " | ".join(report["categories"]) + " |",
              "|---|" + "---|" * len(report["categories"])]
    for key, label in COMPONENT_ROWS:
        cells = []
        for data in report["categories"].values():
            s = data["runtime"].get(key, {"mean": 0.0, "std": 0.0})
            cells.append(f"{s['mean']:.2f} ± {s['std']:.2f}")
        lines.append(f"| {label} | " + " | ".join(cells) + " |")
    return "\n".join(lines) + "\n"


def figure(report: dict[str, Any], path: str) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    cats = list(report["categories"])
    fig, axes = plt.subplots(1, 2, figsize=(12, 4))
    for i, cat in enumerate(cats):
        rows = report["categories"][cat]["instances"]
        names = list(rows)
        x = [i * (len(names) + 1) + j for j in range(len(names))]
        axes[0].bar([v - 0.2 for v in x], [rows[n]["functional"] / max(rows[n]["trials"], 1) for n in names], 0.4,
                    color="tab:green", label="functional" if i == 0 else None)
        axes[0].bar([v + 0.2 for v in x], [rows[n]["grasp"] / max(rows[n]["trials"], 1) for n in names], 0.4,
                    color="tab:blue", label="grasp" if i == 0 else None)
        for v, n in zip(x, names, strict=True):
            axes[0].text(v, -0.08, n, ha="center", fontsize=7, rotation=30)
    axes[0].set_ylim(0, 1.05)
    axes[0].set_ylabel("success rate")
    axes[0].set_xticks([])
    axes[0].legend()
    keys = [k for k, _ in COMPONENT_ROWS if k != "complete_pipeline"]
    for i, cat in enumerate(cats):
        rt = report["categories"][cat]["runtime"]
        axes[1].barh([k + 0.4 * i for k in range(len(keys))], [rt.get(k, {"mean": 0})["mean"] for k in keys], 0.4,
                     label=cat)
    axes[1].set_yticks(range(len(keys)), keys, fontsize=7)
    axes[1].set_xlabel("seconds (mean)")
    axes[1].legend()
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)


def run(args: argparse.Namespace) -> int:
    cats = CATEGORIES if args.category == "all" else (args.category,)
    if args.category != "all" and args.category not in CATEGORIES:
        raise InvalidInput(f"unknown category {args.category!r}; valid: all, {', '.join(CATEGORIES)}")
    if args.trials < 1:
        raise InvalidInput(f"--trials must be >= 1, got {args.trials}")
    report: dict[str, Any] = {"categories": {}, "trials_per_scene": args.trials, "seed": args.seed}
    for cat in cats:
        instances = _instances(args, cat)
        if not instances:
            continue
        yaws = tuple(args.yaws) if args.yaws else YAWS_DEG[cat]
        report["categories"][cat] = run_category(cat, instances, yaws, args.trials, args.seed,
                                                 args.record_dir or None)
    if not report["categories"]:
        raise InvalidInput("no instances to run")
    text = markdown(report)
    print(text)
    if args.json:
        Path(args.json).write_text(json.dumps(report, indent=1))
    if args.markdown:
        Path(args.markdown).write_text(text)
    if args.figure:
        figure(report, args.figure)
    return 0
