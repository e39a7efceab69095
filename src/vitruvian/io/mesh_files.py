"""Triangle-mesh files for CAD, in metres: written as Wavefront OBJ (with normals) and binary
STL; read from STL, OBJ, PLY, glTF and GLB (through ``trimesh``) with a length unit and a
placement (:func:`read_mesh`, used by the mesh obstacles of :mod:`vitruvian.environment`).

Coordinates are the vitruvian world frame (x anterior, y left, z up); CAD tools that assume
millimetres can be given ``scale=1000``.
"""

from __future__ import annotations

import struct
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np

from vitruvian.errors import InputError, MissingDependency
from vitruvian.geometry import matrix_from_quaternion, rotation_xyz
from vitruvian.io.atomic import write_bytes_atomic, write_text_atomic

#: Length units a mesh file may be given in, and their size in metres.
UNITS = {"m": 1.0, "mm": 1e-3}
#: File kinds read, and whether the format fixes the unit (glTF: metres, by specification).
FORMATS = {".stl": None, ".obj": None, ".ply": None, ".gltf": "m", ".glb": "m"}


def _import_trimesh() -> Any:
    try:
        import trimesh
    except ImportError as err:  # pragma: no cover - trimesh is in the dev/skin installs
        raise MissingDependency("mesh obstacles", "skin", err) from err
    return trimesh


# ---------------------------------------------------------------------------- placement
def _numbers(value: Any, n: int, where: str, unit: str) -> np.ndarray:
    try:
        array = np.asarray(value, dtype=float).reshape(-1)
    except (TypeError, ValueError) as err:
        raise InputError(f"{where}: expected {n} numbers ({unit}), got {value!r}.") from err
    if array.size != n or not np.all(np.isfinite(array)):
        raise InputError(f"{where}: expected {n} finite numbers ({unit}), got {value!r}.")
    return array


def placement_matrix(transform: Any, *, where: str = "transform") -> np.ndarray:
    """The 4×4 placement ``T_world_mesh`` from a task-file ``transform``.

    Args:
        transform: None (identity), a 4×4 matrix (rigid, translation in metres), or a mapping
            with ``translation`` [m] and either ``rotation_deg`` (about world x, y, z, in that
            order) or ``quaternion`` (w, x, y, z).
        where: The field name used in error messages.

    Raises:
        InputError: non-finite numbers, a matrix that is not rigid, unknown keys.
    """
    if transform is None:
        return np.eye(4)
    if isinstance(transform, Mapping):
        known = {"translation", "rotation_deg", "quaternion"}
        unknown = sorted(set(transform) - known)
        if unknown:
            raise InputError(f"{where}: unknown key {unknown[0]!r}; expected translation (m) "
                             f"and rotation_deg (x, y, z) or quaternion (w, x, y, z).")
        if "rotation_deg" in transform and "quaternion" in transform:
            raise InputError(f"{where}: give rotation_deg or quaternion, not both.")
        T = np.eye(4)
        if "translation" in transform:
            t = _numbers(transform["translation"], 3, f"{where}.translation", "m")
            if np.max(np.abs(t)) > 1000.0:
                raise InputError(f"{where}.translation = {transform['translation']!r} m is out "
                                 f"of range (±1000 m); the translation is in metres.")
            T[:3, 3] = t
        if "rotation_deg" in transform:
            angles = _numbers(transform["rotation_deg"], 3, f"{where}.rotation_deg", "deg")
            T[:3, :3] = rotation_xyz(np.radians(angles))
        if "quaternion" in transform:
            quat = _numbers(transform["quaternion"], 4, f"{where}.quaternion", "w, x, y, z")
            if np.linalg.norm(quat) < 1e-12:
                raise InputError(f"{where}.quaternion must not be zero; got "
                                 f"{transform['quaternion']!r}.")
            T[:3, :3] = matrix_from_quaternion(quat)
        return T
    T = _numbers(transform, 16, where, "a 4×4 matrix, metres").reshape(4, 4)
    R = T[:3, :3]
    if not np.allclose(T[3], [0, 0, 0, 1], atol=1e-9) or \
            not np.allclose(R.T @ R, np.eye(3), atol=1e-6) or np.linalg.det(R) < 0:
        raise InputError(f"{where}: the 4×4 matrix must be a rigid placement (orthonormal "
                         f"rotation, last row 0 0 0 1); scale the file with 'units' instead.")
    return T


# ---------------------------------------------------------------------------- reading
def read_mesh(path: str | Path, *, units: str | None = None, transform: Any = None,
              where: str | None = None) -> tuple[np.ndarray, np.ndarray]:
    """Read a mesh file into world-frame triangles in metres.

    Args:
        path: An STL, OBJ, PLY, glTF or GLB file.
        units: "m" or "mm"; required for STL, OBJ and PLY (their files carry no unit).
        transform: See :func:`placement_matrix`.
        where: The obstacle's name in error messages (default the file name).

    Returns:
        ``(vertices (n, 3) [m], faces (m, 3))``.

    Raises:
        InputError: missing or unreadable file, an unknown format, no faces, missing or unknown
            units, a bad transform.
    """
    path = Path(path)
    where = where or f"mesh obstacle {str(path)!r}"
    suffix = path.suffix.lower()
    if suffix not in FORMATS:
        raise InputError(f"{where}: file kind {suffix or '(none)'!r} is not read; expected one "
                         f"of {', '.join(FORMATS)}.")
    if units is None:
        units = FORMATS[suffix]
        if units is None:
            raise InputError(f"{where}: units missing; {suffix[1:].upper()} files carry no "
                             f"length unit: give units: mm or units: m.")
    if units not in UNITS:
        raise InputError(f"{where}: units {units!r} is not known; expected one of "
                         f"{', '.join(UNITS)}.")
    T = placement_matrix(transform, where=f"{where}: transform")
    if not path.is_file():
        raise InputError(f"{where}: file {str(path)!r} does not exist.")
    trimesh = _import_trimesh()
    try:
        mesh = trimesh.load(str(path), force="mesh", process=True)
    except Exception as err:  # trimesh raises many kinds on a malformed file
        first = str(err).splitlines()[0] if str(err) else type(err).__name__
        raise InputError(f"{where}: not a readable {suffix[1:].upper()} mesh "
                         f"({first[:120]}).") from err
    faces = np.asarray(getattr(mesh, "faces", np.zeros((0, 3))), dtype=np.int64)
    vertices = np.asarray(getattr(mesh, "vertices", np.zeros((0, 3))), dtype=float)
    if faces.ndim != 2 or faces.shape[0] == 0 or vertices.shape[0] < 3:
        raise InputError(f"{where}: the file holds no triangles (a mesh with no faces, or not "
                         f"a {suffix[1:].upper()} file).")
    if not np.all(np.isfinite(vertices)):
        raise InputError(f"{where}: the file has non-finite vertex coordinates.")
    vertices = vertices * UNITS[units] @ T[:3, :3].T + T[:3, 3]
    return vertices, faces


def _check(vertices: np.ndarray, faces: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    v = np.asarray(vertices, float)
    f = np.asarray(faces, np.int64)
    if v.ndim != 2 or v.shape[1] != 3 or f.ndim != 2 or f.shape[1] != 3:
        raise InputError(f"mesh arrays have shapes {v.shape} and {f.shape}; expected (n, 3) "
                         "vertices [m] and (m, 3) triangles.")
    if len(f) and (f.min() < 0 or f.max() >= len(v)):
        raise InputError("mesh faces index vertices that do not exist.")
    return v, f


def signed_volume(vertices: np.ndarray, faces: np.ndarray) -> float:
    """The signed volume [m³] enclosed by a triangle mesh: positive when the triangles are
    counter-clockwise seen from outside (outward normals), negative when wound inward
    (divergence theorem: Σ v0 · (v1 × v2) / 6 over the triangles)."""
    v = np.asarray(vertices, dtype=float)
    f = np.asarray(faces, dtype=np.int64)
    if f.size == 0:
        return 0.0
    a, b, c = v[f[:, 0]], v[f[:, 1]], v[f[:, 2]]
    return float(np.einsum("ij,ij->i", a, np.cross(b, c)).sum() / 6.0)


def outward_faces(vertices: np.ndarray, faces: np.ndarray) -> np.ndarray:
    """``faces`` wound so that the enclosed volume is positive (normals point outward)."""
    f = np.asarray(faces, dtype=np.int64)
    return f[:, ::-1].copy() if signed_volume(vertices, f) < 0 else f


def write_obj(path: str | Path, vertices: np.ndarray, faces: np.ndarray, *,
              normals: np.ndarray | None = None, name: str = "vitruvian",
              scale: float = 1.0) -> Path:
    """Write a Wavefront OBJ (``v``, optional ``vn``, ``f`` 1-based) and return its path."""
    v, f = _check(vertices, faces)
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    unit = "m" if scale == 1 else f"m x {scale:g}"
    lines = [f"# vitruvian skin: {len(v)} vertices, {len(f)} triangles, units: {unit}",
             f"o {name}"]
    lines += [f"v {x:.6f} {y:.6f} {z:.6f}" for x, y, z in v * scale]
    if normals is not None:
        lines += [f"vn {x:.5f} {y:.5f} {z:.5f}" for x, y, z in np.asarray(normals, float)]
        lines += [f"f {a}//{a} {b}//{b} {c}//{c}" for a, b, c in f + 1]
    else:
        lines += [f"f {a} {b} {c}" for a, b, c in f + 1]
    return write_text_atomic(path, "\n".join(lines) + "\n")


def write_stl(path: str | Path, vertices: np.ndarray, faces: np.ndarray, *,
              name: str = "vitruvian", scale: float = 1.0) -> Path:
    """Write a binary STL (facet normals from the counter-clockwise triangles)."""
    v, f = _check(vertices, faces)
    tri = (v * scale)[f]                                           # (m, 3, 3)
    n = np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0])
    n /= np.maximum(np.linalg.norm(n, axis=1, keepdims=True), 1e-30)
    record = np.zeros(len(f), dtype=[("n", "<f4", 3), ("v", "<f4", (3, 3)), ("a", "<u2")])
    record["n"] = n
    record["v"] = tri
    header = f"vitruvian {name}".encode("ascii", "replace")[:80].ljust(80, b" ")
    return write_bytes_atomic(Path(path), header + struct.pack("<I", len(f)) + record.tobytes())
