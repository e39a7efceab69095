"""Oxygen-uptake kinetics: ramp-on, ramp-off, moderate and heavy steps (Abdel-Malek et al. 2006,
§8.3)."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import vitruvian.physiology as ph
from vitruvian.errors import InputError
from vitruvian.physiology import metabolism as ph_metabolism
from vitruvian.physiology import oxygen as ph_oxygen
from vitruvian.physiology import person as ph_person
from vitruvian.physiology.oxygen import KineticParameters
from vitruvian.physiology.simulate import simulate_power

MAN = ph.Person(sex="male", age=30, body_mass=75.0, stature=1.76)


def test_ramp_on_matches_the_reference_worked_example():
    # Eqs. 18-20 of Abdel-Malek et al. (2006) by hand: moderate step, VO2(b) = 0.3, change
    # 1.0 L/min,
    # A0 = 0.2/(1 - e^-2) = 0.2313, A1 = 0.8, tau0 = 10 s, TD1 = 20 s, tau1 = 30 s.
    t = [0, 10, 20, 30, 60, 120, 180, 300]
    expected = [0.300, 0.446, 0.500, 0.727, 1.089, 1.272, 1.296, 1.300]
    np.testing.assert_allclose(ph_oxygen.ramp_on(t, start=0.3, target=1.3), expected, atol=1.5e-3)


def test_ramp_on_closed_form_in_each_phase():
    a0 = 0.2 / (1 - math.exp(-2.0))
    for t in (5.0, 15.0):
        assert ph_oxygen.ramp_on(t, start=0.3, target=1.3) == pytest.approx(
            0.3 + a0 * (1 - math.exp(-t / 10)))
    for t in (25.0, 90.0):
        assert ph_oxygen.ramp_on(t, start=0.3, target=1.3) == pytest.approx(
            0.3 + 0.2 + 0.8 * (1 - math.exp(-(t - 20) / 30)))


def _step(power_before: float, power_after: float, before: int = 120, after: int = 600,
          person: ph.Person = MAN) -> ph.PhysiologyResult:
    profile = ph.TaskProfile(person, (ph.Cycling(before, power=power_before),
                                      ph.Cycling(after, power=power_after)))
    return ph.simulate(profile)


def test_a_step_up_rises_monotonically_with_the_phase2_time_constant():
    result = _step(0.0, 100.0)  # moderate: ~54 % VO2max
    vo2 = result.vo2[120:]
    assert np.all(np.diff(vo2) >= 0.0) and np.all(np.diff(vo2[:300]) > 0.0)
    # After TD1 the distance to the plateau decays as exp(-(t - TD1)/tau1): fit its log slope.
    t = np.arange(30, 200)
    gap = result.vo2_demand[-1] - vo2[t]
    slope = np.polyfit(t, np.log(gap), 1)[0]
    assert -1.0 / slope == pytest.approx(ph_oxygen.MODERATE.tau1, rel=0.02)
    # ~63 % of the primary rise done one tau1 after TD1
    primary_start = vo2[20]
    done = (vo2[20 + 30] - primary_start) / (result.vo2_demand[-1] - primary_start)
    assert done == pytest.approx(1 - math.exp(-1), abs=0.01)


def test_ramp_off_mirrors_ramp_on():
    symmetric = KineticParameters(off_delay=ph_oxygen.MODERATE.delay1)
    t = np.arange(0, 400)
    rise = np.asarray(ph_oxygen.ramp_on(t, start=0.3, target=1.5, parameters=symmetric)) - 0.3
    fall = 1.5 - np.asarray(ph_oxygen.ramp_off(t, start=1.5, target=0.3, parameters=symmetric))
    np.testing.assert_allclose(fall, rise, atol=1e-12)
    # With the default (shorter) off delay the simulated recovery still mirrors the rise:
    # the same time constant and the half-way time within the 5 s difference of the delays.
    on = _step(0.0, 100.0, after=600)
    off = ph.simulate(ph.TaskProfile(MAN, (ph.Cycling(600, power=100.0), ph.Rest(600))))
    base, top = on.vo2[0], on.vo2[-1]
    half_on = np.argmax(on.vo2[120:] > (base + top) / 2)
    half_off = np.argmax(off.vo2[600:] < (base + top) / 2)
    assert abs(half_on - half_off) <= 6
    assert np.all(np.diff(off.vo2[600:]) <= 0.0)


def test_heavy_step_shows_the_slow_component_and_moderate_does_not():
    moderate = _step(0.0, 100.0, after=480)        # ~54 % VO2max
    heavy = _step(0.0, 200.0, after=480)           # ~88 % VO2max
    vo2max = ph_person.vo2max(MAN)
    assert moderate.vo2_demand[-1] < 0.65 * vo2max < heavy.vo2_demand[-1]
    # moderate: at steady state after 3 min (drift 3 -> 8 min below 1 % of the rise)
    rise = moderate.vo2[-1] - moderate.vo2[0]
    assert moderate.vo2[-1] - moderate.vo2[120 + 180] < 0.01 * rise
    # heavy: VO2 still climbing between 3 and 8 min by several % of the rise (slow component)
    rise = heavy.vo2[-1] - heavy.vo2[0]
    assert heavy.vo2[-1] - heavy.vo2[120 + 180] > 0.05 * rise
    # and before TD2 the heavy curve is the primary component alone
    expected = ph_oxygen.ramp_on(100.0, start=heavy.vo2[120], target=heavy.vo2_demand[-1],
                          parameters=ph_oxygen.HEAVY)
    assert heavy.vo2[220] == pytest.approx(expected, rel=1e-6)


def test_uptake_never_falls_below_baseline_nor_rises_above_vo2max():
    result = _step(400.0, 0.0, before=1500, after=600)  # 400 W: above VO2max
    assert result.vo2_demand[0] > ph_person.vo2max(MAN)
    assert result.vo2.max() <= ph_person.vo2max(MAN) + 1e-12
    assert result.vo2.max() == pytest.approx(ph_person.vo2max(MAN), rel=1e-3)
    assert result.vo2.min() >= ph_person.baseline_vo2(MAN) - 1e-12


def test_a_ramp_in_power_follows_one_curve():
    # A slow ramp (1 W/s) must keep the primary-component kinetics, not restart phase 1.
    power = np.concatenate([np.zeros(60), np.linspace(0, 120, 120), np.full(300, 120.0)])
    watts_to_activity = [ph_metabolism.cycling_power(MAN, p) for p in power]
    result = simulate_power(MAN, watts_to_activity)
    assert np.all(np.diff(result.vo2) >= -1e-12)
    lag = result.vo2_demand[:-1] - result.vo2[1:]
    # uptake lags the demand by about tau1 x slope = 30 s x 0.0102 L/(min s) = 0.3 L/min
    assert 0.2 < lag[170] < 0.4
    assert result.vo2[-1] == pytest.approx(result.vo2_demand[-1], rel=1e-4)


@settings(max_examples=40, deadline=None)
@given(st.lists(st.floats(0.0, 300.0), min_size=1, max_size=6),
       st.integers(10, 200))
def test_uptake_stays_between_baseline_and_vo2max_and_moves_toward_demand(powers, seconds):
    demand_w = np.repeat([ph_metabolism.cycling_power(MAN, p) for p in powers], seconds)
    result = simulate_power(MAN, demand_w)
    base, peak = ph_person.baseline_vo2(MAN), ph_person.vo2max(MAN)
    assert np.all(result.vo2 >= base - 1e-12) and np.all(result.vo2 <= peak + 1e-12)
    target = np.clip(result.vo2_demand[:-1], base, peak)
    before, after = result.vo2[:-1], result.vo2[1:]
    # each second moves toward the target and never overshoots it
    assert np.all(np.abs(after - target) <= np.abs(before - target) + 1e-9)
    assert np.all((after - target) * (before - target) >= -1e-12)


def test_step_uptake_holds_at_steady_state():
    state = ph_oxygen.UptakeState(1.0, 0, 1.0, 1.0)
    after = ph_oxygen.step_uptake(state, 1.0, baseline=0.3, vo2max=3.0)
    assert after.vo2 == 1.0 and after.direction == 0


def test_kinetic_parameters_are_checked():
    with pytest.raises(InputError, match="tau1"):
        KineticParameters(tau1=-1.0)
    with pytest.raises(InputError, match="threshold"):
        ph.OxygenKinetics(threshold=65.0)
