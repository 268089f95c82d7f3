"""Collision model of the paper (Sec. IV-C): static world as an EDT, moving bodies as spheres.

- Static world: the table box of ``robot.yaml`` and any observed points (world frame) as a
  Euclidean distance field (:class:`~skills.kinematics.distance_field.DistanceField`); the
  table is also kept as an exact box distance (covers space outside the grid).
- Moving bodies: arm and hand links approximated by spheres that contain their URDF collision
  primitives (:mod:`skills.kinematics.spheres`); a held object is a bounding sphere fixed to
  the left gripper's tool frame.
- Self-collision (arm vs arm, arm vs torso/head/base, arm vs its own distant links): python-fcl
  on the URDF primitives behind a sphere broad phase (:mod:`skills.kinematics.self_collision`).
- Contacts that a task needs (the gripper closing on the object it grasps, the right hand
  closing on the held object) are allowed per hand within a spherical region
  (:class:`AllowedContact`): such spheres are checked against the table box only.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np
import pinocchio as pin

from core.errors import InvalidInput
from core.robot_config import RobotConfig
from skills.kinematics.distance_field import DistanceField, GridSpec, box_distance
from skills.kinematics.model import FullConfig, RobotModel
from skills.kinematics.self_collision import SelfCollision
from skills.kinematics.spheres import build_spheres, load_geometry

HANDS = ("left_hand", "right_hand")


@dataclass(frozen=True)
class CollisionParams:
    """Parameters of :class:`CollisionModel`.

    Attributes:
        grid: voxel grid of the distance field (world frame).
        world_margin_m: required clearance between a robot sphere and the static world [m].
        self_margin_m: sphere overlap slack that sends a link pair to fcl [m] (>= 0).
        box_cell_m: largest cell edge when covering boxes with spheres [m].
        table_in_field: voxelise the table into the EDT (else only the exact box distance).
        self_collision: check self-collisions with fcl.
        held_vs_world: check the held object's sphere against the static world.
    """

    grid: GridSpec = field(default_factory=GridSpec)
    world_margin_m: float = 0.01
    self_margin_m: float = 0.0
    box_cell_m: float = 0.03
    table_in_field: bool = True
    self_collision: bool = True
    held_vs_world: bool = True

    def __post_init__(self) -> None:
        if self.world_margin_m < 0 or self.self_margin_m < 0 or self.box_cell_m <= 0:
            raise InvalidInput("CollisionParams: margins must be >= 0 and box_cell_m > 0")


@dataclass(frozen=True)
class AllowedContact:
    """Spheres of ``group`` whose centres lie within ``radius_m`` of ``center_world`` may touch
    observed points and the held object; against the table box they may penetrate by up to
    ``table_penetration_m`` (the spheres overshoot the finger boxes by up to ~1 cm, so fingers
    resting on the table read as a slight penetration).

    Attributes:
        group: ``left_hand`` or ``right_hand``.
        center_world: (3,) region centre [m], world.
        radius_m: region radius [m].
        table_penetration_m: tolerated sphere penetration into the table box [m] (>= 0).
    """

    group: str
    center_world: tuple[float, float, float]
    radius_m: float
    table_penetration_m: float = 0.01

    def __post_init__(self) -> None:
        if self.group not in HANDS:
            raise InvalidInput(f"AllowedContact.group {self.group!r}; valid: {', '.join(HANDS)}")
        if not self.radius_m > 0 or self.table_penetration_m < 0:
            raise InvalidInput(f"AllowedContact: radius_m must be > 0 and table_penetration_m >= 0, got "
                               f"{self.radius_m}, {self.table_penetration_m}")


@dataclass(frozen=True)
class CollisionResult:
    """Result of one check.

    Attributes:
        free: no collision.
        reason: empty when free, else the first contact found (``world: <link> ...``,
            ``self: <link> vs <link>``, ``held_object vs <link|world>``).
        min_distance_m: smallest sphere clearance to the static world [m] (negative =
            penetration; ``inf`` without a world).
    """

    free: bool
    reason: str
    min_distance_m: float


class CollisionModel:
    """Fast collision checking of full configurations (see the module docstring).

    Args:
        model: the robot model (its pinocchio model is shared; Data is private).
        cfg: robot config (table box); default ``model.cfg``.
        params: parameters.
    """

    def __init__(self, model: RobotModel, cfg: RobotConfig | None = None,
                 params: CollisionParams | None = None) -> None:
        self.robot = model
        self.cfg = cfg or model.cfg
        self.params = params or CollisionParams()
        self._data = model.model.createData()
        self.geoms = load_geometry(model.model, str(self.cfg.urdf_path))
        self.spheres = build_spheres(self.geoms, self.params.box_cell_m)
        self._joints = np.unique(self.spheres.joint_id)
        self._sphere_j = np.searchsorted(self._joints, self.spheres.joint_id)  # (K,) row in pose arrays
        self._table_c = np.array(self.cfg.table.center_xyz)
        self._table_h = np.array(self.cfg.table.size_xyz) / 2.0
        self._ee_fid = model.frame_id(self.cfg.frames["left_ee"])
        self._held: tuple[float, np.ndarray] | None = None  # one sphere enclosing the held object
        self._held_spheres: tuple[np.ndarray, np.ndarray] | None = None  # (K,) radii, (K, 3) centres in left_ee
        self._held_vs_robot = True
        self._points: np.ndarray | None = None
        self.field: DistanceField | None = None
        self._table_field: DistanceField | None = None
        R_home, t_home = self._poses(model.home)
        self.self_collision = SelfCollision(self.geoms, self.spheres, self._joints, R_home, t_home,
                                            self.params.self_margin_m)
        self._right_mask = np.array([str(x).startswith("right") for x in self.spheres.group])
        self._rebuild_field()

    # ----------------------------------------------------------------- world
    def set_static_points(self, points_world: np.ndarray | None) -> None:
        """Replace the observed points (N, 3) [m], world, and rebuild the EDT (default grid at
        1 cm: ~0.15 s CPU). Pass None or an empty array to keep only the table (cached).
        """
        if points_world is not None:
            points_world = np.asarray(points_world, dtype=float).reshape(-1, 3)
            if not np.all(np.isfinite(points_world)):
                raise InvalidInput("static points contain non-finite values")
        self._points = points_world
        self._rebuild_field()

    def set_held_object(self, radius_m: float | np.ndarray | None, T_ee_center: np.ndarray | None = None,
                        vs_robot: bool = True) -> None:
        """Attach spheres bounding a held object to the left gripper tool frame, or detach (None).

        Args:
            radius_m: sphere radius [m], or (K,) radii of K spheres that together cover the object;
                None detaches.
            T_ee_center: (4, 4) (or (3,) position) of the sphere centre in ``left_ee``, or (K, 3)
                centres of the K spheres.
            vs_robot: also check it against the right arm and the body; False checks it against the
                static world only (the table, observed points): for motions that end with the right
                hand on the object, whose wrist then lies inside the bounding sphere.
        """
        self._held_vs_robot = bool(vs_robot)
        if radius_m is None or T_ee_center is None:
            self._held = None
            self._held_spheres = None
            return
        c = np.asarray(T_ee_center, dtype=float)
        c = c[:3, 3] if c.shape == (4, 4) else c
        c = c.reshape(-1, 3)
        r = np.broadcast_to(np.asarray(radius_m, dtype=float), (len(c),)).copy()
        if not (np.all(r > 0) and np.all(np.isfinite(r)) and np.all(np.isfinite(c))):
            raise InvalidInput(f"held object: radii must be > 0 and the centres finite, got {radius_m}, {c}")
        self._held_spheres = (r, c)
        centre = c.mean(axis=0)  # one sphere enclosing them all, for the callers that want a single one
        self._held = (float(np.max(np.linalg.norm(c - centre, axis=1) + r)), centre)

    # ----------------------------------------------------------------- queries
    def sphere_centers(self, q: FullConfig | None) -> tuple[np.ndarray, np.ndarray]:
        """World centres (K, 3) [m] and radii (K,) of the moving spheres at ``q``."""
        R, t = self._poses(q)
        j = self._sphere_j
        c = np.einsum("kab,kb->ka", R[j], self.spheres.local) + t[j]
        return c, self.spheres.radius

    def check(self, q: FullConfig | None, allowed: Sequence[AllowedContact] = ()) -> CollisionResult:
        """Check a full configuration (dict or (31,) array; None = home).

        Args:
            q: the configuration.
            allowed: contact regions per hand (grasping).

        Returns:
            CollisionResult; the world clearance is always computed, the first contact named.
        """
        R, t = self._poses(q)
        j = self._sphere_j
        c = np.einsum("kab,kb->ka", R[j], self.spheres.local) + t[j]
        r = self.spheres.radius
        ok_mask = np.zeros(len(r), dtype=bool)
        slack = np.zeros(len(r))
        for a in allowed:
            inside = (self.spheres.group == a.group) & (
                np.linalg.norm(c - np.asarray(a.center_world), axis=1) <= a.radius_m)
            ok_mask |= inside
            slack[inside] = np.maximum(slack[inside], a.table_penetration_m)
        d_table = box_distance(c, self._table_c, self._table_h) - r
        d_world = d_table.copy()
        if self.field is not None:
            d_world = np.minimum(d_world, self.field.distance(c) - r)
        # allowed spheres: table only, no margin, the tolerated penetration
        d_world[ok_mask] = d_table[ok_mask] + self.params.world_margin_m + slack[ok_mask]
        k = int(np.argmin(d_world))
        dmin = float(d_world[k])
        if dmin < self.params.world_margin_m:
            return CollisionResult(False, f"world: {self.geoms[self.spheres.geom[k]].link} "
                                          f"(clearance {dmin:+.3f} m)", dmin)
        if self._held is not None:
            why = self._check_held(c, r, ok_mask)
            if why:
                return CollisionResult(False, why, dmin)
        if self.params.self_collision:
            why = self.self_collision.check(c, r, R, t)
            if why:
                return CollisionResult(False, why, dmin)
        return CollisionResult(True, "", dmin)

    def world_clearance(self, centers_world: np.ndarray, radii_m: np.ndarray | float) -> np.ndarray:
        """Clearance [m] of arbitrary spheres (K, 3), radii (K,) to the static world (table box
        and EDT); negative = penetration. Cheap pre-checks (e.g. a held object at a candidate
        gripper pose, before any IK)."""
        c = np.asarray(centers_world, dtype=float).reshape(-1, 3)
        r = np.broadcast_to(np.asarray(radii_m, dtype=float), (len(c),))
        d = box_distance(c, self._table_c, self._table_h)
        if self.field is not None:
            d = np.minimum(d, self.field.distance(c))
        return d - r

    @property
    def held_object(self) -> tuple[float, np.ndarray] | None:
        """(radius [m], centre (3,) in ``left_ee``) of one sphere enclosing the held object's spheres, or None."""
        return self._held

    def is_free(self, q: FullConfig | None, allowed: Sequence[AllowedContact] = ()) -> bool:
        """True if ``q`` is collision-free (see :meth:`check`)."""
        return self.check(q, allowed).free

    # ----------------------------------------------------------------- internals
    def _poses(self, q: FullConfig | None) -> tuple[np.ndarray, np.ndarray]:
        """Rotations (J, 3, 3) and translations (J, 3) of the sphere-carrying joints, world."""
        q_full = q if isinstance(q, np.ndarray) and q.shape == (len(self.robot.joint_names),) \
            else self.robot.full_q(q)
        pin.forwardKinematics(self.robot.model, self._data, self.robot.to_pin(q_full))
        H = np.array([M.homogeneous for M in self._data.oMi])[self._joints]  # (J, 4, 4)
        R, t = H[:, :3, :3], H[:, :3, 3]
        return R, t

    def _check_held(self, c: np.ndarray, r: np.ndarray, ok_mask: np.ndarray) -> str:
        assert self._held_spheres is not None
        radii, c_ee = self._held_spheres
        T_world_ee = pin.updateFramePlacement(self.robot.model, self._data, self._ee_fid)
        p = c_ee @ np.array(T_world_ee.rotation).T + np.array(T_world_ee.translation)  # (K, 3)
        if self.params.held_vs_world:
            d = self.world_clearance(p, radii)
            if float(d.min()) < self.params.world_margin_m:
                return f"held_object vs world (clearance {float(d.min()):+.3f} m)"
        if not self._held_vs_robot:
            return ""
        others = self._right_mask & ~ok_mask
        if others.any():
            d = np.linalg.norm(c[others][:, None, :] - p[None], axis=2) - r[others][:, None] - radii[None]
            if float(d.min()) < self.params.self_margin_m:
                k = np.flatnonzero(others)[int(np.argmin(d.min(axis=1)))]
                return f"held_object vs {self.geoms[self.spheres.geom[k]].link}"
        sc = self.self_collision
        for b, kb in enumerate(sc.body_geom):
            local = (p - sc.body_t[b]) @ sc.body_R[b]
            if np.any(box_distance(local, np.zeros(3), sc.body_h[b]) < radii):
                return f"held_object vs {self.geoms[kb].link}"
        return ""

    def _rebuild_field(self) -> None:
        boxes = ((self._table_c, self._table_h),) if self.params.table_in_field else ()
        has_points = self._points is not None and len(self._points) > 0
        if not boxes and not has_points:
            self.field = None
            return
        if not has_points:  # the table-only field never changes: build it once
            if self._table_field is None:
                self._table_field = DistanceField(self.params.grid, None, boxes)
            self.field = self._table_field
            return
        self.field = DistanceField(self.params.grid, self._points, boxes)
