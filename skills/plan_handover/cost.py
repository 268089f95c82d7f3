"""Joint-limit proximity cost of the paper (Eq. 1 and Eq. 2).

Per joint the proximity ``delta = min(upper - theta, theta - lower)``; the term
``delta^2 / eps^2 - 2 delta / eps + 1 = (1 - delta / eps)^2`` for ``delta < eps`` and 0
beyond, so it is 1 at a limit, 0 at or beyond ``eps`` and falls monotonically in between.
The cost is the mean of the terms; its range is [0, 1].
"""

from __future__ import annotations

import numpy as np

from core.errors import InvalidInput


def proximity_terms(theta: np.ndarray, lower: np.ndarray, upper: np.ndarray, eps_rad: float) -> np.ndarray:
    """Per-joint terms of Eq. 2 (same shape as ``theta``).

    Args:
        theta: joint positions [rad]. lower, upper: position limits [rad] (broadcastable).
        eps_rad: proximity beyond which a joint costs nothing [rad] (> 0).
    """
    if not eps_rad > 0:
        raise InvalidInput(f"eps_rad must be > 0, got {eps_rad}")
    theta = np.asarray(theta, dtype=float)
    delta = np.minimum(np.abs(upper - theta), np.abs(theta - lower))  # Eq. 1
    x = np.clip(delta / eps_rad, 0.0, 1.0)
    return (1.0 - x) ** 2


def joint_limit_proximity_cost(theta: np.ndarray, lower: np.ndarray, upper: np.ndarray, eps_rad: float) -> float:
    """Eq. 2: mean proximity term over all joints of ``theta`` (1 at a limit, 0 beyond eps).

    Args:
        theta: (n,) joint positions [rad] (e.g. both arms concatenated).
        lower, upper: (n,) position limits [rad].
        eps_rad: the paper's epsilon [rad].
    """
    terms = proximity_terms(theta, lower, upper, eps_rad)
    if terms.size == 0:
        raise InvalidInput("joint_limit_proximity_cost needs at least one joint")
    return float(terms.mean())
