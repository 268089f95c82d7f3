"""View pose: f_o at d = 0.6 m on the camera axis, feasible, fast, alternatives on request."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from core.errors import InvalidInput
from core.robot_config import load_robot_config
from skills.kinematics.collision import CollisionModel
from skills.kinematics.ik import solve_ik
from skills.kinematics.model import RobotModel
from skills.observe.families import contact_fixed, folded, roll_model
from skills.observe.view_pose import ViewPoseParams, compute_view_pose

CFG = load_robot_config()
MODEL = RobotModel.from_config(CFG)


@pytest.fixture(scope="module")
def cm() -> CollisionModel:
    model = CollisionModel(MODEL)
    model.set_held_object(0.08, np.array([0.0, 0.0, 0.03]))  # a spray bottle's bounding sphere
    return model


def _down(p: list[float]) -> np.ndarray:
    T = np.eye(4)
    T[:3, :3] = np.diag([1.0, -1.0, -1.0])
    T[:3, 3] = p
    return T


def _holding() -> np.ndarray:
    """The left arm just after a top grasp above the table."""
    r = solve_ik(MODEL, "left", _down([0.55, 0.2, 0.85]))
    assert r.found
    return MODEL.with_arm(MODEL.home, "left", r.q)


def test_view_pose_for_the_default_camera_presents_the_object_at_d(cm: CollisionModel) -> None:
    q = _holding()
    res = compute_view_pose(cm, q)
    assert res.found, res.reason
    T_cam = MODEL.fk(q, "camera")
    T_cam_fo = np.linalg.inv(T_cam) @ res.T_world_fo
    np.testing.assert_allclose(T_cam_fo[:3, 3], [0.0, 0.0, 0.6], atol=1e-9)  # d = 0.5 m + 0.1 m
    np.testing.assert_allclose(T_cam_fo[:3, 2], [0.0, 0.0, -1.0], atol=1e-9)  # approach along the camera axis,
    # pointing back at the camera: the held object faces it, the palm is behind it
    T_cam_ee = np.linalg.inv(T_cam) @ res.T_world_ee
    np.testing.assert_allclose(T_cam_ee[:3, 3], [0.0, 0.0, 0.6], atol=1e-6)  # f_o's position is feasible
    tilt = math.degrees(math.acos(float(np.clip(-T_cam_ee[2, 2], -1.0, 1.0))))
    assert tilt <= 30.0 + 1e-6 and res.distance_to_fo < 0.2
    T_fk = MODEL.fk(MODEL.with_arm(q, "left", res.q_left), "left_ee")
    assert np.linalg.norm(T_fk[:3, 3] - res.T_world_ee[:3, 3]) < 1e-3
    assert cm.is_free(MODEL.with_arm(q, "left", res.q_left))

def test_without_a_held_object_the_view_pose_is_f_o() -> None:
    res = compute_view_pose(CollisionModel(MODEL), _holding(), ViewPoseParams(approach_sign=1))
    assert res.found and res.candidates_tried == 1 and res.distance_to_fo == 0.0
    np.testing.assert_allclose(res.T_world_ee, res.T_world_fo, atol=1e-12)


def test_an_obstacle_at_f_o_moves_the_view_pose(cm: CollisionModel) -> None:
    q = _holding()
    literal = ViewPoseParams(approach_sign=1)  # the ranking mechanics do not depend on the sign
    base = compute_view_pose(cm, q, literal)
    p = (base.T_world_ee @ np.array([0.0, 0.0, 0.03, 1.0]))[:3]  # held sphere centre at the base pose
    blocked = CollisionModel(MODEL)
    blocked.set_held_object(0.08, np.array([0.0, 0.0, 0.03]))
    # a box of points beside the held object, toward the right (-y), touching its sphere
    blocked.set_static_points(p + np.array([0.0, -0.10, 0.0]) + np.random.default_rng(0).uniform(
        -0.03, 0.03, (300, 3)))
    res = compute_view_pose(blocked, q, literal)
    assert res.found, res.reason
    assert res.distance_to_fo > base.distance_to_fo and res.candidates_tried >= 1
    assert blocked.is_free(MODEL.with_arm(q, "left", res.q_left))


def test_alternative_view_poses(cm: CollisionModel) -> None:
    q = _holding()
    first = compute_view_pose(cm, q)
    second = compute_view_pose(cm, q, skip=1)
    other = compute_view_pose(cm, q, exclude=[first.T_world_ee], exclude_radius_m=0.03, exclude_angle_deg=45.0)
    assert first.found and second.found and other.found
    assert not np.allclose(first.T_world_ee, second.T_world_ee)
    R = first.T_world_ee[:3, :3].T @ other.T_world_ee[:3, :3]
    moved = np.linalg.norm(other.T_world_ee[:3, 3] - first.T_world_ee[:3, 3])
    angle = math.acos(min(1.0, (np.trace(R) - 1) / 2))
    assert moved >= 0.03 or angle >= math.radians(45.0)
    assert second.distance_to_fo >= first.distance_to_fo


def test_bad_parameters_raise() -> None:
    with pytest.raises(InvalidInput):
        ViewPoseParams(approach_sign=0)
    with pytest.raises(InvalidInput):
        ViewPoseParams(depth_offsets_m=(-0.2,))
    with pytest.raises(InvalidInput, match="max_evaluations"):
        ViewPoseParams(max_evaluations=0)


def test_a_deterministic_search_stops_after_its_evaluation_budget(cm: CollisionModel) -> None:
    """``max_evaluations`` (deterministic): the search gives up after that many candidates tried, whatever the
    seconds (a budget of 1 ns would end a timed search before its first candidate); the same inputs give the same
    pose, or the same failure, twice."""
    q = _holding()
    params = ViewPoseParams(max_evaluations=50, max_seconds=1e-9)
    timed = compute_view_pose(cm, q, params, skip=10**6)
    assert not timed.found and timed.candidates_tried == 0
    spent = compute_view_pose(cm, q, params, skip=10**6, deterministic=True)  # never satisfied: runs to its budget
    assert not spent.found and spent.candidates_tried == 50 and "within 50 candidates" in spent.reason
    again = compute_view_pose(cm, q, params, skip=10**6, deterministic=True)
    assert (again.candidates_tried, again.reason, again.ik_solves) == (spent.candidates_tried, spent.reason,
                                                                      spent.ik_solves)
    first = compute_view_pose(cm, q, ViewPoseParams(max_seconds=60.0))
    assert first.found and first.candidates_tried > 1
    enough = dataclasses.replace(params, max_evaluations=first.candidates_tried)  # the first feasible is the last
    found = compute_view_pose(cm, q, enough, deterministic=True)
    assert found.found and found.candidates_tried == first.candidates_tried
    np.testing.assert_array_equal(found.q_left, first.q_left)
    short = dataclasses.replace(params, max_evaluations=first.candidates_tried - 1)
    assert not compute_view_pose(cm, q, short, deterministic=True).found


@pytest.mark.parametrize(("radius", "centre"), [(0.08, (0.0, 0.0, 0.03)), (0.12, (0.0, 0.0, 0.06)),
                                                (0.10, (0.03, 0.0, 0.05))])
def test_family_search_is_at_least_as_close_as_one_ik_per_candidate(radius: float, centre: tuple) -> None:
    held = CollisionModel(MODEL)
    held.set_held_object(radius, np.array(centre))  # off the axis in the last case: it turns with the roll
    q = _holding()
    per_candidate = compute_view_pose(held, q, ViewPoseParams(family_search=False, max_seconds=5.0))
    family = compute_view_pose(held, q, ViewPoseParams(max_seconds=5.0))
    assert per_candidate.found and family.found
    assert family.distance_to_fo <= per_candidate.distance_to_fo + 1e-12
    assert family.ik_solves < per_candidate.ik_solves  # one closed-form IK per family, not per candidate
    q_view = MODEL.with_arm(q, "left", family.q_left)
    np.testing.assert_allclose(MODEL.fk(q_view, "left_ee"), family.T_world_ee, atol=1e-9)  # closed form: exact
    assert held.is_free(q_view)


def test_the_roll_model_knows_which_contacts_every_roll_shares() -> None:
    free_cm = CollisionModel(MODEL)
    model = roll_model(free_cm, MODEL.full_q(None))
    assert model is not None and model.round_joints
    assert model.fold_links == {"left_arm_link5", "left_arm_link7"}
    in_table = free_cm.check(MODEL.with_arm(MODEL.home, "left", solve_ik(MODEL, "left", _down([0.55, 0.2, 0.76])).q))
    assert not in_table.free and not contact_fixed(in_table.reason, model)  # the fingers turn with the roll
    idx = MODEL.group_indices("left")
    bent = MODEL.home.copy()
    bent[idx[5]] = 2.0  # the wrist folded onto the forearm
    fold = free_cm.check(bent)
    assert folded(fold.reason, model) and contact_fixed(fold.reason, model)


def test_a_wrist_that_folds_stays_folded_as_it_bends_further() -> None:
    # the premise of skipping configurations bent further than one seen folded
    cm_free = CollisionModel(MODEL)
    model = roll_model(cm_free, MODEL.full_q(None))
    idx = MODEL.group_indices("left")
    for start in (MODEL.home, _holding()):
        status = []
        for q6 in np.linspace(-2.09, 2.09, 85):
            q = np.asarray(start, dtype=float).copy()
            q[idx[5]] = q6
            status.append(folded(cm_free.check(q).reason, model))
        s = np.array(status)
        assert s.any() and not s.all()
        bends = np.abs(np.linspace(-2.09, 2.09, 85))
        assert bends[s].min() > bends[~s].max() - 1e-9  # folded exactly beyond one bend
