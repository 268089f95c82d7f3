"""preprocess_mesh: subdivision of large faces, then vertex clustering to a target count."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
import trimesh
from scipy.spatial import cKDTree

from core.errors import InvalidInput
from core.objects.instance import load_instance
from skills.objects.preprocess import preprocess_mesh, subdivide_to_edge, surface_distance

CANONICAL = Path(__file__).resolve().parents[2] / "config" / "categories" / "watering_can" / "canonical"


def test_subdivision_splits_large_faces_and_keeps_the_shape() -> None:
    box = trimesh.creation.box(extents=(0.2, 0.1, 0.05))
    fine = subdivide_to_edge(box, 0.01)
    edges = np.linalg.norm(fine.vertices[fine.edges[:, 0]] - fine.vertices[fine.edges[:, 1]], axis=1)
    assert edges.max() <= 0.01 + 1e-9
    assert fine.area == pytest.approx(box.area, rel=1e-9)
    assert np.max(surface_distance(box, fine.vertices)) < 1e-6


def test_preprocess_spreads_points_evenly_at_the_target_count() -> None:
    mesh = load_instance(CANONICAL).load_mesh()
    out = preprocess_mesh(mesh, target_vertices=1500, max_edge_m=0.004)
    assert 0.7 * 1500 <= len(out.vertices) <= 1500
    # every output vertex lies near the original surface (within a clustering voxel)
    voxel = np.sqrt(mesh.area / 1500)
    assert np.max(surface_distance(mesh, out.vertices)) < voxel
    # evenness: with about as many vertices as the raw mesh (1048), no part of the surface is far
    # from a vertex; the raw tessellation leaves the large faces (caps, body) bare
    samples, _ = trimesh.sample.sample_surface(mesh, 20000, seed=0)
    gap_raw, _ = cKDTree(np.asarray(mesh.vertices)).query(samples)
    gap_out, _ = cKDTree(np.asarray(out.vertices)).query(samples)
    assert np.max(gap_out) < 0.5 * np.max(gap_raw)
    assert np.percentile(gap_out, 95) < 0.7 * np.percentile(gap_raw, 95)


def test_preprocess_rejects_bad_parameters() -> None:
    box = trimesh.creation.box()
    with pytest.raises(InvalidInput, match="max_edge_m must be positive"):
        preprocess_mesh(box, 100, 0.0)
    with pytest.raises(InvalidInput, match="target_vertices must be >= 20"):
        preprocess_mesh(box, 5, 0.1)
