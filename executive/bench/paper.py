"""``regrasp bench paper``: the paper's protocol in the stand-in (Table I and Table II).

Per category: the 3 held-out instances x 3 yaws (spray -45/0/+45 deg, can -30/0/+30 deg) x
``--trials`` (default 3: 27 trials a category, 54 for both), the object lying on its side. Each trial
is a :class:`PaperTrial` spec (category, instance, yaw, trial seed, clock, tree config, injected skill
faults); its result depends on the spec alone: a worker (:class:`PaperWorker`) starts one stand-in
(``regrasp sim --clock C`` on its own loopback port) and reuses it, resetting the scene before each
trial (``sim/reset``). ``--workers N`` runs the trials in N spawned processes, ``--ray ADDRESS`` as
Ray actors (executive/parallel.py); either way the results are gathered in the order of the specs,
so 1 worker, N workers and Ray write the same tables. Success is judged by the stand-in's ground
truth after each run has ended.

``--inject`` takes skill faults only (executive/faults.py, e.g. ``registration_diverged:1``), seeded by
each trial's seed; driver faults would outlive a trial in the reused stand-in (``bench faults`` gives
each trial its own driver).

JSON (DESIGN.md §8)::

    {categories: {<cat>: {instances: {<name>: {trials, grasp, functional, runs: [<run>]}},
                          overall: {trials, grasp, functional},
                          causes: {"<stage>:<cause>": count},   # the runs whose tree failed; successes are
                                                                 # not counted (their runs say cause "none")
                          runtime: {<component>: {mean, std, median}}}},
     trials_per_scene, seed, clock, workers, ray, inject, wall_s}

``<run>``: ``{trial, yaw_deg, seed, outcome, functional, grasp, cause, stage, message,
functional_distance_m, record, components, wall_s}``; ``workers`` is the number of processes or Ray
actors that ran, ``ray`` the address given or null, ``wall_s`` the whole run's wall time [s].
"""

from __future__ import annotations

import argparse
import contextlib
import functools
import json
import os
import statistics
import sys
import tempfile
import time
from collections import Counter
from collections.abc import Iterator, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from core.errors import InvalidInput
from core.objects.instance import CATEGORIES, load_instance
from drivers.clock import LOCKSTEP
from executive.parallel import add_pool_arguments

HELP = "the paper's protocol: Table I (success) and Table II (runtime) in the stand-in"
ROOT = Path(__file__).resolve().parents[2]
YAWS_DEG = {"spray_bottle": (-45.0, 0.0, 45.0), "watering_can": (-30.0, 0.0, 30.0)}
DEFAULT_YAWS_DEG = (-45.0, 0.0, 45.0)  # a category the paper did not try


def protocol_yaws(category: str) -> tuple[float, ...]:
    """The yaws the paper's protocol lays ``category`` at [deg] (another category: -45, 0, 45)."""
    return YAWS_DEG.get(category, DEFAULT_YAWS_DEG)
STAND_IN_START_S = 180.0  # a stand-in builds its collision geometry before it listens [s, wall]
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
    parser.add_argument("--split", choices=("test", "validation"), default="test",
                        help="the category's instances to run: the held-out test set (evaluation; the default) or "
                             "the validation set (tuning, parameter searches, traced debugging)")
    parser.add_argument("--instances", metavar="DIR", default=None,
                        help="run the instance folders under DIR instead of the held-out test set")
    parser.add_argument("--yaws", type=float, nargs="*", default=None, help="override the yaws [deg]")
    parser.add_argument("--tree-config", metavar="FILE", default=None,
                        help="the tree config to run (default config/trees/regrasp.yaml): A/B a setting on the "
                             "validation split")
    parser.add_argument("--markdown", metavar="FILE", default=None, help="write Tables I and II as Markdown")
    parser.add_argument("--figure", metavar="FILE", default=None, help="write a PNG figure of the results")
    parser.add_argument("--record-dir", default="", help="keep each trial's run record under this folder")
    parser.add_argument("--inject", action="extend", nargs="+", default=[], metavar="FAULT",
                        help="inject skill faults NAME[@stage][:probability] into every trial, seeded by its seed")
    add_pool_arguments(parser)


@dataclass(frozen=True)
class PaperTrial:
    """One trial of the protocol: everything its result may depend on.

    Attributes:
        category: object category.
        instance: the instance's name (Table I's row).
        folder: its folder, relative to the repository root when inside it (a Ray node resolves it in its checkout).
        yaw_deg: yaw of the lying object [deg].
        trial: index of the repetition of this scene.
        seed: the trial's seed (scene, tree, skills, injected faults).
        clock: the stand-in's clock (drivers/clock.py).
        tree: the tree config (config/trees/regrasp.yaml as loaded where the bench started), or None: the worker's.
        inject: skill faults ``NAME[@stage][:probability]``.
        record_dir: parent folder of the run record (absolute) or None.
    """

    category: str
    instance: str
    folder: str
    yaw_deg: float
    trial: int
    seed: int
    clock: str = LOCKSTEP
    tree: Any = field(default=None, repr=False, compare=False)
    inject: tuple[str, ...] = ()
    record_dir: str | None = None

    def scene(self) -> dict[str, Any]:
        """The ``sim/reset`` spec of this trial."""
        return {"category": self.category, "instance": str(resolve_folder(self.folder)), "yaw_deg": self.yaw_deg,
                "seed": self.seed}

    def line(self, row: dict[str, Any]) -> str:
        """The trial's one line for the terminal."""
        return (f"{self.category} {self.instance} yaw {self.yaw_deg:+.0f} trial {self.trial}: {row['outcome']} "
                f"functional={row['functional']} grasp={row['grasp']} cause={row['cause']}")


def trial_seed(seed: int, yaw_deg: float, trial: int) -> int:
    """The seed of trial ``trial`` of a scene at ``yaw_deg`` (``bench planning`` uses trial 0's)."""
    return seed + 1000 * trial + int(yaw_deg) % 997


def portable_folder(folder: str | Path) -> str:
    """``folder`` relative to the repository root when it lies inside it, else absolute."""
    path = Path(folder).absolute()
    try:
        return str(path.relative_to(ROOT))
    except ValueError:
        return str(path)


def resolve_folder(folder: str) -> Path:
    """A :func:`portable_folder` in this checkout."""
    return Path(folder) if Path(folder).is_absolute() else ROOT / folder


def paper_trials(scenes: Mapping[str, tuple[Sequence[tuple[str, str]], Sequence[float]]], trials: int, seed: int,
                 clock: str = LOCKSTEP, tree: Any = None, inject: tuple[str, ...] = (),
                 record_dir: str | None = None) -> list[PaperTrial]:
    """Every trial: by category, instance, yaw (as given) and repetition (the report sorts by :func:`sort_key`).

    Args:
        scenes: category -> ([(instance name, folder)], yaws [deg]).
        trials: repetitions per instance and yaw.
        seed: the bench's ``--seed``.
    """
    return [PaperTrial(cat, name, portable_folder(folder), float(yaw), k, trial_seed(seed, yaw, k), clock, tree,
                       tuple(inject), record_dir)
            for cat, (instances, yaws) in scenes.items() for name, folder in instances for yaw in yaws
            for k in range(trials)]


def sort_key(spec: PaperTrial) -> tuple[int, str, float, int]:
    """The report's order of trials: category (as ``CATEGORIES``), instance name, yaw, repetition."""
    order = CATEGORIES.index(spec.category) if spec.category in CATEGORIES else len(CATEGORIES)
    return order, spec.instance, spec.yaw_deg, spec.trial


def trial_row(spec: PaperTrial, result: dict[str, Any], wall_s: float) -> dict[str, Any]:
    """One run of the JSON from a trial's run result (executive/session.py)."""
    failure = result.get("failure") or {}
    evaluation = (result.get("metrics") or {}).get("evaluation") or {}
    return {"trial": spec.trial, "yaw_deg": spec.yaw_deg, "seed": spec.seed, "outcome": result["outcome"],
            "functional": result["functional_success"], "grasp": result["grasp_success"],
            "cause": failure.get("cause", "none"), "stage": failure.get("stage"), "message": failure.get("message"),
            "functional_distance_m": evaluation.get("functional_distance_m"), "record": result.get("record"),
            "components": {k: float(v) for k, v in result["components"].items()}, "wall_s": round(wall_s, 2)}


class PaperWorker:
    """Runs paper trials against its own stand-in: started at the first trial, reset per trial, restarted
    only if it died. The stand-in gets the bench's ``--seed`` whichever worker starts it.

    Args:
        seed: the bench's ``--seed`` (the stand-in's start-up seed; each trial resets with its own).
        clock: the stand-in's clock.
        stand_in_log: write the stand-in's own lines to a log file (its path in the error when it does not
            start) instead of the terminal, where they would break the progress bar.
    """

    def __init__(self, seed: int = 0, clock: str = LOCKSTEP, stand_in_log: bool = False) -> None:
        self.seed = seed
        self.clock = clock
        self.stand_in_log = stand_in_log
        self.proc: Any = None
        self.port = 0
        self.log_path: str | None = None
        self._robot: Any = None

    def _stand_in(self, spec: PaperTrial) -> str:
        """The endpoint of a live stand-in on the spec's clock (started if there is none)."""
        from executive.commands.demo import free_port, start_stand_in, stop_stand_in, wait_listening

        if self.proc is not None and self.proc.poll() is None:
            return f"tcp/127.0.0.1:{self.port}"
        self.port = free_port()
        if self.stand_in_log and self.log_path is None:
            fd, self.log_path = tempfile.mkstemp(prefix="regrasp-stand-in-", suffix=".log")
            os.close(fd)
        with _output_to(self.log_path):
            self.proc = start_stand_in(spec.category, str(resolve_folder(spec.folder)), spec.yaw_deg, self.seed,
                                       self.port, gui=False, extra=["--clock", self.clock])
        code = wait_listening(self.proc, self.port, timeout_s=STAND_IN_START_S)
        if code is not None or self.proc.poll() is not None:
            stop_stand_in(self.proc)
            log = f" (its output: {self.log_path})" if self.log_path else ""
            raise InvalidInput(f"the stand-in for {spec.category} exited with code {self.proc.returncode} "
                               f"before serving{log}")
        return f"tcp/127.0.0.1:{self.port}"

    def run(self, spec: PaperTrial) -> dict[str, Any]:
        from core.robot_config import load_robot_config
        from drivers.client import RobotClient
        from executive.faults import FaultInjector
        from executive.session import RunOptions, run_task

        if spec.clock != self.clock:
            raise ValueError(f"a {self.clock} worker got a {spec.clock} trial")
        self._robot = self._robot or load_robot_config()
        connect = self._stand_in(spec)
        t0 = time.perf_counter()
        with RobotClient(self._robot, connect=connect, wait_driver_s=20.0) as client:
            client.reset_scene(spec.scene())
        injector = FaultInjector.from_specs(list(spec.inject), seed=spec.seed) if spec.inject else None
        result = run_task(RunOptions(connect=connect, category=spec.category, seed=spec.seed,
                                     record_dir=spec.record_dir, quiet=True, injector=injector,
                                     tree_config=spec.tree), self._robot)
        return trial_row(spec, result, time.perf_counter() - t0)

    def close(self) -> None:
        from executive.commands.demo import stop_stand_in

        if self.proc is not None:
            stop_stand_in(self.proc)
            ok = self.proc.returncode in (0, -15)  # stopped by our SIGTERM
            self.proc = None
            if ok and self.log_path:
                Path(self.log_path).unlink(missing_ok=True)
                self.log_path = None


@contextlib.contextmanager
def _output_to(path: str | None) -> Iterator[None]:
    """File descriptors 1 and 2 point to ``path`` (appended) inside the block, so a child started there
    writes its output to that file; None leaves them as they are."""
    if path is None:
        yield
        return
    sys.stdout.flush()
    sys.stderr.flush()
    saved = os.dup(1), os.dup(2)
    try:
        with open(path, "ab") as f:
            os.dup2(f.fileno(), 1)
            os.dup2(f.fileno(), 2)
        yield
    finally:
        os.dup2(saved[0], 1)
        os.dup2(saved[1], 2)
        os.close(saved[0])
        os.close(saved[1])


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
    from core.objects.category import load_category

    return [(f.name, str(f)) for f in load_category(category).instance_folders(args.split)]


def _stats(values: list[float]) -> dict[str, float]:
    if not values:
        return {"mean": 0.0, "std": 0.0, "median": 0.0}
    return {"mean": round(statistics.fmean(values), 4),
            "std": round(statistics.pstdev(values), 4) if len(values) > 1 else 0.0,
            "median": round(statistics.median(values), 4)}


def summarize(specs: list[PaperTrial], rows: list[dict[str, Any]]) -> dict[str, Any]:
    """``categories`` of the JSON from the trials and their runs (``rows[i]`` is the run of ``specs[i]``).

    The runs are merged sorted by :func:`sort_key` (category, instance, yaw, repetition), so the report never
    depends on the order the trials were listed or completed in.
    """
    if len(specs) != len(rows):
        raise ValueError(f"{len(specs)} trials but {len(rows)} results")
    pairs = sorted(zip(specs, rows, strict=True), key=lambda p: sort_key(p[0]))
    out: dict[str, Any] = {}
    for spec, row in pairs:
        cat = out.setdefault(spec.category, {"instances": {}, "components": {}, "causes": Counter()})
        inst = cat["instances"].setdefault(spec.instance, {"trials": 0, "grasp": 0, "functional": 0, "runs": []})
        inst["trials"] += 1
        inst["grasp"] += int(bool(row["grasp"]))
        inst["functional"] += int(bool(row["functional"]))
        inst["runs"].append(row)
        if row["outcome"] != "success":
            cat["causes"][f"{row['stage']}:{row['cause']}"] += 1
        for key, value in row["components"].items():
            cat["components"].setdefault(key, []).append(float(value))
    for cat in out.values():
        cat["overall"] = {k: sum(r[k] for r in cat["instances"].values()) for k in ("trials", "grasp", "functional")}
        cat["causes"] = dict(sorted(cat["causes"].items()))
        cat["runtime"] = {k: _stats(v) for k, v in cat.pop("components").items()}
    return {c: {k: d[k] for k in ("instances", "overall", "causes", "runtime")} for c, d in out.items()}


def skill_faults(texts: list[str]) -> tuple[str, ...]:
    """The ``--inject`` specs, checked: skill faults only (driver faults need a fresh driver per trial)."""
    from executive.faults import FaultSpec

    specs = [FaultSpec.parse(t) for t in texts]
    driver = [s.name for s in specs if s.where != "skill"]
    if driver:
        raise InvalidInput(f"{', '.join(driver)} act in the driver, which bench paper reuses across trials: "
                           "use bench faults")
    return tuple(s.text for s in specs)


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
    from executive.config import load_tree_config
    from executive.parallel import PoolError, TrialBar, check_ray, check_workers, run_trials

    cats = CATEGORIES if args.category == "all" else (args.category,)
    if args.category != "all" and args.category not in CATEGORIES:
        raise InvalidInput(f"unknown category {args.category!r}; valid: all, {', '.join(CATEGORIES)}")
    if args.trials < 1:
        raise InvalidInput(f"--trials must be >= 1, got {args.trials}")
    check_workers(args.workers)
    check_ray(args.ray)
    seed = int(getattr(args, "seed", 0) or 0)
    inject = skill_faults(args.inject)
    scenes = {}
    for cat in cats:
        instances = _instances(args, cat)
        if instances:
            scenes[cat] = (instances, tuple(args.yaws) if args.yaws else protocol_yaws(cat))
    if not scenes:
        raise InvalidInput("no instances to run")
    record_dir = str(Path(args.record_dir).absolute()) if args.record_dir else None
    specs = paper_trials(scenes, args.trials, seed, args.clock, load_tree_config(args.tree_config), inject,
                         record_dir)
    t0 = time.perf_counter()
    try:
        with TrialBar(len(specs), "functional", quiet=args.quiet) as bar:
            worker = functools.partial(PaperWorker, seed=seed, clock=args.clock, stand_in_log=bar.enabled)
            pool = run_trials(worker, specs, args.workers, args.ray,
                              on_result=lambda i, spec, row: bar.advance(spec.line(row), bool(row["functional"])))
    except PoolError as e:
        sys.stderr.write(f"regrasp bench paper: {e}\n")
        return 1
    report: dict[str, Any] = {"categories": summarize(specs, pool.results), "trials_per_scene": args.trials,
                              "seed": seed, "clock": args.clock, "workers": pool.workers, "ray": args.ray,
                              "inject": list(inject), "split": None if args.instances else args.split,
                              "instances_dir": args.instances, "wall_s": round(time.perf_counter() - t0, 1)}
    text = markdown(report)
    if getattr(args, "json", None):
        Path(args.json).parent.mkdir(parents=True, exist_ok=True)
        Path(args.json).write_text(json.dumps(report, indent=1))
    if args.markdown:
        Path(args.markdown).write_text(text)
    if args.figure:
        figure(report, args.figure)
    sys.stdout.write(text + "\n")
    return 0
