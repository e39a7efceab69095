"""Sight lines: what the manikin can see from its eye point past the environment mesh.

The eye point is the model's ``eye_mid`` landmark (midway between the eyes; Drillis & Contini
1966 eye height, see :mod:`vitruvian.model.human`) at the manikin's posture. The SAE J941
eyellipse (the statistical driver eye-location contour) is *not* used: its tables are not
reproduced here, so a study that needs it should give its eye points explicitly.

For each target the straight line from the eye is cast against the mesh (a vectorised
Möller & Trumbore 1997 ray–triangle test, numpy only): the target is **visible** when nothing is
hit before it. A target is rarely a point (a mirror, a display): a small cone of rays around the
line (half-angle ``cone_deg``, rays on a Vogel/sunflower spiral over the cone's disc) gives the
**obscured fraction**, the share of rays blocked before the target's distance.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np

from vitruvian.errors import ProblemError
from vitruvian.geometry import as_vector3, perpendicular_basis
from vitruvian.model import Model

#: DEFAULT half-angle of the cone around a sight line [rad] (1°: a 17 mm disc at 1 m).
CONE_HALF_ANGLE = math.radians(1.0)
#: DEFAULT number of rays over the cone (the central ray is one of them).
CONE_RAYS = 61


def _triangles(mesh: Any) -> tuple[np.ndarray, np.ndarray]:
    """(vertices (n, 3), faces (m, 3)) of a trimesh, a MeshObstacle or a (V, F) pair."""
    if isinstance(mesh, tuple) and len(mesh) == 2:
        vertices, faces = mesh
    else:
        vertices, faces = getattr(mesh, "vertices", None), getattr(mesh, "faces", None)
    if vertices is None or faces is None:
        raise ProblemError(f"sight lines need a triangle mesh (a trimesh, a MeshObstacle or a "
                           f"(vertices, faces) pair); got {type(mesh).__name__}.")
    v = np.asarray(vertices, dtype=float)
    f = np.asarray(faces, dtype=np.int64)
    if v.ndim != 2 or v.shape[1] != 3 or f.ndim != 2 or f.shape[1] != 3 or len(f) == 0:
        raise ProblemError(f"sight-line mesh must have vertices (n, 3) and faces (m, 3), m > 0; "
                           f"got {v.shape} and {f.shape}.")
    return v, f


def first_hits(origins: Any, directions: Any, mesh: Any, *, chunk: int = 2_000_000
               ) -> np.ndarray:
    """Distance along each ray to the first triangle it crosses (Möller & Trumbore 1997).

    Args:
        origins: Ray origins (k, 3) or (3,) [m].
        directions: Ray directions (k, 3), any length (normalised here).
        mesh: A trimesh, a :class:`~vitruvian.tasks.mesh.MeshObstacle` or
            ``(vertices, faces)``.
        chunk: Ray–triangle pairs evaluated at once (memory bound).

    Returns:
        (k,) distances [m]; ``inf`` where a ray hits nothing.
    """
    v, f = _triangles(mesh)
    d = np.atleast_2d(np.asarray(directions, dtype=float))
    o = np.broadcast_to(np.asarray(origins, dtype=float), d.shape)
    norms = np.linalg.norm(d, axis=1)
    if np.any(norms < 1e-12):
        raise ProblemError("a sight-line direction is the zero vector (target at the eye?).")
    d = d / norms[:, None]
    a, e1, e2 = v[f[:, 0]], v[f[:, 1]] - v[f[:, 0]], v[f[:, 2]] - v[f[:, 0]]
    out = np.full(len(d), np.inf)
    step = max(1, chunk // max(len(f), 1))
    for start in range(0, len(d), step):
        dd, oo = d[start:start + step, None, :], o[start:start + step, None, :]
        p = np.cross(dd, e2[None])
        det = np.einsum("rtk,tk->rt", p, e1)
        ok = np.abs(det) > 1e-12
        inv = np.where(ok, 1.0 / np.where(ok, det, 1.0), 0.0)
        s = oo - a[None]
        u = np.einsum("rtk,rtk->rt", s, p) * inv
        qv = np.cross(s, e1[None])
        w = np.einsum("rtk,rtk->rt", dd, qv) * inv
        t = np.einsum("rtk,tk->rt", qv, e2) * inv
        hit = ok & (u >= 0) & (w >= 0) & (u + w <= 1) & (t > 1e-9)
        out[start:start + step] = np.where(hit, t, np.inf).min(axis=1)
    return out


def eye_point(model: Model, q: Any) -> np.ndarray:
    """The eye point (3,) [m]: the ``eye_mid`` landmark at posture ``q``."""
    from vitruvian.kinematics import Kinematics

    return np.asarray(Kinematics(model, np.asarray(q, dtype=float)).position("eye_mid"))


def cone_directions(direction: Any, half_angle: float, n: int) -> np.ndarray:
    """``n`` unit directions spread evenly over a cone around ``direction`` (the first is the
    axis): a Vogel (sunflower) spiral on the cone's disc."""
    axis = np.asarray(direction, dtype=float)
    axis = axis / np.linalg.norm(axis)
    e1, e2 = perpendicular_basis(axis)
    k = np.arange(n)
    radius = math.tan(half_angle) * np.sqrt(k / max(n - 1, 1))
    phi = k * math.pi * (3.0 - math.sqrt(5.0))
    out = axis + radius[:, None] * (np.cos(phi)[:, None] * e1 + np.sin(phi)[:, None] * e2)
    return out / np.linalg.norm(out, axis=1, keepdims=True)


@dataclass(frozen=True)
class SightLine:
    """One target seen (or not) from the eye.

    Attributes:
        target: The target point (3,) [m].
        distance: Eye-to-target distance [m].
        visible: The central line reaches the target unobstructed.
        obscured_fraction: Share of the cone's rays blocked before the target (0–1).
        blocked_at: Distance [m] of the first obstruction on the central line (``inf``: none).
        down_angle: Angle of the line below the horizontal [rad] (positive = looking down).
    """

    target: np.ndarray
    distance: float
    visible: bool
    obscured_fraction: float
    blocked_at: float
    down_angle: float

    def to_dict(self) -> dict[str, Any]:
        return {"target": [float(v) for v in self.target], "distance_m": self.distance,
                "visible": self.visible, "obscured_fraction": self.obscured_fraction,
                "blocked_at_m": None if math.isinf(self.blocked_at) else self.blocked_at,
                "down_angle_deg": math.degrees(self.down_angle)}


def sight_lines(eye: Any, targets: Mapping[str, Any], mesh: Any, *,
                cone_half_angle: float = CONE_HALF_ANGLE, rays: int = CONE_RAYS,
                tolerance: float = 1e-3) -> dict[str, SightLine]:
    """Cast sight lines from ``eye`` to each target against ``mesh``.

    Args:
        eye: Eye point (3,) [m], e.g. :func:`eye_point`.
        targets: ``{name: (x, y, z)}`` [m].
        mesh: The environment (a trimesh, a MeshObstacle or ``(vertices, faces)``).
        cone_half_angle: Half-angle of the cone around each line [rad], 0–10°.
        rays: Rays over the cone (1–2000; 1 = the central line only).
        tolerance: A hit closer than this to the target [m] does not count (the target's
            own surface).

    Returns:
        ``{name: SightLine}``.
    """
    origin = np.array(as_vector3(eye, "eye point"))
    if not 0.0 <= cone_half_angle <= math.radians(10.0):
        raise ProblemError(f"cone_half_angle {cone_half_angle!r} rad is outside 0–10° "
                           f"(0–0.1745 rad).")
    if not 1 <= int(rays) <= 2000:
        raise ProblemError(f"rays {rays!r} is outside 1–2000.")
    out = {}
    for name, target in targets.items():
        p = np.array(as_vector3(target, f"sight-line target {name!r}"))
        line = p - origin
        distance = float(np.linalg.norm(line))
        if distance < 1e-6:
            raise ProblemError(f"sight-line target {name!r} is at the eye point.")
        dirs = cone_directions(line, cone_half_angle, int(rays))
        hits = first_hits(origin, dirs, mesh)
        # each cone ray ends on the plane through the target normal to the line
        reach = distance / (dirs @ (line / distance))
        blocked = hits < reach - tolerance
        out[name] = SightLine(
            target=p, distance=distance, visible=bool(not blocked[0]),
            obscured_fraction=float(np.mean(blocked)),
            blocked_at=float(hits[0]) if blocked[0] else math.inf,
            down_angle=float(math.asin(-line[2] / distance)))
    return out


__all__ = ["CONE_HALF_ANGLE", "CONE_RAYS", "SightLine", "cone_directions", "eye_point",
           "first_hits", "sight_lines"]
