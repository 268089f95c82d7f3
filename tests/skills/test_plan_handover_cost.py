"""Eq. 2 joint-limit proximity cost and the T_j transforms of Algorithm 1 (laws)."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from core.errors import InvalidInput
from skills.plan_handover import joint_limit_proximity_cost, proximity_terms
from skills.plan_handover.transforms import sample_local_transforms, sample_transforms

LOWER, UPPER = -2.0, 2.0


@given(eps=st.floats(0.05, 1.5))
def test_cost_is_one_at_a_limit_and_zero_at_eps(eps):
    assert joint_limit_proximity_cost(np.array([LOWER]), np.array([LOWER]), np.array([UPPER]), eps) == 1.0
    assert joint_limit_proximity_cost(np.array([UPPER]), np.array([LOWER]), np.array([UPPER]), eps) == 1.0
    at_eps = np.array([LOWER + eps, UPPER - eps])
    cost_at_eps = joint_limit_proximity_cost(at_eps, np.full(2, LOWER), np.full(2, UPPER), eps)
    assert cost_at_eps == pytest.approx(0.0, abs=1e-12)
    beyond = np.array([0.0])
    assert joint_limit_proximity_cost(beyond, np.array([LOWER]), np.array([UPPER]), min(eps, 1.9)) == 0.0


@settings(max_examples=60)
@given(eps=st.floats(0.05, 1.5), a=st.floats(0.0, 1.0), b=st.floats(0.0, 1.0))
def test_cost_falls_monotonically_with_the_distance_to_the_limit(eps, a, b):
    d1, d2 = sorted((a * eps, b * eps))
    c1, c2 = proximity_terms(np.array([LOWER + d1, LOWER + d2]), LOWER, UPPER, eps)
    assert c1 >= c2
    assert c1 == pytest.approx(d1 ** 2 / eps ** 2 - 2 * d1 / eps + 1, abs=1e-12)  # the paper's form


def test_cost_is_the_mean_over_joints():
    theta = np.array([LOWER, 0.0, UPPER - 0.25])
    expect = (1.0 + 0.0 + (1 - 0.25 / 0.5) ** 2) / 3
    assert joint_limit_proximity_cost(theta, np.full(3, LOWER), np.full(3, UPPER), 0.5) == pytest.approx(expect)
    with pytest.raises(InvalidInput):
        joint_limit_proximity_cost(theta, np.full(3, LOWER), np.full(3, UPPER), 0.0)


def _pose(rng: np.random.Generator) -> np.ndarray:
    q, _ = np.linalg.qr(rng.normal(size=(3, 3)))
    T = np.eye(4)
    T[:3, :3] = q * np.sign(np.linalg.det(q))
    T[:3, 3] = rng.uniform(-1, 1, 3)
    return T


@given(seed=st.integers(0, 10_000))
def test_transforms_keep_the_hands_relative_pose_and_put_the_midpoint_in_the_box(seed):
    rng = np.random.default_rng(seed)
    T_q, T_f = _pose(rng), _pose(rng)
    m = 0.5 * (T_q[:3, 3] + T_f[:3, 3])
    lo, hi = np.array([0.3, -0.15, 0.9]), np.array([0.55, 0.15, 1.25])
    for T_j in sample_transforms(rng, 8, m, lo, hi, math.pi):
        q2, f2 = T_j @ T_q, T_j @ T_f
        np.testing.assert_allclose(np.linalg.inv(q2) @ f2, np.linalg.inv(T_q) @ T_f, atol=1e-9)
        m2 = 0.5 * (q2[:3, 3] + f2[:3, 3])  # rotation about the midpoint leaves it where t put it
        assert np.all(m2 >= lo - 1e-9) and np.all(m2 <= hi + 1e-9)
        np.testing.assert_allclose(q2[:3, :3], T_j[:3, :3] @ T_q[:3, :3], atol=1e-12)  # world axes


def test_local_transforms_start_with_identity_and_stay_small():
    rng = np.random.default_rng(0)
    T = sample_local_transforms(rng, 10, np.array([0.4, 0.0, 1.0]), 0.05, math.radians(30))
    np.testing.assert_array_equal(T[0], np.eye(4))
    for T_j in T[1:]:
        angle = math.acos(np.clip((np.trace(T_j[:3, :3]) - 1) / 2, -1, 1))
        assert angle <= math.radians(30) + 1e-9
