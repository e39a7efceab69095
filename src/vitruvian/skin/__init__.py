"""Appearance: an anthropometric skin, automatic skin weights, deformation and pictures.

The skin is generated from the model (sex, percentile, stature, mass): sized implicit
primitives per segment, blended smoothly, meshed by marching cubes, smoothed and decimated
(:mod:`~vitruvian.skin.shape`, :mod:`~vitruvian.skin.mesh`), bound to the skeleton by bone-heat
weights (:mod:`~vitruvian.skin.weights`), posed by linear-blend or dual-quaternion skinning
(:mod:`~vitruvian.skin.deform`) and drawn by the package's software rasteriser
(:mod:`vitruvian.render`), which needs no GPU or display.

Example (builds a skin, a few seconds)::

    import vitruvian as vt, vitruvian.skin as vs
    model = vt.Model.from_anthropometry(sex="female", percentile=5)
    skin = vs.build_skin(model)
    vertices = skin.pose(model, model.neutral, method="dqs")
    vs.render_posture(model, model.neutral, skin=skin, view="iso").save("out/neutral.png")

Optional dependencies (the ``skin`` extra): scikit-image (marching cubes) and
fast-simplification (decimation); the renderer and the file writers need only numpy.
"""

from vitruvian.render.material import CLAY, SKIN, Material, skin_texture, texture_image
from vitruvian.render.raster import Picture, render_meshes, write_png
from vitruvian.skin.picture import render_posture, render_skin
from vitruvian.skin.shape import BIND_JOINTS, bind_posture
from vitruvian.skin.skin import Skin, build_skin, default_cache_dir

__all__ = [
           "BIND_JOINTS",
           "CLAY",
           "SKIN",
           "Material",
           "Picture",
           "Skin",
           "bind_posture",
           "build_skin",
           "default_cache_dir",
           "render_meshes",
           "render_posture",
           "render_skin",
           "skin_texture",
           "texture_image",
           "write_png",
]
