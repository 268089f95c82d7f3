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
