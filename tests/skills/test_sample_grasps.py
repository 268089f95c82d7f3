"""Supportive grasp sampler: antipodal grasps on meshes lying on the table (real values, seeded).

Also the shared test problems of the handover tests: ``from test_sample_grasps import ...``.
"""

from __future__ import annotations

import dataclasses
import math
from pathlib import Path

import numpy as np
import pytest
import trimesh
from scipy.spatial import cKDTree

from core.errors import InvalidInput
from skills.sample import NO_SUPPORTIVE_GRASP, SampleParams, sample_supportive_grasps
from skills.sample.contacts import close_on_mesh, side_finger_contacts, sweep_clear
from skills.sample.sampler import MESH_CACHE_SIZE, _spread_order, clear_mesh_cache, mesh_data

TABLE_Z = 0.75
CYL_RADIUS, CYL_LENGTH = 0.035, 0.2
CYL_CENTER = np.array([0.55, 0.1, 0.785])
CATEGORIES = Path(__file__).resolve().parents[2] / "config" / "categories"


def cylinder_pose() -> np.ndarray:
    """T_world_object of the test cylinder: its axis (object z) along world x, lying on the table."""
    T = np.eye(4)
    T[:3, :3] = trimesh.transformations.rotation_matrix(math.pi / 2, [0, 1, 0])[:3, :3]
    T[:3, 3] = CYL_CENTER
    return T


def cylinder_mesh() -> trimesh.Trimesh:
    """Cylinder r = 0.035 m, length 0.2 m lying on the table at (0.55, 0.1, 0.785), world frame."""
    m = trimesh.creation.cylinder(radius=CYL_RADIUS, height=CYL_LENGTH, sections=48)
    m.apply_transform(cylinder_pose())
    return m


def box_mesh() -> trimesh.Trimesh:
    """Box 0.06 x 0.2 x 0.07 m standing on the table, world frame."""
    b = trimesh.creation.box(extents=[0.06, 0.2, 0.07])
    b.apply_translation([0.55, 0.1, TABLE_Z + 0.035])
    return b


def lying_category_mesh(category: str) -> trimesh.Trimesh:
    """The category's canonical mesh turned on its side (object z -> world -y) on the table."""
    m = trimesh.load(str(CATEGORIES / category / "canonical" / "mesh.obj"), force="mesh")
    m.apply_transform(trimesh.transformations.rotation_matrix(math.pi / 2, [1, 0, 0]))
    lo, hi = m.bounds
    m.apply_translation([0.55 - (lo[0] + hi[0]) / 2, 0.1 - (lo[1] + hi[1]) / 2, TABLE_Z - lo[2]])
    return m


def cylinder_surface_distance(p: np.ndarray) -> np.ndarray:
    """Distance [m] of world points (N, 3) to the side surface of the test cylinder."""
    d = p - CYL_CENTER
    return np.abs(np.hypot(d[:, 1], d[:, 2]) - CYL_RADIUS)


@pytest.fixture(scope="module")
def cylinder_result():
    return sample_supportive_grasps(cylinder_mesh(), SampleParams(seed=3, support_z_m=TABLE_Z))


def test_cylinder_gives_at_least_ten_grasps_doubled_by_180_deg(cylinder_result):
    r = cylinder_result
    assert r.found and r.reason == ""
    assert len(r.grasps) >= 20 and len(r.grasps) % 2 == 0
    assert r.n_candidates >= len(r.grasps) // 2
    turn = np.diag([-1.0, -1.0, 1.0, 1.0])  # 180 deg about the approach axis
    for g, g_flip in zip(r.grasps[::2], r.grasps[1::2], strict=True):
        assert not g.flipped and g_flip.flipped
        np.testing.assert_allclose(g_flip.T_world_grasp, g.T_world_grasp @ turn, atol=1e-12)
        np.testing.assert_allclose(g_flip.contacts_world, g.contacts_world[::-1], atol=1e-12)


def test_cylinder_grasps_are_antipodal_on_the_surface_within_the_width(cylinder_result):
    params = SampleParams()
    cone = math.atan(params.mu)
    for g in cylinder_result.grasps:
        assert params.width_min_m <= g.width_m <= params.width_max_m
        assert np.all(cylinder_surface_distance(g.contacts_world) < 0.002)
        x = g.T_world_grasp[:3, 0]  # closing direction, finger A -> fingers B/C
        a, b = g.contacts_world
        np.testing.assert_allclose((b - a) / np.linalg.norm(b - a), x, atol=1e-9)
        assert g.width_m == pytest.approx(float(np.linalg.norm(b - a)), abs=1e-9)
        for p, push in ((a, x), (b, -x)):  # true (analytic) inward normal inside the friction cone
            d = p - CYL_CENTER
            n_in = -np.array([0.0, d[1], d[2]]) / math.hypot(d[1], d[2])
            assert math.acos(float(np.clip(n_in @ push, -1, 1))) <= cone + 1e-3


def test_grasp_frames_approach_from_above_with_pregrasp_retreat(cylinder_result):
    for g in cylinder_result.grasps:
        T = g.T_world_grasp
        np.testing.assert_allclose(T[:3, :3].T @ T[:3, :3], np.eye(3), atol=1e-9)
        assert np.linalg.det(T[:3, :3]) == pytest.approx(1.0)
        assert T[:3, 2] @ np.array([0.0, 0.0, -1.0]) > 0.999  # one camera: straight down
        np.testing.assert_allclose(T[:3, 3], g.contacts_world.mean(axis=0), atol=1e-9)
        np.testing.assert_allclose(g.T_world_pregrasp[:3, :3], T[:3, :3])
        np.testing.assert_allclose(g.T_world_pregrasp[:3, 3], T[:3, 3] - 0.10 * T[:3, 2], atol=1e-12)
        assert T[2, 3] + 0.035 >= TABLE_Z + 0.01 - 1e-9  # finger tips clear the table


def test_selected_grasps_keep_one_centimetre_horizontal_separation(cylinder_result):
    centres = np.array([g.T_world_grasp[:3, 3] for g in cylinder_result.grasps[::2]])
    d = np.linalg.norm(centres[:, None, :2] - centres[None, :, :2], axis=2)
    assert d[np.triu_indices(len(centres), 1)].min() >= 0.01 - 1e-12
    q = [g.quality for g in cylinder_result.grasps[::2]]
    assert all(v > 0 for v in q) and q == sorted(q, reverse=True)


def test_box_gives_ten_grasps_across_its_short_side():
    r = sample_supportive_grasps(box_mesh(), SampleParams(seed=1, support_z_m=TABLE_Z))
    assert r.found and len(r.grasps) >= 20
    for g in r.grasps:
        assert g.width_m == pytest.approx(0.06, abs=0.002)  # the 0.2 m side exceeds the gripper
        assert np.all(np.abs(np.abs(g.contacts_world[:, 0] - 0.55) - 0.03) < 0.002)
        assert np.all(np.abs(np.abs(g.normals_world[:, 0]) - 1.0) < 1e-6)


def test_side_fingers_land_beside_finger_a_and_only_on_the_surface():
    # the standing box, closed across its 6 cm side (world x); fingers B and C sit 32 mm either side along y
    caster = mesh_data(box_mesh()).caster
    y_box = np.array([0.1, 0.1 + 0.1 - 0.04, 0.1 + 0.1 - 0.02, 0.1 - 0.1 + 0.02])  # middle, 4 and 2 cm from the ends
    centres = np.column_stack([np.full(4, 0.55), y_box, np.full(4, TABLE_Z + 0.04)])
    axes = np.tile([1.0, 0.0, 0.0], (4, 1))
    down = np.tile([0.0, 0.0, -1.0], (4, 1))
    pairs = close_on_mesh(caster, centres, axes, 0.07)
    assert pairs.ok.all()
    for side in (1.0, -1.0):
        sc = side_finger_contacts(caster, pairs, axes, down, 0.07, 0.032, side)
        # 2 cm from an end the finger on that side closes on air (the first is on approach x closing = world -y)
        assert sc.hit.tolist() == [[True, True], [True, True], [True, False], [False, True]]
        face_x = 0.55 + 0.03 * side  # B and C push from the +x face in the grasp, from -x in its copy
        np.testing.assert_allclose(sc.points[sc.hit][:, 0], face_x, atol=1e-9)
        np.testing.assert_allclose(sc.points[0, :, 1], [0.1 - 0.032, 0.1 + 0.032], atol=1e-9)
        np.testing.assert_allclose(sc.normals[sc.hit], np.tile([side, 0.0, 0.0], (int(sc.hit.sum()), 1)), atol=1e-9)


def test_grasps_keep_both_side_fingers_on_the_box():
    params = SampleParams(seed=1, support_z_m=TABLE_Z, side_finger_offset_m=0.032)
    r = sample_supportive_grasps(box_mesh(), params)
    line = sample_supportive_grasps(box_mesh(), dataclasses.replace(params, side_finger_offset_m=0.0))
    assert r.found and line.found
    assert 0 < r.details["side_fingers_on"] < r.details["antipodal_before_side_fingers"]
    assert r.details["mesh_antipodal"] == r.details["side_fingers_on"]
    assert "side_fingers_on" not in line.details
    for g in r.grasps:  # B and C, 32 mm either side of the closing line, on the 20 cm side
        assert abs(g.T_world_grasp[1, 3] - 0.1) <= 0.1 - 0.032 + 1e-6


def test_without_room_for_the_side_fingers_grasps_by_a_and_one_of_them_remain():
    small = trimesh.creation.box(extents=[0.05, 0.03, 0.06])  # 3 cm long: B and C (64 mm apart) close on air
    small.apply_translation([0.55, 0.1, TABLE_Z + 0.03])
    params = SampleParams(seed=0, support_z_m=TABLE_Z, side_finger_offset_m=0.032)
    r = sample_supportive_grasps(small, params)
    line = sample_supportive_grasps(small, dataclasses.replace(params, side_finger_offset_m=0.0))
    assert r.found and r.details["side_fingers_on"] == 0
    assert [g.T_world_grasp.tolist() for g in r.grasps] == [g.T_world_grasp.tolist() for g in line.grasps]


def test_no_grasp_is_sampled_inside_the_keep_out_sphere():
    point = np.array([0.55, 0.15, TABLE_Z + 0.07])  # on the box's top, 5 cm along its length
    params = SampleParams(seed=1, support_z_m=TABLE_Z, keep_out_radius_m=0.06)
    r = sample_supportive_grasps(box_mesh(), params, keep_out_world=point)
    free = sample_supportive_grasps(box_mesh(), params)
    assert r.found and free.found
    d = np.array([np.linalg.norm(g.T_world_grasp[:3, 3] - point) for g in r.grasps])
    assert d.min() >= 0.06
    assert min(np.linalg.norm(g.T_world_grasp[:3, 3] - point) for g in free.grasps) < 0.06
    with pytest.raises(InvalidInput, match="keep_out_world"):
        sample_supportive_grasps(box_mesh(), params, keep_out_world=np.array([np.nan, 0.0, 0.0]))


def test_sampling_is_seeded():
    a = sample_supportive_grasps(cylinder_mesh(), SampleParams(seed=5))
    b = sample_supportive_grasps(cylinder_mesh(), SampleParams(seed=5))
    assert len(a.grasps) == len(b.grasps)
    for ga, gb in zip(a.grasps, b.grasps, strict=True):
        np.testing.assert_array_equal(ga.T_world_grasp, gb.T_world_grasp)


@pytest.mark.parametrize("category", ["spray_bottle", "watering_can"])
def test_category_canonical_mesh_on_its_side_gives_grasps_on_the_surface(category):
    if not (CATEGORIES / category / "canonical" / "mesh.obj").is_file():
        pytest.skip(f"no canonical mesh for {category}")
    mesh = lying_category_mesh(category)
    params = SampleParams(seed=0, n_cameras=3, support_z_m=TABLE_Z)
    r = sample_supportive_grasps(mesh, params)
    # fingers B and C need 64 mm of surface across the closing: the lying spray bottle leaves 8 separated grasps;
    # the can's handle and spout lie in the way of most fingers' sweep across its body: 5 are clear
    assert r.found and len(r.grasps) >= (16 if category == "spray_bottle" else 8)
    if category == "watering_can":
        assert r.details["sweep_clear"] < r.details["antipodal_before_sweep"] / 4
    surface = cKDTree(trimesh.sample.sample_surface_even(mesh, 60000, seed=0)[0])
    for g in r.grasps:
        assert params.width_min_m <= g.width_m <= params.width_max_m
        assert np.all(surface.query(g.contacts_world)[0] < 0.002)
        x = g.T_world_grasp[:3, 0]
        assert -g.normals_world[0] @ x >= math.cos(math.atan(params.mu)) - 1e-9
        assert g.normals_world[1] @ x >= math.cos(math.atan(params.mu)) - 1e-9


def test_object_wider_than_the_gripper_gives_no_supportive_grasp():
    big = trimesh.creation.box(extents=[0.3, 0.3, 0.1])
    big.apply_translation([0.6, 0.0, TABLE_Z + 0.05])
    r = sample_supportive_grasps(big, SampleParams(seed=0))
    assert not r.found and r.grasps == ()
    assert r.reason.startswith(NO_SUPPORTIVE_GRASP)


def test_bad_input_raises_invalid_input():
    with pytest.raises(InvalidInput):
        sample_supportive_grasps(trimesh.Trimesh(vertices=np.zeros((0, 3)), faces=np.zeros((0, 3), int)))
    nan = cylinder_mesh()
    nan.vertices[0] = np.nan
    with pytest.raises(InvalidInput):
        sample_supportive_grasps(nan)
    with pytest.raises(InvalidInput):
        sample_supportive_grasps("not a mesh")
    with pytest.raises(InvalidInput, match="width range"):
        SampleParams(width_min_m=0.1, width_max_m=0.05)
    with pytest.raises(InvalidInput, match="mu"):
        SampleParams(mu=0.0)


def test_triangle_soup_with_mixed_winding_gives_the_same_grasps():
    mesh = cylinder_mesh()
    faces = np.array(mesh.faces)
    faces[::2] = faces[::2, ::-1]  # every other triangle wound the other way (normals inward)
    soup = trimesh.Trimesh(vertices=np.array(mesh.vertices), faces=faces, process=False)
    params = SampleParams(seed=3, support_z_m=TABLE_Z)
    a, b = sample_supportive_grasps(mesh, params), sample_supportive_grasps(soup, params)
    assert b.found and len(a.grasps) == len(b.grasps)
    for ga, gb in zip(a.grasps, b.grasps, strict=True):
        np.testing.assert_allclose(gb.T_world_grasp, ga.T_world_grasp, atol=1e-9)
        np.testing.assert_allclose(gb.normals_world, ga.normals_world, atol=1e-9)


def test_per_mesh_work_is_cached_by_content_and_not_shared_with_another_mesh():
    clear_mesh_cache()
    first = mesh_data(cylinder_mesh())
    assert mesh_data(cylinder_mesh()) is first  # another object with the same vertices and faces
    moved = cylinder_mesh()
    moved.apply_translation([0.001, 0.0, 0.0])  # a registration 1 mm away is another mesh
    other = mesh_data(moved)
    assert other is not first and other.key != first.key
    np.testing.assert_allclose(other.vertices - first.vertices, np.tile([0.001, 0.0, 0.0], (len(first.vertices), 1)),
                               atol=1e-12)
    ray = (np.array([[0.55, 0.1, 0.9]]), np.array([[0.0, 0.0, -1.0]]))  # down onto the top of the cylinder
    assert other.caster.cast(*ray, 1.0).t[0] == pytest.approx(first.caster.cast(*ray, 1.0).t[0], abs=1e-6)
    assert other.com[0] - first.com[0] == pytest.approx(0.001, abs=1e-9)
    changed = cylinder_mesh()
    data = mesh_data(changed)
    changed.vertices[:, 2] += 0.01  # the caller changes its mesh in place afterwards
    assert mesh_data(changed) is not data and data.vertices[:, 2].min() == pytest.approx(TABLE_Z, abs=1e-9)
    for k in range(MESH_CACHE_SIZE):  # the cache keeps the last MESH_CACHE_SIZE meshes
        m = cylinder_mesh()
        m.apply_translation([0.0, 0.01 * (k + 1), 0.0])
        mesh_data(m)
    assert mesh_data(cylinder_mesh()) is not first


def test_sampling_with_a_warm_cache_gives_the_grasps_of_a_cold_one():
    params = SampleParams(seed=3, support_z_m=TABLE_Z)
    clear_mesh_cache()
    cold = sample_supportive_grasps(cylinder_mesh(), params)
    warm = sample_supportive_grasps(cylinder_mesh(), params)
    assert cold.found and len(cold.grasps) == len(warm.grasps)
    for a, b in zip(cold.grasps, warm.grasps, strict=True):
        np.testing.assert_array_equal(a.T_world_grasp, b.T_world_grasp)
        assert a.quality == b.quality


def test_quality_is_scored_one_candidate_per_neighbourhood_first():
    rng = np.random.default_rng(4)
    xy = np.concatenate([rng.normal(c, 0.004, (40, 2)) for c in ((0.0, 0.0), (0.05, 0.0), (0.0, 0.05))])
    order, n_first = _spread_order(xy, 0.01, limit=len(xy))
    assert sorted(order.tolist()) == list(range(len(xy)))  # every candidate once
    first = xy[order[:n_first]]
    d = np.linalg.norm(first[:, None] - first[None], axis=2)
    assert d[np.triu_indices(n_first, 1)].min() >= 0.01  # the first round is separated
    assert order[0] == 0  # the best candidate leads
    rest = xy[order[n_first:]]
    assert np.all(np.linalg.norm(rest[:, None] - first[None], axis=2).min(axis=1) < 0.01)  # nothing else fits
    assert 3 <= n_first < 40


def box_with_bar(gap_m: float) -> trimesh.Trimesh:
    """The standing test box and, ``gap_m`` beyond its -x face, a separate 16 mm bar along it at the height of the
    grasps (a handle beside a can's body)."""
    bar = trimesh.creation.box(extents=[0.016, 0.16, 0.016])
    bar.apply_translation([0.55 - 0.03 - gap_m - 0.008, 0.1, TABLE_Z + 0.035])
    return trimesh.util.concatenate([box_mesh(), bar])


def frustum_mesh() -> trimesh.Trimesh:
    """A solid 6 cm wide at its top and 9 cm at the table (across world x), 10 cm long, 7 cm high: wider below the
    grasps, one body."""
    top = [(x, y, TABLE_Z + 0.07) for x in (-0.03, 0.03) for y in (-0.05, 0.05)]
    base = [(x, y, TABLE_Z) for x in (-0.045, 0.045) for y in (-0.05, 0.05)]
    m = trimesh.convex.convex_hull(np.array(top + base))
    m.apply_translation([0.55, 0.1, 0.0])
    return m


def across_box(mesh: trimesh.Trimesh, depth_m: float = 0.02):
    """Closings across the box's 6 cm side (world x) from above, 2 cm below its top, along its length."""
    caster = mesh_data(mesh).caster
    y = np.linspace(0.05, 0.15, 5)
    centres = np.column_stack([np.full(5, 0.55), y, np.full(5, TABLE_Z + 0.07 - depth_m)])
    axes = np.tile([1.0, 0.0, 0.0], (5, 1))
    down = np.tile([0.0, 0.0, -1.0], (5, 1))
    return caster, close_on_mesh(caster, centres, axes, 0.08), axes, down


def test_a_bar_between_the_open_finger_and_the_body_blocks_the_sweep():
    params = SampleParams()
    for gap, start, clear in ((0.015, 0.065, False),   # the bar lies within the opened finger's reach
                              (0.015, 0.04, True),     # opened to just 1 cm past the box: the bar stays outside
                              (0.06, 0.065, True)):    # the bar lies beyond the open finger
        caster, pairs, axes, down = across_box(box_with_bar(gap))
        assert pairs.ok.all()
        np.testing.assert_allclose(pairs.width_m, 0.06, atol=1e-9)  # the nominal closing finds the box's faces
        got = sweep_clear(caster, pairs, axes, down, start, params.sweep_depths_m, params.sweep_lateral_m,
                          params.sweep_tolerance_m)
        assert got.tolist() == [clear] * 5, (gap, start)


def test_a_body_wider_below_the_contacts_does_not_block_the_sweep():
    params = SampleParams()
    caster, pairs, axes, down = across_box(frustum_mesh())
    assert pairs.ok.all()
    # the finger tips (35 mm below) meet the slanted faces ~8 mm outside the contacts: the same solid
    tips = close_on_mesh(caster, pairs.centre + 0.035 * down, axes, 0.08)
    assert np.all(tips.width_m - pairs.width_m > 2 * params.sweep_tolerance_m)
    got = sweep_clear(caster, pairs, axes, down, 0.065, params.sweep_depths_m, params.sweep_lateral_m,
                      params.sweep_tolerance_m)
    assert got.all()


def test_grasps_open_only_as_wide_as_they_need_and_sweep_clear_of_the_bar():
    mesh = box_with_bar(0.045)  # the bar's inner face 75 mm from the box's middle: inside the open preset's reach
    params = SampleParams(seed=1, support_z_m=TABLE_Z)
    r = sample_supportive_grasps(mesh, params)
    unchecked = sample_supportive_grasps(mesh, dataclasses.replace(params, sweep=False, open_clearance_m=0.0))
    assert r.found and unchecked.found
    assert 0 < r.details["sweep_clear"] < r.details["antipodal_before_sweep"]
    assert "sweep_clear" not in unchecked.details
    # opened fully (the preset), finger A's pad comes down on the bar in every closing across the box: none is
    # clear, and the sampler keeps them all rather than none
    wide = sample_supportive_grasps(mesh, dataclasses.replace(params, open_clearance_m=0.0))
    assert wide.details["sweep_clear"] == 0 and wide.found
    for g in unchecked.grasps:
        assert g.open_width_m is None
    for g in r.grasps:
        assert g.open_width_m == pytest.approx(min(g.width_m + 2 * params.open_clearance_m, params.max_open_width_m))
        assert np.min(g.contacts_world[:, 0]) > 0.55 - 0.03 - 1e-6  # on the box, not on the bar
