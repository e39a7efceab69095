"""A person's body dimensions: sex, stature, mass, hand size, from percentiles or explicitly.

Percentiles follow ANSUR II (see :mod:`vitruvian.anthropometry.tables`). The three tabulated
points p5, p50 and p95 are reproduced exactly; between and beyond them a value is interpolated
linearly in the normal score z = Φ⁻¹(p/100) (piecewise linear through the three points,
extended with the slope of the nearest piece). This keeps the table's skew (body mass) and is
the standard compromise of scaling every segment from stature (docs/assumptions.md):
a "95th-percentile man" is 95th in stature and in mass, not in every segment.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, replace
from functools import cache
from typing import Any, Literal

from vitruvian.anthropometry.tables import (
    ANSUR_PERCENTILES,
    DE_LEVA_LENGTH_FRACTION,
    DRILLIS_CONTINI,
)
from vitruvian.errors import ModelError

Sex = Literal["male", "female"]
SEXES: tuple[str, ...] = ("male", "female")


@cache
def _normal_quantile(p: float) -> float:
    """Φ⁻¹(p) of the standard normal distribution: scipy.special.ndtri, the function
    scipy.stats.norm.ppf calls, imported at the first percentile (scipy.special takes 0.3 s
    to import; ``import vitruvian``, every CLI call and every Dask worker skip it until a
    percentile is needed)."""
    from scipy.special import ndtri

    return float(ndtri(p))

# Segments whose length can be given as a measurement (de Leva 1996 segment names); "trunk" is
# accepted by from_measurements and split over the three trunk pieces in de Leva's proportions.
# "shoulder_width" is the distance between the two glenohumeral joint centres.
LENGTH_SEGMENTS: tuple[str, ...] = tuple(DE_LEVA_LENGTH_FRACTION["male"]) + ("shoulder_width",)
_TRUNK_PIECES = ("lower_trunk", "middle_trunk", "upper_trunk")


def _normalise_lengths(value: Any) -> tuple[tuple[str, float], ...]:
    """``measured_lengths`` as sorted ``((segment, metres), ...)`` (a mapping, pairs or lists)."""
    items = value.items() if isinstance(value, Mapping) else value
    out: dict[str, float] = {}
    try:
        for name, length in items:
            out[str(name)] = length
    except (TypeError, ValueError) as err:
        raise ModelError(f"measured_lengths must map segment names to lengths [m]; got "
                         f"{value!r}.") from err
    return tuple(sorted(out.items()))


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
    z = _normal_quantile(_check_percentile(percentile) / 100.0)
    z95 = _normal_quantile(0.95)
    if z <= 0.0:
        return p50 + (p50 - p5) * z / z95
    return p50 + (p95 - p50) * z / z95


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
        measured_lengths: Measured segment lengths ``((segment, length [m]), ...)`` that
            replace de Leva's stature fractions (segment names of :data:`LENGTH_SEGMENTS`:
            ``upper_arm`` shoulder–elbow centre, ``forearm`` elbow–wrist centre, ``thigh``,
            ``shank``, trunk pieces ...); empty: every length from stature.
    """

    sex: str = "male"
    stature: float = 1.755
    body_mass: float = 84.6
    hand_length: float = 0.193
    hand_breadth: float = 0.088
    age: float = 30.0
    percentile: float | None = 50.0
    source: str = "ANSUR II (2012) 50th-percentile male"
    measured_lengths: tuple[tuple[str, float], ...] = ()

    def __post_init__(self) -> None:
        _check_sex(self.sex)
        object.__setattr__(self, "measured_lengths", _normalise_lengths(self.measured_lengths))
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
        self._check_lengths()

    def _check_lengths(self) -> None:
        fractions = dict(DE_LEVA_LENGTH_FRACTION[self.sex],
                         shoulder_width=2 * self.glenohumeral_half_width(measured=False)
                         / self.stature)
        for name, length in self.measured_lengths:
            if name not in fractions:
                from vitruvian.errors import UnknownNameError

                raise UnknownNameError("segment", name, LENGTH_SEGMENTS,
                                       where="measured_lengths")
            if not isinstance(length, (int, float)) or isinstance(length, bool) or \
                    not math.isfinite(length) or length <= 0:
                raise ModelError(f"measured length of {name!r} must be a positive number [m]; "
                                 f"got {length!r}.")
            expected = fractions[name] * self.stature
            if not 0.5 * expected <= length <= 2.0 * expected:
                hint = " Was it given in millimetres?" if length > 10 * expected else ""
                raise ModelError(
                    f"measured length of {name!r} = {length:g} m is implausible for stature "
                    f"{self.stature:g} m (de Leva: {expected:.3f} m; allowed 0.5–2 times that)."
                    f"{hint}")
        if self.measured_lengths:
            lengths = self.segment_lengths()
            column = DRILLIS_CONTINI["ankle_height"] * self.stature + sum(
                lengths[k] for k in ("shank", "thigh", "head") + _TRUNK_PIECES)
            if column > 0.98 * self.stature:
                raise ModelError(
                    f"the measured segment lengths stack to {column:.3f} m from ankle to vertex, "
                    f"more than the stature {self.stature:.3f} m allows (no room for the neck).")

    def glenohumeral_half_width(self, *, measured: bool = True) -> float:
        """Half the distance between the glenohumeral joint centres [m].

        Measured ``shoulder_width`` / 2 when given; else Drillis & Contini's biacromial breadth
        0.259 H / 2 less a DEFAULT inset of 0.0125 H (acromion to joint centre).
        """
        given = dict(self.measured_lengths).get("shoulder_width") if measured else None
        if given is not None:
            return given / 2
        return (DRILLIS_CONTINI["shoulder_width"] / 2 - 0.0125) * self.stature

    def segment_lengths(self) -> dict[str, float]:
        """Every de Leva segment length and the shoulder width [m]: measured, else from stature.

        >>> body = Anthropometry.from_measurements(sex="female", stature=1.70,
        ...                                        segment_lengths={"forearm": 0.254})
        >>> round(body.segment_lengths()["forearm"], 3), round(body.segment_lengths()["thigh"], 3)
        (0.254, 0.361)
        """
        lengths = {k: v * self.stature for k, v in DE_LEVA_LENGTH_FRACTION[self.sex].items()}
        lengths["shoulder_width"] = 2 * self.glenohumeral_half_width(measured=False)
        lengths.update(dict(self.measured_lengths))
        return lengths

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
                          segment_lengths: Mapping[str, float] | None = None,
                          ) -> Anthropometry:
        """A body from explicit measurements; missing ones are scaled from the 50th percentile.

        Stature alone scales the mass with stature squared (constant body-mass index of the
        50th percentile) and the hand with stature.

        Args:
            segment_lengths: Measured segment lengths [m] by de Leva segment name
                (:data:`LENGTH_SEGMENTS`, e.g. ``{"upper_arm": 0.274, "forearm": 0.254}``;
                ``"trunk"`` is split over the three trunk pieces in de Leva's proportions).
                The model built from the body uses them in place of the stature fractions.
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
        measured = dict(segment_lengths or {})
        if "trunk" in measured:
            trunk = measured.pop("trunk")
            if not isinstance(trunk, (int, float)) or not math.isfinite(trunk) or trunk <= 0:
                raise ModelError(f"measured length of 'trunk' must be a positive number [m]; "
                                 f"got {trunk!r}.")
            fractions = DE_LEVA_LENGTH_FRACTION[sex]
            total = sum(fractions[k] for k in _TRUNK_PIECES)
            measured.update({k: trunk * fractions[k] / total for k in _TRUNK_PIECES})
        measured_text = "".join(f", {k} {v:.3f} m" for k, v in sorted(measured.items())
                                if isinstance(v, (int, float)))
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
                   f"mass {body_mass:.1f} kg{measured_text})",
            measured_lengths=_normalise_lengths(measured),
        )

    def with_age(self, age: float) -> Anthropometry:
        """A copy with another age [years]."""
        return replace(self, age=age)
