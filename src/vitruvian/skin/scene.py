"""Scene objects for pictures: the targets and obstacles of a task file.

The file is read by the one task-file reader, :mod:`vitruvian.io.taskfile` (posture, motion
and zone tasks alike, with the same rules and errors as ``vitruvian posture``); a picture
draws its ``targets`` and ``obstacles``:

.. code-block:: yaml

    targets:   [{point: right_index_tip, position: [0.55, -0.20, 1.10]}]
    obstacles: [{type: box, center: [0.6, 0, 0.7], size: [0.4, 0.8, 0.05]},
                {type: sphere, center: [0.5, 0.4, 1.4], radius: 0.1},
                {type: capsule, a: [0.4, -0.6, 0.2], b: [0.4, -0.6, 0.8], radius: 0.05},
                {type: plane, point: [0, 0, 0.7], normal: [0, 0, 1]},
                {type: mesh, file: desk.stl, units: mm, transform: {...}}]

Box ``size`` is the full edge lengths [m]. A task mapping given in memory may also list
obstacle objects (anything with ``triangles()`` and ``type``, e.g.
:class:`vitruvian.posture.BoxObstacle`) among its obstacles.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from vitruvian.errors import InputError
from vitruvian.io.taskfile import ObstacleSpec, TaskFile, read_task_file, validate_task
from vitruvian.render import SceneMesh, shapes, vertex_normals
from vitruvian.render.scene import OBSTACLE_COLOR, TARGET_COLOR


def icosphere(subdivisions: int = 2) -> tuple[np.ndarray, np.ndarray]:
    """Unit icosphere (vertices, faces), outward counter-clockwise."""
    return shapes.icosphere(subdivisions)


def grid_box(half: np.ndarray, n: int = 6) -> tuple[np.ndarray, np.ndarray]:
    """An axis-aligned box of half extents ``half`` with each face split n × n."""
    verts: list[np.ndarray] = []
    faces: list[np.ndarray] = []
    u = np.linspace(-1, 1, n + 1)
    for axis in range(3):
        for sign in (-1.0, 1.0):
            a1, a2 = [k for k in range(3) if k != axis]
            U, V = np.meshgrid(u, u, indexing="ij")
            P = np.zeros((n + 1, n + 1, 3))
            P[..., axis] = sign
            P[..., a1] = U
            P[..., a2] = V
            base = sum(len(x) for x in verts)
            idx = np.arange((n + 1) ** 2).reshape(n + 1, n + 1) + base
            q = np.stack([idx[:-1, :-1], idx[1:, :-1], idx[1:, 1:], idx[:-1, 1:]],
                         -1).reshape(-1, 4)
            tri = np.vstack([q[:, [0, 1, 2]], q[:, [0, 2, 3]]])
            # orient outward
            flat = P.reshape(-1, 3)
            normal = np.cross(flat[tri[0, 1] - base] - flat[tri[0, 0] - base],
                              flat[tri[0, 2] - base] - flat[tri[0, 0] - base])
            if normal[axis] * sign < 0:
                tri = tri[:, ::-1]
            verts.append(P.reshape(-1, 3))
            faces.append(tri)
    return np.vstack(verts) * half, np.vstack(faces)


def _obstacle_triangles(spec: ObstacleSpec, where: str,
                        base: Path | None) -> tuple[np.ndarray, np.ndarray]:
    """Triangles of a validated obstacle (boxes with split faces for crisp shading)."""
    if spec.type == "mesh":
        from vitruvian.tasks.mesh import mesh_from_dict

        return mesh_from_dict(spec.fields(), base=base, where=where).triangles()
    if spec.type == "box":
        assert spec.center is not None and spec.size is not None     # checked by the schema
        v, f = grid_box(0.5 * np.abs(np.asarray(spec.size, dtype=float)), 8)
        return v + np.asarray(spec.center, dtype=float), f
    if spec.type == "sphere":
        assert spec.center is not None and spec.radius is not None
        return shapes.sphere_triangles(spec.center, spec.radius)
    if spec.type == "capsule":
        assert spec.a is not None and spec.b is not None and spec.radius is not None
        if np.linalg.norm(np.subtract(spec.b, spec.a)) == 0:
            return shapes.sphere_triangles(spec.a, spec.radius)
        return shapes.capsule_triangles(spec.a, spec.b, spec.radius)
    point = spec.point if spec.point is not None else (0.0, 0.0, 0.0)
    normal = spec.normal if spec.normal is not None else (0.0, 0.0, 1.0)
    if not np.linalg.norm(normal) > 0:
        raise InputError(f"{where}.normal: {list(normal)!r} has zero length; give the plane's "
                         f"normal direction, e.g. [0, 0, 1].")
    v, f = shapes.plane_triangles(point, normal, 1.0)
    return v, f[:2]                                              # one side; doubled below


def _mesh(v: Any, f: Any, kind: str) -> SceneMesh:
    v, f = np.asarray(v, dtype=float), np.asarray(f)
    if kind == "plane":
        f = np.vstack([f, f[:, ::-1]])                          # two-sided
    return SceneMesh(v, f, vertex_normals(v, f), None, OBSTACLE_COLOR, 0.15, wire=False,
                     opacity=0.85 if kind == "plane" else 1.0)


def task_meshes(task: TaskFile) -> list[SceneMesh]:
    """Meshes for the targets and obstacles of a validated task file."""
    meshes: list[SceneMesh] = []
    sphere_v, sphere_f = icosphere(3)
    for target in task.spec.targets:
        v = sphere_v * 0.018 + np.asarray(target.position, dtype=float)
        meshes.append(SceneMesh(v, sphere_f, vertex_normals(v, sphere_f), None, TARGET_COLOR,
                                0.5, wire=False))
    for k, spec in enumerate(task.spec.obstacles):
        v, f = _obstacle_triangles(spec, f"{task.where}: obstacles[{k}]", task.base)
        meshes.append(_mesh(v, f, spec.type))
    return meshes


def scene_meshes(task: dict, *, base: Path | None = None,
                 where: str = "scene") -> list[SceneMesh]:
    """Meshes for the targets and obstacles of a task mapping (see the module docstring),
    validated as a task file is; obstacle objects among its obstacles are drawn with their
    own ``triangles()``, and a mesh's ``file`` is read relative to ``base``.

    Raises:
        InputError: the mapping breaks the task-file schema (the field path is named).
    """
    if not isinstance(task, dict):
        raise InputError(f"{where}: expected a task mapping with 'targets' and/or "
                         f"'obstacles', got {type(task).__name__}.")
    listed = task.get("obstacles")
    if not (isinstance(listed, (list, tuple)) and any(hasattr(o, "triangles") for o in listed)):
        return task_meshes(validate_task(task, where=where, base=base))
    given = [o for o in listed if not hasattr(o, "triangles")]
    checked = task_meshes(validate_task({**task, "obstacles": given}, where=where, base=base))
    n_targets = len(checked) - len(given)
    drawn = iter(checked[n_targets:])
    meshes = checked[:n_targets]
    for obstacle in listed:
        if hasattr(obstacle, "triangles"):
            v, f = obstacle.triangles()
            meshes.append(_mesh(v, f, str(getattr(obstacle, "type", ""))))
        else:
            meshes.append(next(drawn))
    return meshes


def read_scene(path: str | Path) -> list[SceneMesh]:
    """Scene meshes from a task YAML (or JSON) file; see the module docstring.

    Raises:
        InputError: the file is missing, not YAML/JSON, or breaks the task-file schema.
    """
    return task_meshes(read_task_file(path))


__all__ = ["grid_box", "icosphere", "read_scene", "scene_meshes", "task_meshes"]
