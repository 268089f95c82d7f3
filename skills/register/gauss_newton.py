"""Robust Gauss-Newton (IRLS, Huber weights) steps for the scaled rigid registration.

Parameters ``x = (w, t, l)``: the rotation ``R = exp([w]) R0``, the translation ``t`` [m] and log
scales ``l`` (``s = exp(l)``); a model point ``p`` goes to ``X = R (s * p) + t``. A step perturbs
``R <- exp([dw]) R``, ``t <- t + dt``, ``l <- l + dl``, so with ``a = R (s * p)``:
``dX/ddw = -[a]x``, ``dX/ddt = I``, ``dX/ddl = R diag(s * p)``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.spatial.transform import Rotation

MAX_STEP_RAD = 0.2
MAX_STEP_M = 0.02
MAX_STEP_LOG_SCALE = 0.1


@dataclass(frozen=True)
class Terms:
    """Fixed correspondences and weights of one robust least-squares problem (arrays in m)."""

    R0: np.ndarray  # (3, 3) rotation that x's rotation vector is relative to
    P: np.ndarray  # (M, 3) model points, object frame
    N: np.ndarray  # (M, 3) model normals, object frame
    plane: np.ndarray  # (4,) table plane (unused when j_low is empty)
    q_c2m: np.ndarray  # (K, 3) observed points paired with model points j_c2m
    j_c2m: np.ndarray
    j_m2c: np.ndarray  # camera-facing model points paired with observed points q_m2c
    q_m2c: np.ndarray
    j_low: np.ndarray  # lowest model points (table contact)
    w_pp: float  # weight of the point-to-point part of cloud-to-model
    w_m2c: float  # per-point weight of model-to-cloud
    w_sup: float  # per-point weight of table contact
    w_prior: float  # weight of log-scale prior
    w_point: np.ndarray | None = None  # (M,) per-model-point weight (e.g. near the functional point)


def pose_of(x: np.ndarray, R0: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(R (3, 3), t (3,), s (3,)) of x = (rotation vector of R R0^-1, t, log s)."""
    return Rotation.from_rotvec(x[:3]).as_matrix() @ R0, x[3:6], np.exp(x[6:9])


def _skew(a: np.ndarray) -> np.ndarray:
    """(N, 3, 3) cross-product matrices of (N, 3) vectors."""
    z = np.zeros(len(a))
    return np.stack([np.stack([z, -a[:, 2], a[:, 1]], -1), np.stack([a[:, 2], z, -a[:, 0]], -1),
                     np.stack([-a[:, 1], a[:, 0], z], -1)], axis=1)


def _points_and_jacobian(k: Terms, idx: np.ndarray, R: np.ndarray, t: np.ndarray,
                         s: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """World points X (n, 3) of model points ``idx`` and dX/d(dw, dt, dl) (n, 3, 9)."""
    u = k.P[idx] * s
    a = u @ R.T
    J = np.zeros((len(idx), 3, 9))
    J[:, :, 0:3] = -_skew(a)
    J[:, :, 3:6] = np.eye(3)
    J[:, :, 6:9] = R[None, :, :] * u[:, None, :]
    return a + t, J


def _huber(r: np.ndarray, k: float) -> np.ndarray:
    """IRLS weights of the Huber loss for residual magnitudes ``r`` with scale ``k``."""
    return np.minimum(1.0, k / np.maximum(np.abs(r), 1e-12))


def gauss_newton_step(x: np.ndarray, k: Terms, huber_m: float, log_scale_bounds: tuple[float, float],
                      damping: float = 1e-4) -> np.ndarray:
    """One damped IRLS Gauss-Newton step from x; returns the new x (scale clipped to its bounds)."""
    R, t, s = pose_of(x, k.R0)
    H = np.zeros((9, 9))
    g = np.zeros(9)
    Xc, Jc = _points_and_jacobian(k, k.j_c2m, R, t, s)
    n = (k.N[k.j_c2m] / s) @ R.T
    n /= np.linalg.norm(n, axis=1, keepdims=True)
    diff = k.q_c2m - Xc
    r_plane = np.einsum("ij,ij->i", diff, n)  # r = n . (q - X), normal held fixed
    J_plane = -np.einsum("ni,nij->nj", n, Jc)
    wc = np.ones(len(k.j_c2m)) if k.w_point is None else k.w_point[k.j_c2m]
    w = _huber(r_plane, huber_m) * wc
    H += J_plane.T @ (w[:, None] * J_plane)
    g += J_plane.T @ (w * r_plane)
    if k.w_pp > 0:  # r = w_pp (q - X)
        w = _huber(k.w_pp * np.linalg.norm(diff, axis=1), huber_m) * k.w_pp**2 * wc
        H += np.einsum("n,nki,nkj->ij", w, Jc, Jc)
        g += np.einsum("n,nki,nk->i", w, -Jc, diff)
    if len(k.j_m2c):  # r = w_m2c (X - q)
        Xm, Jm = _points_and_jacobian(k, k.j_m2c, R, t, s)
        dm = Xm - k.q_m2c
        w = _huber(k.w_m2c * np.linalg.norm(dm, axis=1), huber_m) * k.w_m2c**2
        if k.w_point is not None:
            w = w * k.w_point[k.j_m2c]
        H += np.einsum("n,nki,nkj->ij", w, Jm, Jm)
        g += np.einsum("n,nki,nk->i", w, Jm, dm)
    if len(k.j_low):  # r = w_sup (n_p . X + d)
        Xl, Jl = _points_and_jacobian(k, k.j_low, R, t, s)
        r_sup = Xl @ k.plane[:3] + k.plane[3]
        J_sup = np.einsum("i,nij->nj", k.plane[:3], Jl)
        H += k.w_sup**2 * J_sup.T @ J_sup
        g += k.w_sup**2 * J_sup.T @ r_sup
    H[6:9, 6:9] += k.w_prior**2 * np.eye(3)
    g[6:9] += k.w_prior**2 * x[6:9]
    H += damping * np.diag(np.diag(H)) + 1e-12 * np.eye(9)
    step = -np.linalg.solve(H, g)
    step[0:3] *= min(1.0, MAX_STEP_RAD / max(float(np.linalg.norm(step[0:3])), 1e-12))
    step[3:6] *= min(1.0, MAX_STEP_M / max(float(np.linalg.norm(step[3:6])), 1e-12))
    step[6:9] = np.clip(step[6:9], -MAX_STEP_LOG_SCALE, MAX_STEP_LOG_SCALE)
    rotvec = (Rotation.from_rotvec(step[0:3]) * Rotation.from_rotvec(x[0:3])).as_rotvec()
    return np.concatenate([rotvec, x[3:6] + step[3:6],
                           np.clip(x[6:9] + step[6:9], log_scale_bounds[0], log_scale_bounds[1])])
