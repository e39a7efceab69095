"""Objectives of a posture problem: weighted human performance measures
(Abdel-Malek et al. 2006, §3.1).

Each objective is a :class:`vitruvian.measures.Measure` with a weight; a problem minimises the
weighted sum (Marler & Arora 2004). Names are the task-file keys. The five Santos measures live
in :mod:`vitruvian.measures.core` (re-exported here); the human-like measure is defined here.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, ClassVar

from vitruvian import measures
from vitruvian.errors import ProblemError
from vitruvian.measures.core import (
    DISCOMFORT_G,
    MEASURES,
    DeltaPotentialEnergy,
    Discomfort,
    Effort,
    JointDisplacement,
    Measure,
    Vision,
    measure_class,
    register_measure,
)
from vitruvian.measures.human_like import (
    HUMAN_LIKE_ELEVATION_RHYTHM,
    HUMAN_LIKE_GIRDLE_LIMIT_WEIGHT,
    HUMAN_LIKE_GIRDLE_WEIGHT,
    HUMAN_LIKE_INITIAL_SHARE,
    HUMAN_LIKE_LIMIT_WEIGHT,
)
from vitruvian.model import Model


@register_measure
@dataclass(frozen=True)
class HumanLike(Measure):
    """The human-like measure (:func:`vitruvian.measures.human_like`): discomfort with a
    moving shoulder girdle that follows the scapulohumeral rhythm, and a share of the
    displacement from the initial posture. The default objective of a posture problem;
    calibration and validation in docs/validation.md.

    Attributes:
        girdle_weight: Region weight of the clavicle DOFs (Santos discomfort: 1e8).
        initial_share: Share α in [0, 1] of the displacement from the initial posture.
        elevation_rhythm: Clavicle elevation per humerothoracic elevation [rad/rad].
        limit_weight: Weight of the joint-limit penalties (discomfort: 1).
        girdle_limit_weight: Weight of the clavicle DOFs' limit penalties (None: as
            ``limit_weight``).
    """

    girdle_weight: float = HUMAN_LIKE_GIRDLE_WEIGHT
    initial_share: float = HUMAN_LIKE_INITIAL_SHARE
    elevation_rhythm: float = HUMAN_LIKE_ELEVATION_RHYTHM
    limit_weight: float = HUMAN_LIKE_LIMIT_WEIGHT
    girdle_limit_weight: float | None = HUMAN_LIKE_GIRDLE_LIMIT_WEIGHT
    name: ClassVar[str] = "human_like"
    solver_scale: ClassVar[float] = DISCOMFORT_G

    def __post_init__(self) -> None:
        super().__post_init__()
        if not self.girdle_weight > 0:
            raise ProblemError(f"girdle_weight of 'human_like' must be positive; got "
                               f"{self.girdle_weight!r}.")
        if not 0.0 <= self.initial_share <= 1.0:
            raise ProblemError(f"initial_share of 'human_like' must be within [0, 1]; got "
                               f"{self.initial_share!r}.")

    def value(self, model: Model, q: Any, *, dofs: Any, q_initial: Any, look_at: Any) -> Any:
        return measures.human_like(model, q, model.neutral if q_initial is None else q_initial,
                                   girdle_weight=self.girdle_weight,
                                   initial_share=self.initial_share,
                                   elevation_rhythm=self.elevation_rhythm,
                                   limit_weight=self.limit_weight,
                                   girdle_limit_weight=self.girdle_limit_weight, dofs=dofs)


#: The measures known by name (the same dict as :data:`vitruvian.measures.MEASURES`).
OBJECTIVES: dict[str, type[Measure]] = MEASURES


def objective_from_name(name: str, weight: float) -> Measure:
    """The registered measure ``name`` with this weight (task files)."""
    return measure_class(name)(weight=weight)


__all__ = ["OBJECTIVES", "DeltaPotentialEnergy", "Discomfort", "Effort", "HumanLike",
           "JointDisplacement", "Measure", "Vision", "objective_from_name"]
