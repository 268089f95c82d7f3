"""Parameters and results of the supportive grasp sampler (frozen dataclasses).

All lengths in metres, angles in radians unless the name says ``_deg``. Poses are 4x4
``T_world_<frame>`` in the robot base (world) frame.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from core.errors import InvalidInput
from core.loader import check_ranges

NO_SUPPORTIVE_GRASP = "no_supportive_grasp"


@dataclass(frozen=True)
class SampleParams:
    """Settings of :func:`skills.sample.sampler.sample_supportive_grasps`.

    Attributes:
        n_cameras: virtual cameras; 1 = straight above the object centre, more add cameras
            tilted by ``tilt_deg`` around it at evenly spaced azimuths.
        mu: Coulomb friction coefficient of the fingers on the object (friction cone half
            angle ``atan(mu)``).
        width_min_m, width_max_m: the gripper's usable opening range [m].
        quality_threshold: robust Ferrari-Canny epsilon above which grasps keep being taken
            once ``min_count`` are selected.
        min_count: selected grasps before doubling (at least this many when they exist).
        max_count: cap on selected grasps before doubling.
        separation_m: minimal horizontal (world xy) distance between selected grasp centres.
        seed: seed of the sampler's ``numpy.random.Generator``.
        image_size_px: width and height of the virtual depth image [px].
        camera_distance_m: virtual camera distance from the object centre [m].
        tilt_deg: tilt of the extra cameras from the vertical [deg].
        pregrasp_offset_m: retreat of the pregrasp along the gripper's -z [m].
        max_grasp_depth_m: deepest grasp centre below the object's top along the approach
            (keeps the palm, 0.08 m behind ``left_ee``, off the object) [m].
        min_grasp_depth_m: shallowest grasp centre below the top along the approach [m].
        max_pairs: image contact pairs evaluated on the mesh.
        n_ranked: best candidates (by force-closure margin) scored by robust epsilon.
        n_perturb: perturbed copies per candidate for the robust quality.
        perturb_pos_m, perturb_angle_deg: std of the grasp centre / axis perturbation.
        torsion_radius_m: soft-finger contact patch radius (torsional friction) [m].
        cone_edges: friction cone discretisation (edges per contact).
        support_z_m: height of the surface the object lies on (table top, world z) [m]; when
            given, grasps whose finger tips would come closer to it than
            ``support_clearance_m`` are dropped. None: no support surface.
        finger_reach_m: how far the finger tips reach beyond ``left_ee`` along its z [m].
        support_clearance_m: required finger tip clearance above the support [m].
        side_finger_offset_m: a 3-finger gripper's side fingers (B and C) must both reach the surface this
            far either side of finger A's line, along the gripper's y, in the grasp and in its 180 deg copy
            (held by A and one of them an object turns about the line through the two contacts); where no
            candidate leaves room for both, those of A and one side finger stay. 0: no side fingers (a
            parallel-jaw gripper) [m].
        open_clearance_m: the gripper opens only this much wider than the grasp on either side before it
            comes down (the pads' inner faces ``width + 2 * open_clearance_m`` apart at the grasp depth, at
            most ``max_open_width_m``; ``SupportiveGrasp.open_width_m``): a wide-open finger comes down on a
            can's handle. 0: the open preset (``max_open_width_m``) [m].
        max_open_width_m: the pads' inner faces' distance at the grasp depth with the open preset [m].
        sweep: each finger's sweep from the opened gripper (its pad's outer face) onto its contact must not
            meet another part of the mesh first (:func:`skills.sample.contacts.sweep_clear`); where no
            candidate is clear, the others stay.
        sweep_tolerance_m: how far outside its contact a finger may first touch the surface without a test
            (the same surface bulging below the contact) [m].
        finger_thickness_m: the pads' thickness along the closing line [m].
        finger_width_m: the pads' width along the gripper's y [m].
        finger_spread_m: the side fingers' (B and C) offset from finger A's line along the gripper's y [m].
        keep_out_radius_m: with a keep-out point given to the sampler (the functional point), grasps whose
            centre lies closer to it are not sampled (the supportive gripper stays off the part the right
            hand takes, as the handover planner requires), so the selection spends its count elsewhere [m].
    """

    n_cameras: int = 1
    mu: float = 0.5
    width_min_m: float = 0.01
    width_max_m: float = 0.12
    quality_threshold: float = 0.02
    min_count: int = 10
    max_count: int = 20
    separation_m: float = 0.01
    seed: int = 0
    image_size_px: int = 160
    camera_distance_m: float = 0.5
    tilt_deg: float = 25.0
    pregrasp_offset_m: float = 0.10
    max_grasp_depth_m: float = 0.06
    min_grasp_depth_m: float = 0.01
    max_pairs: int = 300
    n_ranked: int = 30
    n_perturb: int = 3
    perturb_pos_m: float = 0.002
    perturb_angle_deg: float = 3.0
    torsion_radius_m: float = 0.005
    cone_edges: int = 4
    support_z_m: float | None = None
    finger_reach_m: float = 0.035
    support_clearance_m: float = 0.01
    side_finger_offset_m: float = 0.0
    open_clearance_m: float = 0.015
    max_open_width_m: float = 0.16
    sweep: bool = True
    sweep_tolerance_m: float = 0.005
    finger_thickness_m: float = 0.018
    finger_width_m: float = 0.026
    finger_spread_m: float = 0.032
    keep_out_radius_m: float = 0.0

    def __post_init__(self) -> None:
        check_ranges(self, positive_int=("n_cameras", "min_count", "max_count", "image_size_px", "max_pairs",
                                         "n_ranked", "cone_edges"), count=("n_perturb",), positive=("mu",),
                     non_negative=("width_min_m", "width_max_m", "separation_m", "camera_distance_m",
                                   "pregrasp_offset_m", "max_grasp_depth_m", "perturb_pos_m", "perturb_angle_deg",
                                   "torsion_radius_m", "quality_threshold", "min_grasp_depth_m", "tilt_deg",
                                   "finger_reach_m", "support_clearance_m", "side_finger_offset_m",
                                   "keep_out_radius_m", "open_clearance_m", "max_open_width_m", "sweep_tolerance_m",
                                   "finger_thickness_m", "finger_width_m", "finger_spread_m"))
        if not 0.0 < self.width_min_m < self.width_max_m:
            raise InvalidInput(f"SampleParams width range must satisfy 0 < min < max, got "
                               f"[{self.width_min_m}, {self.width_max_m}]")
        if self.min_count > self.max_count:
            raise InvalidInput(f"SampleParams.min_count {self.min_count} exceeds max_count {self.max_count}")
        if self.min_grasp_depth_m >= self.max_grasp_depth_m:
            raise InvalidInput("SampleParams.min_grasp_depth_m must be below max_grasp_depth_m")
        if self.support_z_m is not None and not math.isfinite(float(self.support_z_m)):
            raise InvalidInput(f"SampleParams.support_z_m must be finite or None, got {self.support_z_m}")
        if self.camera_distance_m <= 0.0:
            raise InvalidInput("SampleParams.camera_distance_m must be > 0")

    def open_width(self, width_m: np.ndarray) -> np.ndarray:
        """The pads' inner faces' distance the gripper opens to for grasps of ``width_m`` [m]."""
        if self.open_clearance_m <= 0.0:
            return np.full_like(np.asarray(width_m, dtype=float), self.max_open_width_m)
        return np.minimum(np.asarray(width_m, dtype=float) + 2.0 * self.open_clearance_m, self.max_open_width_m)

    @property
    def sweep_depths_m(self) -> tuple[float, ...]:
        """Depths below the contacts (along the approach) where the fingers' sweep is checked: from 2 cm
        above them (the finger reaches up to its knuckle) to the finger tips [m]."""
        return (-0.02, 0.0, 0.5 * self.finger_reach_m, self.finger_reach_m)

    @property
    def sweep_lateral_m(self) -> tuple[float, ...]:
        """Offsets along the gripper's y where the sweep is checked: the middle and both edges of finger A's
        pad and of the side fingers' (both sides of the closing line get all three fingers' lines: the grasp
        and its copy turned 180 deg) [m]."""
        h, s = 0.5 * self.finger_width_m, self.finger_spread_m
        return (0.0, -h, h, s - h, s, s + h, -s - h, -s, -s + h)

    @property
    def cone_half_angle(self) -> float:
        """Friction cone half angle ``atan(mu)`` [rad]."""
        return math.atan(self.mu)


@dataclass(frozen=True)
class SupportiveGrasp:
    """One grasp of the left 3-finger gripper.

    Attributes:
        T_world_grasp: (4, 4) pose of ``left_ee``: z = approach into the object, x = closing
            direction from finger A toward fingers B/C, origin at the grasp centre.
        T_world_pregrasp: (4, 4) ``T_world_grasp`` retreated by the pregrasp offset along -z.
        width_m: distance between the two contacts [m].
        quality: robust Ferrari-Canny epsilon (soft-finger, L1) of the grasp on the mesh.
        contacts_world: (2, 3) contact of finger A, then of fingers B/C [m].
        normals_world: (2, 3) outward mesh normals at the contacts.
        flipped: True for the copy turned 180 deg about the approach axis.
        open_width_m: the pads' inner faces' distance at the grasp depth to open to before coming down
            (``SampleParams.open_width``); None: the open preset [m].
    """

    T_world_grasp: np.ndarray
    T_world_pregrasp: np.ndarray
    width_m: float
    quality: float
    contacts_world: np.ndarray
    normals_world: np.ndarray
    flipped: bool = False
    open_width_m: float | None = None


@dataclass(frozen=True)
class SampleResult:
    """Result of the sampler; ``found`` False comes with ``reason`` = ``no_supportive_grasp``.

    Attributes:
        found: at least one grasp was produced.
        grasps: the selected grasps, best first, each followed by its 180 deg copy.
        reason: empty on success, else the failure cause and a short explanation.
        seconds: wall-clock compute time [s].
        n_candidates: antipodal candidates that passed the 3D check on the mesh.
        details: counts of the stages (edge pixels, image pairs, ...), for diagnosis.
    """

    found: bool
    grasps: tuple[SupportiveGrasp, ...]
    reason: str
    seconds: float
    n_candidates: int
    details: dict[str, int] = field(default_factory=dict)
