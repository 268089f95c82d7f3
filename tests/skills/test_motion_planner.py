"""OMPL planning against the collision model; paths verified at 1 cm of Cartesian motion."""

from __future__ import annotations

import dataclasses
from typing import cast

import numpy as np
import pytest
from problems import CFG, MODEL, left_arm_at, tool_down

from core.errors import InvalidInput
from skills.kinematics.collision import CollisionModel, CollisionParams
from skills.kinematics.distance_field import GridSpec
from skills.kinematics.ik import solve_ik
from skills.kinematics.model import RobotModel
from skills.motion.cartesian import linear_approach
from skills.motion.planner import PlannerParams, PlanResult, plan_motion
from skills.motion.resolution import joint_resolution

GRID = GridSpec((0.2, -0.5, 0.7), (0.9, 0.7, 1.3), 0.01)




def _post_world(model: RobotModel = MODEL) -> CollisionModel:
    """The table plus a post of observed points between two gripper poses above it."""
    cm = CollisionModel(model, params=CollisionParams(grid=GRID))
    post = np.mgrid[0.50:0.60:0.01, 0.15:0.20:0.01, 0.75:1.05:0.01].reshape(3, -1).T
    cm.set_static_points(post)
    return cm


@pytest.fixture(scope="module")
def post_world() -> CollisionModel:
    return _post_world()


def _dense_check(cm: CollisionModel, q_base: np.ndarray, idx: np.ndarray, path: np.ndarray,
                 step_rad: float) -> tuple[int, float]:
    """Collisions and the largest sphere displacement [m] between consecutive dense samples."""
    qs = []
    for a, b in zip(path[:-1], path[1:], strict=True):
        n = max(1, int(np.ceil(np.linalg.norm(b - a) / step_rad)))
        qs += [a + (b - a) * k / n for k in range(n)]
    qs.append(path[-1])
    bad, worst, prev = 0, 0.0, None
    for q in qs:
        qf = q_base.copy()
        qf[idx] = q
        bad += not cm.is_free(qf)
        c, _ = cm.sphere_centers(qf)
        if prev is not None:
            worst = max(worst, float(np.linalg.norm(c - prev, axis=1).max()))
        prev = c
    return bad, worst


@pytest.mark.slow
def test_path_around_an_obstacle_is_free_at_1cm(post_world: CollisionModel) -> None:
    qa, qb = left_arm_at([0.55, 0.40, 0.95]), left_arm_at([0.55, -0.05, 0.95])
    assert post_world.is_free(qa) and post_world.is_free(qb)
    res = plan_motion(post_world, qa, qb, ("left_arm",), params=PlannerParams(timeout_s=5.0),
                      rng=np.random.default_rng(0))
    assert res.found, res.reason
    assert res.method == "rrt_connect"  # the straight segment crosses the post
    idx = MODEL.group_indices("left")
    np.testing.assert_allclose(res.path[0], qa[idx])
    np.testing.assert_allclose(res.path[-1], qb[idx])
    bad, worst = _dense_check(post_world, qa, idx, res.path, res.resolution_rad)
    assert bad == 0
    assert worst <= 0.01  # every robot point moves <= 1 cm between checks


def test_straight_segment_is_used_when_free() -> None:
    cm = CollisionModel(MODEL, params=CollisionParams(grid=GRID))
    qa, qb = left_arm_at([0.55, 0.30, 0.95]), left_arm_at([0.55, 0.20, 1.00])
    res = plan_motion(cm, qa, qb, ("left",))
    assert res.found and res.method == "straight" and res.path.shape == (2, 7)
    assert res.resolution_rad == pytest.approx(joint_resolution(cm, ["left"], 0.01))


def test_goal_in_collision_is_a_reason_not_an_exception(post_world: CollisionModel) -> None:
    qa = left_arm_at([0.55, 0.40, 0.95])
    res = plan_motion(post_world, qa, left_arm_at([0.55, 0.2, 0.70]), ("left_arm",))
    assert not res.found and res.reason.startswith("goal in collision")


def test_two_arm_plan_over_14_joints() -> None:
    cm = CollisionModel(MODEL, params=CollisionParams(grid=GRID))
    qa = left_arm_at([0.55, 0.30, 0.95])
    rr = solve_ik(MODEL, "right", tool_down([0.55, -0.30, 0.95]))
    assert rr.found
    qg = MODEL.with_arm(qa, "right", rr.q)
    res = plan_motion(cm, MODEL.home, qg, ("left_arm", "right_arm"),
                      params=PlannerParams(timeout_s=3.0))
    assert res.found, res.reason
    assert res.path.shape[1] == 14 and len(res.joint_names) == 14


def test_linear_approach_follows_a_straight_line() -> None:
    cm = CollisionModel(MODEL, params=CollisionParams(grid=GRID))
    q0 = left_arm_at([0.55, 0.25, 1.00])
    T_goal = tool_down([0.55, 0.25, 0.85])
    res = linear_approach(MODEL, "left", q0, T_goal, steps=10, collision=cm)
    assert res.found, res.reason
    assert res.path.shape == (11, 7)
    for k, q in enumerate(res.path):
        p = MODEL.fk(MODEL.with_arm(q0, "left", q), "left_ee")[:3, 3]
        np.testing.assert_allclose(p, [0.55, 0.25, 1.00 - 0.015 * k], atol=1e-3)
    res = linear_approach(MODEL, "left", q0, tool_down([0.55, 0.25, 0.70]), steps=10, collision=cm)
    assert not res.found and "world" in res.reason  # the last steps go into the table


def test_a_start_touching_the_table_can_be_fixed() -> None:
    cm = CollisionModel(MODEL, params=CollisionParams(grid=GRID))
    z = next(z for z in np.arange(0.85, 0.70, -0.002) if not cm.is_free(left_arm_at([0.55, 0.2, float(z)])))
    q_touch, q_up = left_arm_at([0.55, 0.2, float(z)]), left_arm_at([0.55, 0.2, 1.0])
    strict = plan_motion(cm, q_touch, q_up, ("left_arm",))
    assert not strict.found and strict.reason.startswith("start in collision")
    fixed = plan_motion(cm, q_touch, q_up, ("left_arm",), params=PlannerParams(fix_start_rad=0.05))
    assert fixed.found, fixed.reason
    idx = MODEL.group_indices("left")
    np.testing.assert_allclose(fixed.path[0], q_touch[idx])
    assert cm.is_free(MODEL.with_arm(q_touch, "left", fixed.path[1]))
    assert np.max(np.abs(fixed.path[1] - fixed.path[0])) <= 0.05 + 1e-12


def test_the_swivel_line_moves_the_elbow_out_of_the_way_where_tracking_ik_cannot() -> None:
    import pinocchio as pin

    from skills.motion.cartesian import interpolate_pose, swivel_line

    # a spray bottle held at the view pose in front of the camera, carried to a handover pose 0.13 m lower and
    # 110 deg turned (a bench planning scene): tracking IK drives the forearm into the table on the way
    cm = CollisionModel(MODEL)
    cm.set_held_object(0.078, np.array([0.023, 0.052, 0.019]))
    q0 = MODEL.with_arm(MODEL.full_q(None), "left", np.array([0.535, 0.9176, -0.2202, 1.2803, -0.46, 1.6837, 0.0887]))
    for joint, value in MODEL.cfg.hand_preset("left", "closed").items():  # closed on the bottle
        q0[MODEL.index[joint]] = value
    q_goal = MODEL.with_arm(q0, "left", np.array([-1.7514, -1.2892, 2.2893, 1.8916, 1.7077, -1.5848, -2.1864]))
    assert cm.is_free(q0) and cm.is_free(q_goal)
    T_a, T_b = MODEL.fk(q0, "left_ee"), MODEL.fk(q_goal, "left_ee")
    tracking = linear_approach(MODEL, "left", q0, T_b, steps=23, collision=cm)
    assert not tracking.found and "world: left_arm_link5" in tracking.reason
    flat = swivel_line(MODEL, "left", q0, T_b, steps=23, collision=cm)
    assert not flat.found  # the straight line itself leaves the forearm no room over the table ...
    res = swivel_line(MODEL, "left", q0, T_b, steps=23, collision=cm, lift_m=0.1)
    assert res.found, res.reason  # ... 10 cm higher at its middle it does
    assert res.method == "swivel_line" and res.path.shape == (24, 7)
    np.testing.assert_allclose(res.path[0], q0[MODEL.group_indices("left")])
    for k, q in enumerate(res.path):  # every waypoint on the (lifted) line, turning along the shortest rotation
        T = MODEL.fk(MODEL.with_arm(q0, "left", q), "left_ee")
        T_k = interpolate_pose(T_a, T_b, k / 23)
        T_k[2, 3] += 0.4 * (k / 23) * (1 - k / 23)
        np.testing.assert_allclose(T[:3, 3], T_k[:3, 3], atol=1e-3)
        assert np.linalg.norm(pin.log3(T[:3, :3].T @ T_k[:3, :3])) < np.radians(0.5)
    steps = np.diff(res.path, axis=0)
    assert np.max(np.abs(steps)) <= 0.25 + 1e-9
    assert np.max(np.abs(np.diff(steps, axis=0))) < 0.03  # smoothed: no staircase of elbow swivels
    idx = MODEL.group_indices("left")
    bad, _ = _dense_check(cm, q0, idx, res.path, joint_resolution(cm, ["left"], 0.01))
    assert bad == 0


def test_a_lift_where_tracking_ik_stalls_near_a_joint_limit_is_found_with_the_elbow_free() -> None:
    """move_linear's fallback: the numeric line stops short of its pose a few steps in (near a joint limit even a
    lift's last step, a fraction of a degree from the goal, can stall it); the closed-form line reaches it."""
    from skills.motion.cartesian import swivel_line

    rng = np.random.default_rng(0)
    idx = MODEL.group_indices("left")
    frame = MODEL.default_frame("left")
    stalled = 0
    for _ in range(40):  # seeded: the first such start comes within a few draws
        q = MODEL.home.copy()
        q[idx] = rng.uniform(MODEL.lower[idx], MODEL.upper[idx])
        j = idx[rng.integers(7)]
        q[j] = MODEL.upper[j] - 0.02 if rng.random() < 0.5 else MODEL.lower[j] + 0.02
        goal = MODEL.fk(q, frame)
        goal[2, 3] += 0.1
        tracked = linear_approach(MODEL, "left", q, goal, steps=10)
        if tracked.found:
            continue
        line = swivel_line(MODEL, "left", q, goal, steps=10)
        if not line.found:
            continue
        assert "IK no convergence" in tracked.reason
        end = MODEL.with_arm(q, "left", line.path[-1])
        assert np.linalg.norm(MODEL.fk(end, frame)[:3, 3] - goal[:3, 3]) < 1e-3
        assert np.max(np.abs(np.diff(line.path, axis=0))) <= 0.25 + 1e-9
        stalled += 1
        if stalled == 2:
            break
    assert stalled == 2


def test_a_plan_is_reproducible_from_its_seed_whatever_planned_before_or_beside_it(post_world: CollisionModel) -> None:
    """Each search re-seeds OMPL from the caller's generator: the same seed gives the same path after other
    plans in the process (other seeds, another problem), and while another thread starts a search in the middle
    of it (each thread with its own robot and collision model, as the skills' workers have)."""
    import threading
    import time
    from concurrent.futures import ThreadPoolExecutor

    qa, qb = left_arm_at([0.55, 0.40, 0.95]), left_arm_at([0.55, -0.05, 0.95])

    def plan(cm: CollisionModel, seed: int, goal: np.ndarray = qb) -> PlanResult:
        return plan_motion(cm, qa, goal, ("left_arm",), rng=np.random.default_rng(seed), deterministic=True)

    first = plan(post_world, 0)
    assert first.found and first.method == "rrt_connect" and first.checks > 0
    other = plan(post_world, 1)
    plan(post_world, 2, left_arm_at([0.55, 0.00, 1.00]))
    again = plan(post_world, 0)
    np.testing.assert_array_equal(again.path, first.path)
    assert again.checks == first.checks
    assert not np.array_equal(other.path, first.path)

    inside = threading.Event()

    class FirstCheckWaits:
        """The collision model whose first ``is_free`` (OMPL's check of the start state, made before it draws
        its sampler's seed) lets the other thread start its search and waits 0.2 s."""

        def __init__(self, cm: CollisionModel) -> None:
            self.cm = cm

        def __getattr__(self, name: str) -> object:
            return getattr(self.cm, name)

        def is_free(self, q: np.ndarray, allowed: tuple = ()) -> bool:
            if not inside.is_set():
                inside.set()
                time.sleep(0.2)
            return self.cm.is_free(q, allowed)

    slowed = cast(CollisionModel, FirstCheckWaits(_post_world(RobotModel.from_config(CFG))))
    beside_world = _post_world(RobotModel.from_config(CFG))

    def beside() -> PlanResult:
        assert inside.wait(60.0)
        return plan(beside_world, 1)

    with ThreadPoolExecutor(2) as pool:
        interrupted, started = pool.submit(plan, slowed, 0), pool.submit(beside)
        np.testing.assert_array_equal(interrupted.result().path, first.path)
        np.testing.assert_array_equal(started.result().path, other.path)


def test_a_deterministic_search_stops_at_its_validity_check_budget(post_world: CollisionModel) -> None:
    """``max_checks`` bounds each attempt (checked at each RRT-Connect iteration), not the seconds: the same
    seed fails the same way twice with a small budget, and with the default one finds the path a timed search
    from that seed finds (the budget decides only where the search stops)."""
    qa, qb = left_arm_at([0.55, 0.40, 0.95]), left_arm_at([0.55, -0.05, 0.95])
    small = PlannerParams(max_checks=100, timeout_s=1e-9)  # the seconds are not looked at

    def plan(params: PlannerParams) -> PlanResult:
        return plan_motion(post_world, qa, qb, ("left_arm",), params, rng=np.random.default_rng(1),
                           deterministic=True)

    short, short_again = plan(small), plan(small)
    assert not short.found and "RRT-Connect found no path in 100 validity checks" in short.reason
    assert short.checks >= 2 * 100  # both attempts ran to their budget ...
    assert short.checks < PlannerParams().max_checks  # ... and stopped there
    assert (short_again.reason, short_again.checks) == (short.reason, short.checks)
    full = plan(dataclasses.replace(small, max_checks=PlannerParams().max_checks))
    assert full.found and full.checks > short.checks
    timed = plan_motion(post_world, qa, qb, ("left_arm",), PlannerParams(timeout_s=60.0), rng=np.random.default_rng(1))
    np.testing.assert_array_equal(timed.path, full.path)
    with pytest.raises(InvalidInput, match="max_checks"):
        PlannerParams(max_checks=0)
    with pytest.raises(InvalidInput, match="simplify_checks"):
        PlannerParams(simplify_checks=-1)


def test_a_deterministic_full_simplification_is_bounded_by_checks_and_reproducible(post_world: CollisionModel) -> None:
    """``simplify_checks``: OMPL's full simplify after the shortcuts, stopped on validity checks (its seconds,
    ``simplify_s``, are not used then); the same seed gives the same simplified path."""
    qa, qb = left_arm_at([0.55, 0.40, 0.95]), left_arm_at([0.55, -0.05, 0.95])
    plain = plan_motion(post_world, qa, qb, ("left_arm",), rng=np.random.default_rng(0), deterministic=True)
    params = PlannerParams(simplify_checks=300, simplify_s=1e-9)
    a = plan_motion(post_world, qa, qb, ("left_arm",), params, rng=np.random.default_rng(0), deterministic=True)
    b = plan_motion(post_world, qa, qb, ("left_arm",), params, rng=np.random.default_rng(0), deterministic=True)
    assert a.found and a.checks >= plain.checks + 300
    np.testing.assert_array_equal(a.path, b.path)
    assert a.checks == b.checks


def test_a_deterministic_search_ends_on_a_goal_its_checker_refuses(post_world: CollisionModel) -> None:
    """RRT-Connect waits for goal samples when its goal is invalid (a timer ends that wait); a search counted in
    validity checks ends it too, once its termination test sees no new check for ``STALLED_CALLS`` tests."""
    from skills.motion.planner import _rrt_connect

    class RefusingGoal:
        def __init__(self, cm: CollisionModel, q_goal: np.ndarray) -> None:
            self.cm, self.q_goal = cm, q_goal

        def is_free(self, q: np.ndarray, allowed: tuple = ()) -> bool:
            return self.cm.is_free(q, allowed) and not np.allclose(q, self.q_goal)

    qa, qb = left_arm_at([0.55, 0.40, 0.95]), left_arm_at([0.55, -0.05, 0.95])
    idx = MODEL.group_indices("left")
    refusing = cast(CollisionModel, RefusingGoal(post_world, qb))  # the planner calls its is_free only
    path, why, checks = _rrt_connect(refusing, qa, idx, qa[idx], qb[idx], MODEL.lower[idx], MODEL.upper[idx], 0.05,
                                     PlannerParams(), (), 1, deterministic=True)
    assert path is None and "no path" in why and 0 < checks < PlannerParams().max_checks
