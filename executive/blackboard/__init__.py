"""Blackboard keys, failure records and the skill-leaf base class shared by every leaf."""

from executive.blackboard.failures import CAUSES, FailureRecord
from executive.blackboard.keys import COMPONENTS

__all__ = ["CAUSES", "COMPONENTS", "FailureRecord"]
