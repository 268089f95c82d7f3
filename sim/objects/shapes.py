"""Closed primitive meshes the category generators assemble (numpy + trimesh, metres).

Every builder returns a closed, outward-wound ``trimesh.Trimesh`` expressed in the object
frame; an instance mesh is the concatenation of such parts (a triangle soup of several
closed pieces, as meshes from outside are too).
"""

from __future__ import annotations

import numpy as np
import trimesh


def _ring_band_faces(m: int, n_seg: int) -> list[list[int]]:
    """Triangles joining ``m`` consecutive rings of ``n_seg`` vertices each (ring i at i * n_seg)."""
    faces: list[list[int]] = []
    for i in range(m - 1):
        for j in range(n_seg):
            a, b = i * n_seg + j, i * n_seg + (j + 1) % n_seg
            c, d = a + n_seg, b + n_seg
            faces += [[a, b, d], [a, d, c]]
    return faces


def superellipse(n: int, rx: float, ry: float, exponent: float) -> np.ndarray:
    """Points of a superellipse ``|x/rx|^e + |y/ry|^e = 1``, counter-clockwise.

    Args:
        n: number of points.
        rx: half extent along x [m].
        ry: half extent along y [m].
        exponent: 2 gives an ellipse, larger values a rounded rectangle.

    Returns:
        (n, 2) array of points [m].
    """
    t = np.linspace(0.0, 2.0 * np.pi, n, endpoint=False)
    c, s = np.cos(t), np.sin(t)
    p = 2.0 / exponent
    x = rx * np.sign(c) * np.abs(c) ** p
    y = ry * np.sign(s) * np.abs(s) ** p
    return np.stack([x, y], axis=1)


def loft(zs: np.ndarray, rxs: np.ndarray, rys: np.ndarray, exponent: float, n_seg: int = 32,
         x_offsets: np.ndarray | None = None) -> trimesh.Trimesh:
    """A closed body of superelliptic rings stacked along z, capped at both ends.

    Args:
        zs: (m,) ring heights [m], increasing.
        rxs: (m,) ring half extents along x [m].
        rys: (m,) ring half extents along y [m].
        exponent: cross-section exponent (2 ellipse, 4 rounded rectangle).
        n_seg: points per ring.
        x_offsets: (m,) ring centre x offsets [m]; zero when None.

    Returns:
        A closed mesh in the object frame.
    """
    m = len(zs)
    offsets = np.zeros(m) if x_offsets is None else np.asarray(x_offsets, dtype=float)
    unit = superellipse(n_seg, 1.0, 1.0, exponent)
    rings = []
    for i in range(m):
        ring = np.column_stack([unit[:, 0] * rxs[i] + offsets[i], unit[:, 1] * rys[i], np.full(n_seg, zs[i])])
        rings.append(ring)
    vertices = np.vstack(rings + [[[offsets[0], 0.0, zs[0]]], [[offsets[-1], 0.0, zs[-1]]]])
    bottom, top = m * n_seg, m * n_seg + 1
    faces = _ring_band_faces(m, n_seg)
    for j in range(n_seg):
        faces.append([bottom, (j + 1) % n_seg, j])
        last = (m - 1) * n_seg
        faces.append([top, last + j, last + (j + 1) % n_seg])
    return trimesh.Trimesh(vertices=vertices, faces=np.asarray(faces), process=False)


def tube(path: np.ndarray, radii: np.ndarray, n_seg: int = 16) -> trimesh.Trimesh:
    """A closed tube of circular cross-section swept along a polyline (parallel-transport frames).

    Args:
        path: (m, 3) centre-line points [m], object frame.
        radii: (m,) tube radius at each point [m].
        n_seg: points per ring.

    Returns:
        A closed mesh (capped at both ends).
    """
    path = np.asarray(path, dtype=float)
    tangents = np.gradient(path, axis=0)
    tangents /= np.linalg.norm(tangents, axis=1, keepdims=True)
    seed = np.array([0.0, 0.0, 1.0]) if abs(tangents[0][2]) < 0.9 else np.array([1.0, 0.0, 0.0])
    normal = np.cross(tangents[0], seed)
    normal /= np.linalg.norm(normal)
    t = np.linspace(0.0, 2.0 * np.pi, n_seg, endpoint=False)
    rings = []
    for i in range(len(path)):
        normal = normal - tangents[i] * float(normal @ tangents[i])
        normal /= np.linalg.norm(normal)
        binormal = np.cross(tangents[i], normal)
        ring = path[i] + radii[i] * (np.outer(np.cos(t), normal) + np.outer(np.sin(t), binormal))
        rings.append(ring)
    m = len(path)
    vertices = np.vstack(rings + [path[:1], path[-1:]])
    start, end = m * n_seg, m * n_seg + 1
    faces = _ring_band_faces(m, n_seg)
    last = (m - 1) * n_seg
    for j in range(n_seg):
        faces.append([start, (j + 1) % n_seg, j])
        faces.append([end, last + j, last + (j + 1) % n_seg])
    mesh = trimesh.Trimesh(vertices=vertices, faces=np.asarray(faces), process=False)
    if mesh.volume < 0:  # the frame handedness decides the winding; make it outward
        mesh.invert()
    return mesh


def box(extents: tuple[float, float, float], T_object_box: np.ndarray) -> trimesh.Trimesh:
    """A box of ``extents`` [m] centred at the origin of ``T_object_box`` (4x4)."""
    return trimesh.creation.box(extents=extents, transform=T_object_box)


def cylinder(radius: float, length: float, T_object_cyl: np.ndarray, sections: int = 20) -> trimesh.Trimesh:
    """A cylinder along the z axis of ``T_object_cyl`` (4x4), centred at its origin [m]."""
    return trimesh.creation.cylinder(radius=radius, height=length, sections=sections, transform=T_object_cyl)


def transform(rotation: np.ndarray, translation: tuple[float, float, float]) -> np.ndarray:
    """A 4x4 pose from a 3x3 rotation and a translation [m]."""
    T = np.eye(4)
    T[:3, :3] = rotation
    T[:3, 3] = translation
    return T


def rot_y(angle_rad: float) -> np.ndarray:
    """3x3 rotation about y by ``angle_rad``."""
    c, s = np.cos(angle_rad), np.sin(angle_rad)
    return np.array([[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]])


def join(parts: list[trimesh.Trimesh]) -> trimesh.Trimesh:
    """Concatenate closed parts into one triangle soup with rounded, deterministic vertices."""
    vertices = np.vstack([p.vertices for p in parts])
    offsets = np.cumsum([0] + [len(p.vertices) for p in parts[:-1]])
    faces = np.vstack([p.faces + o for p, o in zip(parts, offsets, strict=True)])
    return trimesh.Trimesh(vertices=np.round(vertices, 6), faces=faces, process=False)
