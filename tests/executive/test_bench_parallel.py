"""Parallel trials of ``bench paper`` and ``bench faults`` (executive/parallel.py): the trial list, the
merge in the order of the specs, the summary, the bad flags, and two real trials that give the same
results run serially, in two spawned processes and on a local Ray instance (slow)."""

from __future__ import annotations

import random
from pathlib import Path
from typing import Any

import pytest

from drivers.clock import LOCKSTEP
from executive.bench import paper
from executive.bench.faults import fault_trials
from executive.cli import main
from executive.parallel import PoolError, TrialBar, run_trials

ROOT = Path(__file__).resolve().parents[2]
SPRAY = [("blue", "config/categories/spray_bottle/instances/test/blue"),
         ("pink", "config/categories/spray_bottle/instances/test/pink"),
         ("white", "config/categories/spray_bottle/instances/test/white")]
CAN = [("dark_green", "config/categories/watering_can/instances/test/dark_green"),
       ("light_green", "config/categories/watering_can/instances/test/light_green"),
       ("yellow", "config/categories/watering_can/instances/test/yellow")]


# --- the trial list -----------------------------------------------------------------------------
def test_the_protocol_lists_54_trials_in_report_order_with_bench_papers_seeds() -> None:
    scenes = {"spray_bottle": (SPRAY, paper.YAWS_DEG["spray_bottle"]),
              "watering_can": (CAN, paper.YAWS_DEG["watering_can"])}
    specs = paper.paper_trials(scenes, trials=3, seed=0)
    assert len(specs) == 54
    assert [s.category for s in specs].count("watering_can") == 27
    first, last = specs[0], specs[-1]
    assert (first.category, first.instance, first.yaw_deg, first.trial, first.seed) == ("spray_bottle", "blue", -45.0,
                                                                                        0, 952)  # -45 % 997
    assert (last.category, last.instance, last.yaw_deg, last.trial, last.seed) == ("watering_can", "yellow", 30.0, 2,
                                                                                  2030)
    assert [s.seed for s in specs[3:6]] == [0, 1000, 2000]  # blue at yaw 0, trials 0..2
    assert first.folder == "config/categories/spray_bottle/instances/test/blue"  # relative: any checkout resolves it
    assert first.scene() == {"category": "spray_bottle", "instance": str(ROOT / first.folder), "yaw_deg": -45.0,
                             "seed": 952}
    assert all(s.clock == LOCKSTEP for s in specs)
    assert sorted(specs, key=paper.sort_key) == specs
    assert paper.trial_seed(7, 30.0, 1) == 1037


def test_fault_trials_are_fault_major_then_seed() -> None:
    specs = fault_trials(["estop", "no_grasp"], [3, 4], clock="fast", deadline_s=100.0)
    assert [(s.fault, s.seed) for s in specs] == [("estop", 3), ("estop", 4), ("no_grasp", 3), ("no_grasp", 4)]
    assert {(s.clock, s.deadline_s) for s in specs} == {("fast", 100.0)}


# --- the summary --------------------------------------------------------------------------------
def _row(spec: paper.PaperTrial, outcome: str, functional: bool, grasp: bool, stage: str | None, cause: str,
         pipeline_s: float) -> dict[str, Any]:
    return {"trial": spec.trial, "yaw_deg": spec.yaw_deg, "seed": spec.seed, "outcome": outcome,
            "functional": functional, "grasp": grasp, "cause": cause, "stage": stage, "message": None,
            "functional_distance_m": None, "record": None, "wall_s": 1.0,
            "components": {"segmentation": pipeline_s / 2, "complete_pipeline": pipeline_s}}


def test_summary_counts_stage_causes_and_does_not_depend_on_the_order_of_the_results() -> None:
    specs = paper.paper_trials({"spray_bottle": (SPRAY[:2], (0.0, 45.0))}, trials=1, seed=0)
    assert [(s.instance, s.yaw_deg) for s in specs] == [("blue", 0.0), ("blue", 45.0), ("pink", 0.0), ("pink", 45.0)]
    rows = [_row(specs[0], "success", True, True, None, "none", 8.0),
            _row(specs[1], "failure", False, True, "handover", "functional_grasp_missed", 10.0),
            _row(specs[2], "failure", False, False, "grasp", "grasp_missed", 6.0),
            _row(specs[3], "failure", False, False, "grasp", "grasp_missed", 12.0)]
    out = paper.summarize(specs, rows)["spray_bottle"]
    assert out["overall"] == {"trials": 4, "grasp": 2, "functional": 1}
    assert out["instances"]["blue"] == {"trials": 2, "grasp": 2, "functional": 1, "runs": rows[:2]}
    assert out["causes"] == {"grasp:grasp_missed": 2, "handover:functional_grasp_missed": 1}  # the success: none
    assert out["runtime"]["complete_pipeline"] == {"mean": 9.0, "std": 2.2361, "median": 9.0}
    assert out["runtime"]["segmentation"]["mean"] == 4.5
    shuffled = list(zip(specs, rows, strict=True))
    random.Random(3).shuffle(shuffled)
    assert [s for s, _ in shuffled] != specs
    again = paper.summarize([s for s, _ in shuffled], [r for _, r in shuffled])
    assert again == {"spray_bottle": out}
    assert list(again["spray_bottle"]["instances"]) == ["blue", "pink"]
    with pytest.raises(ValueError, match="4 trials but 3 results"):
        paper.summarize(specs, rows[:3])


def test_trial_row_keeps_the_run_results_fields() -> None:
    spec = paper.paper_trials({"spray_bottle": (SPRAY[2:], (0.0,))}, trials=1, seed=5)[0]
    result = {"outcome": "failure", "functional_success": False, "grasp_success": True,
              "failure": {"cause": "functional_grasp_missed", "stage": "handover", "message": "missed"},
              "components": {"complete_pipeline": 7.5}, "metrics": {"evaluation": {"functional_distance_m": 0.031}}}
    row = paper.trial_row(spec, result, wall_s=41.234)
    assert row == {"trial": 0, "yaw_deg": 0.0, "seed": 5, "outcome": "failure", "functional": False, "grasp": True,
                   "cause": "functional_grasp_missed", "stage": "handover", "message": "missed",
                   "functional_distance_m": 0.031, "record": None, "components": {"complete_pipeline": 7.5},
                   "wall_s": 41.23}
    assert spec.line(row) == ("spray_bottle white yaw +0 trial 0: failure functional=False grasp=True "
                              "cause=functional_grasp_missed")


# --- the pool -----------------------------------------------------------------------------------
class SquareWorker:
    """Squares its specs; counts how many it ran (the result must not depend on it)."""

    def __init__(self, fail_on: int | None = None) -> None:
        self.ran = 0
        self.fail_on = fail_on

    def run(self, spec: int) -> tuple[int, int]:
        if spec == self.fail_on:
            raise RuntimeError(f"spec {spec} fails")
        self.ran += 1
        return spec, spec * spec

    def close(self) -> None:
        pass


@pytest.mark.parametrize("workers", [1, 2])
def test_pool_returns_results_in_spec_order_whoever_ran_them(workers: int) -> None:
    seen: list[int] = []
    specs = [5, 3, 8, 1, 9]
    pool = run_trials(SquareWorker, specs, workers=workers, on_result=lambda i, spec, r: seen.append(i))
    assert pool.results == [(5, 25), (3, 9), (8, 64), (1, 1), (9, 81)]
    assert pool.workers == workers
    assert sorted(seen) == [0, 1, 2, 3, 4]


def test_a_trial_that_raises_in_a_worker_process_fails_the_pool_naming_it() -> None:
    import functools

    with pytest.raises(PoolError, match="trial 8: RuntimeError: spec 8 fails"):
        run_trials(functools.partial(SquareWorker, fail_on=8), [5, 3, 8, 1], workers=2)


def test_without_a_terminal_the_bar_prints_one_line_per_trial(capsys: pytest.CaptureFixture[str]) -> None:
    with TrialBar(2, "functional") as bar:
        bar.advance("spray_bottle white yaw +0 trial 0: success", True)
        bar.advance("spray_bottle white yaw +0 trial 1: failure", False)
    out = capsys.readouterr()
    assert out.out.splitlines() == ["spray_bottle white yaw +0 trial 0: success",
                                    "spray_bottle white yaw +0 trial 1: failure"]
    assert out.err == ""
    assert (bar.done, bar.successes) == (2, 1)


# --- bad flags ----------------------------------------------------------------------------------
@pytest.mark.parametrize("bench", ["paper", "faults"])
@pytest.mark.parametrize("flags", [["--workers", "0"], ["--workers", "-3"], ["--workers", "two"],
                                   ["--workers", "1.5"], ["--clock", "sundial"], ["--ray", ""]])
def test_bad_pool_flags_are_one_line_and_exit_2(bench: str, flags: list[str],
                                                capsys: pytest.CaptureFixture[str]) -> None:
    try:
        code = main(["bench", bench, *flags])
    except SystemExit as e:  # argparse's own checks (a non-integer, an unknown clock)
        code = int(str(e.code))
    err = capsys.readouterr().err
    assert code == 2, err
    assert len([line for line in err.splitlines() if line.strip()]) == 1, err
    assert "--workers" in err or "--clock" in err or "--ray" in err


@pytest.mark.parametrize("bench", ["paper", "faults"])
def test_ray_without_the_cluster_extra_is_bad_input_naming_it(bench: str, monkeypatch: pytest.MonkeyPatch,
                                                              capsys: pytest.CaptureFixture[str]) -> None:
    import importlib.util

    find_spec = importlib.util.find_spec
    monkeypatch.setattr(importlib.util, "find_spec", lambda name, *a: None if name == "ray" else find_spec(name, *a))
    assert main(["bench", bench, "--ray", "auto"]) == 2
    err = capsys.readouterr().err
    assert err.splitlines() == ["regrasp bench: error: --ray needs Ray, the 'cluster' extra: pip install -e "
                                "'.[cluster]'"]


def test_bench_paper_rejects_driver_faults_it_would_leave_in_a_reused_stand_in(
        capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["bench", "paper", "--inject", "estop"]) == 2
    assert "bench faults" in capsys.readouterr().err


# --- two real trials, three ways ----------------------------------------------------------------
CHEAP = ("registration_diverged:1",)  # capture and perceive run for real, register fails: with one perception
#                                       attempt (the spec's tree config) a trial ends in a few seconds
COMPARED = ("trial", "yaw_deg", "seed", "outcome", "functional", "grasp", "cause", "stage", "message")


def two_cheap_trials() -> list[paper.PaperTrial]:
    """Two scenes of two categories (the reused stand-in switches category), each ending early, always the same."""
    import dataclasses

    from executive.config import load_tree_config

    cfg = load_tree_config()
    tree = dataclasses.replace(cfg, attempts=dataclasses.replace(cfg.attempts, perceive=1))
    return paper.paper_trials({"spray_bottle": (SPRAY[2:], (0.0,)), "watering_can": (CAN[1:2], (30.0,))}, trials=1,
                              seed=4, tree=tree, inject=paper.skill_faults(list(CHEAP)))


def run_paper(specs: list[paper.PaperTrial], workers: int | None, ray: str | None = None) -> list[dict[str, Any]]:
    import functools

    pool = run_trials(functools.partial(paper.PaperWorker, seed=4, clock=LOCKSTEP), specs, workers, ray)
    assert len(pool.results) == len(specs)
    return pool.results


def same_runs(a: list[dict[str, Any]], b: list[dict[str, Any]]) -> None:
    assert [{k: r[k] for k in COMPARED} for r in a] == [{k: r[k] for k in COMPARED} for r in b]
    for ra, rb in zip(a, b, strict=True):  # lockstep: the object lies exactly where the same run left it
        assert ra["functional_distance_m"] == rb["functional_distance_m"]


@pytest.fixture(scope="module")
def serial_runs() -> list[dict[str, Any]]:
    specs = two_cheap_trials()
    runs = run_paper(specs, workers=1)
    assert [(r["outcome"], r["functional"], r["grasp"], r["stage"], r["cause"]) for r in runs] == [
        ("failure", False, False, "register", "registration_diverged")] * 2
    assert [r["seed"] for r in runs] == [4, 34]
    return runs


@pytest.mark.slow
def test_two_local_worker_processes_give_the_serial_results(serial_runs: list[dict[str, Any]]) -> None:
    same_runs(run_paper(two_cheap_trials(), workers=2), serial_runs)


@pytest.mark.slow
def test_ray_actors_give_the_serial_results(serial_runs: list[dict[str, Any]]) -> None:
    ray = pytest.importorskip("ray")
    ray.init(num_cpus=2, include_dashboard=False)
    try:
        runs = run_paper(two_cheap_trials(), workers=None, ray="auto")  # the running instance is used as it is
    finally:
        ray.shutdown()
    same_runs(runs, serial_runs)


@pytest.mark.slow
def test_fault_trials_in_two_worker_processes_give_the_serial_verdicts() -> None:
    from executive.bench.faults import FaultWorker

    specs = fault_trials(["estop", "no_grasp"], [0])  # kinematic driver per trial: a few seconds each
    serial, parallel = (run_trials(FaultWorker, specs, workers=w).results for w in (1, 2))
    verdicts = [[(t.fault, t.seed, t.verdict, t.cause, t.coverage) for t in trials] for trials in (serial, parallel)]
    assert verdicts[0] == verdicts[1] == [("estop", 0, "clean_failure", "estop", {"Strategy": 1}),
                                          ("no_grasp", 0, "recovered", None, {"Strategy": 1, "MoreCameras": 1})]
