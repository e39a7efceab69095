"""Stroke volume (Eq. 23), heart rate (Eq. 24) and the physiological venous-saturation model."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import vitruvian.physiology as ph
from vitruvian.errors import InputError
from vitruvian.physiology import heart as ph_heart
from vitruvian.physiology import person as ph_person

DEFAULT = ph.Person(sex="male", age=30, body_mass=75.0, stature=1.76)
# ANSUR II 50th-percentile man (Gordon et al. 2014 public data, as the model command builds).
MEDIAN_MAN = ph.Person(sex="male", age=28, body_mass=84.6, stature=1.755)
# A hand-worked subject: Eq. 23 and Eq. 24 of Abdel-Malek et al. (2006) evaluated by hand.
TABLE_MAN = ph.Person(sex="male", age=30, body_mass=70.0, stature=1.75, vo2max=3.15,
                      max_stroke_volume=110.0, baseline_vo2=0.25)
TABLE_VO2 = [0.25, 0.50, 1.00, 1.50, 2.00, 2.50, 3.15]


def test_stroke_volume_follows_hermansen_1970():
    # f/fmax = (32.553 + 14.291 ln x)/100: 0.556, 0.655, 0.754, 0.853, 0.911, 0.952, 0.984.
    x = np.array([5, 10, 20, 40, 60, 80, 100.0])
    f = ph_heart.stroke_volume(x / 100 * 3.0, vo2max=3.0, max_stroke_volume=100.0)
    np.testing.assert_allclose(f / 100, [0.556, 0.655, 0.754, 0.853, 0.911, 0.952, 0.984],
                               atol=6e-4)
    # clipped at x = 1 % below and f <= fmax above
    assert ph_heart.stroke_volume(0.0, vo2max=3.0, max_stroke_volume=100.0) == pytest.approx(32.553)
    assert ph_heart.stroke_volume(6.0, vo2max=3.0, max_stroke_volume=100.0) <= 100.0


def test_constant_sv_heart_rate_is_the_fick_closed_form():
    model = ph.HeartModel(venous="constant", venous_saturation=0.60, cap=False)
    for vo2 in TABLE_VO2:
        f = (32.553 + 14.291 * math.log(100 * vo2 / 3.15)) * 110 / 100 / 1000   # [L]
        expected = vo2 / (f * 0.20 * (0.97 - 0.60))                           # Eq. 24
        assert ph_heart.heart_rate(vo2, TABLE_MAN, model=model) == pytest.approx(expected, rel=1e-9)


def test_both_models_reproduce_the_reference_worked_table():
    # Hand calculation (Eqs. 23-24): HR with the cardiac-output rule and with Sv = 0.60.
    hr = ph_heart.heart_rate(TABLE_VO2, TABLE_MAN, model=ph.HeartModel(cap=False))
    np.testing.assert_allclose(hr, [73, 80, 101, 123, 145, 166, 194], atol=0.7)
    seed = ph_heart.heart_rate(TABLE_VO2, TABLE_MAN,
                         model=ph.HeartModel(venous="constant", cap=False))
    np.testing.assert_allclose(seed, [49, 85, 150, 210, 267, 323, 393], atol=0.7)
    sv = ph_heart.venous_saturation(TABLE_VO2, TABLE_MAN)
    np.testing.assert_allclose(sv, [0.72, 0.58, 0.42, 0.34, 0.29, 0.25, 0.22], atol=0.006)


def test_seed_constant_sv_gives_impossible_heart_rates_and_the_default_does_not():
    # the reason for the departure from Abdel-Malek et al. (2006): at VO2max the constant-Sv form
    # asks for about twice the maximal heart rate; the default stays within the age-predicted
    # maximum.
    peak = ph_person.vo2max(DEFAULT)
    seed = ph_heart.heart_rate(peak, DEFAULT, model=ph.HeartModel(venous="constant", cap=False))
    default = ph_heart.heart_rate(peak, DEFAULT, model=ph.HeartModel(cap=False))
    assert seed > 1.5 * (220 - DEFAULT.age)
    assert 0.9 * ph_person.max_heart_rate(DEFAULT.age) < default <= 220 - DEFAULT.age


@pytest.mark.parametrize("person", [DEFAULT, MEDIAN_MAN,
                                    ph.Person(sex="female", age=30, body_mass=62, stature=1.64)],
                         ids=["default", "median-man", "woman"])
def test_resting_heart_rate_is_55_to_80_bpm(person):
    result = ph.simulate(ph.TaskProfile(person, (ph.Rest(300),)))
    assert np.all((result.heart_rate >= 55) & (result.heart_rate <= 80))


def test_heart_rate_at_100_w_for_a_median_man_is_in_the_published_range():
    # Submaximal cycle tests (Astrand & Ryhming 1954) put untrained young men at ~40-55 %
    # VO2max at 100 W, with heart rates of about 110-145 bpm (128 bpm on average at 50 %).
    result = ph.simulate(ph.TaskProfile(MEDIAN_MAN, (ph.Rest(120), ph.Cycling(480, power=100))))
    steady = result.heart_rate[-60:]
    assert np.ptp(steady) < 1.0
    assert 110 <= steady.mean() <= 145
    assert 0.40 <= result.vo2[-1] / ph_person.vo2max(MEDIAN_MAN) <= 0.55


@settings(max_examples=60, deadline=None)
@given(sex=st.sampled_from(["male", "female"]), age=st.floats(18, 80),
       mass=st.floats(45, 120), fitness=st.sampled_from(["untrained", "active", "trained"]),
       watts=st.floats(0, 500), venous=st.sampled_from(["cardiac-output", "constant"]))
def test_heart_rate_never_exceeds_220_minus_age(sex, age, mass, fitness, watts, venous):
    person = ph.Person(sex=sex, age=age, body_mass=mass, stature=1.70, fitness=fitness)
    vo2 = np.linspace(ph_person.baseline_vo2(person), ph_person.vo2max(person), 25)
    formula = "tanaka" if age <= 40 else "fox"   # Tanaka's 208 - 0.7 age <= 220 - age to 40 yr
    model = ph.HeartModel(venous=venous, max_heart_rate_formula=formula)
    assert np.all(ph_heart.heart_rate(vo2, person, model=model) <= 220 - age + 1e-9)
    result = ph.simulate(ph.TaskProfile(person, (ph.Cycling(60, power=watts),)), heart=model)
    assert np.all(result.heart_rate <= 220 - age + 1e-9)
    if venous == "cardiac-output":   # (their constant Sv can fall to ~30 bpm at rest)
        assert np.all(result.heart_rate > 40)


def test_default_heart_rate_stays_below_tanaka_max_at_any_age():
    for age in (20, 40, 60, 80):
        person = ph.Person(sex="male", age=age, body_mass=80, stature=1.78)
        hr = ph_heart.heart_rate(np.linspace(0.3, ph_person.vo2max(person), 50), person)
        assert np.all(hr <= 208 - 0.7 * age + 1e-9)


def test_heart_rate_rises_monotonically_with_vo2():
    vo2 = np.linspace(ph_person.baseline_vo2(DEFAULT), ph_person.vo2max(DEFAULT), 200)
    assert np.all(np.diff(ph_heart.heart_rate(vo2, DEFAULT)) >= 0)


def test_fitter_people_have_lower_heart_rates_for_the_same_work():
    untrained = ph.Person(sex="male", age=30, body_mass=75, stature=1.76)
    trained = ph.Person(sex="male", age=30, body_mass=75, stature=1.76, fitness="trained")
    for vo2 in (0.3, 1.0, 2.0):
        assert ph_heart.heart_rate(vo2, trained) < ph_heart.heart_rate(vo2, untrained)


def test_heart_model_is_checked():
    with pytest.raises(InputError, match="venous"):
        ph.HeartModel(venous="fixed")
    with pytest.raises(InputError, match="venous_saturation"):
        ph.HeartModel(venous_saturation=0.99)
