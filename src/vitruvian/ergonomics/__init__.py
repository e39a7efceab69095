"""Ergonomic assessment of postures and motions.

Observational scores from 3D postures (RULA, McAtamney & Corlett 1993; REBA, Hignett &
McAtamney 2000; OWAS, Karhu et al. 1977), the revised NIOSH lifting equation (Waters et al.
1993), L5/S1 compression and shear (static single-equivalent-muscle model), joint strength as
"% capable", and muscle fatigue (three-compartment model, Xia & Frey-Law 2008).

>>> import vitruvian as vt
>>> model = vt.Model.from_anthropometry(sex="female", percentile=50)
>>> vt.ergonomics.rula(model, model.neutral).score in range(1, 8)
True

The package exports each method's entry point and result; the rest stays in its module:
joint angles (:mod:`~vitruvian.ergonomics.angles`), score series and lookup tables
(:mod:`~vitruvian.ergonomics.rula`, ``reba``, ``owas``), lifting geometry and the
composite index (:mod:`~vitruvian.ergonomics.niosh`), strength norms
(:mod:`~vitruvian.ergonomics.strength`), fatigue parameters and endurance times
(:mod:`~vitruvian.ergonomics.fatigue`), input reading (:mod:`~vitruvian.ergonomics.assess`).
"""

from vitruvian.ergonomics.assess import Assessment, assess
from vitruvian.ergonomics.fatigue import FatigueHistory, fatigue_from_motion
from vitruvian.ergonomics.l5s1 import L5S1Result, l5s1_load
from vitruvian.ergonomics.niosh import LiftingTask, NioshResult, niosh_lifting
from vitruvian.ergonomics.objective import RulaSurrogate
from vitruvian.ergonomics.owas import OwasResult, owas
from vitruvian.ergonomics.reba import RebaResult, reba
from vitruvian.ergonomics.report import write_report
from vitruvian.ergonomics.rula import RulaResult, rula
from vitruvian.ergonomics.strength import StrengthResult, percent_capable

__all__ = [
    "Assessment",
    "FatigueHistory",
    "L5S1Result",
    "LiftingTask",
    "NioshResult",
    "OwasResult",
    "RebaResult",
    "RulaResult",
    "RulaSurrogate",
    "StrengthResult",
    "assess",
    "fatigue_from_motion",
    "l5s1_load",
    "niosh_lifting",
    "owas",
    "percent_capable",
    "reba",
    "rula",
    "write_report",
]
