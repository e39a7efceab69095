"""Inverse dynamics (recursive Newton–Euler, numbers and CasADi), loads, joint power and
work, ground reaction and the zero-moment point.

>>> import numpy as np, vitruvian as vt
>>> from vitruvian import dynamics
>>> model = vt.Model.from_anthropometry()
>>> q = model.neutral; zero = np.zeros(model.n_dof)
>>> result = dynamics.rnea(model, q, zero, zero)
>>> round(float(result.root_force[2]) / 9.81, 3) == round(model.total_mass, 3)
True

The foot geometry behind :func:`support_polygon`, the load-file reader and the DOF selection
stay in :mod:`~vitruvian.dynamics.balance`, :mod:`~vitruvian.dynamics.loads` and
:mod:`~vitruvian.dynamics.rnea`.
"""

from vitruvian.dynamics.balance import (
    ground_reaction,
    joint_power,
    mechanical_work,
    support_polygon,
    zero_moment_point,
)
from vitruvian.dynamics.loads import Force, Load, Moment, PointMass
from vitruvian.dynamics.rnea import GRAVITY, RneaResult, joint_torques, rnea

__all__ = [
    "GRAVITY",
    "Force",
    "Load",
    "Moment",
    "PointMass",
    "RneaResult",
    "ground_reaction",
    "joint_power",
    "joint_torques",
    "mechanical_work",
    "rnea",
    "support_polygon",
    "zero_moment_point",
]
