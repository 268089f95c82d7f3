"""Scaled rigid registration (the fallback method): a rigid pose and three per-axis scale factors.

The canonical model ``p`` (object frame) is warped as ``x = R (s * p) + t``; ``R, t, s`` minimise a
robust (Huber) closest-point loss in both directions - observed points to the model surface
(point-to-plane plus a little point-to-point) and camera-facing model points to the cloud - plus,
when the table plane is known, contact of the model's lowest points with the table, and a weak
prior toward unit scale. Correspondences are updated in an outer loop (as in ICP); each inner
problem takes a few robust Gauss-Newton (IRLS) steps over ``(rotation, t, log s)``
(:mod:`skills.register.gauss_newton`).
"""

from __future__ import annotations

import time
from collections.abc import Sequence
from dataclasses import replace
from typing import Any

import numpy as np
from scipy.spatial import cKDTree

from core.errors import InvalidInput
from skills.perceive.icp import sample_model
from skills.perceive.types import ObjectObservation
from skills.register.gauss_newton import Terms, gauss_newton_step, pose_of
from skills.register.metrics import surface_distances
from skills.register.params import ScaledRigidParams
from skills.register.types import Registration


def scaled_rigid_warp(T_world_object: np.ndarray, scale: np.ndarray) -> Any:
    """The warp ``p -> R (scale * p) + t`` of (N, 3) object-frame points to the world."""
    R = np.array(T_world_object[:3, :3])
    t = np.array(T_world_object[:3, 3])
    s = np.array(scale, dtype=float)

    def warp(points_object: np.ndarray) -> np.ndarray:
        p = np.asarray(points_object, dtype=float)
        return (p.reshape(-1, 3) * s) @ R.T + t if p.ndim == 2 else (p * s) @ R.T + t

    return warp


def _check_inputs(points_world: np.ndarray, T_world_object_init: np.ndarray, T_object_palm: np.ndarray,
                  functional_point_object: np.ndarray) -> None:
    if points_world.ndim != 2 or points_world.shape[1] != 3 or len(points_world) < 10:
        raise InvalidInput(f"points_world must be (N >= 10, 3), got shape {points_world.shape}")
    for name, T in (("T_world_object_init", T_world_object_init), ("T_object_palm", T_object_palm)):
        if T.shape != (4, 4) or not np.all(np.isfinite(T)):
            raise InvalidInput(f"{name} must be a finite (4, 4) pose")
    if functional_point_object.shape != (3,) or not np.all(np.isfinite(functional_point_object)):
        raise InvalidInput("functional_point_object must be three finite numbers")
    if not np.all(np.isfinite(points_world)):
        raise InvalidInput("points_world has non-finite values")


def register_scaled_rigid(points_world: np.ndarray, T_world_object_init: np.ndarray, canonical_mesh: Any,
                          T_object_palm: np.ndarray, functional_point_object: np.ndarray,
                          params: ScaledRigidParams, viewpoint_world: np.ndarray | None = None,
                          table_plane: np.ndarray | None = None, scale_init: np.ndarray | None = None,
                          ) -> Registration:
    """Fit pose and per-axis scale of the canonical model to an observed cloud.

    Args:
        points_world: (N, 3) the segmented object points in the world [m].
        T_world_object_init: (4, 4) initial object pose (from perception).
        canonical_mesh: trimesh.Trimesh, the category's canonical model in its object frame [m].
        T_object_palm: (4, 4) the canonical functional grasp (right palm centre) in the object frame.
        functional_point_object: (3,) the canonical functional point, object frame [m].
        params: see :class:`ScaledRigidParams`.
        viewpoint_world: (3,) camera centre; enables the model-to-cloud term on camera-facing points.
        table_plane: (4,) ``n . x + d = 0`` with n up; enables the table contact term.
        scale_init: (3,) initial per-axis scale (e.g. ``ObjectObservation.model_scale``); ones if None.

    Returns:
        A Registration (its functional palm pose keeps the canonical palm-to-point offset rigidly: the
        hand is not scaled); ``found=False`` with cause ``registration_diverged`` on a poor fit
        (residual or score past their thresholds, or a scale factor at its bound).
    """
    t_start = time.perf_counter()
    points_world = np.asarray(points_world, dtype=float)
    T_init = np.asarray(T_world_object_init, dtype=float)
    T_object_palm = np.asarray(T_object_palm, dtype=float)
    functional_point_object = np.asarray(functional_point_object, dtype=float).reshape(-1)
    _check_inputs(points_world, T_init, T_object_palm, functional_point_object)
    rng = np.random.default_rng(params.seed)
    cloud = points_world
    if len(cloud) > params.max_cloud_points:
        cloud = cloud[rng.choice(len(cloud), params.max_cloud_points, replace=False)]
    cloud_tree = cKDTree(cloud)
    model = sample_model(canonical_mesh, params.model_points, seed=params.seed)
    P, N = model.points, model.normals
    use_plane = table_plane is not None and bool(np.all(np.isfinite(table_plane)))
    plane = np.asarray(table_plane, dtype=float) if use_plane else np.zeros(4)

    # Points near the functional point weigh more: the functional grasp needs the fit there.
    d_f = np.linalg.norm(P - functional_point_object, axis=1)
    w_point = 1.0 + params.functional_weight * np.exp(-0.5 * (d_f / params.functional_sigma_m) ** 2)
    R0 = T_init[:3, :3]
    log_lo, log_hi = np.log(params.scale_min), np.log(params.scale_max)
    s_init = np.ones(3) if scale_init is None else np.asarray(scale_init, dtype=float).reshape(3)
    if not np.all(np.isfinite(s_init)) or np.any(s_init <= 0):
        raise InvalidInput(f"scale_init must be three positive numbers, got {s_init}")
    s_init = np.clip(s_init, params.scale_min * 1.05, params.scale_max / 1.05)
    x = np.concatenate([np.zeros(3), T_init[:3, 3], np.log(s_init)])
    n_outer = params.outer_iterations
    for it in range(n_outer):
        R, t, s = pose_of(x, R0)
        X = (P * s) @ R.T + t
        Nw = (N / s) @ R.T
        Nw /= np.linalg.norm(Nw, axis=1, keepdims=True)
        corr_m = params.max_correspondence_m * (0.4 ** (it / max(1, n_outer - 1)))
        d_c2m, j_c2m = cKDTree(X).query(cloud, k=1)
        keep = d_c2m < corr_m
        q_c2m, j_c2m = cloud[keep], j_c2m[keep]
        if len(q_c2m) < 10:
            break
        if viewpoint_world is not None and params.model_to_cloud_weight > 0:
            facing = np.flatnonzero(np.einsum("ij,ij->i", np.asarray(viewpoint_world) - X, Nw) > 0.0)
            d_m2c, i_m2c = cloud_tree.query(X[facing], k=1)
            ok = d_m2c < corr_m
            j_m2c, q_m2c = facing[ok], cloud[i_m2c[ok]]
        else:
            j_m2c, q_m2c = np.zeros(0, dtype=np.int64), np.zeros((0, 3))
        j_low = (np.argsort(X @ plane[:3])[: params.support_points] if use_plane
                 else np.zeros(0, dtype=np.int64))
        n_c = len(q_c2m)
        w_pp = params.point_to_point_weight
        w_m2c = params.model_to_cloud_weight * np.sqrt(n_c / max(1, len(j_m2c)))
        w_sup = params.support_weight * np.sqrt(0.1 * n_c / max(1, len(j_low)))
        w_prior = params.scale_prior_weight * np.sqrt(n_c)

        terms = Terms(R0=R0, P=P, N=N, plane=plane, q_c2m=q_c2m, j_c2m=j_c2m, j_m2c=j_m2c, q_m2c=q_m2c,
                      j_low=j_low, w_pp=w_pp, w_m2c=w_m2c, w_sup=w_sup, w_prior=w_prior, w_point=w_point)
        x_before = x
        for _ in range(params.inner_evaluations):
            x = gauss_newton_step(x, terms, params.robust_scale_m, (log_lo, log_hi))
        step = np.abs(x - x_before)
        if it > 3 and step[:3].max() < 1e-5 and step[3:6].max() < 1e-6 and step[6:].max() < 1e-5:
            break

    R, t, s = pose_of(x, R0)
    T_world_object = np.eye(4)
    T_world_object[:3, :3] = R
    T_world_object[:3, 3] = t
    warp = scaled_rigid_warp(T_world_object, s)
    deformed = canonical_mesh.copy()
    deformed.vertices = warp(np.asarray(canonical_mesh.vertices, dtype=float))
    # the hand does not deform with the object: the palm keeps its canonical offset (object axes) from
    # the functional point, and the point itself goes through the warp (the index finds the trigger)
    T_world_palm = np.eye(4)
    T_world_palm[:3, :3] = R @ T_object_palm[:3, :3]
    T_world_palm[:3, 3] = warp(functional_point_object) + R @ (T_object_palm[:3, 3] - functional_point_object)
    d = surface_distances(deformed, points_world)
    score = float(np.mean(d < params.inlier_m))
    residual = float(np.sqrt(np.mean(np.minimum(d, params.max_correspondence_m) ** 2)))
    at_bound = bool(np.any(np.abs(np.log(s) - log_lo) < 0.01) or np.any(np.abs(np.log(s) - log_hi) < 0.01))
    problems = []
    if not np.all(np.isfinite(x)):
        problems.append("non-finite solution")
    if at_bound:
        problems.append(f"scale {np.round(s, 3).tolist()} at its bound [{params.scale_min}, {params.scale_max}]")
    if residual > params.max_residual_m:
        problems.append(f"residual {1000 * residual:.1f} mm > {1000 * params.max_residual_m:.1f} mm")
    if score < params.min_score:
        problems.append(f"inlier fraction {score:.2f} < {params.min_score}")
    summary = (f"scale {np.round(s, 3).tolist()}, inlier fraction {score:.2f}, residual "
               f"{1000 * residual:.1f} mm over {len(points_world)} points")
    return Registration(
        found=not problems, deformed_mesh=deformed, T_world_object=T_world_object, scale=s, warp=warp,
        functional_point_world=warp(functional_point_object), T_world_palm_functional=T_world_palm,
        latent=None, score=score, residual_m=residual,
        cause="registration_diverged" if problems else None,
        reason=("; ".join(problems) + f" ({summary})") if problems else summary,
        seconds={"mesh_registration": time.perf_counter() - t_start}, method="scaled_rigid")


def register_hypotheses(points_world: np.ndarray, hypotheses: Sequence[tuple[np.ndarray, np.ndarray]],
                        canonical_mesh: Any, T_object_palm: np.ndarray, functional_point_object: np.ndarray,
                        params: ScaledRigidParams, viewpoint_world: np.ndarray | None = None,
                        table_plane: np.ndarray | None = None, max_hypotheses: int = 3) -> Registration:
    """Register from each ``(T_world_object, scale)`` hypothesis; the best fit wins.

    The winner is the found fit with the lowest residual, else (all diverged) the diverged one with
    the lowest residual. ``seconds`` adds up every attempt. Arguments as in
    :func:`register_scaled_rigid`.
    """
    if not hypotheses:
        raise InvalidInput("register_hypotheses: need at least one (T_world_object, scale) hypothesis")
    t0 = time.perf_counter()
    results = [register_scaled_rigid(points_world, T, canonical_mesh, T_object_palm, functional_point_object,
                                     params, viewpoint_world, table_plane, scale_init=scale)
               for T, scale in list(hypotheses)[: max(1, int(max_hypotheses))]]
    found = [r for r in results if r.found]
    best = min(found or results, key=lambda r: r.residual_m)
    note = f"; best of {len(results)} pose hypotheses" if len(results) > 1 else ""
    return replace(best, reason=best.reason + note, seconds={"mesh_registration": time.perf_counter() - t0})


def register_observation(observation: ObjectObservation, canonical_mesh: Any, T_object_palm: np.ndarray,
                         functional_point_object: np.ndarray, params: ScaledRigidParams,
                         max_hypotheses: int = 3) -> Registration:
    """Scaled rigid registration of a perception result (its points, pose hypotheses, viewpoint, table).

    Raises:
        InvalidInput: the observation was not found (register only what was perceived).
    """
    if not observation.found:
        raise InvalidInput(f"register_observation: the observation was not found ({observation.cause})")
    hypotheses = observation.hypotheses or ((observation.T_world_object, observation.model_scale),)
    return register_hypotheses(observation.points_world, hypotheses, canonical_mesh, T_object_palm,
                               functional_point_object, params, observation.viewpoint_world,
                               observation.table_plane, max_hypotheses)
