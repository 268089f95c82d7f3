"""Grasp quality on the mesh: Ferrari-Canny epsilon (L1) with soft-finger contacts.

Each contact contributes the edges of its linearised friction cone and two torsional
generators (normal force plus/minus a torsional moment ``mu * r`` about the normal). The
quality is the radius of the largest origin-centred ball inside the convex hull of all
generators in wrench space (forces per unit normal force, torques scaled by 1/rho to make
them commensurate); 0 when the grasp is not force closure.
"""

from __future__ import annotations

import numpy as np
from scipy.spatial import ConvexHull, QhullError


def tangent_bases(n: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Two unit vectors (..., 3) orthogonal to the unit vectors ``n`` (..., 3) and to each other."""
    helper = np.where((np.abs(n[..., :1]) < 0.9), np.array([1.0, 0.0, 0.0]), np.array([0.0, 1.0, 0.0]))
    t1 = np.cross(n, helper)
    t1 /= np.linalg.norm(t1, axis=-1, keepdims=True)
    return t1, np.cross(n, t1)


def wrench_generators(points: np.ndarray, normals_in: np.ndarray, com: np.ndarray, rho: float, mu: float,
                      torsion_radius_m: float, cone_edges: int) -> np.ndarray:
    """Soft-finger wrench generators of N grasps with K contacts each.

    Args:
        points: (N, K, 3) contact points [m]. normals_in: (N, K, 3) unit inward normals.
        com: (3,) torque origin [m]. rho: torque scale [m]. mu: friction coefficient.
        torsion_radius_m: contact patch radius for torsional friction [m].
        cone_edges: friction cone edges per contact.

    Returns:
        (N, K * (cone_edges + 2), 6) generators [force; torque / rho].
    """
    t1, t2 = tangent_bases(normals_in)
    ang = 2.0 * np.pi * np.arange(cone_edges) / cone_edges
    cone = (normals_in[..., None, :] + mu * (np.cos(ang)[:, None] * t1[..., None, :]
                                            + np.sin(ang)[:, None] * t2[..., None, :]))  # (N, K, E, 3)
    forces = np.concatenate([cone, normals_in[..., None, :], normals_in[..., None, :]], axis=-2)
    r = (points - com)[..., None, :]
    torques = np.cross(np.broadcast_to(r, forces.shape), forces) / rho
    spin = mu * torsion_radius_m / rho
    torques[..., -2, :] += spin * normals_in
    torques[..., -1, :] -= spin * normals_in
    W = np.concatenate([forces, torques], axis=-1)  # (N, K, E + 2, 6)
    return W.reshape(W.shape[0], -1, 6)


def epsilon_of(generators: np.ndarray) -> float:
    """Ferrari-Canny epsilon of one grasp's generators (M, 6): distance from the origin to the
    nearest facet of their convex hull, 0 when the origin is not strictly inside."""
    try:
        hull = ConvexHull(generators)
    except (QhullError, ValueError):
        return 0.0  # generators span less than 6D: no force closure
    dist = -hull.equations[:, -1]  # facet offsets; origin inside <=> all > 0
    return float(max(dist.min(), 0.0))


def ferrari_canny_l1(points: np.ndarray, normals_in: np.ndarray, com: np.ndarray, rho: float, mu: float,
                     torsion_radius_m: float = 0.005, cone_edges: int = 6) -> float:
    """Ferrari-Canny epsilon of one grasp (0 when not force closure).

    Args:
        points: (K, 3) contact points [m]. normals_in: (K, 3) unit inward normals.
        com: (3,) object centre (torque origin) [m]. rho: torque scale [m] (object radius).
        mu: friction coefficient. torsion_radius_m: soft-finger patch radius [m].
        cone_edges: friction cone edges per contact.
    """
    W = wrench_generators(points[None], normals_in[None], com, rho, mu, torsion_radius_m, cone_edges)
    return epsilon_of(W[0])
