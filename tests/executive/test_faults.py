"""Skill fault injection: each fault produces its typed cause; the tree's branch recovers."""

from __future__ import annotations

import py_trees
import pytest
from py_trees.common import Status

from core.errors import InvalidInput
from executive.faults import FaultInjector, FaultSpec
from skills.base import keys


def test_specs_parse_and_unknown_names_list_the_valid_ones() -> None:
    spec = FaultSpec.parse("no_grasp@sample:0.5")
    assert (spec.name, spec.stage, spec.probability, spec.once) == ("no_grasp", "sample", 0.5, False)
    with pytest.raises(InvalidInput, match="valid faults: registration_diverged, no_grasp, ik_unreachable, "
                       "handover_missed, turned_in_hand, camera_dropout, object_displaced_on_grasp, grasp_slip, "
                       "motion_blocked, driver_crash, driver_freeze, estop, slow_driver, malformed_reply$"):
        FaultSpec.parse("meteor")
    with pytest.raises(InvalidInput):
        FaultSpec.parse("no_grasp:2")
    with pytest.raises(InvalidInput):
        FaultSpec.parse("no_grasp@handover")


def test_same_seed_injects_the_same_faults() -> None:
    def pattern(seed: int) -> list[bool]:
        inj = FaultInjector.from_specs(["registration_diverged:0.5"], seed=seed)
        return [inj.skill_fault("register") is not None for _ in range(30)]

    assert pattern(4) == pattern(4)
    assert pattern(4) != pattern(5)
    assert 5 < sum(pattern(4)) < 25


def test_a_once_fault_fires_one_time_with_its_cause() -> None:
    inj = FaultInjector.from_specs(["ik_unreachable"], seed=0)
    first = inj.skill_fault("plan_handover")
    assert first is not None and first.cause == "handover_infeasible"
    assert inj.skill_fault("plan_handover") is None
    assert inj.skill_fault("sample") is None


def test_injected_registration_fault_takes_the_recapture_branch() -> None:
    from core.tree_config import TreeConfig
    from executive.runner import reset_blackboard
    from skills.base.leaf import Done, SkillBehaviour
    from tests.trees.stubs import stub_leaves
    from trees.regrasp import create_regrasp_tree

    class Register(SkillBehaviour):  # a real SkillBehaviour so the injector hook runs
        STAGE = "register"

        def work(self, inputs, cancel):  # noqa: ANN001, ANN201 - test double of the work only
            return Done()

    class Ctx:
        from concurrent.futures import ThreadPoolExecutor

        pool = ThreadPoolExecutor(1)
        injector = FaultInjector.from_specs(["registration_diverged"], seed=1)

    cfg = TreeConfig()
    reset_blackboard(cfg)
    leaves, log, _, _ = stub_leaves({"direct_plan": ["ik_failed"]})
    leaves["register"] = Register
    tree = py_trees.trees.BehaviourTree(create_regrasp_tree(cfg, leaves=leaves, check=lambda c: None))
    tree.setup(context=Ctx())
    for _ in range(400):
        tree.tick()
        if tree.root.status in (Status.SUCCESS, Status.FAILURE):
            break
        import time

        time.sleep(0.002)
    assert tree.root.status == Status.SUCCESS
    assert py_trees.blackboard.Blackboard.get(f"/{keys.COVERAGE}")["Recapture"] == 1
    assert log.count("capture") == 2
    Ctx.pool.shutdown()
