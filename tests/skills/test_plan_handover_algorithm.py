"""Algorithm 1 on the real robot model (pinocchio IK, sphere/fcl collision), seeded."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest
import trimesh
from test_sample_grasps import TABLE_Z, cylinder_mesh, cylinder_pose

from core.errors import InvalidInput
from core.robot_config import load_robot_config
from skills.kinematics.collision import AllowedContact, CollisionModel
from skills.kinematics.ik import solve_ik
from skills.kinematics.model import RobotModel
from skills.plan_handover import (
    HANDOVER_INFEASIBLE,
    HandoverParams,
    HandoverProblem,
    joint_limit_proximity_cost,
    plan_handover,
    replan_from_grasp,
)
from skills.sample import SampleParams, sample_supportive_grasps


def _plan(grasps, T_world_functional, robot, collision, params=None, **problem):
    """plan_handover over the HandoverProblem of these arguments."""
    return plan_handover(grasps, HandoverProblem(T_world_functional, robot, collision, params, **problem))


def _replan(T_world_grasp, T_world_functional, robot, collision, params=None, q_ref_left=None, q_ref_right=None,
            **problem):
    """replan_from_grasp over the HandoverProblem of these arguments."""
    return replan_from_grasp(T_world_grasp, HandoverProblem(T_world_functional, robot, collision, params, **problem),
                             q_ref_left=q_ref_left, q_ref_right=q_ref_right)


def functional_in_object() -> np.ndarray:
    """T_object_palm of the test functional grasp: right palm beside the cylinder near its +x end
    (world: palm normal +y toward the axis, fingers down), in the cylinder's object frame."""
    T_world_palm = np.eye(4)
    T_world_palm[:3, 0], T_world_palm[:3, 1], T_world_palm[:3, 2] = [0, 1, 0], [1, 0, 0], [0, 0, -1]
    T_world_palm[:3, 3] = [0.625, 0.045, 0.785]
    return np.linalg.inv(cylinder_pose()) @ T_world_palm


@pytest.fixture(scope="module")
def robot():
    return RobotModel.from_config(load_robot_config())


@pytest.fixture(scope="module")
def collision(robot):
    return CollisionModel(robot)


@pytest.fixture(scope="module")
def scene():
    mesh = cylinder_mesh()
    grasps = sample_supportive_grasps(mesh, SampleParams(seed=0, support_z_m=TABLE_Z)).grasps
    T_obj = cylinder_pose()
    return mesh, grasps, T_obj, T_obj @ functional_in_object()


@pytest.fixture(scope="module")
def plan(scene, robot, collision):
    mesh, grasps, T_obj, f = scene
    return _plan(grasps, f, robot, collision, HandoverParams(seed=0), T_world_object=T_obj,
                         object_points_world=mesh.vertices)


def _rot_err(A: np.ndarray, B: np.ndarray) -> float:
    return math.acos(np.clip((np.trace(A[:3, :3].T @ B[:3, :3]) - 1) / 2, -1, 1))


def test_plan_keeps_the_object_relative_pose_of_both_hands(plan, scene):
    _, grasps, T_obj, f = scene
    assert plan.found and plan.reason == ""
    q = grasps[plan.grasp_index].T_world_grasp
    np.testing.assert_allclose(np.linalg.inv(plan.q_star) @ plan.f_star, np.linalg.inv(q) @ f, atol=1e-6)
    np.testing.assert_allclose(plan.q_star, plan.T_j @ q, atol=1e-12)
    np.testing.assert_allclose(plan.T_world_object_handover, plan.T_j @ T_obj, atol=1e-12)
    # the object keeps its pose in the gripper
    np.testing.assert_allclose(np.linalg.inv(plan.q_star) @ plan.T_world_object_handover,
                               np.linalg.inv(q) @ T_obj, atol=1e-9)


def test_plan_joint_configurations_reach_both_hand_poses(plan, robot, collision):
    q_full = robot.with_arm(robot.with_arm(robot.full_q(None), "left", plan.q_left), "right", plan.q_right)
    T_left = robot.fk(q_full, "left_ee")
    T_right = robot.fk(q_full, "right_palm_center")
    assert np.linalg.norm(T_left[:3, 3] - plan.q_star[:3, 3]) < 1e-3
    assert np.linalg.norm(T_right[:3, 3] - plan.f_star[:3, 3]) < 1e-3
    assert _rot_err(T_left, plan.q_star) < math.radians(0.5) and _rot_err(T_right, plan.f_star) < math.radians(0.5)
    assert robot.within_limits(q_full)
    lo = np.concatenate([robot.chains["left"].lower, robot.chains["right"].lower])
    hi = np.concatenate([robot.chains["left"].upper, robot.chains["right"].upper])
    assert plan.cost == pytest.approx(joint_limit_proximity_cost(np.concatenate([plan.q_left, plan.q_right]), lo,
                                                                 hi, HandoverParams().eps_rad))
    assert 0.0 <= plan.cost < 1.0
    touch = [AllowedContact("right_hand", tuple(float(v) for v in plan.f_star[:3, 3]), 0.12)]
    assert collision.check(q_full, touch).free  # the right hand may touch the held object only


def test_held_object_bounding_sphere_is_collision_checked(scene, robot, collision):
    _, grasps, T_obj, f = scene
    r = _plan(grasps[:2], f, robot, collision, HandoverParams(seed=0), object_radius_m=0.8,
                      object_center_world=T_obj[:3, 3])  # a 0.8 m sphere always collides
    assert not r.found and r.reason.startswith(HANDOVER_INFEASIBLE)
    assert r.rejected.get("collision", 0) > 0 and r.n_evaluated == 0


def test_plan_supportive_grasp_and_pregrasp_joints_reach_the_grasp(plan, scene, robot):
    g = scene[1][plan.grasp_index]
    for q_arm, T in ((plan.q_grasp_left, g.T_world_grasp), (plan.q_pregrasp_left, g.T_world_pregrasp)):
        T_fk = robot.fk(robot.with_arm(robot.full_q(None), "left", q_arm), "left_ee")
        assert np.linalg.norm(T_fk[:3, 3] - T[:3, 3]) < 1e-3


def test_plan_is_seeded(scene, robot, collision, plan):
    mesh, grasps, T_obj, f = scene
    again = _plan(grasps, f, robot, collision, HandoverParams(seed=0), T_world_object=T_obj,
                          object_points_world=mesh.vertices)
    assert again.grasp_index == plan.grasp_index and again.cost == plan.cost
    np.testing.assert_array_equal(again.T_j, plan.T_j)


def test_object_far_out_of_reach_is_handover_infeasible_with_counts(scene, robot, collision):
    mesh, grasps, T_obj, f = scene
    shift = np.eye(4)
    shift[0, 3] = 1.5
    far = [type(g)(shift @ g.T_world_grasp, shift @ g.T_world_pregrasp, g.width_m, g.quality, g.contacts_world,
                   g.normals_world, g.flipped) for g in grasps]
    r = _plan(far, shift @ f, robot, collision, HandoverParams(seed=0), T_world_object=shift @ T_obj)
    assert not r.found and r.q_star is None and r.grasp_index == -1 and r.cost == 1.0
    assert r.reason.startswith(HANDOVER_INFEASIBLE)
    assert r.rejected == {"grasp_infeasible": len(grasps)}


def test_replan_from_the_held_grasp_searches_only_transforms(plan, scene, robot, collision):
    mesh, grasps, T_obj, f = scene
    q = grasps[plan.grasp_index].T_world_grasp
    r = _replan(q, f, robot, collision, HandoverParams(seed=1), T_world_object=T_obj,
                          object_points_world=mesh.vertices)
    assert r.found and r.grasp_index == 0
    np.testing.assert_allclose(np.linalg.inv(r.q_star) @ r.f_star, np.linalg.inv(q) @ f, atol=1e-6)
    np.testing.assert_allclose(r.q_star, r.T_j @ q, atol=1e-12)
    # from the planned handover itself the identity is feasible: the best cost cannot be worse
    again = _replan(plan.q_star, plan.f_star, robot, collision, HandoverParams(seed=2, n_transforms=1),
                              q_ref_left=plan.q_left, q_ref_right=plan.q_right,
                              object_points_world=(plan.T_j[:3, :3] @ mesh.vertices.T).T + plan.T_j[:3, 3])
    assert again.found and again.cost <= plan.cost + 1e-9


def test_bad_poses_raise_invalid_input(scene, robot, collision):
    _, grasps, _, f = scene
    with pytest.raises(InvalidInput):
        _plan(grasps, np.eye(3), robot, collision)
    bad = f.copy()
    bad[:3, :3] *= 2.0
    with pytest.raises(InvalidInput, match="rotation"):
        _plan(grasps, bad, robot, collision)
    with pytest.raises(InvalidInput, match="SupportiveGrasp"):
        _plan([np.eye(4)], f, robot, collision)
    with pytest.raises(InvalidInput):
        HandoverParams(eps_rad=0.0)


def test_upright_rotations_stand_the_object_up_within_the_tolerance() -> None:
    from skills.plan_handover.transforms import upright_rotations

    rng = np.random.default_rng(0)
    for z in ([1.0, 0.0, 0.0], [0.0, -1.0, 0.2], [0.0, 0.0, -1.0], [0.0, 0.0, 1.0]):
        z_obj = np.asarray(z) / np.linalg.norm(z)
        R = upright_rotations(rng, 50, z_obj, np.radians(20.0))
        assert np.allclose(np.einsum("kab,kcb->kac", R, R), np.eye(3), atol=1e-9)  # rotations
        tilt = np.degrees(np.arccos(np.clip((R @ z_obj)[:, 2], -1.0, 1.0)))
        assert tilt.max() <= 20.0 + 1e-6


def test_supportive_grasps_next_to_the_functional_grasp_are_skipped(scene, robot, collision):
    mesh, grasps, T_obj, f = scene
    d = [float(np.linalg.norm(g.T_world_grasp[:3, 3] - f[:3, 3])) for g in grasps]
    limit = float(np.median(d))
    r = _plan(grasps, f, robot, collision, HandoverParams(seed=0, min_hand_distance_m=limit, c_stop=0.0),
                      T_world_object=T_obj, object_points_world=mesh.vertices)  # c_stop 0: every grasp is looked at
    assert r.rejected["hands_too_close"] == sum(x < limit for x in d) > 0
    if r.found:
        assert np.linalg.norm(grasps[r.grasp_index].T_world_grasp[:3, 3] - f[:3, 3]) >= limit
    everything = _plan(grasps, f, robot, collision, HandoverParams(seed=0, min_hand_distance_m=10.0),
                               T_world_object=T_obj)
    assert not everything.found and everything.rejected == {"hands_too_close": len(grasps)}


def test_supportive_grasps_next_to_the_functional_point_are_skipped(scene, robot, collision):
    mesh, grasps, T_obj, f = scene
    point = f[:3, :3] @ np.array([0.04, 0.0, 0.08]) + f[:3, 3]  # a point in front of the palm, like the trigger
    d = [float(np.linalg.norm(g.T_world_grasp[:3, 3] - point)) for g in grasps]
    limit = float(np.median(d))
    params = HandoverParams(seed=0, min_functional_distance_m=limit, c_stop=0.0, n_transforms=4)
    r = _plan(grasps, f, robot, collision, params, T_world_object=T_obj, functional_point_world=point)
    assert r.rejected["blocks_functional"] == sum(x < limit for x in d) > 0
    if r.found:
        assert np.linalg.norm(grasps[r.grasp_index].T_world_grasp[:3, 3] - point) >= limit
    unset = _plan(grasps, f, robot, collision, params, T_world_object=T_obj)  # no point given: no filter
    assert unset.rejected.get("blocks_functional", 0) == 0


def test_the_chosen_handover_reaches_the_right_hands_pregrasp_too(scene, robot, collision):
    mesh, grasps, T_obj, f = scene
    offset = (-0.06, 0.0, -0.03)
    plan = _plan(grasps, f, robot, collision, HandoverParams(seed=0), T_world_object=T_obj,
                         object_points_world=mesh.vertices, functional_pregrasp_offset_m=offset)
    assert plan.found
    T_pre = plan.f_star.copy()
    T_pre[:3, 3] += plan.f_star[:3, :3] @ np.asarray(offset)
    q_full = robot.with_arm(robot.full_q(None), "right", plan.q_right)
    assert solve_ik(robot, "right", T_pre, q_ref=plan.q_right, q_full=q_full).found
    # an offset no arm can reach leaves nothing feasible, and says why
    far = _plan(grasps, f, robot, collision, HandoverParams(seed=0),
                        T_world_object=T_obj, functional_pregrasp_offset_m=(-3.0, 0.0, 0.0))
    assert not far.found and far.rejected.get("pregrasp_right", 0) > 0


def test_facing_upright_rotations_turn_the_palm_toward_the_target() -> None:
    from skills.plan_handover.transforms import upright_rotations

    rng = np.random.default_rng(1)
    z_obj = np.array([1.0, 0.0, 0.0])  # lying on its side
    palm_normal = np.array([0.0, 0.0, -1.0])
    facing = (palm_normal, np.array([0.0, 1.0, 0.0]), np.radians(20.0), 0.5)
    R = upright_rotations(rng, 40, z_obj, np.radians(10.0), facing)
    assert np.degrees(np.arccos(np.clip((R @ z_obj)[:, 2], -1, 1))).max() <= 10.0 + 1e-6  # still upright
    n = R @ palm_normal
    heading = np.degrees(np.arctan2(n[:, 1], n[:, 0]))
    assert np.all(np.abs(heading[:20] - 90.0) <= 20.0 + 10.0 + 1e-6)  # the facing half (+ the tilt's share)
    assert np.abs(heading[20:] - 90.0).max() > 40.0  # the rest keep a uniform yaw


def test_quality_weight_prefers_the_firmer_supportive_grasp(scene, robot, collision):
    mesh, grasps, T_obj, f = scene
    base = HandoverParams(seed=0, c_stop=0.0, n_transforms=8, max_grasps=8)
    plain = _plan(grasps, f, robot, collision, base, T_world_object=T_obj)
    assert plain.found
    q = np.array([g.quality for g in grasps[:8]])
    weighted = _plan(grasps, f, robot, collision, dataclasses.replace(base, quality_weight=1.0),
                             T_world_object=T_obj)
    assert weighted.found
    # the reported cost is Eq. 2 of the chosen joints plus the chosen grasp's quality term
    from skills.plan_handover.cost import joint_limit_proximity_cost

    idx = np.concatenate([robot.group_indices("left"), robot.group_indices("right")])
    joints = joint_limit_proximity_cost(np.concatenate([weighted.q_left, weighted.q_right]), robot.lower[idx],
                                        robot.upper[idx], base.eps_rad)
    assert weighted.cost == pytest.approx(joints + (1.0 - q[weighted.grasp_index] / q.max()))
    assert q[weighted.grasp_index] >= q[plain.grasp_index] - 1e-12 or weighted.cost <= plain.cost + (
        1.0 - q[plain.grasp_index] / q.max())
    with pytest.raises(InvalidInput):
        HandoverParams(quality_weight=-0.1)


def test_centre_weight_prefers_a_supportive_grasp_near_the_centroid(scene, robot, collision):
    mesh, grasps, T_obj, f = scene
    points = np.asarray(mesh.vertices) @ T_obj[:3, :3].T + T_obj[:3, 3]
    base = HandoverParams(seed=0, c_stop=0.0, n_transforms=8, max_grasps=8)
    d = np.array([np.linalg.norm(g.T_world_grasp[:3, 3] - points.mean(axis=0)) for g in grasps])
    plain = _plan(grasps, f, robot, collision, base, T_world_object=T_obj, object_points_world=points)
    near = _plan(grasps, f, robot, collision, dataclasses.replace(base, centre_weight=2.0),
                         T_world_object=T_obj, object_points_world=points)
    assert plain.found and near.found
    from skills.plan_handover.cost import joint_limit_proximity_cost

    idx = np.concatenate([robot.group_indices("left"), robot.group_indices("right")])
    joints = joint_limit_proximity_cost(np.concatenate([near.q_left, near.q_right]), robot.lower[idx],
                                        robot.upper[idx], base.eps_rad)
    assert near.cost == pytest.approx(joints + 2.0 * d[near.grasp_index] / d.max())
    assert d[near.grasp_index] <= d[plain.grasp_index] + 1e-12
    with pytest.raises(InvalidInput):
        HandoverParams(centre_weight=-1.0)


CAN_CLOSED = {"right_thumb_joint0": 0.937, "right_thumb_joint1": 0.581, "right_thumb_joint2": 0.139,
              "right_index_joint1": 1.6, "right_index_joint2": 1.735, "right_middle_joint1": 1.6,
              "right_middle_joint2": 1.836, "right_ring_joint1": 1.483, "right_ring_joint2": 1.797,
              "right_little_joint1": 1.6, "right_little_joint2": 1.584}


def test_the_chosen_handover_is_free_with_the_right_fingers_closed(scene, robot, collision, plan):
    mesh, grasps, T_obj, f = scene
    closed = _plan(grasps, f, robot, collision, HandoverParams(seed=0), T_world_object=T_obj,
                           object_points_world=mesh.vertices, right_hand_closed=CAN_CLOSED)
    assert closed.found
    q = robot.with_arm(robot.with_arm(robot.full_q(None), "left", closed.q_left), "right", closed.q_right)
    for joint, value in CAN_CLOSED.items():
        q[robot.index[joint]] = value
    p = closed.f_star[:3, 3]
    assert collision.is_free(q, [AllowedContact("right_hand", (float(p[0]), float(p[1]), float(p[2])), 0.12)])
    # closed targets equal to the hand the search checks anyway change nothing
    home = robot.full_q(None)
    same = _plan(grasps, f, robot, collision, HandoverParams(seed=0), T_world_object=T_obj,
                         object_points_world=mesh.vertices,
                         right_hand_closed={j: float(home[robot.index[j]]) for j in CAN_CLOSED})
    assert same.found and np.allclose(same.q_star, plan.q_star) and same.rejected.get("closed_hand_collision", 0) == 0
    with pytest.raises(InvalidInput, match="unknown joints"):
        _plan(grasps, f, robot, collision, HandoverParams(seed=0), T_world_object=T_obj,
                      right_hand_closed={"right_pinky_joint9": 1.0})


def test_closed_hand_check_targets_follow_the_params() -> None:
    from skills.plan_handover.params import closed_hand_check_targets

    opened, closed = {"a": 0.3, "b": 0.0}, {"a": 0.9, "b": 2.0}
    assert closed_hand_check_targets(HandoverParams(), opened, closed) == pytest.approx(closed)
    half = closed_hand_check_targets(HandoverParams(closed_hand_fraction=0.5), opened, closed)
    assert half == pytest.approx({"a": 0.6, "b": 1.0})
    assert closed_hand_check_targets(HandoverParams(closed_hand_check=False), opened, closed) is None
    with pytest.raises(InvalidInput, match="closed_hand_fraction"):
        HandoverParams(closed_hand_fraction=1.5)


def _lying_canonical_can(yaw_deg: float) -> tuple[trimesh.Trimesh, np.ndarray]:
    """The canonical can on its side on the table, turned ``yaw_deg`` about the world z; mesh and pose."""
    from test_sample_grasps import CATEGORIES

    R = trimesh.transformations.rotation_matrix(math.radians(yaw_deg), [0, 0, 1]) @ \
        trimesh.transformations.rotation_matrix(math.pi / 2, [1, 0, 0])
    mesh = trimesh.load(str(CATEGORIES / "watering_can" / "canonical" / "mesh.obj"), force="mesh")
    mesh.apply_transform(R)
    lo, hi = mesh.bounds
    t = np.array([0.55 - (lo[0] + hi[0]) / 2, 0.1 - (lo[1] + hi[1]) / 2, TABLE_Z - lo[2]])
    mesh.apply_translation(t)
    T = R.copy()
    T[:3, 3] += t
    return mesh, T


@pytest.mark.parametrize("yaw_deg", [90.0, -120.0])
def test_supportive_grasps_are_checked_with_the_fingers_they_come_down_with(robot, collision, yaw_deg):
    """With ``left_hand`` the grasp check opens the left fingers as the SupportiveGrasp leaf does (only as
    wide as the grasp needs), not to the open preset of planning time: on the lying canonical can a grasp
    whose wide-open fingers reach into the table is kept, and the kept grasps' IK solutions are free with
    their own fingers."""
    from core.objects.category import load_category
    from skills.plan_handover.params import left_fingers

    cat = load_category("watering_can")
    mesh, T_obj = _lying_canonical_can(yaw_deg)
    point = (T_obj @ np.append(cat.canonical().functional_point, 1.0))[:3]
    sp = SampleParams(seed=0, n_cameras=5, support_z_m=TABLE_Z, open_clearance_m=0.015, sweep=True,
                      width_min_m=cat.gripper_width_min_m, width_max_m=cat.gripper_width_max_m)
    grasps = sample_supportive_grasps(mesh, sp, keep_out_world=point).grasps
    assert grasps and all(g.open_width_m is not None for g in grasps)
    hp = HandoverParams(seed=0, n_transforms=4, object_up_tolerance_deg=30.0, palm_facing_world=(0.0, 1.0, 0.0),
                        min_functional_distance_m=0.08, quality_weight=0.5)
    fingers = left_fingers(hp, robot, sp.finger_thickness_m)
    assert fingers is not None and left_fingers(dataclasses.replace(hp, left_hand_fingers=False), robot, 0.01) is None

    def plan_with(left_hand):
        return _plan(grasps, T_obj @ cat.T_object_palm(), robot, collision, hp, T_world_object=T_obj,
                             object_points_world=mesh.vertices, functional_point_world=point, left_hand=left_hand)

    opened, preshaped = plan_with(None), plan_with(fingers)
    assert opened.rejected.get("grasp_collision", 0) >= 1
    assert preshaped.rejected.get("grasp_collision", 0) < opened.rejected["grasp_collision"]
    # every grasp the preshaped search kept is free at its IK solution with the fingers it comes down with
    home = robot.full_q(None)
    kept = 0
    for g in grasps:
        ik = solve_ik(robot, "left", g.T_world_grasp, q_ref=home[robot.group_indices("left")], q_full=home,
                      rng=np.random.default_rng(0))
        if not ik.found:
            continue
        T = g.T_world_grasp
        centre = (float(T[0, 3]), float(T[1, 3]), float(T[2, 3]))
        touch = [AllowedContact("left_hand", centre, hp.left_contact_radius_m)]
        q_open = robot.with_arm(home, "left", ik.q)
        q_shaped = q_open.copy()
        for joint, value in fingers.approach(g).items():
            q_shaped[robot.index[joint]] = value
        shaped, wide = collision.check(q_shaped, touch), collision.check(q_open, touch)
        if shaped.free and not wide.free:
            kept += 1
            assert "left_finger" in wide.reason  # the wide-open fingers, not the arm
    assert kept >= 1


def test_supportive_preshape_opens_to_the_grasp_width(robot):
    """``approach`` opens to ``open_width_m`` (None without one: the open preset): the base joints between
    the presets, narrower widths closed further, the other joints open."""
    from skills.grasp.preshape import SupportivePreshape, gripper_preshape
    from skills.sample.params import SupportiveGrasp

    cfg = robot.cfg
    open_q, closed_q = cfg.hand_preset("left", "open"), cfg.hand_preset("left", "closed")
    shape = SupportivePreshape(robot, open_q, closed_q, 0.01)
    T = np.eye(4)
    grasp = SupportiveGrasp(T_world_grasp=T, T_world_pregrasp=T, width_m=0.06, quality=1.0,
                            contacts_world=np.zeros((2, 3)), normals_world=np.zeros((2, 3)), open_width_m=0.09)
    assert shape.approach(dataclasses.replace(grasp, open_width_m=None)) is None
    wide, narrow = shape.approach(grasp), shape.approach(dataclasses.replace(grasp, open_width_m=0.06))
    assert wide == gripper_preshape(robot, robot.full_q(None), open_q, closed_q, 0.09, 0.01)
    for joint in open_q:
        if joint.endswith("joint1"):
            assert open_q[joint] < wide[joint] < narrow[joint] < closed_q[joint]
        else:
            assert wide[joint] == narrow[joint] == open_q[joint]


def test_the_time_budget_returns_the_first_handover_found(scene, robot, collision, plan):
    """``max_seconds``: once a feasible handover is found and the budget is spent, the search returns it
    (``budget_hit``); with a budget it never reaches, the search is Algorithm 1's."""
    mesh, grasps, T_obj, f = scene

    def with_budget(seconds):
        return _plan(grasps, f, robot, collision, HandoverParams(seed=0, max_seconds=seconds),
                             T_world_object=T_obj, object_points_world=mesh.vertices)

    spent = with_budget(1e-6)
    assert spent.found and spent.budget_hit and spent.n_evaluated == 1
    assert plan.n_evaluated > 1 and not plan.budget_hit and spent.cost >= plan.cost
    ample = with_budget(3600.0)
    assert not ample.budget_hit and ample.n_evaluated == plan.n_evaluated and np.allclose(ample.q_star, plan.q_star)
    with pytest.raises(InvalidInput, match="max_seconds"):
        HandoverParams(max_seconds=0.0)


def test_a_deterministic_search_stops_at_its_evaluation_budget_with_the_same_plan(scene, robot, collision, plan):
    """``max_evaluations`` (deterministic): once a feasible handover is found and that many candidates T_j have
    been taken, the search returns the best so far; the seconds are not looked at, so the plan is the same on
    any machine, twice over, and with a budget it never reaches it is Algorithm 1's."""
    mesh, grasps, T_obj, f = scene

    def with_budget(evaluations):
        params = HandoverParams(seed=0, max_evaluations=evaluations, max_seconds=1e-6)
        return _plan(grasps, f, robot, collision, params, T_world_object=T_obj,
                             object_points_world=mesh.vertices, deterministic=True)

    first = with_budget(1)  # the first feasible handover, returned at the next candidate
    assert first.found and first.budget_hit and first.n_evaluated == 1
    assert plan.n_candidates > first.n_candidates + 10 and not plan.budget_hit
    budget = first.n_candidates + 10
    spent, again = with_budget(budget), with_budget(budget)
    assert spent.found and spent.budget_hit and spent.n_candidates == budget
    assert spent.cost <= first.cost and spent.cost >= plan.cost
    assert (again.grasp_index, again.cost, again.n_candidates, again.rejected) == \
        (spent.grasp_index, spent.cost, spent.n_candidates, spent.rejected)
    np.testing.assert_array_equal(again.T_j, spent.T_j)
    np.testing.assert_array_equal(again.q_left, spent.q_left)
    ample = with_budget(10**6)
    assert not ample.budget_hit and ample.n_candidates == plan.n_candidates and ample.cost == plan.cost
    np.testing.assert_array_equal(ample.T_j, plan.T_j)
    with pytest.raises(InvalidInput, match="max_evaluations"):
        HandoverParams(max_evaluations=0)


def test_a_deterministic_replan_stops_at_its_evaluation_budget(plan, scene, robot, collision):
    mesh, grasps, T_obj, f = scene
    q = grasps[plan.grasp_index].T_world_grasp

    def replan(evaluations):
        return _replan(q, f, robot, collision, HandoverParams(seed=1, max_evaluations=evaluations,
                                                                        max_seconds=1e-6),
                                 T_world_object=T_obj, object_points_world=mesh.vertices, deterministic=True)

    first, again = replan(1), replan(1)
    assert first.found and first.budget_hit and first.n_evaluated == 1
    assert (again.cost, again.n_candidates) == (first.cost, first.n_candidates)
    np.testing.assert_array_equal(again.T_j, first.T_j)
