"""External loads for inverse dynamics: a mass held at a point, a force or a moment.

Each load is a small frozen dataclass. Points are landmark names, or segment names with an
``offset`` in the segment frame [m]. Forces and moments are given in the world frame
(x anterior, y left, z up).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from vitruvian.errors import ProblemError, UnknownNameError
from vitruvian.geometry import as_vector3
from vitruvian.model import Model


@dataclass(frozen=True)
class PointMass:
    """A mass carried rigidly at a body point (a box in the hand): its weight and its inertial
    force load the joints.

    Args:
        point: Landmark name (``right_palm``) or segment name (with ``offset``).
        mass: [kg], > 0.
        offset: With a segment: the point in the segment frame [m].
    """

    point: str
    mass: float
    offset: tuple[float, float, float] | None = None

    def __post_init__(self) -> None:
        if not isinstance(self.mass, (int, float)) or not self.mass > 0:
            raise ProblemError(f"load mass at {self.point!r} must be a positive number [kg]; "
                               f"got {self.mass!r}.")
        if self.offset is not None:
            object.__setattr__(self, "offset", as_vector3(self.offset, f"offset of {self.point!r}"))


@dataclass(frozen=True)
class Force:
    """A constant external force [N] (world frame) applied at a body point."""

    point: str
    force: tuple[float, float, float]
    offset: tuple[float, float, float] | None = None

    def __post_init__(self) -> None:
        object.__setattr__(self, "force",
                           as_vector3(self.force, f"force at {self.point!r}", unit="N"))
        if self.offset is not None:
            object.__setattr__(self, "offset", as_vector3(self.offset, f"offset of {self.point!r}"))


@dataclass(frozen=True)
class Moment:
    """A constant external moment [N·m] (world frame) applied to a segment."""

    segment: str
    moment: tuple[float, float, float]

    def __post_init__(self) -> None:
        object.__setattr__(self, "moment", as_vector3(self.moment, f"moment on {self.segment!r}",
                                                          unit="N·m"))


Load = PointMass | Force | Moment


def load_segment(model: Model, load: Load) -> tuple[int, np.ndarray]:
    """The segment index a load acts on and its point in the segment frame [m]."""
    if isinstance(load, Moment):
        return model.segment_index(load.segment), np.zeros(3)
    name, offset = load.point, load.offset
    if model.has_landmark(name):
        if offset is not None:
            raise ProblemError(f"{name!r} is a landmark; 'offset' applies to segments only.")
        lm = model.landmark(name)
        return model.segment_index(lm.segment), np.array(lm.position)
    if name in model.segment_names:
        return model.segment_index(name), np.zeros(3) if offset is None else np.array(offset)
    raise UnknownNameError("landmark", name, model.landmark_names + model.segment_names,
                           where="load")


def load_from_dict(data: dict) -> Load:
    """A load from its task-file form: ``{mass: 10, at: right_palm}``,
    ``{force: [0, 0, -50], at: right_palm}`` or ``{moment: [0, 0, 5], segment: right_hand}``."""
    data = dict(data)
    offset = data.pop("offset", None)
    try:
        if "mass" in data:
            return PointMass(data.pop("at"), float(data.pop("mass")), offset=offset)
        if "force" in data:
            return Force(data.pop("at"), data.pop("force"), offset=offset)
        if "moment" in data:
            return Moment(data.pop("segment"), data.pop("moment"))
    except KeyError as err:
        raise ProblemError(f"load {data!r} is missing {err.args[0]!r}.") from err
    raise ProblemError(f"load {data!r}: expected one of 'mass', 'force' or 'moment'.")


__all__ = ["Force", "Load", "Moment", "PointMass", "load_from_dict", "load_segment"]
