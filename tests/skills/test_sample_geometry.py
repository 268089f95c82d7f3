"""Building blocks of the sampler: z-buffer rasteriser, segment casts, Ferrari-Canny epsilon."""

from __future__ import annotations

import math

import numpy as np
import trimesh
from hypothesis import given, settings
from hypothesis import strategies as st

from skills.sample.quality import ferrari_canny_l1
from skills.sample.raycast import MeshRaycaster
from skills.sample.render import render_depth, virtual_cameras


def test_rasterised_box_top_has_the_analytic_depth_and_area():
    box = trimesh.creation.box(extents=[0.1, 0.06, 0.04])
    box.apply_translation([0.5, 0.0, 0.77])
    cam = virtual_cameras(box.vertices, 1, 0.5, 25.0, 160)[0]
    r = render_depth(box.vertices, box.faces, cam)
    top_depth = cam.T_world_camera[2, 3] - 0.79  # camera looks straight down
    assert np.allclose(r.depth[r.mask], top_depth, atol=1e-9)  # only the top face is visible
    pixel_m = top_depth / cam.fx
    area = r.mask.sum() * pixel_m ** 2
    assert abs(area - 0.1 * 0.06) / 0.006 < 0.05
    assert set(np.unique(r.face_id[r.mask])) <= set(np.nonzero(box.face_normals[:, 2] > 0.99)[0])


def test_rasterised_sphere_depth_matches_the_analytic_surface():
    s = trimesh.creation.icosphere(subdivisions=4, radius=0.05)
    s.apply_translation([0.6, 0.1, 0.8])
    cam = virtual_cameras(s.vertices, 1, 0.5, 25.0, 160)[0]
    r = render_depth(s.vertices, s.faces, cam)
    rows, cols = np.nonzero(r.mask)
    p_cam = cam.backproject(np.stack([cols, rows], axis=1).astype(float), r.depth[rows, cols])
    p = p_cam @ cam.T_world_camera[:3, :3].T + cam.T_world_camera[:3, 3]
    dist = np.abs(np.linalg.norm(p - [0.6, 0.1, 0.8], axis=1) - 0.05)
    assert np.percentile(dist, 99) < 0.001  # facet error of the icosphere is ~0.1 mm


@settings(max_examples=40, deadline=None)
@given(x=st.floats(-0.04, 0.04), y=st.floats(-0.02, 0.02), start=st.floats(0.06, 0.2))
def test_segment_cast_hits_a_box_face_at_the_analytic_distance(x, y, start):
    box = trimesh.creation.box(extents=[0.1, 0.05, 0.08])
    caster = MeshRaycaster(box.vertices, box.faces)
    o = np.array([[x, y, start]])
    hits = caster.cast(o, np.array([[0.0, 0.0, -1.0]]), 1.0)
    assert hits.hit[0]
    assert math.isclose(hits.t[0], start - 0.04, abs_tol=1e-9)
    assert abs(abs(caster.normals[hits.face[0]][2]) - 1.0) < 1e-9
    miss = caster.cast(o, np.array([[0.0, 0.0, 1.0]]), 1.0)  # pointing away
    assert not miss.hit[0] and math.isinf(miss.t[0])
    short = caster.cast(o, np.array([[0.0, 0.0, -1.0]]), 0.5 * (start - 0.04))  # segment too short
    assert not short.hit[0]


def test_epsilon_is_positive_for_antipodal_contacts_and_grows_with_friction():
    p = np.array([[-0.03, 0.0, 0.0], [0.03, 0.0, 0.0]])
    n_in = np.array([[1.0, 0.0, 0.0], [-1.0, 0.0, 0.0]])
    com, rho = np.zeros(3), 0.05
    eps = [ferrari_canny_l1(p, n_in, com, rho, mu) for mu in (0.2, 0.4, 0.6, 0.8)]
    assert eps[0] > 0 and all(b > a for a, b in zip(eps, eps[1:], strict=False))


def test_epsilon_is_zero_without_force_closure():
    p = np.array([[-0.03, 0.0, 0.0], [0.03, 0.0, 0.0]])
    same_way = np.array([[1.0, 0.0, 0.0], [1.0, 0.0, 0.0]])  # both push +x: cannot resist +x
    assert ferrari_canny_l1(p, same_way, np.zeros(3), 0.05, 0.5) == 0.0
    tilted = np.array([[math.cos(1.0), math.sin(1.0), 0.0], [-math.cos(1.0), math.sin(1.0), 0.0]])
    assert ferrari_canny_l1(p, tilted, np.zeros(3), 0.05, 0.5) == 0.0  # normals outside atan(0.5)


def _first_hits_brute_force(v: np.ndarray, f: np.ndarray, o: np.ndarray, d: np.ndarray, max_t: float):
    """Reference: Moller-Trumbore of every ray against every triangle in float64 (R, F)."""
    v0, e1, e2 = v[f[:, 0]], v[f[:, 1]] - v[f[:, 0]], v[f[:, 2]] - v[f[:, 0]]
    p = np.cross(d[:, None], e2[None])
    det = np.einsum("fk,rfk->rf", e1, p)
    inv = 1.0 / np.where(np.abs(det) > 1e-14, det, np.nan)
    tv = o[:, None] - v0[None]
    u = np.einsum("rfk,rfk->rf", tv, p) * inv
    q = np.cross(tv, e1[None])
    w = np.einsum("rk,rfk->rf", d, q) * inv
    t = np.einsum("fk,rfk->rf", e2, q) * inv
    t = np.where((u >= 0) & (w >= 0) & (u + w <= 1) & (t >= 0) & (t <= max_t), t, np.inf)
    return t.min(axis=1), t.argmin(axis=1)


def test_segment_casts_match_a_brute_force_reference_on_a_mesh_away_from_the_origin():
    s = trimesh.creation.icosphere(subdivisions=2, radius=0.06)
    s.apply_translation([0.55, 0.1, 0.80])  # world coordinates of an object on the table (float32 in the BVH)
    v, f = np.asarray(s.vertices), np.asarray(s.faces)
    rng = np.random.default_rng(0)
    o = np.array([0.55, 0.1, 0.80]) + rng.uniform(-0.1, 0.1, (400, 3))
    d = rng.normal(size=(400, 3))
    d /= np.linalg.norm(d, axis=1, keepdims=True)
    hits = MeshRaycaster(v, f).cast(o, d, 0.12)
    t_ref, face_ref = _first_hits_brute_force(v, f, o, d, 0.12)
    assert 50 < hits.hit.sum() < 400  # some rays hit, some miss or stop short
    np.testing.assert_array_equal(hits.hit, np.isfinite(t_ref))
    np.testing.assert_allclose(hits.t[hits.hit], t_ref[hits.hit], atol=1e-9)
    same_face = hits.face[hits.hit] == face_ref[hits.hit]
    assert same_face.mean() > 0.99  # a ray through an edge may name either neighbour (same distance)
    np.testing.assert_allclose(hits.points[hits.hit], o[hits.hit] + d[hits.hit] * t_ref[hits.hit, None], atol=1e-9)
