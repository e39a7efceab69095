"""The environment a manikin works in: obstacle meshes (CAD geometry), and the tools built on
them (seating, sight lines, vehicle packages).

Each module imports its optional dependencies itself (``trimesh`` and ``coal`` for meshes), so
``import vitruvian.environment`` works with the core install alone.
"""

from __future__ import annotations

from vitruvian.io.mesh_files import placement_matrix, read_mesh
from vitruvian.render.shapes import obstacle_triangles
from vitruvian.tasks.mesh import MeshObstacle

__all__ = ["MeshObstacle", "obstacle_triangles", "placement_matrix", "read_mesh"]
