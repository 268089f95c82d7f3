"""Blackboard keys shared by the regrasp tree's leaves (py_trees blackboard, root namespace).

Each leaf registers the keys it reads and writes with an access mode. Values:
- ``frame``: drivers.types.RgbdFrame, the last scene capture.
- ``observation``: skills.perceive ObjectObservation of the object on the table.
- ``registration``: skills.register Registration (deformed mesh, warp, functional grasp).
- ``grasps``: skills.sample SampleResult (supportive grasps Q).
- ``plan``: skills.plan_handover HandoverPlan h* = (q*, f*) with joint configurations.
- ``direct``: a direct functional-grasp plan from the table, when reachable.
- ``in_hand``: the refined in-hand object pose (skills.refine InHandResult).
- ``view_frame``: the capture at the view pose.
- ``failure``: the last core.failures.FailureRecord (None before any).
- ``failures``: every failure record, in order.
- ``timings``: {component: seconds}, the paper's Table II components, summed over attempts.
- ``stages``: {stage: {"seconds": s, "attempts": n}}.
- ``params``: mutable knobs retries turn (``n_cameras``, ``view_index``, ``perceive_attempt``).
- ``coverage``: {branch name: times taken} of retry and fallback branches.
"""

from __future__ import annotations

FRAME = "frame"
OBSERVATION = "observation"
REGISTRATION = "registration"
GRASPS = "grasps"
PLAN = "plan"
DIRECT = "direct"
IN_HAND = "in_hand"
VIEW = "view"
VIEW_FRAME = "view_frame"
FAILURE = "failure"
FAILURES = "failures"
TIMINGS = "timings"
STAGES = "stages"
PARAMS = "params"
COVERAGE = "coverage"
EXECUTED_GRASP = "executed_grasp"

ALL_KEYS = (FRAME, OBSERVATION, REGISTRATION, GRASPS, PLAN, DIRECT, IN_HAND, VIEW, VIEW_FRAME, FAILURE,
            FAILURES, TIMINGS, STAGES, PARAMS, COVERAGE, EXECUTED_GRASP)

# The paper's Table II component names (DESIGN.md §7), in pipeline order.
COMPONENTS = (
    "segmentation",
    "pose_estimation_icp",
    "mesh_registration",
    "supportive_grasp_sampling",
    "handover_pose_computation",
    "observation_pose_computation",
    "in_hand_pose_correction",
)
