"""Antipodal contact pairs on a rendered depth image (Dex-Net style, image plane only).

Edges are object pixels with a large depth gradient (silhouette and depth discontinuities);
their outward image-plane normals point up the (smoothed) depth gradient. A pair of edge
pixels is antipodal when the line between them lies inside both friction cones. Every pair
gives a grasp whose closing axis is parallel to the image plane and whose approach is the
camera's z axis.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy import ndimage

from skills.sample.render import DepthRender

EDGE_GRADIENT_M_PER_PX = 0.004  # depth step per pixel that marks an edge [m/px]
MAX_EDGE_PIXELS = 500
SEGMENT_SAMPLES = 16
RANDOM_DEPTHS = 2  # sampled closing depths per pair besides the edge depth


@dataclass(frozen=True)
class ImagePairs:
    """Antipodal image pairs: ``uv_a``/``uv_b`` (N, 2) contact pixels (finger A, fingers B/C),
    ``depth_m`` (N,) grasp centre depth along the camera z [m] (each pair appears with
    1 + RANDOM_DEPTHS depths), ``n_edges`` edge pixels seen, ``n_valid`` antipodal pairs before
    subsampling."""

    uv_a: np.ndarray
    uv_b: np.ndarray
    depth_m: np.ndarray
    n_edges: int
    n_valid: int


def sample_image_pairs(render: DepthRender, mu: float, width_min_m: float, width_max_m: float,
                       min_depth_m: float, max_depth_m: float, max_pairs: int,
                       rng: np.random.Generator) -> ImagePairs:
    """Antipodal edge-pixel pairs of one rendered view.

    Args:
        render: depth/mask of the object from the virtual camera.
        mu: friction coefficient (cone half angle atan(mu)).
        width_min_m, width_max_m: gripper opening range [m] (checked at the pair's depth).
        min_depth_m, max_depth_m: grasp centre depth below the top of the object along the
            segment, along the camera z [m].
        max_pairs: pairs returned at most (uniform random subset of the valid ones).
        rng: random generator.
    """
    mask = render.mask
    empty = ImagePairs(np.zeros((0, 2)), np.zeros((0, 2)), np.zeros(0), 0, 0)
    if mask.sum() < 4:
        return empty
    depth = render.depth
    far = float(depth[mask].max()) + 0.05
    filled = np.where(mask, depth, far)
    gx = ndimage.sobel(filled, axis=1) / 8.0  # d depth / d u [m/px]
    gy = ndimage.sobel(filled, axis=0) / 8.0
    edges = mask & (np.hypot(gx, gy) > EDGE_GRADIENT_M_PER_PX)
    smooth = ndimage.gaussian_filter(filled, 1.0)
    sx = ndimage.sobel(smooth, axis=1)
    sy = ndimage.sobel(smooth, axis=0)
    rows, cols = np.nonzero(edges)
    n_edges = len(rows)
    if n_edges < 2:
        return ImagePairs(empty.uv_a, empty.uv_b, empty.depth_m, n_edges, 0)
    if n_edges > MAX_EDGE_PIXELS:
        keep = rng.choice(n_edges, MAX_EDGE_PIXELS, replace=False)
        rows, cols = rows[keep], cols[keep]
    uv = np.stack([cols, rows], axis=1).astype(float)  # (E, 2)
    n_out = np.stack([sx[rows, cols], sy[rows, cols]], axis=1)
    n_out /= np.maximum(np.linalg.norm(n_out, axis=1, keepdims=True), 1e-12)
    z = depth[rows, cols]
    # the silhouette pixel is a little inside the outline: the deepest neighbour is closer to
    # where the surface turns away (the widest section, where a closing finger lands)
    z_edge = ndimage.maximum_filter(np.where(mask, depth, 0.0), size=3)[rows, cols]
    cos_cone = np.cos(np.arctan(mu))
    diff = uv[None, :, :] - uv[:, None, :]  # (E, E, 2): from i to j
    dist_px = np.linalg.norm(diff, axis=2)
    v = diff / np.maximum(dist_px, 1e-12)[..., None]
    f = render.camera.fx
    width = dist_px * 0.5 * (z[:, None] + z[None, :]) / f
    ok = (width >= width_min_m) & (width <= width_max_m)
    ok &= np.einsum("ik,ijk->ij", -n_out, v) >= cos_cone  # inward normal at i along i->j
    ok &= np.einsum("jk,ijk->ij", n_out, v) >= cos_cone  # inward normal at j along j->i
    ok &= np.triu(np.ones_like(ok), 1)  # (i, j) and (j, i) are the same pair
    ii, jj = np.nonzero(ok)
    n_valid = len(ii)
    if n_valid == 0:
        return ImagePairs(empty.uv_a, empty.uv_b, empty.depth_m, n_edges, 0)
    if n_valid > max_pairs:
        pick = rng.choice(n_valid, max_pairs, replace=False)
        ii, jj = ii[pick], jj[pick]
    uv_a, uv_b = uv[ii], uv[jj]
    s = np.linspace(0.0, 1.0, SEGMENT_SAMPLES)
    seg = uv_a[:, None, :] + s[None, :, None] * (uv_b - uv_a)[:, None, :]  # (N, S, 2)
    sr = np.clip(np.rint(seg[..., 1]).astype(int), 0, mask.shape[0] - 1)
    sc = np.clip(np.rint(seg[..., 0]).astype(int), 0, mask.shape[1] - 1)
    seg_depth = np.where(mask[sr, sc], depth[sr, sc], np.inf)
    top = seg_depth.min(axis=1)
    edge_depth = 0.5 * (z_edge[ii] + z_edge[jj])
    lo, hi = top + min_depth_m, top + max_depth_m
    # closing depths: at the edges (the outline) and, as Dex-Net does, uniformly sampled ones;
    # the mesh check keeps those whose contacts are antipodal
    depths = [np.clip(edge_depth, lo, hi)] + [rng.uniform(lo, hi) for _ in range(RANDOM_DEPTHS)]
    k = len(depths)
    return ImagePairs(np.tile(uv_a, (k, 1)), np.tile(uv_b, (k, 1)), np.concatenate(depths), n_edges, n_valid)
