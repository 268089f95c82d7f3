"""``regrasp bench faults``: every injectable fault x seeds against a fresh driver each (DESIGN.md §8).

Each trial (executive/fault_trial.py) runs the regrasp tree with one fault ``NAME`` (its default stage or
trigger, fired once at a seeded moment) and classifies it: ``recovered``, ``clean_failure`` with its typed
cause, ``unhandled`` (``internal_error``, a hang past the deadline, or an exception out of the run), or
``not_fired``. The driver and skill faults run in the ``kinematic`` setup, the object-level faults in the
``stand-in`` setup; the JSON's ``setup`` field says exactly what runs real in each. The coverage table
counts how often each retry and fallback branch of ``trees/regrasp.py`` ran, summed over the trials.

Every trial (a :class:`FaultTrial` spec: fault, seed, clock, deadline) starts its own driver on its own
loopback port with ``--clock`` (default lockstep), so ``--workers N`` (N spawned processes) and ``--ray
ADDRESS`` (Ray actors) run the same trials as a serial run (executive/parallel.py); the trials are
gathered in the order fault x seed whatever order they ended in.

JSON: ``{setup, seeds, faults: {<fault>: {where, setup, trials, recovered, clean_failure, unhandled,
not_fired, causes, coverage}}, unhandled_total, coverage: {<branch>: count}, branches_not_covered, trials,
clock, workers, ray, wall_s}`` (``workers``: processes or Ray actors that ran; ``wall_s``: the whole run [s]).
Exit 0 when nothing was unhandled and every branch ran at least once, else 1.
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from collections import Counter
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from core.errors import InvalidInput
from drivers.clock import LOCKSTEP
from executive.parallel import add_pool_arguments

HELP = "every injectable fault x seeds: recovered / clean failure (typed cause) / unhandled, and branch coverage"


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--seeds", type=int, default=3, help="seeds per fault, from --seed on (default 3)")
    parser.add_argument("--markdown", metavar="FILE", default=None, help="write the tables as Markdown")
    parser.add_argument("--faults", nargs="+", default=None, metavar="NAME", help="only these faults (default all)")
    parser.add_argument("--deadline-s", type=float, default=240.0,
                        help="a trial not ended by then is unhandled (hang) [s] (default 240)")
    add_pool_arguments(parser)


@dataclass(frozen=True)
class FaultTrial:
    """One trial: the fault (``NAME[@stage][:probability]``), the seed, the driver's clock, the deadline [s]."""

    fault: str
    seed: int
    clock: str = LOCKSTEP
    deadline_s: float = 240.0


def fault_trials(names: list[str], seeds: list[int], clock: str = LOCKSTEP,
                 deadline_s: float = 240.0) -> list[FaultTrial]:
    """Every trial in the report's order: fault, then seed."""
    return [FaultTrial(name, seed, clock, deadline_s) for name in names for seed in seeds]


class FaultWorker:
    """Runs fault trials; each starts and stops its own driver (executive/fault_trial.py)."""

    def run(self, spec: FaultTrial) -> Any:
        from executive.fault_trial import run_trial

        return run_trial(spec.fault, spec.seed, deadline_s=spec.deadline_s, clock=spec.clock)

    def close(self) -> None:
        pass


def trial_line(trial: Any) -> str:
    """One trial's line for the terminal (trial: executive.fault_trial.TrialResult)."""
    return (f"{trial.fault:26s} seed {trial.seed}: {trial.verdict}{f' ({trial.cause})' if trial.cause else ''} "
            f"{trial.coverage or ''} {trial.wall_s:.1f} s")


def tree_branches() -> dict[str, tuple[str, ...]]:
    """Every retry and fallback node of the regrasp tree -> what it handles (the tree built offline)."""
    import py_trees

    from executive.config import load_tree_config
    from trees.idioms import Fallback, RetryOnCause
    from trees.regrasp import STAGES, create_regrasp_tree

    leaves = {s: (lambda s=s: py_trees.behaviours.Success(name=s)) for s in STAGES}
    root = create_regrasp_tree(load_tree_config(), leaves=leaves, check=lambda ctx: None)
    out: dict[str, tuple[str, ...]] = {}
    for node in root.iterate():
        if isinstance(node, RetryOnCause):
            out[node.name] = tuple(sorted(node.causes))
        elif isinstance(node, Fallback):
            out[node.name] = tuple(f"failure of {c.name}" for c in node.children[:-1])
    return out


def summarize(trials: list[Any], branches: dict[str, tuple[str, ...]]) -> dict[str, Any]:
    """The JSON of the benchmark from its trials (executive.fault_trial.TrialResult)."""
    from executive.fault_trial import SETUP_TEXT
    from executive.faults import REGISTRY

    faults: dict[str, Any] = {}
    coverage: Counter[str] = Counter({b: 0 for b in branches})
    exercised_by: dict[str, set[str]] = {b: set() for b in branches}
    for t in trials:
        entry = faults.setdefault(t.fault, {"where": REGISTRY[t.fault].where, "setup": t.setup, "trials": 0,
                                            "recovered": 0, "clean_failure": 0, "unhandled": 0, "not_fired": 0,
                                            "causes": Counter(), "coverage": Counter(),
                                            "ended_after_fault_s_max": None})
        entry["trials"] += 1
        entry[t.verdict] += 1
        if t.verdict in ("clean_failure", "unhandled") and t.cause:
            entry["causes"][t.cause] += 1
        for branch, n in t.coverage.items():
            entry["coverage"][branch] += n
            coverage[branch] += n
            if n and t.verdict != "not_fired":
                exercised_by.setdefault(branch, set()).add(t.fault)
        if t.ended_after_fault_s is not None and t.verdict == "clean_failure":
            worst = entry["ended_after_fault_s_max"]
            entry["ended_after_fault_s_max"] = round(max(worst or 0.0, t.ended_after_fault_s), 3)
    for entry in faults.values():
        entry["causes"], entry["coverage"] = dict(entry["causes"]), dict(entry["coverage"])
    return {
        "setup": SETUP_TEXT,
        "faults": faults,
        "unhandled_total": sum(e["unhandled"] for e in faults.values()),
        "coverage": dict(coverage),
        "branches": {b: list(c) for b, c in branches.items()},
        "exercised_by": {b: sorted(f) for b, f in exercised_by.items()},
        "branches_not_covered": sorted(b for b in branches if coverage[b] == 0),
        "trials": [t.to_json() for t in trials],
    }


def markdown(out: dict[str, Any]) -> str:
    """Two tables: per fault (verdicts, causes) and per branch (coverage)."""
    lines = ["| Fault | Where | Setup | Trials | Recovered | Clean failure (cause) | Unhandled | Not fired |",
             "|---|---|---|---|---|---|---|---|"]
    for name, e in out["faults"].items():
        causes = ", ".join(f"{c} {n}" for c, n in sorted(e["causes"].items()))
        lines.append(f"| {name} | {e['where']} | {e['setup']} | {e['trials']} | {e['recovered']} | "
                     f"{e['clean_failure']}{f' ({causes})' if causes else ''} | {e['unhandled']} | {e['not_fired']} |")
    lines += ["", f"Unhandled in all: {out['unhandled_total']}", "",
              "| Branch | Handles | Times it ran | Exercised by |", "|---|---|---|---|"]
    for branch, n in out["coverage"].items():
        lines.append(f"| {branch} | {', '.join(out['branches'].get(branch, []))} | {n} | "
                     f"{', '.join(out['exercised_by'].get(branch, [])) or '-'} |")
    lines += ["", *(f"- {k}: {v}" for k, v in out["setup"].items())]
    return "\n".join(lines) + "\n"


def run(args: argparse.Namespace) -> int:
    from executive.faults import FAULTS
    from executive.parallel import PoolError, TrialBar, check_ray, check_workers, run_trials

    if args.seeds < 1:
        raise InvalidInput(f"--seeds must be >= 1, got {args.seeds}")
    if not args.deadline_s > 30.0:
        raise InvalidInput(f"--deadline-s must be > 30 s, got {args.deadline_s}")
    check_workers(args.workers)
    check_ray(args.ray)
    names = list(args.faults or FAULTS)
    unknown = [n for n in names if n not in FAULTS]
    if unknown:
        raise InvalidInput(f"unknown fault(s) {', '.join(unknown)}; valid faults: {', '.join(FAULTS)}")
    seed0 = int(getattr(args, "seed", 0) or 0)
    seeds = [seed0 + i for i in range(args.seeds)]
    specs = fault_trials(names, seeds, args.clock, args.deadline_s)
    t0 = time.perf_counter()
    try:
        with TrialBar(len(specs), "recovered", quiet=args.quiet) as bar:
            pool = run_trials(FaultWorker, specs, args.workers, args.ray,
                              on_result=lambda i, spec, trial: bar.advance(trial_line(trial),
                                                                          trial.verdict == "recovered"))
    except PoolError as e:
        sys.stderr.write(f"regrasp bench faults: {e}\n")
        return 1
    out = {"seeds": seeds, **summarize(pool.results, tree_branches()), "clock": args.clock, "workers": pool.workers,
           "ray": args.ray, "wall_s": round(time.perf_counter() - t0, 1)}
    if getattr(args, "json", None):
        Path(args.json).write_text(json.dumps(out, indent=1))
    if args.markdown:
        Path(args.markdown).write_text(markdown(out))
    print(markdown(out))
    return 0 if out["unhandled_total"] == 0 and not out["branches_not_covered"] else 1
