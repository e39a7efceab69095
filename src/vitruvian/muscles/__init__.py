"""Musculoskeletal modelling: muscle paths with smooth wrapping, moment arms by automatic
differentiation, muscle forces by static optimisation (Abdel-Malek et al. 2006, §9), and OpenSim
``.osim`` reading.

>>> import vitruvian as vt, vitruvian.muscles
>>> model = vt.Model.from_anthropometry()
>>> msk = vt.muscles.upper_extremity(model)                   # 28 muscles, 38 action lines
>>> geometry = vt.muscles.MuscleGeometry(msk, coordinates=model.group("right_arm"))
>>> lengths, moment_arms = geometry.evaluate(model.neutral)  # (35,), (9, 35) [m]

The package exports what builds a muscle model and what runs it; OpenSim's path-point kinds
and functions (:mod:`~vitruvian.muscles.path`, :mod:`~vitruvian.muscles.functions`), the
skeleton adapters and the force components stay in their modules.
"""

from vitruvian.muscles.forces import muscle_activations
from vitruvian.muscles.geometry import MuscleGeometry
from vitruvian.muscles.osim import read_osim
from vitruvian.muscles.path import Muscle, MusculoskeletalModel, PathPoint, PathWrap
from vitruvian.muscles.static_opt import StaticOptimization, StaticOptimizationResult, solve_static
from vitruvian.muscles.torques import static_torques
from vitruvian.muscles.upper_extremity import upper_extremity
from vitruvian.muscles.wrapping import WrapCylinder, WrapEllipsoid, WrapSphere

__all__ = [
    "Muscle",
    "MuscleGeometry",
    "MusculoskeletalModel",
    "PathPoint",
    "PathWrap",
    "StaticOptimization",
    "StaticOptimizationResult",
    "WrapCylinder",
    "WrapEllipsoid",
    "WrapSphere",
    "muscle_activations",
    "read_osim",
    "solve_static",
    "static_torques",
    "upper_extremity",
]
