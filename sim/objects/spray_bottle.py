"""Seeded parametric spray bottles in the ``spray_bottle`` category frame (DESIGN.md §4).

Frame: z up along the body axis, origin at the centre of the bottom face, the nozzle points
+x, the trigger hangs on the +x side under the sprayer head. Parts: a lofted body (profile:
taper, waist, shoulder; superelliptic cross-section), a round neck, a rounded sprayer head,
a nozzle, a tilted trigger plate and optionally a guard (a shroud plate behind the trigger).
The functional point is on the trigger's front face where the index finger pulls; the
functional axis is that face's outward normal (the pull direction reversed, +x-ish).
"""

from __future__ import annotations

from dataclasses import asdict, dataclass

import numpy as np
import trimesh

from sim.objects import shapes

# Parameter ranges [m, rad-free: degrees where named _deg]; the splits draw sub-ranges of these.
RANGES: dict[str, tuple[float, float]] = {
    "height_m": (0.14, 0.30),
    "body_radius_m": (0.026, 0.042),
    "depth_ratio": (0.65, 1.0),         # cross-section half extent x / y
    "section_exponent": (2.0, 4.0),     # 2 ellipse .. 4 rounded rectangle
    "taper": (-0.15, 0.15),             # relative radius change bottom -> top
    "waist": (0.0, 0.12),               # relative pinch at mid height
    "shoulder_frac": (0.08, 0.22),      # shoulder length / body length
    "neck_radius_m": (0.012, 0.017),
    "neck_height_m": (0.025, 0.045),
    "head_height_m": (0.025, 0.042),
    "head_length_m": (0.06, 0.095),
    "head_width_m": (0.026, 0.036),
    "head_back_frac": (0.15, 0.35),     # part of the head behind the body axis
    "nozzle_length_m": (0.005, 0.015),
    "nozzle_radius_m": (0.004, 0.007),
    "trigger_length_m": (0.028, 0.045),
    "trigger_width_m": (0.012, 0.022),
    "trigger_angle_deg": (-5.0, 20.0),  # bottom swung forward (+x) from vertical
    "trigger_gap_m": (0.010, 0.020),    # neck surface to trigger back face
}
TRIGGER_THICKNESS_M = 0.008
FUNCTIONAL_FRACTION = 0.55  # functional point: this far down the trigger front face (where the index pulls)


@dataclass(frozen=True)
class SprayBottleParams:
    """Shape parameters of one spray bottle (units in the names; see ``RANGES``)."""

    height_m: float
    body_radius_m: float
    depth_ratio: float
    section_exponent: float
    taper: float
    waist: float
    shoulder_frac: float
    neck_radius_m: float
    neck_height_m: float
    head_height_m: float
    head_length_m: float
    head_width_m: float
    head_back_frac: float
    nozzle_length_m: float
    nozzle_radius_m: float
    trigger_length_m: float
    trigger_width_m: float
    trigger_angle_deg: float
    trigger_gap_m: float
    guard: bool

    def as_dict(self) -> dict[str, float | bool]:
        """Plain dict, floats rounded to 6 digits (for instance.yaml)."""
        return {k: (v if isinstance(v, bool) else round(float(v), 6)) for k, v in asdict(self).items()}


@dataclass(frozen=True)
class GeneratedObject:
    """A generated instance: mesh and exact annotation in the category frame [m, kg]."""

    mesh: trimesh.Trimesh
    functional_point: np.ndarray  # (3,)
    functional_axis: np.ndarray  # (3,) unit
    mass_kg: float


def sample_params(rng: np.random.Generator, ranges: dict[str, tuple[float, float]] | None = None,
                  guard: bool | None = None) -> SprayBottleParams:
    """Draw parameters uniformly from ``ranges`` (default ``RANGES``); ``guard`` drawn when None."""
    ranges = RANGES if ranges is None else ranges
    values = {k: float(rng.uniform(*ranges[k])) for k in RANGES}
    has_guard = bool(rng.random() < 0.5) if guard is None else guard
    return SprayBottleParams(**values, guard=has_guard)


def _body(p: SprayBottleParams, body_h: float) -> trimesh.Trimesh:
    """Lofted body from z=0 to ``body_h`` ending in the shoulder at the neck radius."""
    shoulder_z = body_h * (1.0 - p.shoulder_frac)
    zs = np.concatenate([[0.0, 0.004], np.linspace(0.012, shoulder_z, 10), np.linspace(shoulder_z, body_h, 7)[1:]])
    r = np.empty_like(zs)
    for i, z in enumerate(zs):
        if z <= shoulder_z:
            u = z / shoulder_z
            r[i] = p.body_radius_m * (1.0 + p.taper * (u - 0.5)) * (1.0 - p.waist * np.sin(np.pi * u) ** 2)
        else:
            u = (z - shoulder_z) / (body_h - shoulder_z)
            r_top = p.body_radius_m * (1.0 + 0.5 * p.taper)
            blend = 0.5 * (1.0 - np.cos(np.pi * u))
            r[i] = r_top + (p.neck_radius_m - r_top) * blend
    r[0] *= 0.9  # bevelled bottom edge
    depth = np.where(zs <= shoulder_z, p.depth_ratio, 1.0 + (p.depth_ratio - 1.0) * (1.0 - (zs - shoulder_z)
                                                                                    / (body_h - shoulder_z)))
    return shapes.loft(zs, r * depth, r, p.section_exponent, n_seg=40)


def build(p: SprayBottleParams) -> GeneratedObject:
    """Build the mesh and its functional annotation from parameters."""
    body_h = p.height_m - p.neck_height_m - p.head_height_m
    head_z0 = body_h + p.neck_height_m
    parts = [_body(p, body_h)]
    neck_z = np.array([body_h - 0.004, head_z0 + 0.003])
    parts.append(shapes.loft(neck_z, np.full(2, p.neck_radius_m), np.full(2, p.neck_radius_m), 2.0, n_seg=24))
    head_front = p.head_length_m * (1.0 - p.head_back_frac)
    head_cx = head_front - p.head_length_m / 2.0
    head_zs = np.linspace(head_z0, p.height_m, 4)
    head_rx = p.head_length_m / 2.0 * np.array([1.0, 1.0, 0.97, 0.9])
    head_ry = p.head_width_m / 2.0 * np.array([1.0, 1.0, 0.95, 0.85])
    offsets = head_cx + (head_rx - head_rx[0])  # the top rounds off at the back
    parts.append(shapes.loft(head_zs, head_rx, head_ry, 4.0, n_seg=24, x_offsets=offsets))
    nozzle_z = head_z0 + 0.6 * p.head_height_m
    T_nozzle = shapes.transform(shapes.rot_y(np.pi / 2.0), (head_front + p.nozzle_length_m / 2.0 - 0.002, 0.0,
                                                            nozzle_z))
    parts.append(shapes.cylinder(p.nozzle_radius_m, p.nozzle_length_m + 0.004, T_nozzle, sections=12))
    # trigger: a plate hanging from the head, pivot at its top, bottom swung toward +x
    t = TRIGGER_THICKNESS_M
    trig_x = min(p.neck_radius_m + p.trigger_gap_m + t / 2.0, head_front - t)
    R_trig = shapes.rot_y(-np.radians(p.trigger_angle_deg))
    top = np.array([trig_x, 0.0, head_z0 + 0.003])
    centre = top + R_trig @ np.array([0.0, 0.0, -p.trigger_length_m / 2.0])
    parts.append(shapes.box((t, p.trigger_width_m, p.trigger_length_m), shapes.transform(R_trig, tuple(centre))))
    if p.guard:
        back = trig_x - t / 2.0 - 0.003
        front = p.neck_radius_m * 0.6
        length = 0.7 * p.trigger_length_m
        T_guard = shapes.transform(np.eye(3), ((back + front) / 2.0, 0.0, head_z0 + 0.003 - length / 2.0))
        parts.append(shapes.box((back - front, 0.8 * p.trigger_width_m, length), T_guard))
    normal = R_trig @ np.array([1.0, 0.0, 0.0])
    point = top + R_trig @ np.array([t / 2.0, 0.0, -FUNCTIONAL_FRACTION * p.trigger_length_m])
    mesh = shapes.join(parts)
    volume_l = float(np.pi * p.body_radius_m**2 * p.depth_ratio * body_h) * 1000.0
    mass = float(np.clip(0.06 + 0.3 * volume_l, 0.1, 0.4))
    return GeneratedObject(mesh, np.round(point, 6), normal / np.linalg.norm(normal), round(mass, 4))
