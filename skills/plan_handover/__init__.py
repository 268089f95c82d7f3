"""Handover pose generation, Algorithm 1 (algorithm modules; no py_trees, no zenoh)."""

from skills.plan_handover.algorithm import HandoverProblem, plan_handover, replan_from_grasp
from skills.plan_handover.cost import joint_limit_proximity_cost, proximity_terms
from skills.plan_handover.params import HANDOVER_INFEASIBLE, HandoverParams, HandoverPlan

__all__ = ["HANDOVER_INFEASIBLE", "HandoverParams", "HandoverPlan", "HandoverProblem", "joint_limit_proximity_cost",
           "plan_handover", "proximity_terms", "replan_from_grasp"]
