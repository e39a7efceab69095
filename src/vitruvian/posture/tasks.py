"""Tasks (constraints) of a posture problem: reach, orientation, environment obstacles.

Each task is a small frozen dataclass; :meth:`PostureProblem` turns it into CasADi constraint
expressions. Targets and directions are NLP parameters, so a problem is built once and
re-solved for new values (advanced IK).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import casadi
import numpy as np

from vitruvian.environment import shapes
from vitruvian.environment.mesh import MeshObstacle, mesh_from_dict
from vitruvian.errors import ProblemError
from vitruvian.geometry import as_vector3 as _vector3
from vitruvian.geometry import perpendicular_basis


@dataclass(frozen=True)
class Reach:
    """Put a point of the body on a world target (Abdel-Malek et al. 2006, Eq. 4; multiple
    end-effectors §3.3).

    Args:
        point: A landmark name (``right_index_tip``) or a segment name with ``offset``.
        offset: With a segment: the point in the segment frame [m].
        key: Name of the target in ``solve(targets={key: xyz})``; default ``point``.
    """

    point: str
    offset: tuple[float, float, float] | None = None
    key: str | None = None

    def __post_init__(self) -> None:
        if self.offset is not None:
            object.__setattr__(self, "offset", _vector3(self.offset, f"offset of {self.point!r}"))
        if self.key is None:
            object.__setattr__(self, "key", self.point)

    def position(self, kin: Any) -> Any:
        return kin.position(self.point, self.offset)


@dataclass(frozen=True)
class Orientation:
    """Point a local axis of a segment along a world direction (Abdel-Malek et al. 2006, §3.2).

    One constraint fixes two rotational DOFs; two on different axes fix the segment's
    orientation. Expressed as two equalities (the axis has no component across the direction)
    and one inequality (it points the same way).

    Args:
        segment: Segment name.
        axis: The local axis in the segment frame (normalised).
        direction: The world direction (normalised); may be changed per solve with
            ``solve(orientations={key: direction})``.
        key: Name used in ``solve``; default ``"<segment>:<axis>"``.
    """

    segment: str
    axis: tuple[float, float, float] = (0.0, 0.0, 1.0)
    direction: tuple[float, float, float] = (0.0, 0.0, 1.0)
    key: str | None = None

    def __post_init__(self) -> None:
        axis = np.array(_vector3(self.axis, f"orientation axis of {self.segment!r}", unit="-",
                                 nonzero=True))
        direction = np.array(_vector3(self.direction, f"orientation direction of "
                                      f"{self.segment!r}", unit="-", nonzero=True))
        object.__setattr__(self, "axis", tuple(axis / np.linalg.norm(axis)))
        object.__setattr__(self, "direction", tuple(direction / np.linalg.norm(direction)))
        if self.key is None:
            axis_text = ",".join(f"{a:g}" for a in self.axis)
            object.__setattr__(self, "key", f"{self.segment}:{axis_text}")


def _task_key(task: Reach | Orientation) -> str:
    """The key of a Reach or Orientation task (``__post_init__`` fills in the default)."""
    assert task.key is not None
    return task.key


# ---------------------------------------------------------------------------- obstacles
def _smooth_norm(v: Any) -> Any:
    return casadi.sqrt(casadi.sumsqr(v) + 1e-12)


@dataclass(frozen=True)
class SphereObstacle:
    """A sphere the body keeps clear of. center [m], radius [m]."""

    center: tuple[float, float, float]
    radius: float
    type: str = field(default="sphere", init=False)

    def __post_init__(self) -> None:
        object.__setattr__(self, "center", _vector3(self.center, "sphere obstacle center"))
        if not self.radius > 0:
            raise ProblemError(f"sphere obstacle radius must be > 0 m; got {self.radius!r}.")

    def clearance(self, p: Any, r: float) -> Any:
        """Signed clearance [m] between a body sphere (centre p, radius r) and the obstacle."""
        return _smooth_norm(p - casadi.DM(self.center)) - (r + self.radius)

    def clearance_numeric(self, p: np.ndarray, r: float) -> float:
        return float(np.linalg.norm(p - np.array(self.center)) - (r + self.radius))

    def triangles(self) -> tuple[np.ndarray, np.ndarray]:
        """``(vertices [m], faces)`` of the sphere, for pictures and the viewer."""
        return shapes.sphere_triangles(self.center, self.radius)


@dataclass(frozen=True)
class CapsuleObstacle:
    """A capsule (segment a–b swept by a radius) the body keeps clear of [m]."""

    a: tuple[float, float, float]
    b: tuple[float, float, float]
    radius: float
    type: str = field(default="capsule", init=False)

    def __post_init__(self) -> None:
        object.__setattr__(self, "a", _vector3(self.a, "capsule obstacle end a"))
        object.__setattr__(self, "b", _vector3(self.b, "capsule obstacle end b"))
        if not self.radius > 0:
            raise ProblemError(f"capsule obstacle radius must be > 0 m; got {self.radius!r}.")
        if np.linalg.norm(np.subtract(self.b, self.a)) < 1e-9:
            raise ProblemError("capsule obstacle ends a and b coincide; use a sphere.")

    def _closest(self, p: Any, xp: Any) -> Any:
        a, b = np.array(self.a), np.array(self.b)
        ab = b - a
        t = (xp.dot(p - a, ab) if xp is casadi else np.dot(p - a, ab)) / float(ab @ ab)
        t = xp.fmin(xp.fmax(t, 0.0), 1.0) if xp is casadi else min(max(t, 0.0), 1.0)
        return a + t * ab

    def clearance(self, p: Any, r: float) -> Any:
        return _smooth_norm(p - self._closest(p, casadi)) - (r + self.radius)

    def clearance_numeric(self, p: np.ndarray, r: float) -> float:
        return float(np.linalg.norm(p - self._closest(p, np)) - (r + self.radius))

    def triangles(self) -> tuple[np.ndarray, np.ndarray]:
        """``(vertices [m], faces)`` of the capsule, for pictures and the viewer."""
        return shapes.capsule_triangles(self.a, self.b, self.radius)


@dataclass(frozen=True)
class BoxObstacle:
    """An axis-aligned box (center, full size along x, y, z [m]) the body keeps clear of."""

    center: tuple[float, float, float]
    size: tuple[float, float, float]
    type: str = field(default="box", init=False)

    def __post_init__(self) -> None:
        object.__setattr__(self, "center", _vector3(self.center, "box obstacle center"))
        object.__setattr__(self, "size", _vector3(self.size, "box obstacle size"))
        if min(self.size) <= 0:
            raise ProblemError(f"box obstacle size must be positive in x, y and z [m]; got "
                               f"{self.size}.")

    def clearance(self, p: Any, r: float) -> Any:
        half = casadi.DM(np.array(self.size) / 2)
        u = casadi.sqrt((p - casadi.DM(self.center)) ** 2 + 1e-10) - half  # smooth |·| − h
        outside = casadi.sqrt(casadi.sumsqr(casadi.fmax(u, 0.0)) + 1e-12)
        inside = casadi.fmin(casadi.mmax(u), 0.0)
        return outside + inside - r

    def clearance_numeric(self, p: np.ndarray, r: float) -> float:
        u = np.abs(np.asarray(p) - np.array(self.center)) - np.array(self.size) / 2
        return float(np.linalg.norm(np.maximum(u, 0.0)) + min(u.max(), 0.0) - r)

    def triangles(self) -> tuple[np.ndarray, np.ndarray]:
        """``(vertices [m], faces)`` of the box, for pictures and the viewer."""
        return shapes.box_triangles(self.center, self.size)


@dataclass(frozen=True)
class PlaneObstacle:
    """A half-space boundary (floor, seat, wall): the body stays on the side ``normal``
    points to. point [m], normal (any length)."""

    point: tuple[float, float, float] = (0.0, 0.0, 0.0)
    normal: tuple[float, float, float] = (0.0, 0.0, 1.0)
    type: str = field(default="plane", init=False)

    def __post_init__(self) -> None:
        object.__setattr__(self, "point", _vector3(self.point, "plane obstacle point"))
        n = np.array(_vector3(self.normal, "plane obstacle normal", unit="-", nonzero=True))
        object.__setattr__(self, "normal", tuple(n / np.linalg.norm(n)))

    def clearance(self, p: Any, r: float) -> Any:
        return casadi.dot(p - casadi.DM(self.point), casadi.DM(self.normal)) - r

    def clearance_numeric(self, p: np.ndarray, r: float) -> float:
        return float(np.dot(np.asarray(p) - np.array(self.point), np.array(self.normal)) - r)

    def triangles(self) -> tuple[np.ndarray, np.ndarray]:
        """``(vertices [m], faces)`` of a 1.6 m square patch of the plane (two-sided)."""
        return shapes.plane_triangles(self.point, self.normal)


Obstacle = SphereObstacle | CapsuleObstacle | BoxObstacle | PlaneObstacle | MeshObstacle


def obstacle_from_dict(data: dict, *, base: Path | None = None,
                       where: str = "obstacle") -> Obstacle:
    """An obstacle from its task-file form, e.g. ``{"type": "box", "center": [...], ...}``;
    a mesh's ``file`` is taken relative to ``base`` (the task file's folder)."""
    kinds = {"sphere": SphereObstacle, "capsule": CapsuleObstacle, "box": BoxObstacle,
             "plane": PlaneObstacle}
    kind = data.get("type")
    if kind == "mesh":
        return mesh_from_dict(data, base=base, where=where)
    if kind not in kinds:
        raise ProblemError(f"obstacle type {kind!r} is not known; expected one of "
                           f"{', '.join(kinds)}, mesh.")
    fields = {k: v for k, v in data.items() if k != "type"}
    try:
        return kinds[kind](**fields)
    except TypeError as err:
        raise ProblemError(f"{kind} obstacle: {err}") from err


def obstacle_to_dict(obstacle: Obstacle) -> dict:
    if isinstance(obstacle, MeshObstacle):
        return obstacle.to_dict()
    out: dict[str, Any] = {"type": obstacle.type}
    for name in obstacle.__dataclass_fields__:
        if name != "type":
            value = getattr(obstacle, name)
            out[name] = list(value) if isinstance(value, tuple) else value
    return out


__all__ = [
    "BoxObstacle",
    "CapsuleObstacle",
    "MeshObstacle",
    "Obstacle",
    "Orientation",
    "PlaneObstacle",
    "Reach",
    "SphereObstacle",
    "obstacle_from_dict",
    "obstacle_to_dict",
    "perpendicular_basis",
]
