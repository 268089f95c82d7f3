"""The regrasp tree ticked one tick at a time with stub leaves, along every retry/fallback path."""

from __future__ import annotations

import py_trees
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from py_trees.common import Status

from core.failures import CAUSES, FailureRecord
from core.tree_config import Attempts, TreeConfig
from executive.runner import reset_blackboard
from skills.base import keys
from tests.trees.stubs import stub_leaves
from trees.regrasp import STAGES, create_regrasp_tree

HANDOVER_PATH = ["prepare", "capture", "perceive", "register", "direct_plan", "sample", "plan_handover", "grasp",
                 "observe", "refine", "handover"]


def build(scripts: dict[str, list[str]], cfg: TreeConfig | None = None, check=lambda ctx: None):
    cfg = cfg or TreeConfig()
    reset_blackboard(cfg)
    leaves, log, halted, built = stub_leaves(scripts)
    root = create_regrasp_tree(cfg, leaves=leaves, check=check)
    tree = py_trees.trees.BehaviourTree(root)
    tree.setup(context=None)
    return tree, log, halted, built


def tick_to_end(tree: py_trees.trees.BehaviourTree, limit: int = 500) -> int:
    for n in range(1, limit + 1):
        tree.tick()
        if tree.root.status in (Status.SUCCESS, Status.FAILURE):
            return n
    raise AssertionError(f"tree did not end within {limit} ticks")


def failure() -> FailureRecord:
    return py_trees.blackboard.Blackboard.get(f"/{keys.FAILURE}")


def coverage() -> dict:
    return py_trees.blackboard.Blackboard.get(f"/{keys.COVERAGE}") or {}


def test_direct_branch_falls_back_to_handover_and_succeeds_tick_by_tick() -> None:
    # tick | running leaf   | root
    #   1  | prepare        | RUNNING
    #   2  | capture        | RUNNING   (prepare SUCCESS on its 2nd tick, capture starts)
    #  ..  | ...            | RUNNING
    #  12  | handover done  | SUCCESS
    tree, log, _, built = build({"direct_plan": ["ik_failed"]})
    tree.tick()
    assert tree.root.status == Status.RUNNING and tree.root.tip().name == "prepare"
    tree.tick()
    assert tree.root.tip().name == "capture" and built["prepare"].status == Status.SUCCESS
    n = tick_to_end(tree)
    assert tree.root.status == Status.SUCCESS
    assert log == HANDOVER_PATH
    assert n + 2 == len(HANDOVER_PATH) + 1  # one RUNNING tick per leaf, the last tick ends the tree


def test_direct_branch_used_when_reachable() -> None:
    tree, log, _, _ = build({})
    tick_to_end(tree)
    assert tree.root.status == Status.SUCCESS
    assert log == ["prepare", "capture", "perceive", "register", "direct_plan", "direct_execute"]


def test_perception_failure_recaptures_then_succeeds() -> None:
    tree, log, _, _ = build({"perceive": ["perception_no_object"], "direct_plan": ["ik_failed"]})
    tick_to_end(tree)
    assert tree.root.status == Status.SUCCESS
    assert log.count("capture") == 2 and log.count("prepare") == 1
    assert coverage()["Recapture"] == 1


def test_registration_diverged_reperceives() -> None:
    tree, log, _, _ = build({"register": ["registration_diverged"], "direct_plan": ["ik_failed"]})
    tick_to_end(tree)
    assert tree.root.status == Status.SUCCESS
    assert log.count("perceive") == 2


def test_perception_keeps_failing_ends_with_typed_cause_after_bounded_attempts() -> None:
    cfg = TreeConfig(attempts=Attempts(perceive=3))
    tree, log, _, _ = build({"perceive": ["perception_low_confidence"] * 10}, cfg)
    tick_to_end(tree)
    assert tree.root.status == Status.FAILURE
    assert failure().cause == "perception_low_confidence"
    assert log.count("capture") == 3 and "grasp" not in log


def test_no_handover_samples_again_with_more_cameras() -> None:
    cfg = TreeConfig(n_cameras=1, n_cameras_step=2)
    tree, log, _, built = build({"direct_plan": ["ik_failed"], "plan_handover": ["handover_infeasible"]}, cfg)
    tick_to_end(tree)
    assert tree.root.status == Status.SUCCESS
    assert log.count("sample") == 2
    assert [p["n_cameras"] for p in built["sample"].params_seen] == [1, 3]
    assert coverage()["MoreCameras"] == 1


def test_handover_infeasible_everywhere_fails_cleanly() -> None:
    tree, log, _, _ = build({"direct_plan": ["ik_failed"], "plan_handover": ["handover_infeasible"] * 9})
    tick_to_end(tree)
    assert tree.root.status == Status.FAILURE and failure().cause == "handover_infeasible"
    assert log.count("sample") == 2 and "grasp" not in log


def test_no_handover_around_the_held_grasp_puts_it_back_and_grasps_again() -> None:
    tree, log, _, _ = build({"direct_plan": ["ik_failed"] * 2, "refine": ["handover_infeasible"]})
    tick_to_end(tree)
    assert tree.root.status == Status.SUCCESS
    assert log.count("prepare") == 2 and log.count("grasp") == 2 and coverage()["ReplanOnMiss"] == 1


def test_grasp_missed_reperceives_and_replans() -> None:
    tree, log, _, _ = build({"direct_plan": ["ik_failed", "ik_failed"], "grasp": ["grasp_missed"]})
    tick_to_end(tree)
    assert tree.root.status == Status.SUCCESS
    assert log.count("prepare") == 2 and log.count("perceive") == 2 and log.count("sample") == 2
    assert coverage()["ReplanOnMiss"] == 1


def test_object_dropped_during_observe_reperceives() -> None:
    tree, log, _, _ = build({"direct_plan": ["ik_failed"] * 2, "observe": ["object_dropped"]})
    tick_to_end(tree)
    assert tree.root.status == Status.SUCCESS and log.count("capture") == 2


def test_refinement_failure_tries_other_view_poses() -> None:
    tree, log, _, built = build({"direct_plan": ["ik_failed"], "refine": ["refinement_failed"] * 2})
    tick_to_end(tree)
    assert tree.root.status == Status.SUCCESS
    assert [p["view_index"] for p in built["observe"].params_seen] == [0, 1, 2]
    assert coverage()["OtherViewPose"] == 2


def test_refinement_failing_at_every_view_pose_puts_it_back_and_grasps_again() -> None:
    cfg = TreeConfig(attempts=Attempts(view=2, replan=2))
    tree, log, _, built = build({"direct_plan": ["ik_failed"] * 2, "refine": ["refinement_failed"] * 2}, cfg)
    tick_to_end(tree)
    assert tree.root.status == Status.SUCCESS
    assert log.count("prepare") == 2 and log.count("grasp") == 2 and log.count("refine") == 3
    assert coverage()["OtherViewPose"] == 1 and coverage()["ReplanOnMiss"] == 1
    # and it ends: refinement failing every time fails the run after the bounded attempts
    tree, log, _, _ = build({"direct_plan": ["ik_failed"] * 2, "refine": ["refinement_failed"] * 9}, cfg)
    tick_to_end(tree)
    assert tree.root.status == Status.FAILURE and failure().cause == "refinement_failed"
    assert log.count("grasp") == 2 and log.count("refine") == 4


def test_functional_grasp_missed_measures_again_and_hands_over_again() -> None:
    tree, log, _, _ = build({"direct_plan": ["ik_failed"], "handover": ["functional_grasp_missed"]})
    tick_to_end(tree)
    assert tree.root.status == Status.SUCCESS
    assert log == HANDOVER_PATH + ["observe", "refine", "handover"]  # the object stays in the left hand
    assert coverage()["RetryHandover"] == 1


def test_motion_plan_failed_on_the_way_to_the_handover_tries_again_from_the_view_pose() -> None:
    tree, log, _, _ = build({"direct_plan": ["ik_failed"], "handover": ["motion_plan_failed"]})
    tick_to_end(tree)
    assert tree.root.status == Status.SUCCESS
    assert log == HANDOVER_PATH + ["observe", "refine", "handover"]


def test_functional_grasp_missed_every_time_puts_it_back_then_ends_after_bounded_attempts() -> None:
    cfg = TreeConfig(attempts=Attempts(handover=2, replan=2))
    tree, log, _, _ = build({"direct_plan": ["ik_failed"] * 2, "handover": ["functional_grasp_missed"] * 9}, cfg)
    tick_to_end(tree)
    assert tree.root.status == Status.FAILURE and failure().cause == "functional_grasp_missed"
    # two handovers from one grasp, then the object goes back (prepare) and is grasped again: twice
    assert log.count("handover") == 4 and log.count("observe") == 4 and log.count("grasp") == 2
    assert log.count("prepare") == 2 and coverage()["ReplanOnMiss"] == 1


def test_handover_that_gives_up_once_succeeds_after_a_new_grasp() -> None:
    cfg = TreeConfig(attempts=Attempts(handover=2, replan=2))
    tree, log, _, _ = build({"direct_plan": ["ik_failed"] * 2, "handover": ["functional_grasp_missed"] * 2}, cfg)
    tick_to_end(tree)
    assert tree.root.status == Status.SUCCESS
    assert log.count("prepare") == 2 and log[-1] == "handover" and log.count("grasp") == 2


def test_guard_halts_running_leaf_on_driver_loss() -> None:
    lost = {"now": False}

    def check(ctx):
        return FailureRecord("driver_lost", "guard", 1, "gone") if lost["now"] else None

    tree, log, halted, _ = build({"direct_plan": ["ik_failed"]}, check=check)
    for _ in range(8):
        tree.tick()
    running = tree.root.tip().name
    assert tree.root.status == Status.RUNNING
    lost["now"] = True
    tree.tick()
    assert tree.root.status == Status.FAILURE and failure().cause == "driver_lost"
    assert halted == [running]


@pytest.mark.parametrize("cause", ["motion_execution_failed", "internal_error", "estop"])
def test_unhandled_causes_pass_straight_up(cause: str) -> None:
    tree, log, _, _ = build({"direct_plan": ["ik_failed"], "grasp": [cause]})
    tick_to_end(tree)
    assert tree.root.status == Status.FAILURE and failure().cause == cause
    assert log.count("prepare") == 1


@settings(max_examples=60, deadline=None)
@given(st.fixed_dictionaries({s: st.lists(st.sampled_from(("SUCCESS", *CAUSES)), max_size=6) for s in STAGES}))
def test_every_path_ends(scripts: dict[str, list[str]]) -> None:
    tree, _, _, _ = build(scripts)
    tick_to_end(tree, limit=2000)
    assert tree.root.status in (Status.SUCCESS, Status.FAILURE)
    if tree.root.status == Status.FAILURE:
        assert failure().cause in CAUSES
