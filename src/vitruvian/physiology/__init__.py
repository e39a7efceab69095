"""Physiology: energy expenditure, oxygen uptake and heart rate over a task (Abdel-Malek et al.
2006, §8).

The avatar reports its vital signs as it works. A :class:`TaskProfile` (a :class:`Person` and a
sequence of phases: rest, walking, cycling, lifting, a given power or a power time series) is
turned into metabolic power (Harris–Benedict BMR + activity power), a steady-state oxygen demand
(Eq. 17), a transient oxygen uptake stepped once per second along three-exponential response
curves (Eqs. 18-22), stroke volume (Eq. 23) and heart rate by the Fick relation (Eq. 24).

Example:
    >>> import vitruvian.physiology as ph
    >>> man = ph.Person(sex="male", age=30, body_mass=75.0, stature=1.76)
    >>> profile = ph.TaskProfile(man, (ph.Rest(120), ph.Cycling(360, power=100), ph.Rest(300)))
    >>> result = ph.simulate(profile)
    >>> round(result.summary().peak_heart_rate)
    129

Files: :func:`load_profile` reads the YAML/JSON profile format of ``vitruvian heart``;
:func:`plot_heart_rate` (needs the ``plot`` extra) draws heart rate and VO2 against time.
"""

from __future__ import annotations

from vitruvian.physiology.activities import (
    ConstantPower,
    Cycling,
    Lifting,
    PowerSeries,
    Rest,
    TaskProfile,
    Walking,
)
from vitruvian.physiology.heart import HeartModel
from vitruvian.physiology.oxygen import OxygenKinetics
from vitruvian.physiology.person import Person
from vitruvian.physiology.plot import plot_heart_rate
from vitruvian.physiology.profile import load_profile
from vitruvian.physiology.simulate import PhysiologyResult, Summary, simulate

__all__ = [
    "ConstantPower",
    "Cycling",
    "HeartModel",
    "Lifting",
    "OxygenKinetics",
    "Person",
    "PhysiologyResult",
    "PowerSeries",
    "Rest",
    "Summary",
    "TaskProfile",
    "Walking",
    "load_profile",
    "plot_heart_rate",
    "simulate",
]
