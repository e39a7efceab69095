"""Phases of a task profile: what the person does, for how long, at what power.

Each phase is a frozen dataclass with a ``duration`` [s] and one method,
``activity_power(person, t)``: the metabolic power above basal [W] at times ``t`` [s] since the
phase began. :class:`ConstantPower` with ``mechanical_power`` and :class:`PowerSeries` are the
entry points for power computed elsewhere (e.g. from a predicted motion).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import ClassVar, Literal, Protocol, runtime_checkable

import numpy as np
from numpy.typing import NDArray

from vitruvian.errors import InputError
from vitruvian.physiology.metabolism import (
    GROSS_EFFICIENCY,
    cycling_power,
    lifting_power,
    metabolic_from_mechanical,
    rest_power,
    walking_power,
)
from vitruvian.physiology.person import Person


@runtime_checkable
class Phase(Protocol):
    """What every phase provides: a duration [s], a label and its activity power."""

    @property
    def duration(self) -> float:
        """Duration [s]."""
        ...

    @property
    def label(self) -> str:
        """Name shown in plots and summaries."""
        ...

    def activity_power(self, person: Person, t: NDArray[np.float64]) -> NDArray[np.float64]:
        """Metabolic power above basal [W] at times t [s] since the phase began."""
        ...


def _check(name: str, value: object, *, unit: str, low: float | None = None,
           high: float | None = None, strict: bool = True) -> None:
    """Raise InputError ``name: value — must be ...`` unless low < value <= high."""
    if not isinstance(value, (int, float)) or isinstance(value, bool) or not math.isfinite(value):
        raise InputError(f"{name}: {value!r} — must be a finite number [{unit}].")
    if low is not None and (value <= low if strict else value < low):
        raise InputError(f"{name}: {value:g} — must be {'>' if strict else '>='} {low:g} {unit}.")
    if high is not None and value > high:
        raise InputError(f"{name}: {value:g} — must be <= {high:g} {unit}.")


def _duration(value: float) -> None:
    _check("duration", value, unit="s", low=0.0)


def _constant(value: float, t: NDArray[np.float64]) -> NDArray[np.float64]:
    return np.full(np.shape(t), float(value))


@dataclass(frozen=True)
class Rest:
    """Quiet sitting rest (1 MET): the person sits at baseline oxygen uptake.

    Args:
        duration: [s].
        label: Name shown in plots and summaries.
    """

    activity: ClassVar[str] = "rest"

    duration: float
    label: str = "rest"

    def __post_init__(self) -> None:
        _duration(self.duration)

    def activity_power(self, person: Person, t: NDArray[np.float64]) -> NDArray[np.float64]:
        return _constant(rest_power(person), t)


@dataclass(frozen=True)
class Cycling:
    """Leg cycling at a constant power at the pedals.

    Args:
        duration: [s].
        power: Mechanical power at the pedals [W], 0-1000.
        label: Name shown in plots (DEFAULT e.g. ``"cycling 100 W"``).
    """

    activity: ClassVar[str] = "cycling"

    duration: float
    power: float
    label: str = ""

    def __post_init__(self) -> None:
        _duration(self.duration)
        _check("power", self.power, unit="W", low=0.0, high=1000.0, strict=False)
        if not self.label:
            object.__setattr__(self, "label", f"cycling {self.power:g} W")

    def activity_power(self, person: Person, t: NDArray[np.float64]) -> NDArray[np.float64]:
        return _constant(float(cycling_power(person, self.power)), t)


@dataclass(frozen=True)
class Walking:
    """Walking at a constant speed and uphill grade, optionally carrying a load (Pandolf 1977).

    Args:
        duration: [s].
        speed: [m/s], 0.2-2.5.
        grade: Uphill grade as a fraction (0.05 = 5 %), 0-0.3.
        load: Carried load [kg], 0-80.
        terrain: Pandolf terrain factor, 1.0 (road, treadmill) to 2.1 (loose sand).
        label: Name shown in plots.
    """

    activity: ClassVar[str] = "walking"

    duration: float
    speed: float
    grade: float = 0.0
    load: float = 0.0
    terrain: float = 1.0
    label: str = ""

    def __post_init__(self) -> None:
        _duration(self.duration)
        _check("speed", self.speed, unit="m/s", low=0.2, high=2.5, strict=False)
        _check("grade", self.grade, unit="(fraction; downhill is not modelled)", low=0.0,
               high=0.3, strict=False)
        _check("load", self.load, unit="kg", low=0.0, high=80.0, strict=False)
        _check("terrain", self.terrain, unit="(Pandolf factor)", low=1.0, high=2.1, strict=False)
        if not self.label:
            grade = f", {100 * self.grade:g} %" if self.grade else ""
            object.__setattr__(self, "label", f"walking {self.speed:g} m/s{grade}")

    def activity_power(self, person: Person, t: NDArray[np.float64]) -> NDArray[np.float64]:
        return _constant(walking_power(person, self.speed, self.grade, load=self.load,
                                       terrain=self.terrain), t)


@dataclass(frozen=True)
class Lifting:
    """Repetitive lifting of an object at a rate (Garg, Chaffin & Herrin 1978).

    Args:
        duration: [s].
        rate: Lifts per minute, 0-20.
        load: Object mass [kg], 0-50.
        start_height: Hand height at pick-up [m] (DEFAULT floor).
        end_height: Hand height at put-down [m] (DEFAULT 0.76 m), above ``start_height``.
        technique: ``"squat"`` or ``"stoop"`` for the part of the lift below 0.81 m.
        label: Name shown in plots.
    """

    activity: ClassVar[str] = "lifting"

    duration: float
    rate: float
    load: float
    start_height: float = 0.0
    end_height: float = 0.76
    technique: Literal["squat", "stoop"] = "squat"
    label: str = ""

    def __post_init__(self) -> None:
        _duration(self.duration)
        _check("rate", self.rate, unit="lifts/min", low=0.0, high=20.0)
        _check("load", self.load, unit="kg", low=0.0, high=50.0, strict=False)
        _check("start_height", self.start_height, unit="m", low=0.0, high=2.0, strict=False)
        _check("end_height", self.end_height, unit="m", low=0.0, high=2.2)
        if self.end_height <= self.start_height:
            raise InputError(f"end_height: {self.end_height:g} — must be above start_height "
                             f"{self.start_height:g} m.")
        if self.technique not in ("squat", "stoop"):
            raise InputError(f"technique: {self.technique!r} — must be 'squat' or 'stoop'.")
        if not self.label:
            object.__setattr__(self, "label", f"lifting {self.load:g} kg x {self.rate:g}/min")

    def activity_power(self, person: Person, t: NDArray[np.float64]) -> NDArray[np.float64]:
        return _constant(lifting_power(person, self.rate, load=self.load,
                                       start_height=self.start_height,
                                       end_height=self.end_height, technique=self.technique), t)


@dataclass(frozen=True)
class ConstantPower:
    """A constant power given directly: metabolic, or mechanical through a gross efficiency.

    Give exactly one of ``metabolic_power`` (above basal) and ``mechanical_power`` (e.g. the
    mean joint power of a predicted motion).

    Args:
        duration: [s].
        metabolic_power: Metabolic power above basal [W].
        mechanical_power: Mechanical power [W], divided by ``efficiency``.
        efficiency: Gross efficiency for ``mechanical_power`` (DEFAULT 0.22).
        label: Name shown in plots.
    """

    activity: ClassVar[str] = "power"

    duration: float
    metabolic_power: float | None = None
    mechanical_power: float | None = None
    efficiency: float = GROSS_EFFICIENCY
    label: str = ""

    def __post_init__(self) -> None:
        _duration(self.duration)
        if (self.metabolic_power is None) == (self.mechanical_power is None):
            raise InputError("power: give exactly one of metabolic_power [W] and "
                             "mechanical_power [W].")
        for name in ("metabolic_power", "mechanical_power"):
            value = getattr(self, name)
            if value is not None:
                _check(name, value, unit="W", low=0.0, high=5000.0, strict=False)
        _check("efficiency", self.efficiency, unit="(fraction)", low=0.0, high=1.0)
        if not self.label:
            kind, value = (("metabolic", self.metabolic_power) if self.metabolic_power is not None
                           else ("mechanical", self.mechanical_power))
            object.__setattr__(self, "label", f"{value:g} W {kind}")

    def activity_power(self, person: Person, t: NDArray[np.float64]) -> NDArray[np.float64]:
        if self.metabolic_power is not None:
            return _constant(self.metabolic_power, t)
        mechanical = 0.0 if self.mechanical_power is None else self.mechanical_power
        return _constant(float(metabolic_from_mechanical(mechanical,
                                                         efficiency=self.efficiency)), t)


@dataclass(frozen=True)
class PowerSeries:
    """A power time series (e.g. exported from a motion), interpolated linearly in time.

    Args:
        t: Sample times [s], strictly increasing, shape (n,), n >= 2; the phase starts at t[0].
        power: Power at those times [W], >= 0, shape (n,).
        kind: ``"mechanical"`` (DEFAULT; divided by ``efficiency``) or ``"metabolic"`` (above
            basal).
        efficiency: Gross efficiency for mechanical power (DEFAULT 0.22).
        duration: [s], at most the span t[-1] - t[0] (DEFAULT the span).
        label: Name shown in plots.
    """

    activity: ClassVar[str] = "series"

    t: NDArray[np.float64]
    power: NDArray[np.float64]
    kind: Literal["mechanical", "metabolic"] = "mechanical"
    efficiency: float = GROSS_EFFICIENCY
    duration: float = field(default=0.0)
    label: str = "power series"

    def __post_init__(self) -> None:
        t = np.array(self.t, dtype=float)
        power = np.array(self.power, dtype=float)
        if t.ndim != 1 or t.shape != power.shape or t.size < 2:
            raise InputError(f"series: t and power must be 1-D and of equal length >= 2; got "
                             f"shapes {t.shape} and {power.shape}.")
        if not (np.all(np.isfinite(t)) and np.all(np.isfinite(power))):
            raise InputError("series: t and power must be finite numbers.")
        bad = np.flatnonzero(np.diff(t) <= 0.0)
        if bad.size:
            i = int(bad[0]) + 1
            raise InputError(f"series.t[{i}]: {t[i]:g} s — times must be sorted and strictly "
                             f"increasing (previous t = {t[i - 1]:g} s).")
        if np.any(power < 0.0):
            i = int(np.flatnonzero(power < 0.0)[0])
            raise InputError(f"series.power[{i}]: {power[i]:g} — must be >= 0 W.")
        if self.kind not in ("mechanical", "metabolic"):
            raise InputError(f"kind: {self.kind!r} — must be 'mechanical' or 'metabolic'.")
        _check("efficiency", self.efficiency, unit="(fraction)", low=0.0, high=1.0)
        span = float(t[-1] - t[0])
        duration = span if not self.duration else self.duration
        _duration(duration)
        if duration > span + 1e-9:
            raise InputError(f"duration: {duration:g} — must not exceed the series span "
                             f"{span:g} s.")
        for array in (t, power):
            array.setflags(write=False)
        object.__setattr__(self, "t", t)
        object.__setattr__(self, "power", power)
        object.__setattr__(self, "duration", duration)

    def activity_power(self, person: Person, t: NDArray[np.float64]) -> NDArray[np.float64]:
        sampled = np.interp(np.asarray(t, dtype=float) + self.t[0], self.t, self.power)
        if self.kind == "metabolic":
            return sampled
        return np.asarray(metabolic_from_mechanical(sampled, efficiency=self.efficiency))


@dataclass(frozen=True)
class TaskProfile:
    """A person and the phases they go through, one after another.

    Args:
        person: Who does the task.
        phases: The phases in order (at least one).
    """

    person: Person
    phases: tuple[Phase, ...]

    def __post_init__(self) -> None:
        phases = tuple(self.phases)
        if not phases:
            raise InputError("phases: [] — a profile needs at least one phase.")
        for i, phase in enumerate(phases):
            if not isinstance(phase, Phase):
                raise InputError(f"phases[{i}]: {phase!r} — not a phase (Rest, Cycling, "
                                 f"Walking, Lifting, ConstantPower, PowerSeries).")
        object.__setattr__(self, "phases", phases)

    @property
    def duration(self) -> float:
        """Total duration [s]."""
        return float(sum(phase.duration for phase in self.phases))


__all__ = [
    "ConstantPower",
    "Cycling",
    "Lifting",
    "Phase",
    "PowerSeries",
    "Rest",
    "TaskProfile",
    "Walking",
]
