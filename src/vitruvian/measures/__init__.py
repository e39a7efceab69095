"""Human performance measures (seed §3.1; reference performance-measures.md).

Each measure is a pure function of ``(model, q, ...)`` that evaluates on numbers — ``q`` of
shape ``(n_dof,)`` or a batch ``(..., n_dof)`` — and builds a CasADi expression when ``q`` is
symbolic, from one code path. Lower is better for every measure.

>>> import vitruvian as vt
>>> model = vt.Model.from_anthropometry()
>>> round(float(vt.measures.joint_displacement(model, model.neutral)), 12)
0.0
"""

from vitruvian.measures.core import (
    DISCOMFORT_G,
    VISION_ACUITY_FACTOR,
    acuity,
    delta_potential_energy,
    discomfort,
    discomfort_region_weight,
    effort,
    joint_displacement,
    joint_limit_penalty,
    line_of_sight_angle,
    vision,
)

__all__ = [
    "DISCOMFORT_G",
    "VISION_ACUITY_FACTOR",
    "acuity",
    "delta_potential_energy",
    "discomfort",
    "discomfort_region_weight",
    "effort",
    "joint_displacement",
    "joint_limit_penalty",
    "line_of_sight_angle",
    "vision",
]
