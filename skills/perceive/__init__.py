"""Perceive: the object's points and 6-D pose from one RGB-D capture.

Each method lives in its own module and returns :class:`skills.perceive.types.ObjectObservation`;
:mod:`skills.perceive.geometric` is the geometric fallback (table plane, clustering, PCA + ICP).
"""
