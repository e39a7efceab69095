"""Mesh environments: CAD geometry (STL, OBJ, PLY, glTF/GLB) as an obstacle the body keeps clear of.

A task, motion or zone file names the mesh, its length unit and where it sits:

.. code-block:: yaml

    obstacles:
      - type: mesh
        file: cockpit.glb            # relative to the task file
        units: mm                    # m or mm; required for STL, OBJ and PLY (they carry none)
        transform:                   # optional placement: a 4×4 matrix, or
          translation: [0.2, 0, 0]   #   metres, applied after the rotation
          rotation_deg: [0, 0, 90]   #   about the world x, then y, then z axis
          # quaternion: [w, x, y, z] #   instead of rotation_deg

The file's vertices are scaled to metres, rotated, then translated. glTF is in metres by its
specification, so ``units`` defaults to ``m`` there; its "+Y up" convention is *not* applied
automatically (vitruvian is +Z up): give ``rotation_deg: [90, 0, 0]`` to stand a Y-up file up.

Clearance: the mesh is held as a bounding-volume hierarchy of oriented boxes / rectangle swept
spheres (``coal.BVHModelOBBRSS``; Gottschalk, Lin & Manocha 1996, OBB-Tree; Larsen et al. 2000,
RSS) and each body sphere asks for the closest point of the mesh (``coal.distance``). For a
closed (watertight) mesh, a centre inside the solid is detected by the angle-weighted
pseudo-normal of the closest face, edge or vertex (Bærentzen & Aanæs 2005) and its clearance is
negative; an open mesh
(a surface) is kept clear from the side the sphere is on. The posture and motion problems use
the *locally constant normal* linearisation: with witness point w and unit normal n from the
query, ``n · (c(q) − w) − r ≥ 0`` is an inequality of the NLP whose (n, n·w + r) are
parameters, re-queried between solves until the clearance holds.

Needs the optional packages ``trimesh`` (reading) and ``coal`` (distance queries).
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from vitruvian.errors import InputError, MissingDependency
from vitruvian.io.mesh_files import FORMATS, UNITS, placement_matrix, read_mesh

#: Spheres farther than this from the mesh get an inactive constraint [m].
NEARBY = 0.05


def _import_coal() -> Any:
    try:
        import coal  # type: ignore[import-untyped]  # coal ships no stubs or py.typed
    except ImportError as err:  # pragma: no cover
        raise MissingDependency("mesh obstacle clearance", "environment", err) from err
    return coal


# ---------------------------------------------------------------------------- the obstacle
@dataclass(frozen=True, eq=False)
class MeshObstacle:
    """A triangle mesh (world frame, metres) the body keeps clear of.

    Build one with :meth:`from_file` (a CAD file) or :meth:`from_triangles`; the
    bounding-volume hierarchy is built on first use and rebuilt after unpickling.

    Attributes:
        vertices: (n, 3) [m], world frame.
        faces: (m, 3) vertex indices.
        file, units, transform: Where the mesh came from (for task files and pictures).
    """

    vertices: np.ndarray
    faces: np.ndarray
    file: str | None = None
    units: str = "m"
    transform: Any = None
    type: str = field(default="mesh", init=False)
    #: The posture/motion problems linearise this obstacle (witness point + normal).
    linearised: bool = field(default=True, init=False, repr=False)
    _cache: dict = field(default_factory=dict, init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        v = np.array(self.vertices, dtype=float)
        f = np.array(self.faces, dtype=np.int64)
        if v.ndim != 2 or v.shape[1] != 3 or not np.all(np.isfinite(v)):
            raise InputError(f"mesh obstacle vertices must be finite, shape (n, 3) [m]; got "
                             f"shape {v.shape}.")
        if f.ndim != 2 or f.shape[1] != 3 or f.shape[0] == 0:
            raise InputError(f"mesh obstacle has no faces (faces of shape {f.shape}); a mesh "
                             f"obstacle needs triangles.")
        if f.min() < 0 or f.max() >= len(v):
            raise InputError("mesh obstacle faces index vertices that do not exist.")
        v.setflags(write=False)
        f.setflags(write=False)
        object.__setattr__(self, "vertices", v)
        object.__setattr__(self, "faces", f)

    @classmethod
    def from_file(cls, path: str | Path, *, units: str | None = None, transform: Any = None,
                  base: Path | None = None, where: str | None = None) -> MeshObstacle:
        """Read an STL, OBJ, PLY, glTF or GLB file (see :func:`read_mesh`); a relative
        ``path`` is taken from ``base`` (the task file's folder)."""
        full = Path(path)
        if base is not None and not full.is_absolute():
            full = base / full
        vertices, faces = read_mesh(full, units=units, transform=transform,
                                    where=where or f"mesh obstacle {str(path)!r}")
        return cls(vertices, faces, file=str(path), units=units or FORMATS.get(
            full.suffix.lower()) or "m", transform=transform)

    @classmethod
    def from_triangles(cls, vertices: Any, faces: Any) -> MeshObstacle:
        """A mesh obstacle from world-frame vertices [m] and faces (e.g. a trimesh's)."""
        return cls(np.asarray(vertices, dtype=float), np.asarray(faces))

    def __getstate__(self) -> dict[str, Any]:
        return {**self.__dict__, "_cache": {}}

    def __setstate__(self, state: dict[str, Any]) -> None:
        self.__dict__.update(state)

    # ------------------------------------------------------------------ geometry
    def triangles(self) -> tuple[np.ndarray, np.ndarray]:
        """``(vertices (n, 3) [m], faces (m, 3))`` in the world frame."""
        return self.vertices, self.faces

    @property
    def n_triangles(self) -> int:
        return int(self.faces.shape[0])

    @property
    def _corners(self) -> np.ndarray:
        if "corners" not in self._cache:
            self._cache["corners"] = self.vertices[self.faces]
        return self._cache["corners"]

    @property
    def face_normals(self) -> np.ndarray:
        """Unit normals of the faces (right-hand rule on the vertex order)."""
        if "normals" not in self._cache:
            t = self._corners
            n = np.cross(t[:, 1] - t[:, 0], t[:, 2] - t[:, 0])
            length = np.linalg.norm(n, axis=1, keepdims=True)
            self._cache["normals"] = n / np.where(length > 0, length, 1.0)
        return self._cache["normals"]

    @property
    def closed(self) -> bool:
        """Whether the mesh bounds a solid (every edge shared by exactly two faces)."""
        if "closed" not in self._cache:
            edges = np.sort(np.concatenate([self.faces[:, [0, 1]], self.faces[:, [1, 2]],
                                            self.faces[:, [2, 0]]]), axis=1)
            _, counts = np.unique(edges, axis=0, return_counts=True)
            self._cache["closed"] = bool(np.all(counts == 2))
        return self._cache["closed"]

    def _feature_normals(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Angle-weighted vertex normals, edge normals (sum of the two faces') and each face's
        edge ids (edge j joins corners j and j + 1)."""
        if "features" not in self._cache:
            t, fn = self._corners, self.face_normals
            vertex_n = np.zeros_like(self.vertices)
            for j in range(3):
                e1 = t[:, (j + 1) % 3] - t[:, j]
                e2 = t[:, (j + 2) % 3] - t[:, j]
                cos = np.einsum("ij,ij->i", e1, e2) / np.maximum(
                    np.linalg.norm(e1, axis=1) * np.linalg.norm(e2, axis=1), 1e-300)
                np.add.at(vertex_n, self.faces[:, j], fn * np.arccos(np.clip(cos, -1, 1))[:, None])
            edges = np.sort(np.stack([self.faces, np.roll(self.faces, -1, axis=1)], axis=2),
                            axis=2).reshape(-1, 2)
            _, inverse = np.unique(edges, axis=0, return_inverse=True)
            inverse = inverse.reshape(-1)
            edge_n = np.zeros((inverse.max() + 1, 3))
            np.add.at(edge_n, inverse, np.repeat(fn, 3, axis=0))
            self._cache["features"] = (vertex_n, edge_n, inverse.reshape(-1, 3))
        return self._cache["features"]

    def _pseudo_normals(self, face: np.ndarray, witness: np.ndarray) -> np.ndarray:
        """The pseudo-normal of the feature of ``face`` that holds ``witness``."""
        vertex_n, edge_n, face_edges = self._feature_normals()
        t = self._corners[face]
        v0, v1, v2 = t[:, 1] - t[:, 0], t[:, 2] - t[:, 0], witness - t[:, 0]
        d00, d01, d11 = (np.einsum("ij,ij->i", a, b) for a, b in ((v0, v0), (v0, v1), (v1, v1)))
        d20, d21 = np.einsum("ij,ij->i", v2, v0), np.einsum("ij,ij->i", v2, v1)
        den = np.maximum(d00 * d11 - d01 * d01, 1e-300)
        b1 = (d11 * d20 - d01 * d21) / den
        b2 = (d00 * d21 - d01 * d20) / den
        bary = np.stack([1 - b1 - b2, b1, b2], axis=1)
        out = self.face_normals[face].copy()
        eps = 1e-6
        small = bary < eps
        for k in np.flatnonzero(small.sum(axis=1) == 1):          # on an edge
            opposite = int(np.argmax(small[k]))
            out[k] = edge_n[face_edges[face[k], (opposite + 1) % 3]]
        for k in np.flatnonzero(small.sum(axis=1) >= 2):          # at a vertex
            corner = int(np.argmax(bary[k]))
            out[k] = vertex_n[self.faces[face[k], corner]]
        return out

    def _bvh(self) -> Any:
        if "bvh" not in self._cache:
            coal = _import_coal()
            bvh = coal.BVHModelOBBRSS()
            bvh.beginModel(len(self.faces), len(self.vertices))
            bvh.addVertices(np.ascontiguousarray(self.vertices))
            bvh.addTriangles(np.ascontiguousarray(self.faces, dtype=np.int32))
            bvh.endModel()
            self._cache["bvh"] = bvh
            self._cache["probe"] = coal.Sphere(1e-9)
            self._cache["request"] = coal.DistanceRequest()
            self._cache["result"] = coal.DistanceResult()
            self._cache["identity"] = coal.Transform3s()
        return self._cache["bvh"]

    def closest_points(self, points: Any) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Signed distance of each point to the mesh, the closest mesh point and the unit
        direction from the mesh towards free space.

        Args:
            points: (n, 3) [m].

        Returns:
            ``(distance (n,) [m], negative inside a closed mesh; witness (n, 3) [m];
            normal (n, 3))``.
        """
        coal = _import_coal()
        bvh = self._bvh()
        probe, request, result, identity = (self._cache[k] for k in
                                            ("probe", "request", "result", "identity"))
        pts = np.atleast_2d(np.asarray(points, dtype=float))
        n = len(pts)
        witness = np.empty((n, 3))
        face = np.empty(n, dtype=np.int64)
        eye = np.eye(3)
        for k in range(n):
            result.clear()
            coal.distance(bvh, identity, probe, coal.Transform3s(eye, pts[k]), request, result)
            witness[k] = result.getNearestPoint1()
            face[k] = result.b1
        offset = pts - witness
        length = np.linalg.norm(offset, axis=1)
        face_n = self.face_normals[face]
        normal = np.where(length[:, None] > 1e-9, offset / np.maximum(length, 1e-300)[:, None],
                          face_n)
        distance = length
        if self.closed:
            # the sign from the angle-weighted pseudo-normal of the closest feature (face,
            # edge or vertex) is exact for a closed mesh (Bærentzen & Aanæs 2005)
            pseudo = self._pseudo_normals(face, witness)
            flip = np.flatnonzero(np.einsum("ij,ij->i", offset, pseudo) < 0)
            distance[flip] = -distance[flip]
            normal[flip] = np.where(length[flip, None] > 1e-9, -normal[flip], face_n[flip])
        return distance, witness, normal

    def clearance_numeric(self, p: Any, r: float) -> float:
        """Signed clearance [m] between a body sphere (centre p, radius r) and the mesh."""
        distance, _, _ = self.closest_points(np.asarray(p, dtype=float)[None])
        return float(distance[0] - r)

    def contact_parameters(self, centres: Any, radii: Any, *,
                           nearby: float = NEARBY) -> np.ndarray:
        """Linearised clearance parameters ``(n_x, n_y, n_z, n·w + r)`` for each sphere, so
        that ``n·c − (n·w + r) ≥ 0`` keeps it clear; spheres farther than ``nearby`` [m]
        get an inactive row (0, 0, 0, −1)."""
        centres = np.atleast_2d(np.asarray(centres, dtype=float))
        radii = np.broadcast_to(np.asarray(radii, dtype=float), (len(centres),))
        out = np.tile([0.0, 0.0, 0.0, -1.0], (len(centres), 1))
        # spheres far outside the mesh's bounding box need no query
        lo, hi = self.bounds
        outside = np.linalg.norm(np.maximum(np.maximum(lo - centres, centres - hi), 0.0), axis=1)
        near = np.flatnonzero(outside - radii <= nearby)
        if len(near) == 0:
            return out
        distance, witness, normal = self.closest_points(centres[near])
        rows = np.zeros((len(near), 4))
        rows[:, :3] = normal
        rows[:, 3] = np.einsum("ij,ij->i", normal, witness) + radii[near]
        far = distance - radii[near] > nearby
        rows[far] = (0.0, 0.0, 0.0, -1.0)
        out[near] = rows
        return out

    @property
    def bounds(self) -> tuple[np.ndarray, np.ndarray]:
        """The axis-aligned bounding box (lower, upper corner) [m]."""
        if "box" not in self._cache:
            self._cache["box"] = (self.vertices.min(axis=0), self.vertices.max(axis=0))
        return self._cache["box"]

    def clearance(self, p: Any, r: float) -> Any:
        """Not available symbolically: a mesh is linearised by the problems (see module)."""
        raise TypeError("a mesh obstacle has no closed-form clearance; the posture and motion "
                        "problems linearise it (contact_parameters)")

    def to_dict(self) -> dict[str, Any]:
        out: dict[str, Any] = {"type": "mesh", "file": self.file, "units": self.units}
        if self.transform is not None:
            out["transform"] = self.transform
        return out


def mesh_from_dict(data: Mapping[str, Any], *, base: Path | None = None,
                   where: str = "mesh obstacle") -> MeshObstacle:
    """A :class:`MeshObstacle` from its task-file form ``{type: mesh, file, units, transform}``."""
    known = {"type", "file", "units", "transform"}
    unknown = sorted(set(data) - known)
    if unknown:
        raise InputError(f"{where}: unknown field {unknown[0]!r}; a mesh obstacle has file, "
                         f"units (m or mm) and transform.")
    file = data.get("file")
    if not isinstance(file, str) or not file:
        raise InputError(f"{where}.file: expected a mesh file name (STL, OBJ, PLY, glTF, GLB), "
                         f"got {file!r}.")
    units = data.get("units")
    if units is not None and not isinstance(units, str):
        raise InputError(f"{where}.units: {units!r} is not known; expected m or mm.")
    full = Path(file) if base is None or Path(file).is_absolute() else base / file
    try:
        stat = full.stat()
        key: tuple | None = (str(full.resolve()), stat.st_mtime_ns, stat.st_size, units,
                             repr(data.get("transform")))
    except OSError:
        key = None                       # missing file: from_file raises the clear error
    if key is not None and key in _LOADED:
        return _LOADED[key]
    obstacle = MeshObstacle.from_file(file, units=units, transform=data.get("transform"),
                                      base=base, where=f"{where} ({file})")
    if key is not None:
        # task files are re-parsed often (viewer edits, studies of many manikins): keep the
        # last few meshes (immutable, their BVH built once)
        if len(_LOADED) >= 8:
            _LOADED.pop(next(iter(_LOADED)))
        _LOADED[key] = obstacle
    return obstacle


_LOADED: dict[tuple, MeshObstacle] = {}


__all__ = ["FORMATS", "UNITS", "MeshObstacle", "mesh_from_dict", "placement_matrix",
           "read_mesh"]
