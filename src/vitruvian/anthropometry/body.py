"""A person's body dimensions: sex, stature, mass, hand size, from percentiles or explicitly.

Percentiles follow ANSUR II (see :mod:`vitruvian.anthropometry.tables`). The three tabulated
points p5, p50 and p95 are reproduced exactly; between and beyond them a value is interpolated
linearly in the normal score z = Φ⁻¹(p/100) (piecewise linear through the three points,
extended with the slope of the nearest piece). This keeps the table's skew (body mass) and is
the standard compromise of scaling every segment from stature (reference anthropometry.md §4):
a "95th-percentile man" is 95th in stature and in mass, not in every segment.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace
from typing import Literal

from scipy.stats import norm

from vitruvian.anthropometry.tables import ANSUR_PERCENTILES
from vitruvian.errors import ModelError

Sex = Literal["male", "female"]
SEXES: tuple[str, ...] = ("male", "female")
_Z95 = float(norm.ppf(0.95))


def _check_sex(sex: str) -> str:
    if sex not in SEXES:
        raise ModelError(f"sex {sex!r} is not known; expected one of {', '.join(SEXES)}.")
    return sex


def _check_percentile(percentile: float) -> float:
    if not isinstance(percentile, (int, float)) or not 1.0 <= float(percentile) <= 99.0:
        raise ModelError(
            f"percentile {percentile!r} is outside 1–99; give a stature percentile such as 5, "
            f"50 or 95 (or explicit stature and body mass).")
    return float(percentile)


def percentile_value(sex: str, measure: str, percentile: float) -> float:
    """A body measure at a population percentile (ANSUR II, z-interpolated).

    Args:
        sex: "male" or "female".
        measure: "stature" [m], "body_mass" [kg], "hand_length" [m] or "hand_breadth" [m].
        percentile: 1–99.

    Returns:
        The value in SI units.

    >>> round(percentile_value("male", "stature", 50), 3)
    1.755
    """
    table = ANSUR_PERCENTILES[_check_sex(sex)]
    if measure not in table:
        raise ModelError(f"measure {measure!r} is not tabulated; expected one of {sorted(table)}.")
    p5, p50, p95 = table[measure]
    z = float(norm.ppf(_check_percentile(percentile) / 100.0))
    if z <= 0.0:
        return p50 + (p50 - p5) * z / _Z95
    return p50 + (p95 - p50) * z / _Z95


@dataclass(frozen=True)
class Anthropometry:
    """The body dimensions from which a :class:`~vitruvian.Model` is built.

    Attributes:
        sex: "male" or "female" (selects the de Leva and ANSUR II columns).
        stature: Standing height [m].
        body_mass: [kg].
        hand_length: Wrist crease to the tip of the middle finger, HL [m].
        hand_breadth: Breadth across the metacarpal heads, HB [m].
        age: [years]; used by physiology only.
        percentile: Stature percentile when built from one, else None.
        source: How the numbers were obtained (shown in summaries and model files).
    """

    sex: str = "male"
    stature: float = 1.755
    body_mass: float = 84.6
    hand_length: float = 0.193
    hand_breadth: float = 0.088
    age: float = 30.0
    percentile: float | None = 50.0
    source: str = "ANSUR II (2012) 50th-percentile male"

    def __post_init__(self) -> None:
        _check_sex(self.sex)
        for field_name, unit, low, high in (
            ("stature", "m", 0.5, 2.6),
            ("body_mass", "kg", 10.0, 400.0),
            ("hand_length", "m", 0.08, 0.3),
            ("hand_breadth", "m", 0.03, 0.15),
            ("age", "years", 1.0, 120.0),
        ):
            value = getattr(self, field_name)
            if not isinstance(value, (int, float)) or not math.isfinite(value) or value <= 0:
                raise ModelError(
                    f"{field_name} must be a positive number [{unit}]; got {value!r}.")
            if not low <= value <= high:
                hint = " Was it given in millimetres?" if unit == "m" and value > high else ""
                raise ModelError(
                    f"{field_name} = {value:g} {unit} is outside the plausible human range "
                    f"{low:g}–{high:g} {unit}.{hint}")

    @classmethod
    def from_percentile(cls, sex: str = "male", percentile: float = 50.0, *,
                        age: float = 30.0) -> Anthropometry:
        """A body whose stature, mass and hand size are at one ANSUR II percentile."""
        _check_percentile(percentile)
        return cls(
            sex=sex,
            stature=percentile_value(sex, "stature", percentile),
            body_mass=percentile_value(sex, "body_mass", percentile),
            hand_length=percentile_value(sex, "hand_length", percentile),
            hand_breadth=percentile_value(sex, "hand_breadth", percentile),
            age=age,
            percentile=float(percentile),
            source=f"ANSUR II (2012) {percentile:g}th-percentile {sex}",
        )

    @classmethod
    def from_measurements(cls, *, sex: str = "male", stature: float | None = None,
                          body_mass: float | None = None, hand_length: float | None = None,
                          hand_breadth: float | None = None, age: float = 30.0,
                          ) -> Anthropometry:
        """A body from explicit measurements; missing ones are scaled from the 50th percentile.

        Stature alone scales the mass with stature squared (constant body-mass index of the
        50th percentile) and the hand with stature.
        """
        _check_sex(sex)
        table = ANSUR_PERCENTILES[sex]
        p50_stature, p50_mass = table["stature"][1], table["body_mass"][1]
        for name, value in (("stature", stature), ("body_mass", body_mass)):
            if value is not None and (not isinstance(value, (int, float)) or value <= 0):
                unit = "m" if name == "stature" else "kg"
                raise ModelError(f"{name} must be a positive number [{unit}]; got {value!r}.")
        if stature is None:
            stature = p50_stature
        if body_mass is None:
            body_mass = p50_mass * (stature / p50_stature) ** 2
        scale = stature / p50_stature
        return cls(
            sex=sex,
            stature=float(stature),
            body_mass=float(body_mass),
            hand_length=float(hand_length if hand_length is not None
                              else table["hand_length"][1] * scale),
            hand_breadth=float(hand_breadth if hand_breadth is not None
                               else table["hand_breadth"][1] * scale),
            age=age,
            percentile=None,
            source=f"explicit measurements ({sex}, stature {stature:.3f} m, "
                   f"mass {body_mass:.1f} kg)",
        )

    def with_age(self, age: float) -> Anthropometry:
        """A copy with another age [years]."""
        return replace(self, age=age)
