"""Closed-form S-R-S IK: every solution reproduces the pose, the generating configuration is among
them, unreachable poses give none, joints 1-6 do not depend on the roll about the tool z."""

from __future__ import annotations

import numpy as np
import pytest
from problems import MODEL, tool_down

from skills.kinematics.srs_ik import BRANCHES, srs_arm, srs_ik

GRID = np.radians(np.arange(-180.0, 180.0, 10.0))
FINE = np.radians(np.arange(-180.0, 180.0, 0.5))


@pytest.mark.parametrize("arm", ["left", "right"])
def test_every_solution_within_the_limits_reaches_the_pose(arm: str) -> None:
    geometry = srs_arm(MODEL, arm)
    assert geometry is not None  # both arms of robot.yaml are S-R-S arms
    rng = np.random.default_rng(1)
    idx, frame = MODEL.group_indices(arm), MODEL.default_frame(arm)
    n_solutions = 0
    for _ in range(25):
        q = MODEL.with_arm(MODEL.home, arm, rng.uniform(MODEL.lower[idx], MODEL.upper[idx]))
        T = MODEL.fk(q, frame)
        qs, ok = srs_ik(geometry, T, GRID)
        assert qs.shape == (len(GRID) * BRANCHES, 7)
        assert np.all(qs[ok] >= geometry.lower) and np.all(qs[ok] <= geometry.upper)
        for q_arm in qs[ok][:: max(1, int(ok.sum()) // 12)]:
            T_q = MODEL.fk(MODEL.with_arm(MODEL.home, arm, q_arm), frame)
            np.testing.assert_allclose(T_q, T, atol=1e-9)
        n_solutions += int(ok.sum())
    assert n_solutions > 25 * len(GRID)  # several branches per swivel angle on average


def test_the_configuration_of_a_pose_is_one_of_its_solutions() -> None:
    geometry = srs_arm(MODEL, "left")
    rng = np.random.default_rng(2)
    idx = MODEL.group_indices("left")
    for _ in range(20):
        q_arm = rng.uniform(MODEL.lower[idx], MODEL.upper[idx])
        T = MODEL.fk(MODEL.with_arm(MODEL.home, "left", q_arm), "left_ee")
        qs, _ = srs_ik(geometry, T, FINE)
        gap = np.abs((qs - q_arm + np.pi) % (2 * np.pi) - np.pi).max(axis=1).min()
        assert gap < 0.1  # on the 0.5 deg swivel grid (joint steps grow near the shoulder singularity)


def test_a_pose_out_of_reach_has_no_solution() -> None:
    qs, ok = srs_ik(srs_arm(MODEL, "left"), tool_down([2.0, 0.3, 1.0]), GRID)
    assert not ok.any()


def test_joints_one_to_six_do_not_depend_on_the_roll() -> None:
    geometry = srs_arm(MODEL, "left")
    T = tool_down([0.5, 0.25, 0.95])
    Rz = np.eye(4)
    Rz[:2, :2] = [[np.cos(0.7), -np.sin(0.7)], [np.sin(0.7), np.cos(0.7)]]
    qa, oka = srs_ik(geometry, T, GRID)
    qb, okb = srs_ik(geometry, T @ Rz, GRID)  # the same pose turned 0.7 rad about the tool z
    assert oka.any()
    np.testing.assert_allclose(qa[:, :6], qb[:, :6], atol=1e-9)
    turn = (qb[:, 6] - qa[:, 6] + np.pi) % (2 * np.pi) - np.pi
    np.testing.assert_allclose(turn, 0.7, atol=1e-9)


@pytest.mark.parametrize("arm", ["left", "right"])
def test_a_batch_of_poses_gives_each_poses_solutions(arm: str) -> None:
    """N poses at once (reachable ones and some out of reach) give exactly the solutions of one pose at a time,
    and ``reachable_many`` agrees with ``reachable`` on every pose."""
    from skills.kinematics.ik import reachable, reachable_many

    geometry = srs_arm(MODEL, arm)
    rng = np.random.default_rng(3)
    idx, frame = MODEL.group_indices(arm), MODEL.default_frame(arm)
    poses = []
    for k in range(12):
        T = MODEL.fk(MODEL.with_arm(MODEL.home, arm, rng.uniform(MODEL.lower[idx], MODEL.upper[idx])), frame)
        if k % 4 == 0:
            T[:3, 3] *= 3.0  # out of reach
        poses.append(T)
    qs, ok = srs_ik(geometry, np.array(poses), GRID)
    assert qs.shape == (12, len(GRID) * BRANCHES, 7) and ok.shape == (12, len(GRID) * BRANCHES)
    assert not ok[::4].any() and ok[1::4].any()
    T_last = MODEL.T_last_frame(None, arm, frame)
    many = reachable_many(MODEL, arm, np.array(poses), T_last)
    for k, T in enumerate(poses):
        one_q, one_ok = srs_ik(geometry, T, GRID)
        np.testing.assert_array_equal(ok[k], one_ok)
        np.testing.assert_allclose(qs[k][one_ok], one_q[one_ok], atol=1e-12)
        assert many[k] == reachable(MODEL, arm, T, T_last)[0]
    assert not many[::4].any()
