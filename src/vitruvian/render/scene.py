"""Scene meshes for the rasteriser: obstacles (any kind with ``triangles()``) and targets."""

from __future__ import annotations

from typing import Any

import numpy as np

from vitruvian.render.raster import SceneMesh, vertex_normals
from vitruvian.render.shapes import obstacle_triangles, sphere_triangles

TARGET_COLOR = (0.85, 0.16, 0.12)
OBSTACLE_COLOR = (0.42, 0.56, 0.72)


def obstacle_mesh(obstacle: Any, *, color: tuple[float, float, float] = OBSTACLE_COLOR
                  ) -> SceneMesh:
    """The :class:`SceneMesh` of an obstacle object (anything with ``triangles()`` and
    ``type``): planes are drawn two-sided and slightly translucent."""
    v, f = obstacle_triangles(obstacle)
    return triangles_mesh(np.asarray(v, dtype=float), np.asarray(f),
                          plane=getattr(obstacle, "type", "") == "plane", color=color)


def triangles_mesh(vertices: np.ndarray, faces: np.ndarray, *, plane: bool = False,
                   color: tuple[float, float, float] = OBSTACLE_COLOR) -> SceneMesh:
    """An obstacle's triangles ``(vertices (n, 3) [m], faces (m, 3))`` as a
    :class:`SceneMesh` (``plane``: two-sided, opacity 0.85)."""
    if plane:
        faces = np.vstack([faces, faces[:, ::-1]])
    return SceneMesh(vertices, faces, vertex_normals(vertices, faces), None, color, 0.15,
                     wire=False, opacity=0.85 if plane else 1.0)


def target_mesh(position: Any, radius: float = 0.018, *,
                color: tuple[float, float, float] = TARGET_COLOR) -> SceneMesh:
    """A target as a small sphere (``radius`` [m]) at ``position`` [m]."""
    v, f = sphere_triangles(position, radius, subdivisions=3)
    return SceneMesh(v, f, vertex_normals(v, f), None, color, 0.5, wire=False)


__all__ = ["OBSTACLE_COLOR", "TARGET_COLOR", "obstacle_mesh", "target_mesh", "triangles_mesh"]
