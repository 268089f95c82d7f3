"""Collision model: EDT values, sphere coverage, table/self/held-object contacts, allowances."""

from __future__ import annotations

import time

import numpy as np
import pytest
from problems import CFG, MODEL, left_arm_at, tool_down

from core.errors import InvalidInput
from skills.kinematics.collision import AllowedContact, CollisionModel, CollisionParams
from skills.kinematics.distance_field import DistanceField, GridSpec
from skills.kinematics.ik import solve_ik
from skills.kinematics.spheres import primitive_spheres


@pytest.fixture(scope="module")
def cm() -> CollisionModel:
    return CollisionModel(MODEL)




def _free_ik(cm: CollisionModel, arm: str, T: np.ndarray, q_base: np.ndarray) -> np.ndarray:
    """A collision-free IK solution (different random seeds until one is free)."""
    for seed in range(30):
        r = solve_ik(MODEL, arm, T, rng=np.random.default_rng(seed), q_ref=None if seed == 0 else
                     np.random.default_rng(seed).uniform(-1.0, 1.0, 7))
        if r.found:
            q = MODEL.with_arm(q_base, arm, r.q)
            if cm.check(q).free:
                return q
    raise AssertionError("no collision-free IK solution")


def test_edt_distance_matches_a_known_point() -> None:
    spec = GridSpec((0.0, 0.0, 0.0), (1.0, 1.0, 1.0), 0.01)
    field = DistanceField(spec, np.array([[0.5, 0.5, 0.5]]))
    d = field.distance(np.array([[0.5, 0.5, 0.7], [0.5, 0.8, 0.9], [0.5, 0.5, 0.5], [0.5, 0.5, 1.3]]))
    np.testing.assert_allclose(d[:3], [0.2, 0.5, 0.0], atol=0.006)
    assert 0.58 <= d[3] <= 0.8 + 1e-9  # outside: lower bound sqrt(0.5^2 + 0.3^2) of the true 0.8


def test_edt_of_the_table_box() -> None:
    spec = GridSpec((0.2, -0.6, 0.55), (1.0, 0.6, 1.2), 0.01)
    c, h = np.array(CFG.table.center_xyz), np.array(CFG.table.size_xyz) / 2
    field = DistanceField(spec, None, ((c, h),))
    np.testing.assert_allclose(field.distance(np.array([[0.6, 0.0, 0.90], [0.6, 0.2, 0.76]])), [0.15, 0.01],
                               atol=0.006)


@pytest.mark.parametrize(("kind", "size"), [("box", (0.15, 0.11, 0.05)), ("box", (0.02, 0.026, 0.06)),
                                            ("cylinder", (0.065, 0.16)), ("cylinder", (0.045, 0.045))])
def test_spheres_contain_their_primitive(kind: str, size: tuple[float, ...]) -> None:
    rng = np.random.default_rng(0)
    if kind == "box":
        pts = (rng.uniform(-0.5, 0.5, (4000, 3)) * np.array(size))
    else:
        r, length = size
        a, rad = rng.uniform(0, 2 * np.pi, 4000), r * np.sqrt(rng.uniform(0, 1, 4000))
        pts = np.stack([rad * np.cos(a), rad * np.sin(a), rng.uniform(-length / 2, length / 2, 4000)], axis=1)
    centers, radii = primitive_spheres(kind, size)
    inside = (np.linalg.norm(pts[:, None] - centers[None], axis=2) <= radii[None] + 1e-12).any(axis=1)
    assert inside.all()


def test_home_is_free(cm: CollisionModel) -> None:
    res = cm.check(MODEL.home)
    assert res.free, res.reason
    assert res.min_distance_m > 0.1


def test_gripper_below_the_table_top_collides(cm: CollisionModel) -> None:
    res = cm.check(left_arm_at([0.55, 0.2, 0.70]))  # table top at 0.75 m
    assert not res.free and res.reason.startswith("world: left_")
    assert res.min_distance_m < 0
    assert cm.check(left_arm_at([0.55, 0.2, 0.95])).free


def test_observed_points_collide_unless_the_hand_may_touch_them() -> None:
    cm = CollisionModel(MODEL, params=CollisionParams(grid=GridSpec((0.2, -0.4, 0.7), (0.9, 0.6, 1.2), 0.01)))
    q = left_arm_at([0.55, 0.2, 0.90])
    assert cm.check(q).free
    T_ee = MODEL.fk(q, "left_ee")
    p_ee = T_ee[:3, 3]
    # an "object" between the fingers, up to 5 cm from the palm face
    blob = p_ee - 0.03 * T_ee[:3, 2] + np.random.default_rng(0).uniform(-0.03, 0.03, (300, 3))
    cm.set_static_points(blob)
    res = cm.check(q)
    assert not res.free and "left_" in res.reason
    allow = AllowedContact("left_hand", tuple(p_ee), 0.15)
    assert cm.check(q, [allow]).free
    assert not cm.check(q, [AllowedContact("right_hand", tuple(p_ee), 0.15)]).free


def test_both_hands_at_one_point_is_a_self_collision(cm: CollisionModel) -> None:
    p = [0.45, 0.0, 1.0]
    rl = solve_ik(MODEL, "left", tool_down(p))
    T_r = np.eye(4)
    T_r[:3, :3] = np.array([[0.0, 0.0, 1.0], [0.0, -1.0, 0.0], [1.0, 0.0, 0.0]])
    T_r[:3, 3] = p
    rr = solve_ik(MODEL, "right", T_r)
    assert rl.found and rr.found
    q = MODEL.with_arm(MODEL.with_arm(MODEL.home, "left", rl.q), "right", rr.q)
    res = cm.check(q)
    assert not res.free and res.reason.startswith("self:")
    assert "left_" in res.reason and "right_" in res.reason


def test_held_object_sphere_collides_with_the_other_hand() -> None:
    cm = CollisionModel(MODEL, params=CollisionParams(table_in_field=False))
    q_l = left_arm_at([0.45, 0.1, 1.0])
    p_obj = MODEL.fk(q_l, "left_ee")[:3, 3]
    T_r = np.eye(4)
    T_r[:3, :3] = np.array([[0.0, 0.0, 1.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]])  # palm normal +y, fingers +x
    T_r[:3, 3] = p_obj + np.array([-0.04, -0.04, 0.0])
    q = _free_ik(cm, "right", T_r, q_l)
    cm.set_held_object(0.04, np.array([0.0, 0.0, 0.0]))
    res = cm.check(q)
    assert not res.free and res.reason.startswith("held_object vs right_")
    assert cm.check(q, [AllowedContact("right_hand", tuple(p_obj), 0.15)]).free
    cm.set_held_object(None)
    assert cm.check(q).free
    with pytest.raises(InvalidInput):
        cm.set_held_object(-1.0, np.zeros(3))


def test_held_object_as_several_spheres_and_world_only() -> None:
    cm = CollisionModel(MODEL, params=CollisionParams(table_in_field=False))
    q_l = left_arm_at([0.45, 0.1, 1.0])
    p_obj = MODEL.fk(q_l, "left_ee")[:3, 3]
    T_r = np.eye(4)
    T_r[:3, :3] = np.array([[0.0, 0.0, 1.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]])
    T_r[:3, 3] = p_obj + np.array([-0.04, -0.04, 0.0])
    q = _free_ik(cm, "right", T_r, q_l)
    # two small spheres along the gripper's approach axis, far from the right hand: free; one more at the
    # tool point: it touches the right hand
    far = np.array([[0.0, 0.0, -0.30], [0.0, 0.0, -0.36]])
    cm.set_held_object(np.array([0.02, 0.02]), far)
    assert cm.check(q).free
    radius, centre = cm.held_object  # one sphere enclosing both, for single-sphere callers
    assert radius == pytest.approx(0.05) and np.allclose(centre, [0.0, 0.0, -0.33])
    cm.set_held_object(np.array([0.02, 0.02, 0.04]), np.vstack([far, np.zeros(3)]))
    res = cm.check(q)
    assert not res.free and res.reason.startswith("held_object vs right_")
    cm.set_held_object(np.array([0.02, 0.02, 0.04]), np.vstack([far, np.zeros(3)]), vs_robot=False)
    assert cm.check(q).free  # the right hand may wrap it; the world is still checked
    low = np.array([[0.0, 0.0, MODEL.fk(q_l, "left_ee")[2, 3] - cm.cfg.table.top_z]])  # at the table top
    cm.set_held_object(0.03, low, vs_robot=False)
    assert not cm.check(q).free
    cm.set_held_object(None)


def test_thousands_of_checks_per_second(cm: CollisionModel) -> None:
    rng = np.random.default_rng(1)
    qs = [rng.uniform(MODEL.lower, MODEL.upper) for _ in range(600)]
    qs = [q for q in qs if cm.is_free(q)][:200]
    t0 = time.perf_counter()
    for q in qs:
        cm.check(q)
    per_check = (time.perf_counter() - t0) / len(qs)
    assert per_check < 2e-3  # measured ~0.35 ms on the 2-core dev box; loose for shared CPUs


def test_allowed_hand_may_rest_on_the_table_but_not_sink_into_it(cm: CollisionModel) -> None:
    z = next(z for z in np.arange(0.85, 0.70, -0.005) if not cm.check(left_arm_at([0.55, 0.2, float(z)])).free)
    q = left_arm_at([0.55, 0.2, float(z)])
    assert cm.check(q).reason.startswith("world: left_")
    allow = AllowedContact("left_hand", (0.55, 0.2, float(z)), 0.2)
    assert cm.check(q, [allow]).free  # touching within the margin is allowed
    assert not cm.check(left_arm_at([0.55, 0.2, 0.70]), [allow]).free  # 5 cm into the table is not
