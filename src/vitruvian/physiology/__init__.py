"""Physiology: energy expenditure, oxygen uptake and heart rate over a task (seed §8).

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
    128

Files: :func:`load_profile` reads the YAML/JSON profile format of ``vitruvian heart``;
:func:`plot_heart_rate` (needs the ``plot`` extra) draws heart rate and VO2 against time.
"""

from __future__ import annotations

from vitruvian.physiology.activities import (
    ConstantPower,
    Cycling,
    Lifting,
    Phase,
    PowerSeries,
    Rest,
    TaskProfile,
    Walking,
)
from vitruvian.physiology.heart import (
    HeartModel,
    cardiac_output,
    heart_rate,
    stroke_volume,
    venous_saturation,
)
from vitruvian.physiology.metabolism import (
    CYCLING_DELTA_EFFICIENCY,
    GROSS_EFFICIENCY,
    OXYGEN_ENERGY_EQUIVALENT,
    basal_metabolic_rate,
    cycling_power,
    harris_benedict,
    lift_energy,
    lifting_power,
    metabolic_from_mechanical,
    metabolic_power_of_vo2,
    rest_power,
    resting_metabolic_rate,
    steady_state_vo2,
    walking_power,
)
from vitruvian.physiology.oxygen import (
    HEAVY,
    MODERATE,
    KineticParameters,
    OxygenKinetics,
    UptakeState,
    amplitudes,
    ramp_off,
    ramp_on,
    simulate_uptake,
    step_uptake,
)
from vitruvian.physiology.person import (
    Person,
    baseline_vo2,
    hemoglobin_capacity,
    max_heart_rate,
    max_stroke_volume,
    vo2max,
)
from vitruvian.physiology.plot import plot_heart_rate
from vitruvian.physiology.profile import load_profile, parse_profile, read_power_series
from vitruvian.physiology.simulate import (
    CSV_COLUMNS,
    PhaseSpan,
    PhaseSummary,
    PhysiologyResult,
    Summary,
    activity_power,
    simulate,
    simulate_power,
)

__all__ = [
    # person
    "Person", "vo2max", "max_stroke_volume", "baseline_vo2", "max_heart_rate",
    "hemoglobin_capacity",
    # metabolism
    "OXYGEN_ENERGY_EQUIVALENT", "GROSS_EFFICIENCY", "CYCLING_DELTA_EFFICIENCY",
    "harris_benedict", "basal_metabolic_rate", "steady_state_vo2", "metabolic_power_of_vo2",
    "metabolic_from_mechanical", "resting_metabolic_rate", "rest_power", "cycling_power",
    "walking_power", "lift_energy", "lifting_power",
    # oxygen kinetics
    "KineticParameters", "MODERATE", "HEAVY", "OxygenKinetics", "amplitudes", "ramp_on",
    "ramp_off", "UptakeState", "step_uptake", "simulate_uptake",
    # heart
    "HeartModel", "stroke_volume", "cardiac_output", "venous_saturation", "heart_rate",
    # phases and profiles
    "Phase", "Rest", "Cycling", "Walking", "Lifting", "ConstantPower", "PowerSeries",
    "TaskProfile", "load_profile", "parse_profile", "read_power_series",
    # simulation
    "CSV_COLUMNS", "PhaseSpan", "PhaseSummary", "Summary", "PhysiologyResult",
    "activity_power", "simulate", "simulate_power",
    # plot
    "plot_heart_rate",
]
