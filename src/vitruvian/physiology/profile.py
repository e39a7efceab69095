"""Task-profile files (YAML or JSON) for ``vitruvian heart``.

Format (units: s, W, m/s, kg, m; ``grade`` is a fraction)::

    person: {sex: male, age: 30, mass: 75, stature: 1.76}   # fitness: untrained|active|trained
    phases:
      - {activity: rest, duration: 120}
      - {activity: cycling, power: 100, duration: 360}        # power at the pedals [W]
      - {activity: walking, speed: 1.4, grade: 0.0, duration: 300}   # optional load [kg]
      - {activity: lifting, rate: 6, load: 10, duration: 300} # lifts/min; start/end_height [m]
      - {activity: power, metabolic_power: 350, duration: 60} # or mechanical_power [W]
      - {activity: series, file: power.csv}                   # columns t [s], power [W]

Structure and types are checked by pydantic, values by the phase dataclasses; either way a bad
file raises one :class:`~vitruvian.errors.InputError` line naming the field path, the value and
what is allowed, e.g. ``phases[2].duration: -5 — must be > 0 s``.
"""

from __future__ import annotations

import csv
import difflib
from collections.abc import Mapping
from os import PathLike
from pathlib import Path
from typing import Annotated, Any, Literal

import numpy as np
from pydantic import BaseModel, ConfigDict, Field, ValidationError

from vitruvian.errors import InputError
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
from vitruvian.physiology.person import Person

#: Units of file fields, for messages.
UNITS: dict[str, str] = {
    "duration": "s", "power": "W", "speed": "m/s", "grade": "(fraction)", "load": "kg",
    "terrain": "(factor)", "rate": "lifts/min", "start_height": "m", "end_height": "m",
    "metabolic_power": "W", "mechanical_power": "W", "efficiency": "(fraction)", "age": "yr",
    "mass": "kg", "stature": "m", "vo2max": "L/min", "max_stroke_volume": "mL",
    "baseline_vo2": "L/min",
}
ACTIVITIES: tuple[str, ...] = ("rest", "cycling", "walking", "lifting", "power", "series")

_Number = float  # pydantic coerces ints; strings are rejected in strict number fields


#: Longest profile [s] (the simulation steps once per second).
MAX_PROFILE_DURATION = 7 * 86400.0


class _Strict(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True, allow_inf_nan=False)


class PersonSpec(_Strict):
    """``person:`` block."""

    sex: Literal["male", "female"]
    age: _Number
    mass: _Number
    stature: _Number
    fitness: Literal["untrained", "active", "trained"] = "untrained"
    vo2max: _Number | None = None
    max_stroke_volume: _Number | None = None
    baseline_vo2: _Number | None = None


class _PhaseSpec(_Strict):
    label: str = ""


class RestSpec(_PhaseSpec):
    activity: Literal["rest"]
    duration: _Number


class CyclingSpec(_PhaseSpec):
    activity: Literal["cycling"]
    duration: _Number
    power: _Number


class WalkingSpec(_PhaseSpec):
    activity: Literal["walking"]
    duration: _Number
    speed: _Number
    grade: _Number = 0.0
    load: _Number = 0.0
    terrain: _Number = 1.0


class LiftingSpec(_PhaseSpec):
    activity: Literal["lifting"]
    duration: _Number
    rate: _Number
    load: _Number
    start_height: _Number = 0.0
    end_height: _Number = 0.76
    technique: Literal["squat", "stoop"] = "squat"


class PowerSpec(_PhaseSpec):
    activity: Literal["power"]
    duration: _Number
    metabolic_power: _Number | None = None
    mechanical_power: _Number | None = None
    efficiency: _Number = 0.22


class SeriesSpec(_PhaseSpec):
    activity: Literal["series"]
    file: str
    kind: Literal["mechanical", "metabolic"] = "mechanical"
    efficiency: _Number = 0.22
    duration: _Number | None = None


PhaseSpec = Annotated[RestSpec | CyclingSpec | WalkingSpec | LiftingSpec | PowerSpec | SeriesSpec,
                      Field(discriminator="activity")]


_SPECS: dict[str, type[BaseModel]] = {
    "rest": RestSpec, "cycling": CyclingSpec, "walking": WalkingSpec, "lifting": LiftingSpec,
    "power": PowerSpec, "series": SeriesSpec,
}


class ProfileSpec(_Strict):
    """The whole file."""

    person: PersonSpec
    phases: list[PhaseSpec] = Field(min_length=1)


def _path(loc: tuple[Any, ...]) -> str:
    """('phases', 2, 'cycling', 'duration') -> 'phases[2].duration' (drops the union tag)."""
    out = ""
    for i, part in enumerate(loc):
        if isinstance(part, int):
            out += f"[{part}]"
        elif i > 0 and isinstance(loc[i - 1], int) and part in ACTIVITIES and loc[0] == "phases":
            continue  # the discriminator tag pydantic inserts
        else:
            out += f".{part}" if out else str(part)
    return out


def _allowed_fields(loc: tuple[Any, ...]) -> list[str]:
    """Field names allowed where an unexpected field ``loc`` was found."""
    if loc and loc[0] == "person":
        model: type[BaseModel] = PersonSpec
    elif len(loc) >= 3 and loc[0] == "phases" and loc[2] in _SPECS:
        model = _SPECS[loc[2]]
    else:
        model = ProfileSpec
    return list(model.model_fields)


def _message(error: Mapping[str, Any]) -> str:
    """One pydantic error as ``path: value — what is allowed``."""
    kind, loc, value = error["type"], tuple(error["loc"]), error.get("input")
    path = _path(loc)
    field_name = str(loc[-1]) if loc else ""
    unit = UNITS.get(field_name, "")
    if kind == "union_tag_invalid":
        tag = error.get("ctx", {}).get("tag", value)
        close = difflib.get_close_matches(str(tag), ACTIVITIES, n=1)
        hint = f" Did you mean {close[0]!r}?" if close else ""
        return (f"{path}.activity: {tag!r} — unknown activity; expected one of "
                f"{', '.join(ACTIVITIES)}.{hint}")
    if kind == "union_tag_not_found":
        return f"{path}.activity: missing — every phase needs one of {', '.join(ACTIVITIES)}."
    if kind == "missing":
        return f"{path}: missing — required{f' [{unit}]' if unit else ''}."
    if kind == "extra_forbidden":
        allowed = _allowed_fields(loc)
        close = difflib.get_close_matches(field_name, allowed, n=1)
        hint = f" Did you mean {close[0]!r}?" if close else ""
        return (f"{path}: unexpected field (value {value!r}).{hint} Allowed: "
                f"{', '.join(allowed)}.")
    if kind == "literal_error":
        return f"{path}: {value!r} — must be {error['ctx']['expected']}."
    if kind.startswith(("float", "int")):
        return f"{path}: {value!r} — must be a number{f' [{unit}]' if unit else ''}."
    if kind == "too_short":
        return f"{path}: empty — needs at least one entry."
    if kind in ("model_type", "model_attributes_type", "list_type", "dict_type"):
        return f"{path or 'profile'}: {value!r} — {error['msg'].lower()}."
    return f"{path or 'profile'}: {value!r} — {error['msg']}."


def _validation_error(err: ValidationError) -> InputError:
    # A misspelt field also shows up as a missing one: report the misspelling first.
    errors = sorted(err.errors(), key=lambda e: e["type"] != "extra_forbidden")
    more = f" (and {len(errors) - 1} more problem{'s' if len(errors) > 2 else ''})" \
        if len(errors) > 1 else ""
    return InputError(_message(errors[0]) + more)


def read_power_series(path: str | PathLike[str]) -> tuple[np.ndarray, np.ndarray]:
    """Read a power time series CSV with a header row naming columns ``t`` [s] and ``power`` [W].

    Returns:
        (t, power) arrays.

    Raises:
        InputError: Missing file or column, a non-number, fewer than 2 rows or unsorted times.
    """
    import io

    from vitruvian.io.atomic import read_text_file

    path = Path(path)
    if not path.is_file():
        raise InputError(f"series file {str(path)!r}: cannot read (it does not exist or is not "
                         "a file).")
    text = read_text_file(path, what="series file")
    try:
        rows = list(csv.DictReader(io.StringIO(text, newline="")))
    except csv.Error as err:
        raise InputError(f"series file {str(path)!r} is not valid CSV: {err}.") from err
    if not rows or not {"t", "power"} <= set(rows[0]):
        found = sorted(rows[0]) if rows else []
        raise InputError(f"series file {path.name!r}: needs a header with columns 't' [s] and "
                         f"'power' [W]; found {found}.")
    t, power = [], []
    for line, row in enumerate(rows, start=2):
        try:
            t.append(float(row["t"]))
            power.append(float(row["power"]))
        except (TypeError, ValueError) as err:
            raise InputError(f"series file {path.name!r} line {line}: t={row['t']!r}, "
                             f"power={row['power']!r} — must be numbers.") from err
        if len(t) > 1 and t[-1] <= t[-2]:
            raise InputError(f"series file {path.name!r} line {line}: t = {t[-1]:g} s — times "
                             f"must be sorted and strictly increasing (previous {t[-2]:g} s).")
    if len(t) < 2:
        raise InputError(f"series file {path.name!r}: needs at least 2 rows; got {len(t)}.")
    return np.array(t), np.array(power)


def _phase(spec: Any, base_dir: Path) -> Phase:
    fields = spec.model_dump(exclude={"activity"})
    if not fields["label"] and spec.activity != "series":
        del fields["label"]  # let the phase name itself, e.g. "cycling 100 W"
    if spec.activity == "rest":
        return Rest(**fields)
    if spec.activity == "cycling":
        return Cycling(**fields)
    if spec.activity == "walking":
        return Walking(**fields)
    if spec.activity == "lifting":
        return Lifting(**fields)
    if spec.activity == "power":
        return ConstantPower(**fields)
    file = Path(fields.pop("file"))
    t, power = read_power_series(file if file.is_absolute() else base_dir / file)
    duration = fields.pop("duration") or 0.0
    label = fields.pop("label") or file.stem
    return PowerSeries(t, power, duration=duration, label=label, **fields)


def parse_profile(data: Any, *, base_dir: str | PathLike[str] = ".") -> TaskProfile:
    """Build a :class:`TaskProfile` from parsed YAML/JSON data.

    Args:
        data: The mapping read from a profile file.
        base_dir: Directory against which ``series`` file names are resolved.

    Raises:
        InputError: One line naming the first bad field, its value and what is allowed.
    """
    try:
        spec = ProfileSpec.model_validate(data)
    except ValidationError as err:
        raise _validation_error(err) from err
    p = spec.person
    try:
        person = Person(sex=p.sex, age=p.age, body_mass=p.mass, stature=p.stature,
                        fitness=p.fitness, vo2max=p.vo2max,
                        max_stroke_volume=p.max_stroke_volume, baseline_vo2=p.baseline_vo2)
    except InputError as err:
        raise InputError(str(err).replace("person.body_mass", "person.mass")) from err
    phases = []
    for i, phase_spec in enumerate(spec.phases):
        try:
            phases.append(_phase(phase_spec, Path(base_dir)))
        except InputError as err:
            message = str(err)
            prefix = "" if message.startswith("series file") else f"phases[{i}]."
            raise InputError(f"{prefix}{message}" if prefix else
                             f"phases[{i}]: {message}") from err
    total = sum(float(getattr(phase, "duration", 0.0) or 0.0) for phase in phases)
    if not total <= MAX_PROFILE_DURATION:
        raise InputError(f"phases: total duration {total:g} s is outside the allowed range "
                         f"0–{MAX_PROFILE_DURATION:g} s (one week, stepped once per second).")
    return TaskProfile(person, tuple(phases))


def load_profile(path: str | PathLike[str]) -> TaskProfile:
    """Read a task profile from a YAML (``.yaml``/``.yml``) or JSON (``.json``) file.

    Raises:
        InputError: Unreadable file, malformed YAML/JSON, or a bad field (named by its path).
    """
    from vitruvian.io.taskfile import read_data

    path = Path(path)
    data = read_data(path, what="profile")
    if not isinstance(data, dict):
        raise InputError(f"profile {path.name!r}: expected a mapping with 'person' and "
                         f"'phases'; got {type(data).__name__}.")
    return parse_profile(data, base_dir=path.parent)


__all__ = ["UNITS", "ProfileSpec", "load_profile", "parse_profile", "read_power_series"]
