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
"""

from vitruvian.render.material import CLAY, SKIN, Material, skin_texture, texture_image
from vitruvian.render.raster import (
    STYLES,
    VIEWS,
    Picture,
    SceneMesh,
    png_bytes,
    render_meshes,
    skin_scene_mesh,
    vertex_normals,
    write_png,
)
from vitruvian.render.scene import (
    OBSTACLE_COLOR,
    TARGET_COLOR,
    obstacle_mesh,
    target_mesh,
    triangles_mesh,
)
from vitruvian.render.shapes import (
    Triangles,
    box_triangles,
    capsule_triangles,
    icosphere,
    obstacle_triangles,
    plane_triangles,
    sphere_triangles,
)

__all__ = [
    "CLAY",
    "OBSTACLE_COLOR",
    "SKIN",
    "STYLES",
    "TARGET_COLOR",
    "VIEWS",
    "Material",
    "Picture",
    "SceneMesh",
    "Triangles",
    "box_triangles",
    "capsule_triangles",
    "icosphere",
    "obstacle_mesh",
    "obstacle_triangles",
    "plane_triangles",
    "png_bytes",
    "render_meshes",
    "skin_scene_mesh",
    "skin_texture",
    "sphere_triangles",
    "target_mesh",
    "texture_image",
    "triangles_mesh",
    "vertex_normals",
    "write_png",
]
