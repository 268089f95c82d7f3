"""The regrasp task tree: perceive, register, sample, plan-handover, grasp, observe, refine, handover.

Retry and fallback branches are chosen by failure cause (DESIGN.md §6)::

    Guard "DriverGuard"                          driver_lost / estop -> halt, FAILURE
    └─ RetryOnCause "ReplanOnMiss"                grasp_missed, object_dropped, handover_infeasible from refine,
       │                                          functional_grasp_missed (RetryHandover gave up),
       │                                          refinement_failed (OtherViewPose gave up): the object is
       │                                          put back on the table, grasped again
       └─ Sequence "Attempt"
          ├─ prepare                              arms home, hands open
          ├─ RetryOnCause "Recapture"             perception_no_object, perception_low_confidence,
          │  └─ Sequence: capture, perceive,      registration_diverged
          │               register
          └─ Fallback "Strategy"                 (counts each fall-back to the handover)
             ├─ Sequence "Direct": direct_plan, direct_execute      (when enabled)
             └─ Sequence "ViaHandover"
                ├─ RetryOnCause "MoreCameras"     no_supportive_grasp, handover_infeasible
                │  └─ Sequence: sample, plan_handover
                ├─ grasp
                └─ RetryOnCause "RetryHandover"   functional_grasp_missed (the left hand still holds it),
                   │                              motion_plan_failed (a carry the sampling planner missed)
                   └─ Sequence "MeasureHandOver"
                      ├─ RetryOnCause "OtherViewPose"   refinement_failed
                      │  └─ Sequence: observe, refine
                      └─ handover

Every retry is bounded (``config/trees/regrasp.yaml`` ``attempts``), so the tree always ends.
The leaves are built by factories so that tests can put stubs in their place.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from typing import Any

import py_trees

from core.failures import FailureRecord
from core.tree_config import TreeConfig
from trees.idioms import Fallback, Guard, RetryOnCause

LeafFactory = Callable[[], py_trees.behaviour.Behaviour]

STAGES = ("prepare", "capture", "perceive", "register", "direct_plan", "direct_execute", "sample",
          "plan_handover", "grasp", "observe", "refine", "handover")
PERCEPTION_CAUSES = ("perception_no_object", "perception_low_confidence", "registration_diverged")
PLANNING_CAUSES = ("no_supportive_grasp", "handover_infeasible")
# handover_infeasible@refine: the object turned in the left gripper so far that no handover is left around
# the held grasp; functional_grasp_missed once RetryHandover gave up (it kept turning on the way): put it back
# (Prepare) and grasp it again
# refinement_failed once OtherViewPose gave up (no view pose's in-hand fit found the object, turned far in the
# gripper): put it back with its pose in the gripper taken as lost (Prepare), and begin again from the table
REPLAN_CAUSES = ("grasp_missed", "object_dropped", "handover_infeasible@refine", "functional_grasp_missed",
                 "refinement_failed")
VIEW_CAUSES = ("refinement_failed",)
HANDOVER_CAUSES = ("functional_grasp_missed", "motion_plan_failed")


def default_leaves() -> dict[str, LeafFactory]:
    """The real skill leaves (imported lazily so the tree module stays light)."""
    from skills.grasp.behaviour import DirectExecute, Prepare, SupportiveGrasp
    from skills.handover.behaviour import Handover
    from skills.observe.behaviour import Observe
    from skills.perceive.behaviour import Capture, Perceive
    from skills.plan_handover.behaviour import DirectPlan, PlanHandover
    from skills.refine.behaviour import Refine
    from skills.register.behaviour import Register
    from skills.sample.behaviour import Sample

    return {
        "prepare": Prepare, "capture": Capture, "perceive": Perceive, "register": Register,
        "direct_plan": DirectPlan, "direct_execute": DirectExecute, "sample": Sample,
        "plan_handover": PlanHandover, "grasp": SupportiveGrasp, "observe": Observe, "refine": Refine,
        "handover": Handover,
    }


def driver_check(context: Any) -> FailureRecord | None:
    """The guard's condition: the driver must be alive and not e-stopped."""
    client = getattr(context, "client", None)
    if client is None:
        return None
    if not client.driver_alive:
        return FailureRecord("driver_lost", "guard", 1, "driver liveliness token lost")
    if client.safety_state().get("estop"):
        return FailureRecord("estop", "guard", 1, "e-stop is active")
    return None


def _more_cameras(step: int) -> Callable[[dict[str, Any]], dict[str, Any]]:
    def on_retry(params: dict[str, Any]) -> dict[str, Any]:
        return {**params, "n_cameras": int(params.get("n_cameras", 1)) + step}

    return on_retry


def _next_view(params: dict[str, Any]) -> dict[str, Any]:
    return {**params, "view_index": int(params.get("view_index", 0)) + 1}


def _seq(name: str, *children: py_trees.behaviour.Behaviour) -> py_trees.composites.Sequence:
    return py_trees.composites.Sequence(name=name, memory=True, children=list(children))


def create_regrasp_tree(cfg: TreeConfig, leaves: Mapping[str, LeafFactory] | None = None,
                        check: Callable[[Any], FailureRecord | None] = driver_check) -> py_trees.behaviour.Behaviour:
    """Build the regrasp tree (no I/O: it renders offline).

    Args:
        cfg: tree configuration (attempt bounds, direct branch on/off).
        leaves: stage name -> factory; missing stages use :func:`default_leaves`.
        check: the guard's condition (driver alive, no e-stop).
    """
    factories: dict[str, LeafFactory] = dict(leaves) if leaves is not None else {}
    if set(STAGES) - set(factories):
        factories = {**default_leaves(), **factories}

    def leaf(stage: str) -> py_trees.behaviour.Behaviour:
        return factories[stage]()

    a = cfg.attempts
    perceive = RetryOnCause("Recapture", _seq("PerceiveRegister", leaf("capture"), leaf("perceive"),
                                               leaf("register")), PERCEPTION_CAUSES, a.perceive)
    planning = RetryOnCause("MoreCameras", _seq("PlanRegrasp", leaf("sample"), leaf("plan_handover")),
                            PLANNING_CAUSES, a.planning, on_retry=_more_cameras(cfg.n_cameras_step))
    view = RetryOnCause("OtherViewPose", _seq("ObserveRefine", leaf("observe"), leaf("refine")),
                        VIEW_CAUSES, a.view, on_retry=_next_view)
    # the handover leaf reports functional_grasp_missed only with the right hand backed off and the object still
    # in the left hand (it turned there, or the right hand closed beside the handle): measure it again, try
    # again; a motion the sampling planner did not find (the carry with the object) is tried again the same way
    again = RetryOnCause("RetryHandover", _seq("MeasureHandOver", view, leaf("handover")), HANDOVER_CAUSES,
                         a.handover)
    handover = _seq("ViaHandover", planning, leaf("grasp"), again)
    strategies: list[py_trees.behaviour.Behaviour] = []
    if cfg.direct:
        strategies.append(_seq("Direct", leaf("direct_plan"), leaf("direct_execute")))
    strategies.append(handover)
    strategy = Fallback("Strategy", strategies)
    attempt = _seq("Attempt", leaf("prepare"), perceive, strategy)
    replan = RetryOnCause("ReplanOnMiss", attempt, REPLAN_CAUSES, a.replan)
    return Guard("DriverGuard", replan, check)
