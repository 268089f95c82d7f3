"""Supportive grasp sampling for the left gripper (algorithm modules; no py_trees, no zenoh)."""

from skills.sample.params import NO_SUPPORTIVE_GRASP, SampleParams, SampleResult, SupportiveGrasp
from skills.sample.sampler import sample_supportive_grasps

__all__ = ["NO_SUPPORTIVE_GRASP", "SampleParams", "SampleResult", "SupportiveGrasp", "sample_supportive_grasps"]
