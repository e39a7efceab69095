"""Obstacle tasks: environment shapes the body keeps clear of, and self-collision.

The shapes (sphere, capsule, box, oriented box, plane; meshes in
:mod:`vitruvian.tasks.mesh`) give a signed clearance [m] between a body sphere and themselves,
symbolic for the NLP and numeric for checks. :class:`ObstacleClearance` keeps every moving body
sphere clear of a list of obstacles (meshes through their linearised contacts, NLP parameters
re-queried at the solution); :class:`SelfCollision` keeps the body's own sphere pairs apart
(Abdel-Malek et al. 2006, Eq. 7). Body spheres and pairs come from the problem through the
:class:`~vitruvian.tasks.base.Context`.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import casadi
import numpy as np

from vitruvian.errors import ProblemError
from vitruvian.geometry import as_vector3 as _vector3
from vitruvian.render import shapes
from vitruvian.tasks.base import Context, Parameter, Task, Term
from vitruvian.tasks.mesh import MeshObstacle, mesh_from_dict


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


@dataclass(frozen=True)
class OrientedBoxObstacle:
    """A box of any orientation the body keeps clear of (seat cushions and backrests).

    Args:
        center: Box centre [m], world frame.
        axes: Rotation whose columns are the box's local x, y, z axes in the world frame.
        size: Full edge lengths along the local axes [m].
    """

    center: tuple[float, float, float]
    axes: tuple[tuple[float, float, float], ...]
    size: tuple[float, float, float]
    type: str = field(default="oriented_box", init=False)

    def __post_init__(self) -> None:
        object.__setattr__(self, "center", _vector3(self.center, "oriented box center"))
        object.__setattr__(self, "size", _vector3(self.size, "oriented box size"))
        if min(self.size) <= 0:
            raise ProblemError(f"oriented box size must be positive [m]; got {self.size}.")
        R = np.asarray(self.axes, dtype=float)
        if R.shape != (3, 3) or not np.allclose(R.T @ R, np.eye(3), atol=1e-9):
            raise ProblemError("oriented box axes must be a 3×3 rotation (orthonormal columns).")
        object.__setattr__(self, "axes", tuple(tuple(float(v) for v in row) for row in R))

    @property
    def rotation(self) -> np.ndarray:
        return np.array(self.axes)

    def clearance(self, p: Any, r: float) -> Any:
        """Signed clearance [m] of a body sphere (centre ``p``, radius ``r``): smooth box SDF."""
        local = casadi.mtimes(casadi.DM(self.rotation.T), p - casadi.DM(self.center))
        half = casadi.DM(np.array(self.size) / 2)
        u = casadi.sqrt(local ** 2 + 1e-10) - half
        outside = casadi.sqrt(casadi.sumsqr(casadi.fmax(u, 0.0)) + 1e-12)
        inside = casadi.fmin(casadi.mmax(u), 0.0)
        return outside + inside - r

    def clearance_numeric(self, p: np.ndarray, r: float) -> float:
        local = self.rotation.T @ (np.asarray(p, dtype=float) - np.array(self.center))
        u = np.abs(local) - np.array(self.size) / 2
        return float(np.linalg.norm(np.maximum(u, 0.0)) + min(u.max(), 0.0) - r)

    def corners(self) -> np.ndarray:
        """The eight corners (8, 3) [m]."""
        signs = np.array([[x, y, z] for x in (-0.5, 0.5) for y in (-0.5, 0.5)
                          for z in (-0.5, 0.5)])
        return np.array(self.center) + (signs * np.array(self.size)) @ self.rotation.T

    def triangles(self) -> tuple[np.ndarray, np.ndarray]:
        """``(vertices (8, 3) [m], faces (12, 3))``, outward counter-clockwise."""
        f = np.array([[0, 1, 3], [0, 3, 2], [4, 6, 7], [4, 7, 5], [0, 4, 5], [0, 5, 1],
                      [2, 3, 7], [2, 7, 6], [0, 2, 6], [0, 6, 4], [1, 5, 7], [1, 7, 3]])
        return self.corners(), f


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


def _linearised(obstacle: Any) -> bool:
    return bool(getattr(obstacle, "linearised", False))


@dataclass(frozen=True)
class ObstacleClearance(Task):
    """Keep every body sphere a free DOF moves clear of the obstacles: one inequality block
    ``clearance ≥ 0`` [m] per obstacle. A mesh (``linearised``) enters as
    ``n·c(q) − (n·w + r) ≥ 0`` with its ``(n, n·w + r)`` per sphere in the ``"contacts"``
    parameter, which the solver loop re-queries at each solution (see
    :mod:`vitruvian.tasks.mesh`).

    Args:
        obstacles: The obstacles.
        key: The task's key.
    """

    obstacles: tuple[Any, ...] = ()
    key: str | None = "obstacles"

    def __post_init__(self) -> None:
        object.__setattr__(self, "obstacles", tuple(self.obstacles))

    def meshes(self) -> list[int]:
        """Indices of the linearised (mesh) obstacles."""
        return [m for m, o in enumerate(self.obstacles) if _linearised(o)]

    def parameters(self, context: Context) -> tuple[Parameter, ...]:
        meshes, moving = self.meshes(), context.moving_spheres
        if not meshes or not moving:
            return ()
        radii = np.array([context.spheres[k].radius for k in moving])
        centres = _numeric_centres(context, moving)

        def refresh(q: np.ndarray) -> np.ndarray:
            c = centres(q)
            return np.concatenate([self.obstacles[m].contact_parameters(c, radii).ravel()
                                   for m in meshes])

        return (Parameter("contacts", 4 * len(meshes) * len(moving), unit="m",
                          refresh=refresh, describe="mesh contacts"),)

    def terms(self, context: Context, params: Mapping[str, Any]) -> tuple[Term, ...]:
        moving = context.moving_spheres
        meshes = self.meshes()
        out = []
        for m, obstacle in enumerate(self.obstacles):
            if m in meshes:
                rows = params["contacts"]
                base = 4 * len(moving) * meshes.index(m)
                clear = [casadi.dot(rows[base + 4 * i:base + 4 * i + 3],
                                    context.sphere_centre(k)) - rows[base + 4 * i + 3]
                         for i, k in enumerate(moving)]
            else:
                clear = [obstacle.clearance(context.sphere_centre(k), context.spheres[k].radius)
                         for k in moving]
            if clear:
                out.append(Term.inequality(casadi.vertcat(*clear), label=f"obstacle {m}"))
        return tuple(out)


@dataclass(frozen=True)
class SelfCollision(Task):
    """Keep the body's own sphere pairs apart (Abdel-Malek et al. 2006, Eq. 7):
    ``‖c_i(q) − c_j(q)‖² − (R_i + R_j)² ≥ 0`` [m²] for each pair of ``context.pairs``."""

    key: str | None = "self_collision"

    def terms(self, context: Context, params: Mapping[str, Any]) -> tuple[Term, ...]:
        sp = context.spheres
        sep = [casadi.sumsqr(context.sphere_centre(i) - context.sphere_centre(j))
               - (sp[i].radius + sp[j].radius) ** 2 for i, j in context.pairs]
        return (Term.inequality(casadi.vertcat(*sep), label="pairs"),) if sep else ()


def _numeric_centres(context: Context, spheres: Sequence[int]) -> Any:
    """A numeric function ``q (n_dof,) -> centres (len(spheres), 3)`` [m] (compiled CasADi)."""
    from vitruvian.kinematics import Kinematics

    model = context.model
    q = casadi.SX.sym("q", model.n_dof)
    kin = Kinematics(model, q)
    fn = casadi.Function("vt_sphere_centres", [q], [casadi.horzcat(*[
        kin.position(context.spheres[k].segment, context.spheres[k].offset)
        for k in spheres])])

    def centres(q_value: np.ndarray) -> np.ndarray:
        return np.asarray(fn(np.asarray(q_value, dtype=float))).reshape(3, -1).T

    return centres


__all__ = [
    "BoxObstacle",
    "CapsuleObstacle",
    "MeshObstacle",
    "Obstacle",
    "ObstacleClearance",
    "OrientedBoxObstacle",
    "PlaneObstacle",
    "SelfCollision",
    "SphereObstacle",
    "obstacle_from_dict",
    "obstacle_to_dict",
]
