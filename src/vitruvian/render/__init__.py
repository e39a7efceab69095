"""Pictures without a GPU: the software rasteriser, its materials and the scene meshes.

Every picture in the package is drawn here: skinned bodies (:mod:`vitruvian.skin`), posture
scenes, muscle tubes (:mod:`vitruvian.muscles`) and the textures of the glTF export
(:mod:`vitruvian.io`). It imports nothing of vitruvian but :mod:`vitruvian.errors` and
:mod:`vitruvian.geometry`, so any layer may draw.

* :mod:`~vitruvian.render.raster`: :class:`SceneMesh`, :func:`render_meshes` →
  :class:`Picture`, :func:`write_png`, :func:`vertex_normals`;
* :mod:`~vitruvian.render.material`: :class:`Material` (``SKIN``, ``CLAY``) and the procedural
  skin texture;
* :mod:`~vitruvian.render.shapes`: triangle meshes of the primitive obstacle shapes (sphere,
  box, capsule, plane) and :func:`obstacle_triangles` for any obstacle with ``triangles()``;
* :mod:`~vitruvian.render.scene`: obstacles and targets as :class:`SceneMesh` (one look for
  every scene picture).

The package exports what draws a picture; the primitive triangle meshes and scene colours stay in
:mod:`~vitruvian.render.shapes` and :mod:`~vitruvian.render.scene`.
"""

from vitruvian.render.material import CLAY, SKIN, Material
from vitruvian.render.raster import (
    STYLES,
    VIEWS,
    Picture,
    SceneMesh,
    png_bytes,
    render_meshes,
    vertex_normals,
    write_png,
)
from vitruvian.render.scene import obstacle_mesh, target_mesh

__all__ = [
    "CLAY",
    "SKIN",
    "STYLES",
    "VIEWS",
    "Material",
    "Picture",
    "SceneMesh",
    "obstacle_mesh",
    "png_bytes",
    "render_meshes",
    "target_mesh",
    "vertex_normals",
    "write_png",
]
