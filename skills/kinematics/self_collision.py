"""Self-collision of the dual-arm robot: python-fcl on the URDF primitives, sphere broad phase.

Link pairs checked: the two arms (and hands) against each other; each arm's links from link 2
on and its hand against the fixed body (torso, head, base, mounts); links of one arm at least
two links apart. Pairs that touch at the home configuration (adjacency artefacts) are
disabled once. Per query, only pairs whose covering spheres overlap (or whose spheres reach a
body primitive's bounding box) go to fcl: the spheres contain the primitives, so disjoint
spheres prove a pair free.
"""

from __future__ import annotations

import fcl
import numpy as np
from scipy.spatial.distance import cdist

from skills.kinematics.distance_field import box_distance
from skills.kinematics.spheres import BODY, GeomInfo, SphereSet


def _fcl_geometry(g: GeomInfo) -> fcl.CollisionGeometry:
    if g.kind == "box":
        return fcl.Box(*g.size)
    if g.kind == "cylinder":
        return fcl.Cylinder(g.size[0], g.size[1])
    return fcl.Sphere(g.size[0])


def half_extents(g: GeomInfo) -> np.ndarray:
    """Half extents (3,) [m] of a primitive's bounding box in its own frame."""
    if g.kind == "box":
        return np.array(g.size) / 2.0
    if g.kind == "cylinder":
        return np.array([g.size[0], g.size[0], g.size[1] / 2.0])
    return np.full(3, g.size[0])


def pair_allowed(a: GeomInfo, b: GeomInfo) -> bool:
    """Whether a primitive pair is checked at all (before the home-configuration filter)."""
    if a.group == BODY and b.group == BODY:
        return False
    if BODY in (a.group, b.group):
        moving = b if a.group == BODY else a
        return moving.chain_index >= 2
    if a.group.split("_")[0] != b.group.split("_")[0]:
        return True
    return abs(a.chain_index - b.chain_index) >= 2


class SelfCollision:
    """Self-collision checker over fixed geometry and sphere sets.

    Args:
        geoms: URDF collision primitives.
        spheres: covering spheres of the moving primitives.
        joints: sorted joint ids whose poses are passed to :meth:`check` (rows of R, t).
        R_home, t_home: (J, 3, 3) / (J, 3) joint poses at the home configuration, world.
        margin_m: sphere-overlap slack sending a pair to fcl [m].
    """

    def __init__(self, geoms: list[GeomInfo], spheres: SphereSet, joints: np.ndarray,
                 R_home: np.ndarray, t_home: np.ndarray, margin_m: float = 0.0) -> None:
        self.geoms = geoms
        self.spheres = spheres
        self.joints = joints
        self.margin_m = margin_m
        self._fcl = [fcl.CollisionObject(_fcl_geometry(g), fcl.Transform()) for g in geoms]
        n = len(geoms)
        allowed = np.zeros((n, n), dtype=bool)
        for a in range(n):
            for b in range(a + 1, n):
                if pair_allowed(geoms[a], geoms[b]) and not self.fcl_hit(a, b, R_home, t_home):
                    allowed[a, b] = allowed[b, a] = True
        self.allowed_pairs = allowed  # (G, G) primitive pairs checked
        g, r = spheres.geom, spheres.radius
        pair_mask = np.triu(allowed[g[:, None], g[None, :]], k=1)  # (K, K) sphere pairs to test
        self._pair_a, self._pair_b = np.nonzero(pair_mask)
        self._pair_flat = self._pair_a * len(g) + self._pair_b
        self._pair_thr2 = (r[self._pair_a] + r[self._pair_b] + margin_m) ** 2
        body = [k for k, geo in enumerate(geoms) if geo.group == BODY]
        self.body_geom = np.array(body, dtype=int)  # (B,) primitive index of each body primitive
        self.body_R = np.array([geoms[k].T_joint_geom[:3, :3] for k in body])  # (B, 3, 3) world
        self.body_t = np.array([geoms[k].T_joint_geom[:3, 3] for k in body])  # (B, 3) world
        self.body_h = np.array([half_extents(geoms[k]) for k in body])  # (B, 3)
        self._body_r = np.linalg.norm(self.body_h, axis=1)  # bounding sphere of each box
        self._body_mask = allowed[self.body_geom[:, None], g[None, :]]  # (B, K)

    @property
    def n_sphere_pairs(self) -> int:
        """Sphere pairs tested in the broad phase."""
        return len(self._pair_a)

    def fcl_hit(self, a: int, b: int, R: np.ndarray, t: np.ndarray) -> bool:
        """Exact fcl test of primitives a and b given the joint poses R (J, 3, 3), t (J, 3)."""
        oa, ob = self._fcl[a], self._fcl[b]
        oa.setTransform(self._pose(a, R, t))
        ob.setTransform(self._pose(b, R, t))
        return fcl.collide(oa, ob, fcl.CollisionRequest(), fcl.CollisionResult()) > 0

    def check(self, c: np.ndarray, r: np.ndarray, R: np.ndarray, t: np.ndarray) -> str:
        """First self-contact as ``self: <link> vs <link>``, or empty when free.

        Args:
            c: (K, 3) sphere centres [m], world; r: (K,) radii [m].
            R, t: joint poses (J, 3, 3), (J, 3), world, rows as ``joints``.
        """
        D2 = cdist(c, c, "sqeuclidean").ravel()  # (K * K,)
        hit = np.flatnonzero(D2[self._pair_flat] < self._pair_thr2)
        g = self.spheres.geom
        cand = set(zip(g[self._pair_a[hit]].tolist(), g[self._pair_b[hit]].tolist(), strict=True))
        near_b, near_k = np.nonzero((cdist(self.body_t, c) < self._body_r[:, None] + r[None] + self.margin_m)
                                    & self._body_mask)
        for b in np.unique(near_b):
            k = near_k[near_b == b]
            local = (c[k] - self.body_t[b]) @ self.body_R[b]
            inside = box_distance(local, np.zeros(3), self.body_h[b]) < r[k] + self.margin_m
            kb = int(self.body_geom[b])
            cand |= {(int(g[i]), kb) for i in k[inside]}
        for a, b in sorted(cand):
            if self.fcl_hit(a, b, R, t):
                return f"self: {self.geoms[a].link} vs {self.geoms[b].link}"
        return ""

    def _pose(self, k: int, R: np.ndarray, t: np.ndarray) -> fcl.Transform:
        g = self.geoms[k]
        T = g.T_joint_geom
        if g.joint_id == 0:
            return fcl.Transform(T[:3, :3], T[:3, 3])
        n = int(np.searchsorted(self.joints, g.joint_id))
        return fcl.Transform(R[n] @ T[:3, :3], R[n] @ T[:3, 3] + t[n])
