"""Pictures of a posture: the posed skin, optional task scene, floor grid (no GPU needed)."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from vitruvian.model import Model
from vitruvian.render.raster import Picture, SceneMesh, render_meshes, skin_scene_mesh
from vitruvian.skin.skin import Skin, build_skin


def render_skin(skin: Skin, vertices: np.ndarray, *, view: str = "iso", style: str = "solid",
                width: int = 1280, height: int = 720, scene: list[SceneMesh] | None = None,
                floor: bool = True, supersample: int = 2) -> Picture:
    """Render posed skin ``vertices`` (n, 3) [m] with optional scene meshes."""
    body = skin_scene_mesh(np.asarray(vertices, float), skin.faces, skin.vertices, style)
    meshes = [body, *(scene or [])]
    lo = body.vertices.min(0)
    hi = body.vertices.max(0)
    for m in scene or []:
        lo = np.minimum(lo, m.vertices.min(0))
        hi = np.maximum(hi, m.vertices.max(0))
    lo = np.minimum(lo, [lo[0], lo[1], 0.0])
    return render_meshes(meshes, view=view, style=style, width=width, height=height,
                         floor=floor, supersample=supersample, frame_box=(lo, hi))


def render_posture(model: Model, q: Any, *, skin: Skin | None = None, view: str = "iso",
                   style: str = "solid", width: int = 1280, height: int = 720,
                   scene: str | Path | dict | list[SceneMesh] | None = None,
                   method: str = "dqs", relax: bool = True, floor: bool = True,
                   supersample: int = 2) -> Picture:
    """A picture of ``model`` at posture ``q`` (a State or joint values (n_dof,) [rad or m]).

    Args:
        model: The body.
        q: The posture.
        skin: A skin built for ``model``; built (and cached on disk) when omitted.
        view: ``front``, ``side``, ``top`` or ``iso``.
        style: ``solid``, ``wireframe`` or ``textured``.
        width, height: Picture size [px].
        scene: A task YAML path, a task mapping, or scene meshes (targets, obstacles).
        method: Skinning method, ``"dqs"`` (default) or ``"lbs"``.
        relax: Untangle folded creases after skinning (see :meth:`Skin.pose`).
        floor: Draw the floor grid.
        supersample: Anti-aliasing factor per axis.

    Returns:
        The :class:`~vitruvian.render.Picture`; ``.save(path)`` writes a PNG.
    """
    from vitruvian.skin.scene import read_scene, scene_meshes

    if skin is None:
        skin = build_skin(model, cache=True)
    vertices = skin.pose(model, q, method=method, relax=relax)  # type: ignore[arg-type]
    if isinstance(scene, (str, Path)):
        scene = read_scene(scene)
    elif isinstance(scene, dict):
        scene = scene_meshes(scene)
    return render_skin(skin, vertices, view=view, style=style, width=width, height=height,
                       scene=scene, floor=floor, supersample=supersample)
