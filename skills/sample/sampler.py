"""Supportive grasp sampling (paper Sec. "Grasp Sampling of the Supportive Arm").

Render the deformed mesh from virtual cameras above the object, sample antipodal pairs on
the depth image, verify them on the mesh (contacts, friction cones, gripper width; optionally the
fingers' sweep from the opened gripper onto the contacts clear of other parts, a keep-out sphere around the
functional point and room for a 3-finger gripper's side fingers), rank
them by robust Ferrari-Canny epsilon, select greedily with a minimal horizontal separation
and double them by a 180 deg turn about the approach axis.
"""

from __future__ import annotations

import hashlib
import math
import threading
import time
from collections import OrderedDict
from dataclasses import dataclass
from typing import Any

import numpy as np

from core.errors import InvalidInput
from skills.sample.antipodal import sample_image_pairs
from skills.sample.contacts import ContactPairs, close_on_mesh, in_friction_cones, side_finger_contacts, sweep_clear
from skills.sample.params import NO_SUPPORTIVE_GRASP, SampleParams, SampleResult, SupportiveGrasp
from skills.sample.quality import epsilon_of, wrench_generators
from skills.sample.raycast import MeshRaycaster
from skills.sample.render import render_depth, virtual_cameras

CLOSE_MARGIN_M = 0.01  # fingers start this far outside the widest opening [m]
MAX_SCORED_BATCHES = 4  # n_ranked-sized batches scored at most while min_count is not reached
MESH_CACHE_SIZE = 4  # meshes whose per-mesh work is kept (a retry samples the same mesh again)


def _mesh_arrays(mesh: Any) -> tuple[np.ndarray, np.ndarray]:
    try:
        vertices = np.asarray(mesh.vertices, dtype=float)
        faces = np.asarray(mesh.faces, dtype=int)
    except (AttributeError, TypeError, ValueError) as e:
        raise InvalidInput(f"expected a triangle mesh with vertices and faces, got {type(mesh).__name__}") from e
    if vertices.ndim != 2 or vertices.shape[1] != 3 or len(vertices) == 0 or faces.ndim != 2 \
            or faces.shape[1] != 3 or len(faces) == 0:
        raise InvalidInput(f"mesh must have (V, 3) vertices and (F, 3) faces, got {vertices.shape} and {faces.shape}")
    if not np.all(np.isfinite(vertices)):
        raise InvalidInput("mesh has non-finite vertices")
    if faces.min() < 0 or faces.max() >= len(vertices):
        raise InvalidInput("mesh faces index vertices that do not exist")
    return vertices, faces


def _centre_and_radius(mesh: Any, vertices: np.ndarray) -> tuple[np.ndarray, float]:
    """Torque origin (centre of mass if the mesh is a closed volume, else the surface centroid)
    and the torque scale rho (largest vertex distance from it) [m]."""
    com = None
    if bool(getattr(mesh, "is_volume", False)):
        com = np.asarray(mesh.center_mass, dtype=float)
    if com is None or not np.all(np.isfinite(com)):
        centroid = getattr(mesh, "centroid", None)
        com = np.asarray(centroid, float) if centroid is not None else vertices.mean(axis=0)
    rho = float(np.linalg.norm(vertices - com, axis=1).max())
    return com, max(rho, 1e-3)


@dataclass(frozen=True)
class MeshData:
    """Per-mesh work of the sampler, shared by every sampling of a mesh with the same content.

    Attributes:
        key: digest of the vertices and faces (the cache key).
        vertices: (V, 3) [m]. faces: (F, 3).
        caster: the mesh prepared for segment casts (BVH).
        com: (3,) torque origin of the quality metric [m]. rho: torque scale [m].
    """

    key: bytes
    vertices: np.ndarray
    faces: np.ndarray
    caster: MeshRaycaster
    com: np.ndarray
    rho: float


_mesh_cache: OrderedDict[bytes, MeshData] = OrderedDict()
_mesh_cache_lock = threading.Lock()


def mesh_data(mesh: Any) -> MeshData:
    """The per-mesh work for ``mesh`` (checked), from a small LRU cache keyed by the mesh content:
    a mesh with other vertices or faces (a new registration) gets its own entry.

    Raises:
        InvalidInput: the mesh is not a usable triangle mesh.
    """
    vertices, faces = _mesh_arrays(mesh)
    vertices, faces = vertices.copy(), faces.copy()  # the caller may change its mesh in place later
    vertices.setflags(write=False)
    faces.setflags(write=False)
    h = hashlib.blake2b(digest_size=16)
    for a in (vertices, faces):
        h.update(str(a.shape).encode())
        h.update(np.ascontiguousarray(a).tobytes())
    key = h.digest()
    with _mesh_cache_lock:
        found = _mesh_cache.get(key)
        if found is not None:
            _mesh_cache.move_to_end(key)
            return found
    com, rho = _centre_and_radius(mesh, vertices)
    data = MeshData(key, vertices, faces, MeshRaycaster(vertices, faces), com, rho)
    with _mesh_cache_lock:
        _mesh_cache[key] = data
        while len(_mesh_cache) > MESH_CACHE_SIZE:
            _mesh_cache.popitem(last=False)
    return data


def clear_mesh_cache() -> None:
    """Forget every cached mesh."""
    with _mesh_cache_lock:
        _mesh_cache.clear()


def _spread_order(xy: np.ndarray, separation_m: float, limit: int) -> tuple[np.ndarray, int]:
    """Scoring order (N,) of candidates given best first with their grasp centres ``xy`` (N, 2),
    and the size of its first round.

    Rounds of greedy picks at least ``separation_m`` apart (horizontally), each round in the
    given order: the first round holds the best candidate of every neighbourhood, the next one
    the runners-up; after ``limit`` picks the rest follow in the given order. The quality is
    computed in this order, so the first batch holds candidates the separated selection can all
    take."""
    n = len(xy)
    if n == 0 or separation_m <= 0.0:
        return np.arange(n), n
    close = np.sum((xy[:, None, :] - xy[None, :, :]) ** 2, axis=2) < separation_m ** 2  # (N, N)
    out: list[int] = []
    first_round = 0
    left = np.ones(n, dtype=bool)
    limit = min(n, limit)
    while len(out) < limit:  # one round
        free = left.copy()
        while len(out) < limit:
            i = int(np.argmax(free))
            if not free[i]:
                break
            out.append(i)
            left[i] = False
            free &= ~close[i]
        first_round = first_round or len(out)
    return np.concatenate([np.asarray(out, dtype=int), np.flatnonzero(left)]), first_round


def _candidates(vertices: np.ndarray, faces: np.ndarray, caster: MeshRaycaster, params: SampleParams,
                rng: np.random.Generator) -> tuple[np.ndarray, np.ndarray, np.ndarray, dict[str, int]]:
    """Image pairs of every camera lifted to 3D: centres (N, 3), axes (N, 3), approaches (N, 3)."""
    cams = virtual_cameras(vertices, params.n_cameras, params.camera_distance_m, params.tilt_deg,
                           params.image_size_px)
    centres, axes, approaches = [], [], []
    details = {"edge_pixels": 0, "image_pairs": 0}
    for cam in cams:
        render = render_depth(vertices, faces, cam)
        per_camera = max(1, params.max_pairs // len(cams))  # max_pairs is the total over cameras
        pairs = sample_image_pairs(render, params.mu, params.width_min_m, params.width_max_m,
                                   params.min_grasp_depth_m, params.max_grasp_depth_m, per_camera, rng)
        details["edge_pixels"] += pairs.n_edges
        details["image_pairs"] += pairs.n_valid
        if len(pairs.depth_m) == 0:
            continue
        mid = 0.5 * (pairs.uv_a + pairs.uv_b)
        c_cam = cam.backproject(mid, pairs.depth_m)
        d = pairs.uv_b - pairs.uv_a
        a_cam = np.stack([d[:, 0] / cam.fx, d[:, 1] / cam.fy, np.zeros(len(d))], axis=1)
        a_cam /= np.linalg.norm(a_cam, axis=1, keepdims=True)
        R, t = cam.T_world_camera[:3, :3], cam.T_world_camera[:3, 3]
        centres.append(c_cam @ R.T + t)
        axes.append(a_cam @ R.T)
        approaches.append(np.repeat(R[:, 2][None], len(d), axis=0))
    if not centres:
        empty = np.zeros((0, 3))
        return empty, empty, empty, details
    return np.vstack(centres), np.vstack(axes), np.vstack(approaches), details


def _take(pairs: ContactPairs, index: np.ndarray) -> ContactPairs:
    """The contact pairs at ``index``."""
    return ContactPairs(*(np.asarray(getattr(pairs, f))[index] for f in ContactPairs.__dataclass_fields__))


def _rotate_about(axes: np.ndarray, about: np.ndarray, angles: np.ndarray) -> np.ndarray:
    """Rodrigues rotation of unit vectors ``axes`` (N, 3) about unit ``about`` (N, 3) by ``angles`` (N,)."""
    c, s = np.cos(angles)[:, None], np.sin(angles)[:, None]
    k = about
    return axes * c + np.cross(k, axes) * s + k * np.einsum("ij,ij->i", k, axes)[:, None] * (1 - c)


def _robust_quality(caster: MeshRaycaster, nominal: ContactPairs, centres: np.ndarray, axes: np.ndarray,
                    approaches: np.ndarray, com: np.ndarray, rho: float, params: SampleParams,
                    rng: np.random.Generator) -> np.ndarray:
    """Robust epsilon (N,): mean Ferrari-Canny epsilon over the nominal grasp and
    ``n_perturb`` copies with the centre and the closing axis perturbed."""
    n = len(centres)
    half = 0.5 * params.width_max_m + CLOSE_MARGIN_M
    sets = [nominal]
    for _ in range(params.n_perturb):
        dc = rng.normal(0.0, params.perturb_pos_m, (n, 3))
        ang = rng.normal(0.0, math.radians(params.perturb_angle_deg), n)
        sets.append(close_on_mesh(caster, centres + dc, _rotate_about(axes, approaches, ang), half))
    eps = np.zeros((len(sets), n))
    for k, cp in enumerate(sets):
        good = np.nonzero(cp.ok)[0]
        if len(good) == 0:
            continue
        pts = np.stack([cp.p_a[good], cp.p_b[good]], axis=1)  # (G, 2, 3)
        n_in = -np.stack([cp.n_a[good], cp.n_b[good]], axis=1)
        W = wrench_generators(pts, n_in, com, rho, params.mu, params.torsion_radius_m, params.cone_edges)
        eps[k, good] = [epsilon_of(w) for w in W]
    return eps.mean(axis=0)


def _select(centres: np.ndarray, quality: np.ndarray, params: SampleParams) -> list[int]:
    """Greedy best-first selection with a horizontal (world xy) separation; takes grasps while
    their quality passes the threshold, but at least ``min_count`` (when that many exist)."""
    chosen: list[int] = []
    for i in np.argsort(-quality, kind="stable"):
        if len(chosen) >= params.max_count:
            break
        if len(chosen) >= params.min_count and quality[i] < params.quality_threshold:
            break
        if quality[i] <= 0.0:
            break  # sorted: the rest are not force closure either
        if chosen:
            d = np.linalg.norm(centres[chosen, :2] - centres[i, :2], axis=1)
            if d.min() < params.separation_m:
                continue
        chosen.append(int(i))
    return chosen


def grasp_pose(centre: np.ndarray, closing_axis: np.ndarray, approach: np.ndarray) -> np.ndarray:
    """``T_world_grasp`` (4, 4) of ``left_ee``: z = approach, x = closing axis (made orthogonal), origin
    at the centre."""
    z = approach / np.linalg.norm(approach)
    x = closing_axis - np.dot(closing_axis, z) * z
    x /= np.linalg.norm(x)
    T = np.eye(4)
    T[:3, 0], T[:3, 1], T[:3, 2], T[:3, 3] = x, np.cross(z, x), z, centre
    return T


def _make_grasp(T_world_grasp: np.ndarray, params: SampleParams, width: float, quality: float,
                contacts: np.ndarray, normals: np.ndarray, flipped: bool) -> SupportiveGrasp:
    T_grasp_pregrasp = np.eye(4)
    T_grasp_pregrasp[2, 3] = -params.pregrasp_offset_m
    open_width = float(params.open_width(np.array(width))) if params.open_clearance_m > 0.0 else None
    return SupportiveGrasp(T_world_grasp, T_world_grasp @ T_grasp_pregrasp, width, quality, contacts, normals,
                           flipped, open_width)


def sample_supportive_grasps(mesh: Any, params: SampleParams | None = None,
                             rng: np.random.Generator | None = None,
                             keep_out_world: np.ndarray | None = None) -> SampleResult:
    """Sample supportive grasps for the left gripper on a mesh lying in the world.

    Args:
        mesh: the deformed (registered) object mesh in the world frame (``trimesh.Trimesh`` or
            anything with ``vertices`` (V, 3) [m] and ``faces`` (F, 3)); any triangle soup.
        params: sampler settings (gripper width range, friction, counts...).
        rng: random generator; default ``numpy.random.default_rng(params.seed)``.
        keep_out_world: (3,) a point grasps keep ``params.keep_out_radius_m`` away from (the functional
            point) [m]; None: none.

    Returns:
        SampleResult with the grasps best first, each followed by its 180 deg copy; found=False
        and reason ``no_supportive_grasp: ...`` when no antipodal grasp exists.

    Raises:
        InvalidInput: the mesh is not a usable triangle mesh.
    """
    t0 = time.perf_counter()
    params = params or SampleParams()
    rng = rng if rng is not None else np.random.default_rng(params.seed)
    data = mesh_data(mesh)
    vertices, faces, caster = data.vertices, data.faces, data.caster
    centres, axes, approaches, details = _candidates(vertices, faces, caster, params, rng)

    def fail(why: str, n_cand: int = 0) -> SampleResult:
        return SampleResult(False, (), f"{NO_SUPPORTIVE_GRASP}: {why}", time.perf_counter() - t0, n_cand, details)

    if len(centres) == 0:
        return fail("no antipodal edge pairs in the rendered depth image")
    half = 0.5 * params.width_max_m + CLOSE_MARGIN_M
    contacts = close_on_mesh(caster, centres, axes, half)
    ok, margin = in_friction_cones(contacts, axes, params.mu)
    ok &= (contacts.width_m >= params.width_min_m) & (contacts.width_m <= params.width_max_m)
    if params.support_z_m is not None:  # finger tips stay above the table
        tips_z = contacts.centre[:, 2] + params.finger_reach_m * approaches[:, 2]
        ok &= tips_z >= params.support_z_m + params.support_clearance_m
    keep_out = keep_out_world is not None and params.keep_out_radius_m > 0.0
    if keep_out:
        point = np.asarray(keep_out_world, dtype=float).reshape(3)
        if not np.all(np.isfinite(point)):
            raise InvalidInput(f"keep_out_world must be a finite point, got {keep_out_world!r}")
        ok &= np.linalg.norm(contacts.centre - point, axis=1) >= params.keep_out_radius_m
    if params.sweep:  # no handle or spout between an open finger and its contact
        at = np.nonzero(ok)[0]
        sub = _take(contacts, at)
        start = 0.5 * params.open_width(sub.width_m) + params.finger_thickness_m
        clear = np.zeros_like(ok)
        clear[at] = sweep_clear(caster, sub, axes[at], approaches[at], start, params.sweep_depths_m,
                                params.sweep_lateral_m, params.sweep_tolerance_m)
        details["antipodal_before_sweep"] = int(ok.sum())
        details["sweep_clear"] = int(clear.sum())
        if clear.any():  # else every closing meets another part first: those stay (the registered model is
            ok = clear   # not the object, and a miss is detected and retried)
    details["antipodal_before_side_fingers"] = int(ok.sum())
    if params.side_finger_offset_m > 0.0:  # fingers B and C on the surface, in the grasp and in its copy
        both = ok.copy()
        for side in (1.0, -1.0):
            both &= side_finger_contacts(caster, contacts, axes, approaches, half, params.side_finger_offset_m,
                                         side).hit.all(axis=1)
        details["side_fingers_on"] = int(both.sum())
        if both.any():  # else the object has no room for them (a narrow part): grasps by A and one of them
            ok = both
    idx = np.nonzero(ok)[0]
    details["mesh_antipodal"] = len(idx)
    if len(idx) == 0:
        where = " outside the keep-out sphere" if keep_out else ""
        return fail(f"no image pair is antipodal on the mesh within the gripper width{where}")
    # rank by force-closure margin, spread out (the best of every neighbourhood first), score
    # n_ranked at a time by robust epsilon; further batches only while fewer than min_count
    # separated grasps are found, up to one batch past the neighbourhoods' best (the runners-up
    # of a region too small for min_count separated grasps cannot add many)
    order = idx[np.argsort(-margin[idx], kind="stable")]
    spread, n_first = _spread_order(contacts.centre[order, :2], params.separation_m,
                                    (MAX_SCORED_BATCHES + 1) * params.n_ranked)
    order = order[spread]
    com, rho = data.com, data.rho
    scored = np.zeros(0, dtype=int)
    quality = np.zeros(0)
    chosen: list[int] = []
    for start in range(0, len(order), params.n_ranked):
        batch = order[start:start + params.n_ranked]
        sub = _take(contacts, batch)
        q_b = _robust_quality(caster, sub, sub.centre, axes[batch], approaches[batch], com, rho, params, rng)
        scored, quality = np.concatenate([scored, batch]), np.concatenate([quality, q_b])
        chosen = _select(contacts.centre[scored], quality, params)
        if len(chosen) >= params.min_count or len(scored) >= n_first + params.n_ranked \
                or start >= MAX_SCORED_BATCHES * params.n_ranked:
            break
    details["scored"] = len(scored)
    details["force_closure"] = int((quality > 0.0).sum())
    if not chosen:
        return fail("no candidate is force closure on the mesh", len(idx))
    sub = _take(contacts, scored)
    c_idx, a_idx, z_idx = sub.centre, axes[scored], approaches[scored]
    grasps: list[SupportiveGrasp] = []
    flip = np.diag([-1.0, -1.0, 1.0, 1.0])  # 180 deg about the approach (z) axis
    for i in chosen:
        T = grasp_pose(c_idx[i], a_idx[i], z_idx[i])
        pts = np.stack([sub.p_a[i], sub.p_b[i]])
        nrm = np.stack([sub.n_a[i], sub.n_b[i]])
        w, q = float(sub.width_m[i]), float(quality[i])
        grasps.append(_make_grasp(T, params, w, q, pts, nrm, False))
        grasps.append(_make_grasp(T @ flip, params, w, q, pts[::-1].copy(), nrm[::-1].copy(), True))
    return SampleResult(True, tuple(grasps), "", time.perf_counter() - t0, len(idx), details)
