"""Muscle lines coloured by activation in vitruvian's offscreen renderer (``vitruvian.skin``):
each effective path (wrap arcs included) becomes a thin tube, drawn inside a translucent skin.
"""

from __future__ import annotations

import dataclasses
from pathlib import Path
from typing import Any

import numpy as np


def activation_color(a: float) -> tuple[float, float, float]:
    """Blue (0) → white (0.5) → red (1), sRGB 0–1."""
    a = float(np.clip(a, 0.0, 1.0))
    blue, white, red = np.array([0.23, 0.30, 0.75]), np.array([0.87, 0.87, 0.87]), \
        np.array([0.71, 0.02, 0.15])
    c = blue + (white - blue) * 2 * a if a < 0.5 else white + (red - white) * (2 * a - 1)
    return (float(c[0]), float(c[1]), float(c[2]))


def _tube(points: np.ndarray, radius: float, sides: int) -> tuple[np.ndarray, np.ndarray]:
    keep = [0]
    for k in range(1, len(points)):
        if np.linalg.norm(points[k] - points[keep[-1]]) > 1e-6:
            keep.append(k)
    P = points[keep]
    if len(P) < 2:
        return np.zeros((0, 3)), np.zeros((0, 3), dtype=int)
    rings = []
    for k in range(len(P)):
        t = P[min(k + 1, len(P) - 1)] - P[max(k - 1, 0)]
        t /= np.linalg.norm(t)
        ref = np.array([0.0, 0.0, 1.0]) if abs(t[2]) < 0.9 else np.array([1.0, 0.0, 0.0])
        u = np.cross(t, ref)
        u /= np.linalg.norm(u)
        v = np.cross(t, u)
        angles = np.linspace(0, 2 * np.pi, sides, endpoint=False)
        rings.append(P[k] + radius * (np.outer(np.cos(angles), u) + np.outer(np.sin(angles), v)))
    vertices = np.vstack(rings)
    faces = []
    for k in range(len(P) - 1):
        for j in range(sides):
            a, b = k * sides + j, k * sides + (j + 1) % sides
            c, d = a + sides, b + sides
            faces += [(a, b, d), (a, d, c)]
    return vertices, np.array(faces, dtype=int)


def muscle_meshes(geometry: Any, q: Any, activations: Any, *, radius: float = 0.0035,
                  sides: int = 8) -> list[Any]:
    """One tube :class:`~vitruvian.render.SceneMesh` per line, coloured by activation."""
    from vitruvian.render import SceneMesh, vertex_normals

    meshes = []
    for P, a in zip(geometry.path_points(q).values(), np.asarray(activations, float),
                    strict=False):
        vertices, faces = _tube(np.asarray(P), radius * (1 + float(a)), sides)
        if len(faces):
            meshes.append(SceneMesh(vertices, faces, vertex_normals(vertices, faces), None,
                                    activation_color(a), 0.2, False))
    return meshes


def bone_meshes(model: Any, q: Any, *, radius: float = 0.009) -> list[Any]:
    """Grey tubes along the segments (origin to tip) of the trunk, arms and legs."""
    from vitruvian.kinematics import segment_poses
    from vitruvian.render import SceneMesh, vertex_normals

    poses = segment_poses(model, np.asarray(q, dtype=float))
    meshes = []
    for seg in model.segments:
        if seg.length < 0.03 or any(f in seg.name for f in ("index", "middle_", "ring",
                                                            "little", "thumb")):
            continue
        T = poses[seg.name]
        a, b = T[:3, 3], T[:3, :3] @ seg.tip + T[:3, 3]
        vertices, faces = _tube(np.array([a, b]), radius, 10)
        if len(faces):
            meshes.append(SceneMesh(vertices, faces, vertex_normals(vertices, faces), None,
                                    (0.80, 0.78, 0.72), 0.1, False))
    return meshes


def render_muscles(geometry: Any, q: Any, activations: Any, path: str | Path, *,
                   view: str = "front", width: int = 960, height: int = 960,
                   skin_opacity: float = 0.0) -> Path:
    """A PNG of the skeleton (grey tubes) with the muscle lines coloured by activation
    (blue 0 → white 0.5 → red 1; thicker when more active).

    Args:
        geometry: :class:`~vitruvian.muscles.MuscleGeometry` of a model on a vitruvian body.
        q: The posture (n_dof,) [rad]. activations: One per line, in [0, 1].
        path: Output PNG. view: ``front``, ``side``, ``top`` or ``iso``.
        skin_opacity: > 0 also draws the skin, translucent (it hides lines behind it).
    """
    from vitruvian.render.raster import render_meshes, skin_scene_mesh

    model = geometry.model.skeleton.model
    q = np.asarray(q, dtype=float)
    lines = muscle_meshes(geometry, q, activations)
    meshes = [*bone_meshes(model, q), *lines]
    if skin_opacity > 0:
        from vitruvian.skin import build_skin

        skin = build_skin(model, cache=True)
        body = skin_scene_mesh(skin.pose(model, q), skin.faces, skin.vertices, "solid")
        meshes.append(dataclasses.replace(body, opacity=skin_opacity))
    P = np.vstack([m.vertices for m in lines])
    lo, hi = P.min(0) - 0.08, P.max(0) + 0.08
    picture = render_meshes(meshes, view=view, width=width, height=height, floor=False,
                            frame_box=(lo, hi))
    return Path(picture.save(path))


__all__ = ["activation_color", "bone_meshes", "muscle_meshes", "render_muscles"]
