"""FK against hand-computed URDF values, Jacobian vs finite differences, IK properties."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from core.errors import InvalidInput
from core.robot_config import load_robot_config
from skills.kinematics.ik import IkParams, solve_ik
from skills.kinematics.model import RobotModel

CFG = load_robot_config()
MODEL = RobotModel.from_config(CFG)


def _rot_err(Ra: np.ndarray, Rb: np.ndarray) -> float:
    return math.acos(min(1.0, max(-1.0, (np.trace(Ra.T @ Rb) - 1.0) / 2.0)))


def test_fk_camera_matches_urdf_chain() -> None:
    # torso at (-0.05, 0, 0.55), head +(0.10, 0, 0.80), optical +0.05 x; pitched 55 deg down
    T = MODEL.fk(None, "camera")
    np.testing.assert_allclose(T[:3, 3], [0.10, 0.0, 1.55], atol=1e-9)
    pitch = math.radians(55.0)
    np.testing.assert_allclose(T[:3, 2], [math.cos(pitch), 0.0, -math.sin(pitch)], atol=1e-6)  # rpy has 6 decimals
    np.testing.assert_allclose(T[:3, 0], [0.0, -1.0, 0.0], atol=1e-6)  # optical x = right = -y_world


def test_fk_left_ee_is_130mm_beyond_flange_along_its_z() -> None:
    q = MODEL.home.copy()
    q[MODEL.group_indices("left")] = [0.3, -0.5, 0.2, 1.0, -0.4, 0.6, 0.1]
    poses = MODEL.fk_many(q, ("left_flange", "left_ee"))
    F, E = poses["left_flange"], poses["left_ee"]
    np.testing.assert_allclose(E[:3, 3], F[:3, 3] + 0.13 * F[:3, 2], atol=1e-9)
    np.testing.assert_allclose(E[:3, :3], F[:3, :3], atol=1e-9)


def test_full_q_accepts_dicts_and_rejects_unknown_joints() -> None:
    q = MODEL.full_q({"left_arm_joint1": 0.5})
    assert q[MODEL.index["left_arm_joint1"]] == 0.5
    with pytest.raises(InvalidInput, match="unknown joint"):
        MODEL.full_q({"no_such_joint": 0.0})
    with pytest.raises(InvalidInput, match="unknown frame"):
        MODEL.fk(None, "no_such_frame")


def test_jacobian_matches_finite_differences() -> None:
    rng = np.random.default_rng(3)
    idx = MODEL.group_indices("right")
    q = MODEL.home.copy()
    q[idx] = rng.uniform(MODEL.lower[idx], MODEL.upper[idx]) * 0.5
    J = MODEL.jacobian(q, "right")
    T0 = MODEL.fk(q, "right_palm_center")
    h = 1e-6
    for k in range(7):
        qk = q.copy()
        qk[idx[k]] += h
        Tk = MODEL.fk(qk, "right_palm_center")
        np.testing.assert_allclose((Tk[:3, 3] - T0[:3, 3]) / h, J[:3, k], atol=1e-4)


@settings(max_examples=60, deadline=None, derandomize=True)
@given(st.sampled_from(["left", "right"]), st.integers(0, 2**31 - 1))
def test_fk_of_ik_reproduces_the_target(arm: str, seed: int) -> None:
    rng = np.random.default_rng(seed)
    idx = MODEL.group_indices(arm)
    q = MODEL.home.copy()
    q[idx] = rng.uniform(MODEL.lower[idx], MODEL.upper[idx])
    frame = MODEL.default_frame(arm)
    T = MODEL.fk(q, frame)
    r = solve_ik(MODEL, arm, T, rng=rng)
    if r.found:
        T2 = MODEL.fk(MODEL.with_arm(MODEL.home, arm, r.q), frame)
        assert np.linalg.norm(T2[:3, 3] - T[:3, 3]) < 1e-3
        assert _rot_err(T2[:3, :3], T[:3, :3]) < math.radians(0.5)
        assert MODEL.within_limits(MODEL.with_arm(MODEL.home, arm, r.q))
        assert r.position_error_m < 1e-3


def test_ik_solves_most_reachable_targets_fast() -> None:
    rng = np.random.default_rng(7)
    found, seconds = 0, []
    for _ in range(100):
        idx = MODEL.group_indices("left")
        q = MODEL.home.copy()
        q[idx] = rng.uniform(MODEL.lower[idx], MODEL.upper[idx])
        r = solve_ik(MODEL, "left", MODEL.fk(q, "left_ee"), rng=rng)
        found += r.found
        if r.found:
            seconds.append(r.seconds)
    assert found >= 90
    assert float(np.median(seconds)) < 0.005


def test_ik_returns_the_solution_closest_to_q_ref() -> None:
    idx = MODEL.group_indices("left")
    q_true = np.array([0.4, -0.6, 0.3, 1.1, -0.5, 0.7, 0.2])
    T = MODEL.fk(MODEL.with_arm(MODEL.home, "left", q_true), "left_ee")
    r = solve_ik(MODEL, "left", T, q_ref=q_true + 0.05, params=IkParams(n_solutions=3, n_seeds=8))
    assert r.found
    np.testing.assert_allclose(r.q, q_true, atol=0.05)
    assert idx.shape == (7,)


def test_ik_rejects_unreachable_target_early() -> None:
    T = np.eye(4)
    T[:3, 3] = [2.0, 0.0, 1.0]
    r = solve_ik(MODEL, "left", T)
    assert not r.found and r.reason.startswith("unreachable") and r.seeds_tried == 0
    assert r.seconds < 0.005


def test_ik_of_index_tip_frame() -> None:
    q = MODEL.home.copy()
    q[MODEL.group_indices("right")] = [-0.3, 0.6, 0.2, 0.9, 0.1, -0.4, 0.3]
    q[MODEL.index["right_index_joint1"]] = 0.5
    T = MODEL.fk(q, "right_index_tip")
    r = solve_ik(MODEL, "right", T, frame="right_index_tip", q_full=q)
    assert r.found
    T2 = MODEL.fk(MODEL.with_arm(q, "right", r.q), "right_index_tip")
    assert np.linalg.norm(T2[:3, 3] - T[:3, 3]) < 1e-3
