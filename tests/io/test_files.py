from __future__ import annotations

import json

import numpy as np
import pytest
from tests.conftest import random_postures

import vitruvian as vt
from vitruvian.errors import InputError, UnknownNameError


def test_model_file_round_trips_exactly(full_body, tmp_path, rng):
    path = vt.io.save_model(full_body, tmp_path / "model.json")
    loaded = vt.io.load_model(path)
    assert loaded.dof_names == full_body.dof_names
    for q in random_postures(full_body, rng, 5):
        a = vt.kinematics.landmark_positions(full_body, q)
        b = vt.kinematics.landmark_positions(loaded, q)
        for name in a:
            np.testing.assert_array_equal(a[name], b[name])
    assert loaded.total_mass == full_body.total_mass


def test_posture_file_keeps_left_out_dofs_neutral(full_body, tmp_path):
    path = tmp_path / "p.json"
    path.write_text(json.dumps({"joints": {"right_elbow_flexion": 1.2}, "note": "ignored"}))
    state = vt.io.read_posture(full_body, path)
    expected = np.array(full_body.neutral)
    expected[full_body.dof_index("right_elbow_flexion")] = 1.2
    np.testing.assert_array_equal(state.q, expected)
    out = vt.io.write_posture(full_body, state, tmp_path / "out.json", status="converged")
    data = json.loads(out.read_text())
    assert data["status"] == "converged" and data["joints"]["right_elbow_flexion"] == 1.2


@pytest.mark.parametrize(("text", "error", "message"), [
    ("{", InputError, "not valid JSON.*line 1"),
    ("[]", InputError, "expected a JSON object"),
    ('{"angles": {}}', InputError, "missing the 'joints' field"),
    ('{"joints": {"right_elbo_flexion": 1}}', UnknownNameError, "right_elbow_flexion"),
    ('{"joints": {"right_elbow_flexion": "a"}}', InputError, "not a finite number"),
])
def test_bad_posture_files_name_the_problem(full_body, tmp_path, text, error, message):
    path = tmp_path / "bad.json"
    path.write_text(text)
    with pytest.raises(error, match=message):
        vt.io.read_posture(full_body, path)
