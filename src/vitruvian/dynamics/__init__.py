"""Inverse dynamics (recursive Newton–Euler, numbers and CasADi), loads, joint power and
work, ground reaction and the zero-moment point.

>>> import numpy as np, vitruvian as vt
>>> from vitruvian import dynamics
>>> model = vt.Model.from_anthropometry()
>>> q = model.neutral; zero = np.zeros(model.n_dof)
>>> result = dynamics.rnea(model, q, zero, zero)
>>> round(float(result.root_force[2]) / 9.81, 3) == round(model.total_mass, 3)
True
"""

from vitruvian.dynamics.balance import (
    FOOT_BREADTH_FRACTION,
    foot_corners,
    ground_reaction,
    joint_power,
    mechanical_work,
    polygon_halfplanes,
    support_polygon,
    zero_moment_point,
)
from vitruvian.dynamics.loads import Force, Load, Moment, PointMass, load_from_dict
from vitruvian.dynamics.rnea import GRAVITY, RneaResult, joint_torques, relevant_dofs, rnea

__all__ = [
    "FOOT_BREADTH_FRACTION",
    "GRAVITY",
    "Force",
    "Load",
    "Moment",
    "PointMass",
    "RneaResult",
    "foot_corners",
    "ground_reaction",
    "joint_power",
    "joint_torques",
    "load_from_dict",
    "mechanical_work",
    "polygon_halfplanes",
    "relevant_dofs",
    "rnea",
    "support_polygon",
    "zero_moment_point",
]
