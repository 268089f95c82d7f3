"""Seeded parametric watering cans in the ``watering_can`` category frame (DESIGN.md §4).

Frame: z up, origin at the centre of the bottom face, spout on +x, handle on -x. Parts: a
lofted body (round or oval, straight or tapered, rounded top), a fill rim, a tapered spout
(position, angle, length) with an optional rose, and either a rear handle (a C-shaped bar
behind the body) or a top arch handle (a bar over the top, toward the back). The functional
point is the middle of the handle on the side the palm presses; the functional axis runs
along the handle there (rear: up, arch: toward +x).
"""

from __future__ import annotations

from dataclasses import asdict, dataclass, replace

import numpy as np

from sim.objects import shapes
from sim.objects.spray_bottle import GeneratedObject

RANGES: dict[str, tuple[float, float]] = {
    "height_m": (0.12, 0.30),
    "body_radius_m": (0.045, 0.068),
    "depth_ratio": (0.7, 1.0),          # oval: half extent x / y (1 = round)
    "taper": (-0.3, 0.05),              # relative radius change bottom -> top (negative: narrows)
    "top_round_frac": (0.05, 0.2),      # rounded top edge / height
    "spout_height_frac": (0.1, 0.4),    # spout root height / body height
    "spout_angle_deg": (25.0, 60.0),    # above horizontal
    "spout_length_m": (0.10, 0.22),
    "spout_radius_m": (0.009, 0.014),   # at the root; the tip is half of it
    "rose_radius_m": (0.015, 0.028),
    "handle_radius_m": (0.008, 0.011),  # bar radius
    "handle_reach_m": (0.05, 0.07),     # rear: bar distance behind the body wall
    "handle_span_frac": (0.3, 0.42),    # rear: half height of the bar / body height
    "arch_height_m": (0.045, 0.07),     # arch: bar height over the top
}


@dataclass(frozen=True)
class WateringCanParams:
    """Shape parameters of one watering can (units in the names; see ``RANGES``)."""

    height_m: float
    body_radius_m: float
    depth_ratio: float
    taper: float
    top_round_frac: float
    spout_height_frac: float
    spout_angle_deg: float
    spout_length_m: float
    spout_radius_m: float
    rose_radius_m: float
    handle_radius_m: float
    handle_reach_m: float
    handle_span_frac: float
    arch_height_m: float
    rose: bool
    arch_handle: bool

    def as_dict(self) -> dict[str, float | bool]:
        """Plain dict, floats rounded to 6 digits (for instance.yaml)."""
        return {k: (v if isinstance(v, bool) else round(float(v), 6)) for k, v in asdict(self).items()}


def sample_params(rng: np.random.Generator, ranges: dict[str, tuple[float, float]] | None = None,
                  rose: bool | None = None, arch_handle: bool | None = None) -> WateringCanParams:
    """Draw parameters uniformly from ``ranges`` (default ``RANGES``); flags drawn when None."""
    ranges = RANGES if ranges is None else ranges
    values = {k: float(rng.uniform(*ranges[k])) for k in RANGES}
    has_rose = bool(rng.random() < 0.5) if rose is None else rose
    arch = bool(rng.random() < 0.3) if arch_handle is None else arch_handle
    return WateringCanParams(**values, rose=has_rose, arch_handle=arch)


def _radius_at(p: WateringCanParams, z: float) -> float:
    """Body half extent along y at height ``z`` [m], before the rounded top."""
    return p.body_radius_m * (1.0 + p.taper * z / p.height_m)


def _body(p: WateringCanParams) -> list:
    h = p.height_m
    z_round = h * (1.0 - p.top_round_frac)
    zs = np.concatenate([[0.0, 0.004], np.linspace(0.01, z_round, 8), z_round + (h - z_round)
                         * np.sin(np.linspace(0.0, np.pi / 2.0, 6)[1:])])
    r = np.array([_radius_at(p, min(z, z_round)) for z in zs])
    top = zs > z_round
    r[top] *= np.cos(np.arcsin(np.clip((zs[top] - z_round) / (h - z_round), 0.0, 1.0)) * 0.9) * 0.5 + 0.5
    r[0] *= 0.94
    body = shapes.loft(zs, r * p.depth_ratio, r, 2.0, n_seg=40)
    rim_r = 0.45 * r[-1]
    rim = shapes.loft(np.array([h - 0.01, h + 0.012]), np.full(2, rim_r), np.full(2, rim_r), 2.0, n_seg=24,
                      x_offsets=np.full(2, -0.2 * r[-1] * p.depth_ratio))
    return [body, rim]


def _spout(p: WateringCanParams) -> list:
    z0 = p.spout_height_frac * p.height_m
    x0 = 0.6 * _radius_at(p, z0) * p.depth_ratio
    a = np.radians(p.spout_angle_deg)
    direction = np.array([np.cos(a), 0.0, np.sin(a)])
    s = np.linspace(0.0, p.spout_length_m, 8)
    path = np.array([x0, 0.0, z0]) + np.outer(s, direction)
    radii = p.spout_radius_m * (1.0 - 0.5 * s / p.spout_length_m)
    parts = [shapes.tube(path, radii, n_seg=14)]
    if p.rose:
        R = np.column_stack([np.cross([0.0, 1.0, 0.0], direction), [0.0, 1.0, 0.0], direction])
        parts.append(shapes.cylinder(p.rose_radius_m, 0.014, shapes.transform(R, tuple(path[-1])), sections=20))
    return parts


def _handle(p: WateringCanParams) -> tuple[list, np.ndarray, np.ndarray]:
    """Handle parts and the functional point/axis at its middle (palm side)."""
    rb = p.handle_radius_m
    if p.arch_handle:
        h = p.height_m
        x_back, x_front = -0.75 * _radius_at(p, h) * p.depth_ratio, 0.25 * _radius_at(p, h) * p.depth_ratio
        t = np.linspace(0.0, np.pi, 17)
        cx, half = (x_back + x_front) / 2.0, (x_front - x_back) / 2.0
        rise = h - 0.02 + (p.arch_height_m + 0.02) * np.sin(t)
        path = np.column_stack([cx - half * np.cos(t), np.zeros_like(t), rise])
        point = np.array([cx, 0.0, h + p.arch_height_m + rb])
        axis = np.array([1.0, 0.0, 0.0])
    else:
        zc = 0.55 * p.height_m
        half = p.handle_span_frac * p.height_m
        x_wall = -_radius_at(p, zc) * p.depth_ratio
        t = np.linspace(0.0, np.pi, 17)
        path = np.column_stack([x_wall * 0.8 - p.handle_reach_m * np.sin(t), np.zeros_like(t), zc + half * np.cos(t)])
        point = np.array([x_wall * 0.8 - p.handle_reach_m - rb, 0.0, zc])
        axis = np.array([0.0, 0.0, 1.0])
    return [shapes.tube(path, np.full(len(path), rb), n_seg=14)], point, axis


def build(p: WateringCanParams) -> GeneratedObject:
    """Build the mesh and its functional annotation from parameters.

    ``height_m`` is the overall height: with an arch handle the body is lower by the arch.
    """
    if p.arch_handle:
        p = replace(p, height_m=p.height_m - p.arch_height_m - p.handle_radius_m)
    handle, point, axis = _handle(p)
    mesh = shapes.join(_body(p) + _spout(p) + handle)
    volume_l = float(np.pi * p.body_radius_m**2 * p.depth_ratio * p.height_m) * 1000.0
    mass = float(np.clip(0.1 + 0.12 * volume_l, 0.1, 0.4))
    return GeneratedObject(mesh, np.round(point, 6), axis, round(mass, 4))
