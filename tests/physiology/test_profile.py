"""Profile files: the format of the issue, power series, and clear messages for bad input."""

from __future__ import annotations

import json
import re
import textwrap

import numpy as np
import pytest

import vitruvian.physiology as ph
from vitruvian.errors import InputError
from vitruvian.physiology import metabolism as ph_metabolism
from vitruvian.physiology.simulate import activity_power

ISSUE_PROFILE = """
person: {sex: male, age: 30, mass: 75, stature: 1.76}   # fitness optional
phases:
  - {activity: rest, duration: 120}                     # [s]
  - {activity: cycling, power: 100, duration: 360}      # power [W] at the pedals
  - {activity: walking, speed: 1.4, grade: 0.0, duration: 300}
  - {activity: power, metabolic_power: 350, duration: 60}   # [W], or a motion file
"""
PERSON = "person: {sex: male, age: 30, mass: 75, stature: 1.76}\n"


def _write(tmp_path, text, name="profile.yaml"):
    path = tmp_path / name
    path.write_text(textwrap.dedent(text), encoding="utf-8")
    return path


def test_the_issue_profile_loads_and_runs(tmp_path):
    profile = ph.load_profile(_write(tmp_path, ISSUE_PROFILE))
    assert [type(p).__name__ for p in profile.phases] == ["Rest", "Cycling", "Walking",
                                                          "ConstantPower"]
    assert profile.person == ph.Person(sex="male", age=30, body_mass=75, stature=1.76)
    result = ph.simulate(profile)
    assert result.t.size == 841 and result.t[-1] == 840
    assert [s.label for s in result.phases] == ["rest", "cycling 100 W", "walking 1.4 m/s",
                                                "350 W metabolic"]
    # energy is the integral of the demanded power, basal included: check against the phases
    bmr = ph_metabolism.basal_metabolic_rate(profile.person)
    rest = 3.5e-3 * 75 * 20.92e3 / 60                     # 1 MET [W]
    cycling = ph_metabolism.cycling_power(profile.person, 100)
    walking = ph_metabolism.walking_power(profile.person, 1.4)
    expected = (120 * rest + 360 * (cycling + bmr) + 300 * (walking + bmr)
                + 60 * (350 + bmr)) / 1e3
    assert result.energy[-1] == pytest.approx(expected, rel=1e-9)
    assert np.all(np.diff(result.energy) > 0)


def test_json_and_yaml_profiles_are_the_same(tmp_path):
    data = {"person": {"sex": "female", "age": 40, "mass": 60, "stature": 1.62,
                       "fitness": "active"},
            "phases": [{"activity": "lifting", "rate": 6, "load": 8, "duration": 300,
                        "technique": "stoop", "label": "palletising"}]}
    from_json = ph.load_profile(_write(tmp_path, json.dumps(data), "p.json"))
    from_yaml = ph.load_profile(_write(tmp_path, json.dumps(data), "p.yaml"))  # JSON is YAML
    assert from_json == from_yaml
    assert from_json.phases[0].label == "palletising"
    assert from_json.person.fitness == "active"


def test_mechanical_power_and_power_series_for_motion_output(tmp_path):
    (tmp_path / "power.csv").write_text("t,power\n0,0\n30,44\n60,44\n", encoding="utf-8")
    profile = ph.load_profile(_write(tmp_path, PERSON + """
phases:
  - {activity: power, mechanical_power: 44, duration: 60}
  - {activity: series, file: power.csv}
"""))
    power = activity_power(profile)
    assert power.size == 120
    # 44 W mechanical / 0.22 gross efficiency = 200 W metabolic
    np.testing.assert_allclose(power[:60], 200.0)
    # the series is interpolated linearly at mid-seconds and converted the same way
    assert power[60] == pytest.approx(0.5 * 44 / 30 / 0.22)
    np.testing.assert_allclose(power[90:], 200.0)


def test_a_power_series_can_be_given_directly():
    phase = ph.PowerSeries(t=[10.0, 20.0, 40.0], power=[100.0, 100.0, 300.0], kind="metabolic")
    assert phase.duration == 30.0
    np.testing.assert_allclose(phase.activity_power(None, np.array([5.0, 20.0])), [100.0, 200.0])


@pytest.mark.parametrize(("phases", "message"), [
    (("- {activity: rest, duration: 120}\n  - {activity: cycling, power: 100, duration: 360}\n"
     "  - {activity: rest, duration: -5}"),
     "phases[2].duration: -5 — must be > 0 s"),
    ("- {activity: cycling, power: -100, duration: 60}",
     "phases[0].power: -100 — must be >= 0 W"),
    ("- {activity: power, metabolic_power: -1, duration: 60}",
     "phases[0].metabolic_power: -1 — must be >= 0 W"),
    ("- {activity: swimming, duration: 60}",
     ("phases[0].activity: 'swimming' — unknown activity; expected one of rest, cycling, "
     "walking, lifting, power, series")),
    ("- {activity: cyclng, power: 100, duration: 60}", "Did you mean 'cycling'?"),
    ("- {activity: cycling, duration: 60}", "phases[0].power: missing — required [W]"),
    ("- {activity: cycling, power: 100, duraton: 60}",
     "phases[0].duraton: unexpected field (value 60). Did you mean 'duration'?"),
    ("- {activity: rest, duration: soon}", "phases[0].duration: 'soon' — must be a number [s]"),
    ("- {duration: 60}", "phases[0].activity: missing"),
    ("- {activity: walking, speed: 1.4, grade: -0.1, duration: 60}",
     "phases[0].grade: -0.1 — must be >= 0"),
    ("- {activity: power, duration: 60}", "give exactly one of metabolic_power"),
    ("[]", "phases: empty"),
])
def test_bad_phases_give_one_clear_line(tmp_path, phases, message):
    path = _write(tmp_path, PERSON + "phases:\n  " + phases + "\n")
    with pytest.raises(InputError) as info:
        ph.load_profile(path)
    assert message in str(info.value)
    assert "\n" not in str(info.value)


@pytest.mark.parametrize(("person", "message"), [
    ("{sex: male, age: 30, mass: 75, stature: 176}", "was it given in centimetres? Use 1.76"),
    ("{sex: man, age: 30, mass: 75, stature: 1.76}", ("person.sex: 'man' — must be 'male' or "
                                                     "'female'")),
    ("{sex: male, age: 12, mass: 40, stature: 1.5}", "person.age: 12.0 — must be between 18"),
    ("{sex: male, age: 30, mass: -75, stature: 1.76}", "person.mass: -75.0 — must be between"),
    ("{sex: male, age: 30, mass: 75}", "person.stature: missing — required [m]"),
])
def test_bad_person_gives_one_clear_line(tmp_path, person, message):
    path = _write(tmp_path, f"person: {person}\nphases:\n  - {{activity: rest, duration: 1}}\n")
    with pytest.raises(InputError, match=re.escape(message)):
        ph.load_profile(path)


def test_unsorted_series_times_are_rejected(tmp_path):
    (tmp_path / "power.csv").write_text("t,power\n0,10\n5,20\n3,30\n", encoding="utf-8")
    path = _write(tmp_path, PERSON + "phases:\n  - {activity: series, file: power.csv}\n")
    with pytest.raises(InputError, match=r"phases\[0\]: series file 'power.csv' line 4: "
                                         r"t = 3 s — times must be sorted"):
        ph.load_profile(path)
    with pytest.raises(InputError, match=r"series.t\[2\]: 3 s — times must be sorted"):
        ph.PowerSeries(t=[0, 5, 3], power=[1, 2, 3])


@pytest.mark.parametrize(("csv_text", "message"), [
    ("time,watts\n0,1\n1,2\n", "needs a header with columns 't' [s] and 'power' [W]"),
    ("t,power\n0,1\n", "needs at least 2 rows"),
    ("t,power\n0,1\n1,lots\n", "line 3: t='1', power='lots' — must be numbers"),
    ("t,power\n0,1\n1,-2\n", "series.power[1]: -2 — must be >= 0 W"),
])
def test_bad_series_files(tmp_path, csv_text, message):
    (tmp_path / "power.csv").write_text(csv_text, encoding="utf-8")
    path = _write(tmp_path, PERSON + "phases:\n  - {activity: series, file: power.csv}\n")
    with pytest.raises(InputError) as info:
        ph.load_profile(path)
    assert message in str(info.value)


def test_unreadable_and_malformed_files(tmp_path):
    with pytest.raises(InputError, match="cannot read"):
        ph.load_profile(tmp_path / "missing.yaml")
    with pytest.raises(InputError, match=r"not valid YAML: .*line 2"):
        ph.load_profile(_write(tmp_path, "person: {sex: male\nphases: [}\n"))
    with pytest.raises(InputError, match=r"not valid JSON: .*line 1"):
        ph.load_profile(_write(tmp_path, '{"person": ', "p.json"))
    with pytest.raises(InputError, match="expected a mapping"):
        ph.load_profile(_write(tmp_path, "- 1\n- 2\n"))
    with pytest.raises(InputError, match=r"phases\[0\]: series file '.*nope.csv': cannot read"):
        ph.load_profile(_write(tmp_path, PERSON + "phases:\n  - {activity: series, "
                                                  "file: nope.csv}\n"))


def test_phase_dataclasses_check_their_values():
    with pytest.raises(InputError, match="duration: 0 — must be > 0 s"):
        ph.Rest(0)
    with pytest.raises(InputError, match="speed: 9 — must be <= 2.5 m/s"):
        ph.Walking(60, speed=9)
    with pytest.raises(InputError, match="end_height: 0.5 — must be above start_height 0.8"):
        ph.Lifting(60, rate=4, load=5, start_height=0.8, end_height=0.5)
    with pytest.raises(InputError, match="phases: \\[\\]"):
        ph.TaskProfile(ph.Person(sex="male", age=30, body_mass=75, stature=1.76), ())
