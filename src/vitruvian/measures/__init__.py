"""Human performance measures (Abdel-Malek et al. 2006, §3.1; Abdel-Malek & Arora 2013).

Each measure is a pure function of ``(model, q, ...)`` that evaluates on numbers — ``q`` of
shape ``(n_dof,)`` or a batch ``(..., n_dof)`` — and builds a CasADi expression when ``q`` is
symbolic, from one code path. Lower is better for every measure.

:class:`Measure` is the public base of the weighted measures a problem minimises (a
user-defined measure subclasses it, see docs/extending.md); :data:`MEASURES` is the one
registry of them by name and :data:`REPORTED_MEASURES` the ones every result reports.

>>> import vitruvian as vt
>>> model = vt.Model.from_anthropometry()
>>> round(float(vt.measures.joint_displacement(model, model.neutral)), 12)
0.0

The human-like model's constants and the discomfort and vision constants stay in
:mod:`~vitruvian.measures.human_like` and :mod:`~vitruvian.measures.core`.
"""

from vitruvian.measures.core import (
    MEASURES,
    REPORTED_MEASURES,
    Measure,
    delta_potential_energy,
    discomfort,
    effort,
    joint_displacement,
    joint_limit_penalty,
    line_of_sight_angle,
    register_measure,
    reported_measures,
    vision,
)
from vitruvian.measures.human_like import human_like, humerothoracic_elevation

__all__ = [
    "MEASURES",
    "REPORTED_MEASURES",
    "Measure",
    "delta_potential_energy",
    "discomfort",
    "effort",
    "human_like",
    "humerothoracic_elevation",
    "joint_displacement",
    "joint_limit_penalty",
    "line_of_sight_angle",
    "register_measure",
    "reported_measures",
    "vision",
]
