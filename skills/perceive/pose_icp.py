"""Object pose from a segmented cloud: principal axes, many initial orientations, ICP, best score."""

from __future__ import annotations

import itertools
from dataclasses import replace

import numpy as np
from scipy.spatial.transform import Rotation

from skills.perceive.icp import IcpFit, ModelPoints, icp, scaled_model, score_fit
from skills.perceive.params import PerceiveParams


def cube_rotations() -> list[np.ndarray]:
    """The 24 proper rotations that map the coordinate axes onto signed coordinate axes."""
    out = []
    for perm in itertools.permutations(range(3)):
        for signs in itertools.product((1.0, -1.0), repeat=3):
            P = np.zeros((3, 3))
            for col, (row, s) in enumerate(zip(perm, signs, strict=True)):
                P[row, col] = s
            if np.linalg.det(P) > 0:
                out.append(P)
    return out


def initial_orientations(points: np.ndarray, lying_max_tilt_deg: float | None,
                         long_axis_steps_deg: tuple[float, ...] = (0.0, 45.0)) -> list[np.ndarray]:
    """Candidate R_world_object (3, 3): the object axes on the cloud's signed principal axes.

    Every one of the 24 axis assignments, each also turned about the longest principal axis by
    ``long_axis_steps_deg``; with ``lying_max_tilt_deg`` only those whose object z axis lies
    within that angle of the horizontal (the object lies on its side).
    """
    centred = points - points.mean(axis=0)
    _, vecs = np.linalg.eigh(centred.T @ centred)
    E = vecs[:, ::-1].copy()  # columns: principal axes, largest variance first
    if np.linalg.det(E) < 0:
        E[:, 2] = -E[:, 2]
    candidates = []
    for step in long_axis_steps_deg:
        R_turn = Rotation.from_rotvec(np.radians(step) * E[:, 0]).as_matrix()
        for P in cube_rotations():
            R = R_turn @ E @ P
            if lying_max_tilt_deg is not None:
                elevation = np.degrees(np.arcsin(min(1.0, abs(float(R[2, 2])))))
                if elevation > lying_max_tilt_deg:
                    continue
            candidates.append(R)
    return candidates


def initial_translation(R_world_object: np.ndarray, points: np.ndarray, model: ModelPoints,
                        viewpoint_world: np.ndarray, table_plane: np.ndarray | None) -> np.ndarray:
    """A translation (3,) that rests the rotated model on the table and aligns its front with the cloud's.

    The model centroid goes to the cloud centroid; then the model is moved along the table
    normal so its lowest point touches the plane, and along the horizontal viewing direction so
    its nearest point to the camera meets the cloud's nearest point (the cloud is the front).
    """
    rotated = model.points @ R_world_object.T
    t = points.mean(axis=0) - rotated.mean(axis=0)
    if table_plane is not None and np.all(np.isfinite(table_plane)):
        n = table_plane[:3]
        t = t - (float(np.min((rotated + t) @ n)) + table_plane[3]) * n
    else:
        n = np.array([0.0, 0.0, 1.0])
    view = points.mean(axis=0) - viewpoint_world
    view = view - float(view @ n) * n
    norm = float(np.linalg.norm(view))
    if norm > 1e-6:
        view /= norm
        t = t + (float(np.min(points @ view)) - float(np.min((rotated + t) @ view))) * view
    return t


def candidate_scale(R_world_object: np.ndarray, points: np.ndarray, model_extents: np.ndarray,
                    params: PerceiveParams) -> np.ndarray:
    """Per-axis model scale (3,) for one orientation: the cloud's extent along each object axis
    over the model's. From above, an object lying on the table shows 80-100 % of its extent
    along every axis, so this is a slight underestimate that the registration corrects. Extents
    are taken between the 0.5 and 99.5 percentiles (edge outliers); clipped to
    ``model_scale_min..model_scale_max``; ones when ``params.scale_model`` is off.
    """
    if not params.scale_model:
        return np.ones(3)
    along = (points - points.mean(axis=0)) @ R_world_object  # coordinates along the object axes
    extents = np.percentile(along, 99.5, axis=0) - np.percentile(along, 0.5, axis=0)
    return np.clip(extents / np.maximum(model_extents, 1e-6), params.model_scale_min, params.model_scale_max)


def _fit(points: np.ndarray, model: ModelPoints, T: np.ndarray, scale: np.ndarray, correspondence_m: float,
         iterations: int, inlier_m: float, depth: np.ndarray, K: np.ndarray, T_world_camera: np.ndarray,
         params: PerceiveParams, table_plane: np.ndarray | None) -> IcpFit:
    stretched = scaled_model(model, scale)
    T = icp(points, stretched, T, correspondence_m, iterations)
    fit = score_fit(points, stretched, T, inlier_m, depth, K, T_world_camera, params.free_space_margin_m,
                    table_plane)
    return replace(fit, scale=np.asarray(scale, dtype=float))


def estimate_pose(points: np.ndarray, model: ModelPoints, viewpoint_world: np.ndarray,
                  table_plane: np.ndarray | None, depth: np.ndarray, K: np.ndarray,
                  T_world_camera: np.ndarray, params: PerceiveParams,
                  rng: np.random.Generator) -> tuple[list[IcpFit], int]:
    """Distinct refined ICP solutions, best score first, and how many orientations were tried.

    Each orientation gets its own per-axis model scale (:func:`candidate_scale`); the best few
    coarse solutions are refined: ICP, the scale re-estimated in the fitted orientation, ICP again,
    and ICP at the canonical size (an instance of the canonical's size should not be stretched);
    the best-scoring of the three stays (score less a tenth of RMSE / inlier distance: on a tie of
    fitness, the tighter fit).

    Args:
        points: (N, 3) the object's (downsampled) points in the world [m].
        model: the canonical model sampled in its object frame (unscaled).
        viewpoint_world: (3,) camera centre [m]; table_plane: (4,) or None.
        depth, K, T_world_camera: the capture, for the free-space test of each solution.
        params: ICP settings; rng: for the coarse subsample.
    """
    coarse = points
    if len(points) > params.coarse_points:
        coarse = points[rng.choice(len(points), params.coarse_points, replace=False)]
    model_extents = np.ptp(model.points, axis=0)
    fits = []
    orientations = initial_orientations(points, params.lying_max_tilt_deg)
    for R in orientations:
        scale = candidate_scale(R, points, model_extents, params)
        T = np.eye(4)
        T[:3, :3] = R
        T[:3, 3] = initial_translation(R, points, scaled_model(model, scale), viewpoint_world, table_plane)
        fits.append(_fit(coarse, model, T, scale, params.coarse_correspondence_m, params.coarse_iterations,
                         params.inlier_m * 1.5, depth, K, T_world_camera, params, table_plane))
    fits.sort(key=lambda f: f.score, reverse=True)
    refined = []
    for fit in fits[: params.fine_candidates]:
        first = _fit(points, model, fit.T_world_object, fit.scale, params.fine_correspondence_m,
                     params.fine_iterations, params.inlier_m, depth, K, T_world_camera, params, table_plane)
        scale = candidate_scale(first.T_world_object[:3, :3], points, model_extents, params)
        second = _fit(points, model, first.T_world_object, scale, params.fine_correspondence_m,
                      params.fine_iterations, params.inlier_m, depth, K, T_world_camera, params, table_plane)
        unit = _fit(points, model, first.T_world_object, np.ones(3), params.fine_correspondence_m,
                    params.fine_iterations, params.inlier_m, depth, K, T_world_camera, params, table_plane)
        refined.append(max(first, second, unit, key=lambda f: f.score - 0.1 * f.rmse_m / params.inlier_m))
    refined.sort(key=lambda f: f.score, reverse=True)
    distinct: list[IcpFit] = []
    for fit in refined:
        if all(not _same_pose(fit.T_world_object, d.T_world_object) for d in distinct):
            distinct.append(fit)
    return distinct, len(orientations)


def _same_pose(T_a: np.ndarray, T_b: np.ndarray, max_deg: float = 20.0, max_m: float = 0.02) -> bool:
    d = np.linalg.inv(T_a) @ T_b
    angle = float(np.degrees(np.arccos(np.clip((np.trace(d[:3, :3]) - 1.0) / 2.0, -1.0, 1.0))))
    return angle < max_deg and float(np.linalg.norm(T_a[:3, 3] - T_b[:3, 3])) < max_m
