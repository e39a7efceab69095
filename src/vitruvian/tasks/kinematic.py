"""Kinematic tasks: reach a point, orient a segment's axis, look at a point.

Targets and directions are NLP parameters (:class:`~vitruvian.tasks.base.Parameter`), so a
problem is built once and re-solved for new values (advanced IK, Abdel-Malek et al. 2006,
§3.4).
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import casadi
import numpy as np

from vitruvian.errors import ProblemError, UnknownNameError
from vitruvian.geometry import as_vector3, perpendicular_basis
from vitruvian.model import Model
from vitruvian.tasks.base import Context, Parameter, Task, Term

__all__ = ["LookAt", "Orientation", "Reach", "direction_parameters", "target_parameter"]


def target_parameter(describe: str = "target position") -> Parameter:
    """The ``"target"`` parameter of a point task: a 3-vector in metres, world frame, given
    with ``solve(targets={key: (x, y, z)})``."""
    return Parameter("target", 3, unit="m",
                     convert=lambda value, where: np.array(as_vector3(value, where)),
                     describe=describe, example="(x, y, z) in metres")


def direction_parameters(value: Any, where: str) -> np.ndarray:
    """A world direction as the 9 NLP numbers ``(d, p1, p2)``: the unit direction and two
    unit vectors perpendicular to it and to each other.

    Raises:
        ProblemError: not a finite nonzero 3-vector (names ``where``).
    """
    d = np.array(as_vector3(value, where, unit="-", nonzero=True))
    d = d / np.linalg.norm(d)
    p1, p2 = perpendicular_basis(d)
    return np.concatenate([d, p1, p2])


@dataclass(frozen=True)
class Reach(Task):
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
            object.__setattr__(self, "offset",
                               as_vector3(self.offset, f"offset of {self.point!r}"))
        if self.key is None:
            object.__setattr__(self, "key", self.point)

    def position(self, kin: Any) -> Any:
        """The point's world position [m] for a :class:`~vitruvian.kinematics.Kinematics`."""
        return kin.position(self.point, self.offset)

    def check(self, model: Model) -> None:
        names = set(model.landmark_names) | set(model.segment_names)
        if self.point not in names:
            raise UnknownNameError("landmark", self.point, model.landmark_names,
                                   where="reach task")
        if self.offset is not None and model.has_landmark(self.point):
            raise ProblemError(f"reach point {self.point!r} is a landmark; 'offset' applies "
                               f"to segment points only.")

    def parameters(self, context: Context) -> tuple[Parameter, ...]:
        return (target_parameter(),)

    def terms(self, context: Context, params: Mapping[str, Any]) -> tuple[Term, ...]:
        return (Term.equality(self.target_error(context, params), label="position"),)

    def target_error(self, context: Context, params: Mapping[str, Any]) -> Any:
        return self.position(context.kinematics) - params["target"]


@dataclass(frozen=True)
class Orientation(Task):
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
        axis = np.array(as_vector3(self.axis, f"orientation axis of {self.segment!r}",
                                   unit="-", nonzero=True))
        direction = np.array(as_vector3(self.direction, f"orientation direction of "
                                        f"{self.segment!r}", unit="-", nonzero=True))
        object.__setattr__(self, "axis", tuple(axis / np.linalg.norm(axis)))
        object.__setattr__(self, "direction", tuple(direction / np.linalg.norm(direction)))
        if self.key is None:
            axis_text = ",".join(f"{a:g}" for a in self.axis)
            object.__setattr__(self, "key", f"{self.segment}:{axis_text}")

    def check(self, model: Model) -> None:
        model.segment(self.segment)

    def parameters(self, context: Context) -> tuple[Parameter, ...]:
        default = tuple(direction_parameters(self.direction, "direction"))
        return (Parameter("direction", 9, default=default, unit="-",
                          convert=direction_parameters, describe="direction",
                          example="(x, y, z)"),)

    def terms(self, context: Context, params: Mapping[str, Any]) -> tuple[Term, ...]:
        v = casadi.mtimes(context.kinematics.orientation(self.segment), casadi.DM(self.axis))
        p = params["direction"]
        d, p1, p2 = p[0:3], p[3:6], p[6:9]
        return (Term.equality(casadi.vertcat(casadi.dot(v, p1), casadi.dot(v, p2)),
                              label="axis"),
                Term.inequality(casadi.dot(v, d), lower=0.0, label="sign"))


@dataclass(frozen=True)
class LookAt(Task):
    """Keep a point within a cone around a segment's viewing axis: the line of sight
    (the head's x axis at q = 0, from the mid-eye point) within ``max_angle`` of the target
    (Abdel-Malek et al. 2006, §3.1.2 use the same angle β in the vision measure; here it is a
    constraint).

    Args:
        key: Name of the looked-at point in ``solve(targets={key: xyz})`` [m].
        max_angle: Largest angle β between the line of sight and the target [rad].
        segment: The segment carrying the eyes.
        axis: The viewing axis in the segment frame.
        eye: The landmark the line of sight starts from.
    """

    key: str | None = "look_at"
    max_angle: float = math.radians(5.0)
    segment: str = "head"
    axis: tuple[float, float, float] = (1.0, 0.0, 0.0)
    eye: str = "eye_mid"

    def __post_init__(self) -> None:
        if not (isinstance(self.max_angle, (int, float)) and 0.0 < self.max_angle < math.pi):
            raise ProblemError(f"look-at {self.key!r}: max_angle must be in (0, π) rad; got "
                               f"{self.max_angle!r}.")
        axis = np.array(as_vector3(self.axis, f"look-at axis of {self.segment!r}", unit="-",
                                   nonzero=True))
        object.__setattr__(self, "axis", tuple(axis / np.linalg.norm(axis)))

    def check(self, model: Model) -> None:
        model.segment(self.segment)
        if not model.has_landmark(self.eye):
            raise UnknownNameError("landmark", self.eye, model.landmark_names,
                                   where="look-at task")

    def parameters(self, context: Context) -> tuple[Parameter, ...]:
        return (target_parameter("looked-at point"),)

    def terms(self, context: Context, params: Mapping[str, Any]) -> tuple[Term, ...]:
        kin = context.kinematics
        forward = casadi.mtimes(kin.orientation(self.segment), casadi.DM(self.axis))
        to_target = params["target"] - kin.position(self.eye)
        cosine = casadi.dot(forward, to_target) / casadi.sqrt(casadi.sumsqr(to_target) + 1e-12)
        return (Term.inequality(cosine, lower=math.cos(self.max_angle), label="cone"),)
