"""Where the closing gripper touches the mesh: two segment casts along the closing axis."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from skills.sample.raycast import MeshRaycaster


@dataclass(frozen=True)
class ContactPairs:
    """Contacts of N closing motions (world frame).

    Attributes:
        ok: (N,) both fingers touch the mesh, finger A before fingers B/C along the axis.
        p_a, p_b: (N, 3) contact of finger A / fingers B/C [m].
        n_a, n_b: (N, 3) outward unit mesh normals there (oriented against the finger motion).
        centre: (N, 3) midpoint of the contacts [m]. width_m: (N,) contact distance [m].
    """

    ok: np.ndarray
    p_a: np.ndarray
    p_b: np.ndarray
    n_a: np.ndarray
    n_b: np.ndarray
    centre: np.ndarray
    width_m: np.ndarray


def close_on_mesh(caster: MeshRaycaster, centres: np.ndarray, axes: np.ndarray, half_span_m: float) -> ContactPairs:
    """Close two fingers along ``axes`` through ``centres`` and find the first surface each hits.

    Finger A starts at ``centre - half_span * axis`` and moves along +axis; fingers B/C start
    at ``centre + half_span * axis`` and move along -axis.

    Args:
        caster: the mesh. centres: (N, 3) [m]. axes: (N, 3) unit closing directions.
        half_span_m: half the opening the fingers start from [m].
    """
    n = len(centres)
    origins = np.vstack([centres - half_span_m * axes, centres + half_span_m * axes])
    dirs = np.vstack([axes, -axes])
    hits = caster.cast(origins, dirs, 2.0 * half_span_m)
    t_a, t_b = hits.t[:n], hits.t[n:]
    ok = hits.hit[:n] & hits.hit[n:]
    s_a = t_a - half_span_m  # signed position along the axis from the centre
    s_b = half_span_m - t_b
    ok &= s_a < s_b
    s_a = np.where(ok, s_a, 0.0)
    s_b = np.where(ok, s_b, 0.0)
    p_a = centres + s_a[:, None] * axes
    p_b = centres + s_b[:, None] * axes
    n_a = caster.normals[np.maximum(hits.face[:n], 0)]
    n_b = caster.normals[np.maximum(hits.face[n:], 0)]
    n_a = np.where((np.einsum("ij,ij->i", n_a, axes) > 0)[:, None], -n_a, n_a)  # faces -axis
    n_b = np.where((np.einsum("ij,ij->i", n_b, axes) < 0)[:, None], -n_b, n_b)  # faces +axis
    return ContactPairs(ok, p_a, p_b, n_a, n_b, 0.5 * (p_a + p_b), s_b - s_a)


def in_friction_cones(pairs: ContactPairs, axes: np.ndarray, mu: float) -> tuple[np.ndarray, np.ndarray]:
    """Antipodal test in 3D: the closing line inside both friction cones.

    Returns:
        ok: (N,) both contacts' inward normals within ``atan(mu)`` of the line.
        margin_rad: (N,) ``atan(mu)`` minus the larger of the two normal-to-line angles [rad].
    """
    cos_a = np.clip(-np.einsum("ij,ij->i", pairs.n_a, axes), -1.0, 1.0)
    cos_b = np.clip(np.einsum("ij,ij->i", pairs.n_b, axes), -1.0, 1.0)
    worst = np.maximum(np.arccos(cos_a), np.arccos(cos_b))
    margin = np.arctan(mu) - worst
    return pairs.ok & (margin >= 0.0), margin


@dataclass(frozen=True)
class SideContacts:
    """Where the two side fingers (B and C of the 3-finger gripper) land, for N closings.

    Attributes:
        hit: (N, 2) the side finger on +y / -y (y = approach x closing axis: B / C in the grasp, C / B in its
            turned copy) reaches the surface before it would pass finger A's contact.
        points: (N, 2, 3) their contacts [m] (the cast's start where no hit).
        normals: (N, 2, 3) outward unit normals there, oriented against the finger's push.
    """

    hit: np.ndarray
    points: np.ndarray
    normals: np.ndarray


def side_finger_contacts(caster: MeshRaycaster, pairs: ContactPairs, axes: np.ndarray, approaches: np.ndarray,
                         half_span_m: float, offset_m: float, side: float) -> SideContacts:
    """Close the side fingers B and C, ``offset_m`` either side of finger A's line along the gripper's y
    (approach x closing axis), and find where each first touches the mesh.

    ``side`` +1 is the grasp as sampled (B and C start on the +axis side and push along -axis); -1 is its copy
    turned 180 deg about the approach, where they start on the other side and finger A is where the +axis
    side's contact was. A side finger counts only where it lands before it would pass finger A's contact.

    Args:
        caster: the mesh. pairs: the closing along ``axes`` (:func:`close_on_mesh`).
        axes: (N, 3) unit closing directions. approaches: (N, 3) unit approach directions.
        half_span_m: half the opening the fingers start from [m]. offset_m: side finger offset [m].
        side: +1 or -1 (see above).
    """
    y = np.cross(approaches, axes)
    y /= np.maximum(np.linalg.norm(y, axis=1, keepdims=True), 1e-12)
    stop = pairs.p_a if side > 0 else pairs.p_b  # finger A's contact in this orientation
    push = -side * axes
    hit, points, normals = [], [], []
    for sign in (1.0, -1.0):  # along +-(approach x axis): fingers B, C in the grasp (C, B in its copy)
        origins = pairs.centre + sign * offset_m * y + side * half_span_m * axes
        hits = caster.cast(origins, push, 2.0 * half_span_m)
        reach = np.einsum("ij,ij->i", stop - origins, push)
        nrm = caster.normals[np.maximum(hits.face, 0)]
        nrm = np.where((np.einsum("ij,ij->i", nrm, push) > 0)[:, None], -nrm, nrm)  # faces the finger
        hit.append(pairs.ok & hits.hit & (hits.t < reach))
        points.append(np.where(hits.hit[:, None], hits.points, origins))
        normals.append(nrm)
    return SideContacts(np.stack(hit, axis=1), np.stack(points, axis=1), np.stack(normals, axis=1))


SWEEP_GAP_SAMPLES = 12  # points tested for free space between a finger's first touch and its contact
SWEEP_GAP_MARGIN_M = 0.002  # a gap's points this far from the surface at least [m]


def sweep_clear(caster: MeshRaycaster, pairs: ContactPairs, axes: np.ndarray, approaches: np.ndarray,
                start_m: np.ndarray | float, depths_m: tuple[float, ...], lateral_m: tuple[float, ...],
                tolerance_m: float) -> np.ndarray:
    """Whether the open fingers close onto the contacts without meeting another part of the object first.

    A finger is a bar along the approach, not a point: it starts ``start_m`` from the grasp centre on its
    side of the closing line (the open gripper) and sweeps in. On both sides (the grasp's finger A and its
    turned copy's, the fingers B / C), at each depth ``depths_m`` below the contacts along the approach (from
    above the contact down to the finger tips) and each lateral offset ``lateral_m`` along the gripper's y
    (finger A's line and the side fingers'), a cast from the open finger toward the centre may first touch
    the surface farther out than that side's contact (by more than ``tolerance_m``) only where the object is
    solid from there to the contact (the same body, wider there); free space between that first touch and the
    contact means a separate part (a handle bar, a spout) that stops the finger before the body it was to
    close on: not clear (a lying can's handle bar can catch finger A on its way down to the body); so is a
    start inside the mesh (the opened finger would come down on that part).

    Args:
        caster: the mesh. pairs: the closings (:func:`close_on_mesh`). axes: (N, 3) unit closing directions.
        approaches: (N, 3) unit approach directions. start_m: (N,) or scalar: the open finger's (its pad's outer
            face's) distance from the centre [m].
        depths_m: depths below the contacts along the approach [m]. lateral_m: offsets along y [m].
        tolerance_m: a first touch this close outside the contact needs no test [m].

    Returns:
        (N,) bool: clear on both sides at every depth and offset (False where ``pairs.ok`` is False).
    """
    y = np.cross(approaches, axes)
    y /= np.maximum(np.linalg.norm(y, axis=1, keepdims=True), 1e-12)
    s_a = np.einsum("ij,ij->i", pairs.p_a - pairs.centre, axes)  # contact positions along the axis
    s_b = np.einsum("ij,ij->i", pairs.p_b - pairs.centre, axes)
    start = np.broadcast_to(np.asarray(start_m, dtype=float), (len(axes),))[:, None]
    clear = pairs.ok.copy()
    f = (np.arange(SWEEP_GAP_SAMPLES) + 0.5) / SWEEP_GAP_SAMPLES
    for side, s_contact in ((-1.0, s_a), (1.0, s_b)):
        for depth in depths_m:
            for lateral in lateral_m:
                origins = pairs.centre + depth * approaches + lateral * y + side * start * axes
                clear &= caster.free(origins, 0.0)  # the opened pad's outer face itself not inside a part
                hits = caster.cast(origins, -side * axes, start[:, 0])
                s_hit = side * (start[:, 0] - hits.t)  # where along the axis the finger first meets the surface
                outside = np.nonzero(clear & hits.hit & (side * (s_hit - s_contact) > tolerance_m))[0]
                if len(outside) == 0:
                    continue
                line = origins[outside] - (side * start[outside]) * axes[outside]  # the line's point at the centre
                s = s_hit[outside, None] + f[None, :] * (s_contact[outside] - s_hit[outside])[:, None]  # (K, S)
                points = line[:, None, :] + s[:, :, None] * axes[outside, None, :]
                gap = caster.free(points.reshape(-1, 3), SWEEP_GAP_MARGIN_M).reshape(len(outside), -1).any(axis=1)
                clear[outside[gap]] = False
    return clear
