"""Objectives of a posture problem: weighted human performance measures (seed §3.1).

Each objective wraps one measure of :mod:`vitruvian.measures` with a weight; a problem
minimises the weighted sum (reference §8). Names are the task-file keys.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, ClassVar

from vitruvian import measures
from vitruvian.errors import ProblemError


@dataclass(frozen=True)
class _Objective:
    weight: float = 1.0
    name: ClassVar[str] = ""
    #: Internal factor that brings the measure's curvature near 1 for the solver; the
    #: reported objective and costs are unscaled.
    solver_scale: ClassVar[float] = 1.0

    def __post_init__(self) -> None:
        if not isinstance(self.weight, (int, float)) or not self.weight > 0:
            raise ProblemError(f"weight of {self.name!r} must be a positive number; got "
                               f"{self.weight!r}.")

    def value(self, model, q, *, dofs, q_initial, look_at) -> Any:  # pragma: no cover
        raise NotImplementedError


@dataclass(frozen=True)
class JointDisplacement(_Objective):
    """Σ w_i (q_i − q_i^N)² over the free DOFs (seed Eq. 5), w_i = 1/Δ_i²."""

    name: ClassVar[str] = "joint_displacement"

    def value(self, model, q, *, dofs, q_initial, look_at):
        return measures.joint_displacement(model, q, dofs=dofs)


@dataclass(frozen=True)
class Effort(_Objective):
    """Σ w_i (q_i − q_i^0)² from the initial posture over the free DOFs."""

    name: ClassVar[str] = "effort"

    def value(self, model, q, *, dofs, q_initial, look_at):
        return measures.effort(model, q, q_initial, dofs=dofs)


@dataclass(frozen=True)
class DeltaPotentialEnergy(_Objective):
    """Σ (m_k g Δh_k)² [J²] over the segments (reference §5)."""

    name: ClassVar[str] = "delta_potential_energy"
    solver_scale: ClassVar[float] = 1e-2

    def value(self, model, q, *, dofs, q_initial, look_at):
        return measures.delta_potential_energy(model, q)


@dataclass(frozen=True)
class Discomfort(_Objective):
    """Marler's discomfort over the free DOFs (reference §6)."""

    name: ClassVar[str] = "discomfort"
    solver_scale: ClassVar[float] = measures.DISCOMFORT_G

    def value(self, model, q, *, dofs, q_initial, look_at):
        return measures.discomfort(model, q, dofs=dofs)


@dataclass(frozen=True)
class Vision(_Objective):
    """Vision: acuity of the looked-at point, neck-limit penalty, head tilt (reference §7)."""

    name: ClassVar[str] = "vision"

    def value(self, model, q, *, dofs, q_initial, look_at):
        return measures.vision(model, q, look_at)


OBJECTIVES: dict[str, type[_Objective]] = {
    cls.name: cls for cls in (JointDisplacement, Effort, DeltaPotentialEnergy, Discomfort, Vision)
}


def objective_from_name(name: str, weight: float) -> _Objective:
    if name not in OBJECTIVES:
        import difflib

        close = difflib.get_close_matches(name, list(OBJECTIVES), n=1)
        hint = f" Did you mean {close[0]!r}?" if close else ""
        raise ProblemError(f"unknown measure {name!r}.{hint} Expected one of "
                           f"{', '.join(OBJECTIVES)}.")
    return OBJECTIVES[name](weight=weight)
