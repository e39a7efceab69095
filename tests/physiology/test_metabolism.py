"""BMR (Harris–Benedict), Eq. 17, and steady-state VO2 against the ACSM metabolic equations."""

from __future__ import annotations

import numpy as np
import pytest

import vitruvian.physiology as ph
from vitruvian.errors import InputError
from vitruvian.physiology import metabolism as ph_metabolism
from vitruvian.physiology import person as ph_person

MAN = ph.Person(sex="male", age=30, body_mass=75.0, stature=1.76)


# Worked examples from the original Harris & Benedict (1919) coefficients, each computed by
# hand from a + b w + c h - d age.
@pytest.mark.parametrize(("sex", "mass", "height_cm", "age", "kcal_per_day"), [
    ("male", 70.0, 175.0, 30, 1702.0),     # 66.473 + 962.61 + 875.58 - 202.65
    ("male", 84.6, 175.5, 28, 1918.8),     # ANSUR II median man
    ("female", 60.0, 165.0, 30, 1393.8),   # 655.10 + 573.80 + 305.18 - 140.27
    ("female", 66.8, 162.6, 27, 1468.4),   # ANSUR II median woman
])
def test_harris_benedict_matches_published_worked_examples(sex, mass, height_cm, age,
                                                          kcal_per_day):
    bmr = ph_metabolism.harris_benedict(sex=sex, body_mass=mass, stature=height_cm / 100, age=age)
    assert bmr == pytest.approx(kcal_per_day, abs=0.1)


def test_harris_benedict_seed_rounding_and_revised_coefficients():
    # Seed Eq. 15 (rounded): 66 + 13.75*70 + 5.0*175 - 6.76*30 = 1700.7 kcal/day.
    assert ph_metabolism.harris_benedict(sex="male", body_mass=70, stature=1.75, age=30,
                              coefficients="seed") == pytest.approx(1700.7, abs=0.05)
    # Roza & Shizgal (1984): 88.362 + 13.397*70 + 4.799*175 - 5.677*30 = 1695.7 kcal/day.
    assert ph_metabolism.harris_benedict(sex="male", body_mass=70, stature=1.75, age=30,
                              coefficients="revised") == pytest.approx(1695.7, abs=0.1)
    # Seed Eq. 16 (rounded): 655 + 9.56*60 + 1.85*165 - 4.68*30 = 1393.45 kcal/day.
    assert ph_metabolism.harris_benedict(sex="female", body_mass=60, stature=1.65, age=30,
                              coefficients="seed") == pytest.approx(1393.45, abs=0.05)


def test_basal_metabolic_rate_in_watts_and_its_oxygen_equivalent():
    man = ph.Person(sex="male", age=30, body_mass=70.0, stature=1.75)
    # 1702.0 kcal/day x 4184 J / 86400 s = 82.42 W -> 0.236 L/min (hand calculation).
    assert ph_metabolism.basal_metabolic_rate(man) == pytest.approx(82.42, abs=0.02)
    bmr = ph_metabolism.basal_metabolic_rate(man)
    assert ph_metabolism.steady_state_vo2(bmr) == pytest.approx(0.236, abs=5e-4)


def test_eq17_power_to_oxygen_uptake():
    # 60 P / 20.92 with P in kW: 0.1 kW -> 0.287, 0.4 kW -> 1.147, 1 kW -> 2.868 L/min.
    np.testing.assert_allclose(ph_metabolism.steady_state_vo2([100.0, 400.0, 1000.0]),
                               [0.2868, 1.1472, 2.8681], atol=1e-4)
    assert ph_metabolism.metabolic_power_of_vo2(1.0) == pytest.approx(348.67, abs=0.01)


def test_mechanical_power_goes_through_the_gross_efficiency():
    assert ph_metabolism.metabolic_from_mechanical(22.0) == pytest.approx(100.0)
    assert ph_metabolism.metabolic_from_mechanical(50.0, efficiency=0.25) == pytest.approx(200.0)
    with pytest.raises(InputError, match="efficiency"):
        ph_metabolism.metabolic_from_mechanical(50.0, efficiency=0.0)


def _acsm_cycling(watts: float, mass: float) -> float:
    """ACSM leg-cycling equation: VO2 = 1.8 W/M + 7 mL/(kg·min), W in kg·m/min [L/min]."""
    return (1.8 * 6.12 * watts / mass + 7.0) * mass / 1000.0


def _acsm_walking(speed: float, grade: float, mass: float) -> float:
    """ACSM walking equation: VO2 = 0.1 S + 1.8 S G + 3.5 mL/(kg·min), S in m/min [L/min]."""
    s = 60.0 * speed
    return (0.1 * s + 1.8 * s * grade + 3.5) * mass / 1000.0


def _steady(person: ph.Person, phase) -> float:
    """Steady-state VO2 reached by the full simulation after 15 min of a phase [L/min]."""
    result = ph.simulate(ph.TaskProfile(person, (phase,)))
    return float(result.vo2[-1])


PEOPLE = [MAN, ph.Person(sex="female", age=45, body_mass=62.0, stature=1.64),
          ph.Person(sex="male", age=25, body_mass=95.0, stature=1.88, fitness="trained")]


@pytest.mark.parametrize("person", PEOPLE, ids=["man75", "woman62", "man95"])
def test_cycling_steady_state_vo2_within_10_percent_of_acsm(person):
    # ACSM's equation holds for 50-200 W; stay below VO2max; 30 min reach steady state even
    # with the slow component of heavy work.
    watts = [w for w in (50.0, 75.0, 100.0, 125.0, 150.0, 200.0)
             if _acsm_cycling(w, person.body_mass) < 0.9 * ph_person.vo2max(person)]
    assert len(watts) >= 3
    for w in watts:
        assert _steady(person, ph.Cycling(1800, power=w)) == pytest.approx(
            _acsm_cycling(w, person.body_mass), rel=0.10), w


@pytest.mark.parametrize("person", PEOPLE, ids=["man75", "woman62", "man95"])
@pytest.mark.parametrize("speed", [1.0, 1.2, 1.4])       # 60-84 m/min
@pytest.mark.parametrize("grade", [0.0, 0.05, 0.10])
def test_walking_steady_state_vo2_within_10_percent_of_acsm(person, speed, grade):
    assert _steady(person, ph.Walking(900, speed=speed, grade=grade)) == pytest.approx(
        _acsm_walking(speed, grade, person.body_mass), rel=0.10)


def test_rest_sits_at_one_met():
    # 1 MET = 3.5 mL/(kg·min) (ACSM): 0.2625 L/min for 75 kg.
    assert _steady(MAN, ph.Rest(300)) == pytest.approx(3.5e-3 * 75.0, rel=1e-6)


def test_lift_energy_follows_garg_1978():
    # Garg, Chaffin & Herrin (1978) squat lift, floor (0 m) to 0.76 m, 10 kg, man of 75 kg:
    # 1e-2 [0.514*75*0.81 + (2.19 + 0.62)*10*0.76] = 0.52582 kcal per lift.
    squat = ph_metabolism.lift_energy(body_mass=75, sex="male", load=10, start_height=0.0,
                           end_height=0.76, technique="squat")
    assert squat == pytest.approx(0.52582 * 4184, rel=1e-4)
    # Stoop lift, woman 60 kg, 0.2 -> 0.8 m, 5 kg: 1e-2 [0.325*60*0.61 + 1.41*5*0.6] = 0.16125.
    stoop = ph_metabolism.lift_energy(body_mass=60, sex="female", load=5, start_height=0.2,
                           end_height=0.8, technique="stoop")
    assert stoop == pytest.approx(0.16125 * 4184, rel=1e-4)
    # Arm lift 0.9 -> 1.5 m, man 80 kg, 8 kg: 1e-2 [0.062*80*0.69 + (3.19 - 0.52)*8*0.6].
    arm = ph_metabolism.lift_energy(body_mass=80, sex="male", load=8, start_height=0.9,
                                    end_height=1.5)
    assert arm == pytest.approx(1e-2 * (0.062 * 80 * 0.69 + 2.67 * 8 * 0.6) * 4184, rel=1e-4)


def test_lifting_is_harder_with_more_load_and_a_higher_rate():
    base = ph_metabolism.lifting_power(MAN, 4, load=10)
    assert ph_metabolism.lifting_power(MAN, 8, load=10) > base
    assert ph_metabolism.lifting_power(MAN, 4, load=20) > base
    # 6 lifts/min of 10 kg floor-to-table: a moderate job, roughly 3-7 kcal/min in total.
    total_kcal_min = (ph_metabolism.lifting_power(MAN, 6, load=10)
                      + ph_metabolism.basal_metabolic_rate(MAN)) * 60 / 4184
    assert 3.0 < total_kcal_min < 7.0


def test_walking_costs_more_with_load_grade_and_rough_terrain():
    base = ph_metabolism.walking_power(MAN, 1.3)
    assert ph_metabolism.walking_power(MAN, 1.3, load=20) > base
    assert ph_metabolism.walking_power(MAN, 1.3, 0.05) > base
    assert ph_metabolism.walking_power(MAN, 1.3, terrain=1.5) > base
