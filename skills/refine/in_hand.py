"""In-hand pose refinement: ICP of the capture at the view pose against the registered mesh.

As in the paper, the gripper's points are removed by a cuboid around the end effector from
forward kinematics (no segmentation); points beyond the object's reach are dropped; the rest is
registered onto the (registered, object-frame) mesh by ICP from the expected pose and a few
perturbed starts. Solutions that turn or move the object implausibly far are rejected (the
paper reports 90-degree ICP flips here). An object held between the fingers slips mostly by
turning about the gripper's closing axis (gravity's torque about the contacts); starts turned about
that axis through the tool point, and a separate, wider bound for that turn, find it there.
"""

from __future__ import annotations

import time
from dataclasses import replace
from typing import Any

import numpy as np
from scipy.spatial.transform import Rotation

from core.errors import InvalidInput
from skills.perceive.cloud import depth_to_world
from skills.perceive.icp import IcpFit, icp, sample_model, score_fit
from skills.refine.params import InHandParams
from skills.refine.types import InHandResult


def crop_in_hand(points_world: np.ndarray, T_world_ee: np.ndarray, centre_world: np.ndarray, radius_m: float,
                 params: InHandParams) -> np.ndarray:
    """(N,) bool: points outside the gripper cuboid (``left_ee`` frame) and within ``radius_m`` of the centre."""
    T_ee_world = np.linalg.inv(T_world_ee)
    p_ee = points_world @ T_ee_world[:3, :3].T + T_ee_world[:3, 3]
    in_box = np.all((p_ee >= np.asarray(params.hand_box_min_m)) & (p_ee <= np.asarray(params.hand_box_max_m)),
                    axis=1)
    near = np.linalg.norm(points_world - centre_world, axis=1) <= radius_m
    return near & ~in_box


def _slip(T_world_ee: np.ndarray, angle_rad: float) -> np.ndarray:
    """(4, 4) world motion: a turn by ``angle_rad`` about the gripper's closing axis (ee x) through the tool point."""
    axis, pivot = T_world_ee[:3, 0], T_world_ee[:3, 3]
    T = np.eye(4)
    T[:3, :3] = Rotation.from_rotvec(angle_rad * axis / np.linalg.norm(axis)).as_matrix()
    T[:3, 3] = pivot - T[:3, :3] @ pivot
    return T


def _starts(T_world_object_expected: np.ndarray, T_world_ee: np.ndarray, params: InHandParams) -> list[np.ndarray]:
    """The expected pose, its perturbations about and along each object axis, and slips about the closing axis."""
    starts = [T_world_object_expected]
    for axis in range(3):
        for sign in (1.0, -1.0):
            if params.start_rotation_deg > 0:
                d = np.eye(4)
                rotvec = sign * np.radians(params.start_rotation_deg) * np.eye(3)[axis]
                d[:3, :3] = Rotation.from_rotvec(rotvec).as_matrix()
                starts.append(T_world_object_expected @ d)
            if params.start_translation_m > 0:
                d = np.eye(4)
                d[axis, 3] = sign * params.start_translation_m
                starts.append(T_world_object_expected @ d)
    for deg in params.slip_start_deg:
        for sign in (1.0, -1.0):
            starts.append(_slip(T_world_ee, sign * np.radians(deg)) @ T_world_object_expected)
    return starts


def _displacement(T_world_object_expected: np.ndarray, T_world_object: np.ndarray) -> tuple[np.ndarray, float, float]:
    T_view = np.linalg.inv(T_world_object_expected) @ T_world_object
    rotation_deg = float(np.degrees(Rotation.from_matrix(T_view[:3, :3]).magnitude()))
    return T_view, rotation_deg, float(np.linalg.norm(T_view[:3, 3]))


def slip_decomposition(T_world_object_expected: np.ndarray, T_world_object: np.ndarray, T_world_ee: np.ndarray,
                       max_slip_deg: float) -> tuple[float, float, float]:
    """Split a solution's motion into a slip about the closing axis (at most ``max_slip_deg``) and the rest.

    Returns:
        (slip [deg], rest's rotation [deg], rest's translation [m]): the rest is the motion left after
        undoing the slip (the twist of the world rotation about the closing axis, clipped to the bound).
    """
    R = T_world_object[:3, :3] @ T_world_object_expected[:3, :3].T
    x, y, z, w = Rotation.from_matrix(R).as_quat()
    axis = T_world_ee[:3, 0] / np.linalg.norm(T_world_ee[:3, 0])
    twist = 2.0 * np.arctan2(float(np.dot([x, y, z], axis)), float(w))
    twist = (twist + np.pi) % (2.0 * np.pi) - np.pi
    limit = np.radians(max_slip_deg)
    twist = float(np.clip(twist, -limit, limit))
    rest = np.linalg.inv(_slip(T_world_ee, twist)) @ T_world_object
    _, rot, trans = _displacement(T_world_object_expected, rest)
    return float(np.degrees(abs(twist))), rot, trans


def _motion(slip_deg: float, rot_deg: float, trans_m: float) -> float:
    """How far a solution moves the object: degrees / 10 plus centimetres (10 deg, of a slip about the closing
    axis or any other turn, weigh like 1 cm): among near-equal fits the one that moves it least wins, so the
    slip starts widen the search without making a turn more likely than before."""
    return (slip_deg + rot_deg) / 10.0 + trans_m / 0.01


def _wide_round(depth: np.ndarray, K: np.ndarray, T_world_camera: np.ndarray, T_world_ee: np.ndarray,
                T_exp: np.ndarray, mesh_object: Any, params: InHandParams, t0: float, why: str) -> InHandResult:
    """The grasp tipped the object further than the first round looks: a wider, stricter second round."""
    wide = replace(params, start_rotation_deg=params.wide_start_rotation_deg,
                   max_rotation_deg=params.wide_max_rotation_deg,
                   min_fitness=max(params.min_fitness, params.wide_min_fitness),
                   wide_max_rotation_deg=0.0, slip_start_deg=(), max_slip_deg=0.0)  # one bound on any turn
    second = refine_in_hand(depth, K, T_world_camera, T_world_ee, T_exp, mesh_object, wide)
    return replace(second, seconds={"in_hand_pose_correction": time.perf_counter() - t0},
                   reason=f"{second.reason} (wide search after {why})")


def refine_in_hand(depth: np.ndarray, K: np.ndarray, T_world_camera: np.ndarray, T_world_ee: np.ndarray,
                   T_world_object_expected: np.ndarray, mesh_object: Any, params: InHandParams) -> InHandResult:
    """Measure the held object's pose and its displacement T_view from the expected pose.

    Args:
        depth: (H, W) depth at the view pose [m], optical z; 0/NaN = missing.
        K: (3, 3) intrinsics; T_world_camera: (4, 4) optical camera frame in the world.
        T_world_ee: (4, 4) the supportive gripper's ``left_ee`` frame from forward kinematics.
        T_world_object_expected: (4, 4) where the object should be (grasp plan at the view pose).
        mesh_object: trimesh.Trimesh, the registered mesh in its object frame
            (``Registration.mesh_in_object_frame()``).
        params: see :class:`InHandParams`.

    Returns:
        InHandResult with ``T_view = inv(T_world_object_expected) @ T_world_object``;
        ``found=False``, cause ``refinement_failed`` when too few points remain, the best
        fitness or RMSE is poor, or every solution moved the object too far.
    """
    import open3d as o3d

    t0 = time.perf_counter()
    T_exp = np.asarray(T_world_object_expected, dtype=float)
    T_world_ee = np.asarray(T_world_ee, dtype=float)
    for name, T in (("T_world_ee", T_world_ee), ("T_world_object_expected", T_exp)):
        if T.shape != (4, 4) or not np.all(np.isfinite(T)):
            raise InvalidInput(f"{name} must be a finite (4, 4) pose")
    points, _ = depth_to_world(np.asarray(depth), np.asarray(K, dtype=float), np.asarray(T_world_camera, dtype=float),
                               params.max_depth_m)
    vertices = np.asarray(mesh_object.vertices, dtype=float)
    centre_object = 0.5 * (vertices.min(axis=0) + vertices.max(axis=0))
    radius = float(np.max(np.linalg.norm(vertices - centre_object, axis=1))) + params.radius_margin_m
    centre_world = T_exp[:3, :3] @ centre_object + T_exp[:3, 3]
    kept = points[crop_in_hand(points, T_world_ee, centre_world, radius, params)]
    if len(kept):
        kept = np.asarray(o3d.geometry.PointCloud(o3d.utility.Vector3dVector(kept))
                          .voxel_down_sample(params.voxel_m).points)

    def result(found: bool, fit: IcpFit | None, reason: str) -> InHandResult:
        T = fit.T_world_object if (fit is not None and found) else T_exp
        T_view, rot, trans = _displacement(T_exp, T)
        return InHandResult(
            found=found, T_world_object=T, T_view=T_view, fitness=fit.fitness if fit else 0.0,
            rmse_m=fit.rmse_m if fit else float("nan"), n_points=len(kept), rotation_deg=rot, translation_m=trans,
            cause=None if found else "refinement_failed", reason=reason,
            seconds={"in_hand_pose_correction": time.perf_counter() - t0})

    if len(kept) < params.min_points:
        return result(False, None, f"only {len(kept)} object points outside the hand cuboid (need "
                                   f"{params.min_points})")
    model = sample_model(mesh_object, params.model_points, seed=params.seed)
    fits: list[IcpFit] = []
    motion: dict[int, float] = {}
    rejected = 0
    for T_start in _starts(T_exp, T_world_ee, params):
        T = icp(kept, model, T_start, params.coarse_correspondence_m, params.iterations)
        T = icp(kept, model, T, params.fine_correspondence_m, params.iterations)
        slip, rot, trans = slip_decomposition(T_exp, T, T_world_ee, params.max_slip_deg)
        if rot > params.max_rotation_deg or trans > params.max_translation_m:
            rejected += 1
            continue
        motion[len(fits)] = _motion(slip, rot, trans)
        fits.append(score_fit(kept, model, T, params.inlier_m, np.asarray(depth), np.asarray(K, dtype=float),
                              np.asarray(T_world_camera, dtype=float), params.free_space_margin_m))
    widen = params.wide_max_rotation_deg > params.max_rotation_deg
    if not fits and widen:
        return _wide_round(depth, K, T_world_camera, T_world_ee, T_exp, mesh_object, params, t0,
                           f"{rejected} solutions moved it more than {params.max_rotation_deg} deg / "
                           f"{params.max_translation_m} m")
    if not fits:
        return result(False, None, f"all {rejected} ICP solutions moved the object more than "
                                   f"{params.max_rotation_deg} deg / {params.max_translation_m} m (besides a slip "
                                   f"of up to {params.max_slip_deg} deg about the closing axis)")
    top = max(f.score for f in fits)
    # the least motion among near-best fits
    best = fits[min((k for k, f in enumerate(fits) if f.score >= top - params.score_margin), key=motion.__getitem__)]
    if (best.fitness < params.min_fitness or best.rmse_m > params.max_rmse_m) and widen:
        return _wide_round(depth, K, T_world_camera, T_world_ee, T_exp, mesh_object, params, t0,
                           f"the best near fit had fitness {best.fitness:.2f}, rmse {1000 * best.rmse_m:.1f} mm")
    if best.fitness < params.min_fitness or best.rmse_m > params.max_rmse_m:
        return result(False, best, f"poor ICP fit: fitness {best.fitness:.2f} (min {params.min_fitness}), rmse "
                                   f"{1000 * best.rmse_m:.1f} mm (max {1000 * params.max_rmse_m:.1f})")
    T_view, rot, trans = _displacement(T_exp, best.T_world_object)
    return result(True, best, f"T_view {rot:.1f} deg, {1000 * trans:.1f} mm; fitness {best.fitness:.2f}, rmse "
                              f"{1000 * best.rmse_m:.1f} mm over {len(kept)} points ({rejected} starts rejected)")
