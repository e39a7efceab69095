"""Triangle meshes of the primitive obstacle shapes (numpy only), for pictures and the viewer.

Every obstacle kind has a ``triangles()`` method returning ``(vertices (n, 3) [m], faces (m, 3)
int)`` in the world frame, outward counter-clockwise; the drawers (posture pictures, skinned
pictures, the viewer) draw whatever that returns, so a new obstacle kind is drawn everywhere
once it has the method.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from vitruvian.geometry import perpendicular_basis

Triangles = tuple[np.ndarray, np.ndarray]


def icosphere(subdivisions: int = 2) -> Triangles:
    """Unit icosphere (vertices, faces), outward counter-clockwise."""
    t = (1 + 5 ** 0.5) / 2
    v = np.array([[-1, t, 0], [1, t, 0], [-1, -t, 0], [1, -t, 0], [0, -1, t], [0, 1, t],
                  [0, -1, -t], [0, 1, -t], [t, 0, -1], [t, 0, 1], [-t, 0, -1], [-t, 0, 1]],
                 float)
    f = np.array([[0, 11, 5], [0, 5, 1], [0, 1, 7], [0, 7, 10], [0, 10, 11], [1, 5, 9],
                  [5, 11, 4], [11, 10, 2], [10, 7, 6], [7, 1, 8], [3, 9, 4], [3, 4, 2],
                  [3, 2, 6], [3, 6, 8], [3, 8, 9], [4, 9, 5], [2, 4, 11], [6, 2, 10],
                  [8, 6, 7], [9, 8, 1]])
    v /= np.linalg.norm(v, axis=1, keepdims=True)
    for _ in range(subdivisions):
        edges = np.sort(np.concatenate([f[:, [0, 1]], f[:, [1, 2]], f[:, [2, 0]]]), axis=1)
        uniq, inv = np.unique(edges, axis=0, return_inverse=True)
        mid = v[uniq].mean(axis=1)
        mid /= np.linalg.norm(mid, axis=1, keepdims=True)
        m = inv.reshape(3, -1).T + len(v)
        v = np.vstack([v, mid])
        a, b, c = f[:, 0], f[:, 1], f[:, 2]
        ab, bc, ca = m[:, 0], m[:, 1], m[:, 2]
        f = np.vstack([np.column_stack([a, ab, ca]), np.column_stack([b, bc, ab]),
                       np.column_stack([c, ca, bc]), np.column_stack([ab, bc, ca])])
    return v, f


def sphere_triangles(center: Any, radius: float, subdivisions: int = 3) -> Triangles:
    v, f = icosphere(subdivisions)
    return v * float(radius) + np.asarray(center, dtype=float), f


def box_triangles(center: Any, size: Any) -> Triangles:
    """An axis-aligned box: ``center`` [m], full edge lengths ``size`` [m]; 12 triangles."""
    corners = np.array([[x, y, z] for x in (-0.5, 0.5) for y in (-0.5, 0.5) for z in (-0.5, 0.5)])
    v = corners * np.asarray(size, dtype=float) + np.asarray(center, dtype=float)
    # corner index = 4 ix + 2 iy + iz
    f = np.array([[0, 1, 3], [0, 3, 2], [4, 6, 7], [4, 7, 5],      # x−, x+
                  [0, 4, 5], [0, 5, 1], [2, 3, 7], [2, 7, 6],      # y−, y+
                  [0, 2, 6], [0, 6, 4], [1, 5, 7], [1, 7, 3]])     # z−, z+
    return v, f


def capsule_triangles(a: Any, b: Any, radius: float, subdivisions: int = 3) -> Triangles:
    """A capsule: the unit sphere's upper half moved to ``b``, its lower half at ``a``."""
    a, b = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
    axis = b - a
    length = float(np.linalg.norm(axis))
    z = axis / length
    x, y = perpendicular_basis(z)
    v, f = icosphere(subdivisions)
    local = v * float(radius)
    shift = np.where(local[:, 2:3] > 0, length, 0.0)
    return a + local[:, :1] * x + local[:, 1:2] * y + (local[:, 2:3] + shift) * z, f


def plane_triangles(point: Any, normal: Any, size: float = 1.6) -> Triangles:
    """A square patch of a plane (``size`` [m] on a side), two-sided."""
    n = np.asarray(normal, dtype=float)
    n = n / np.linalg.norm(n)
    x, y = perpendicular_basis(n)
    p = np.asarray(point, dtype=float)
    h = size / 2
    v = np.array([p - h * x - h * y, p + h * x - h * y, p + h * x + h * y, p - h * x + h * y])
    f = np.array([[0, 1, 2], [0, 2, 3], [0, 2, 1], [0, 3, 2]])
    return v, f


def obstacle_triangles(obstacle: Any) -> Triangles:
    """``(vertices [m], faces)`` of any obstacle kind (its ``triangles()`` method)."""
    return obstacle.triangles()


__all__ = ["box_triangles", "capsule_triangles", "icosphere", "obstacle_triangles",
           "plane_triangles", "sphere_triangles"]
