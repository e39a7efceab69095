"""The biceps examples (Abdel-Malek et al. 2006, §9.2.2, Fig. 28) on a coarse mesh."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

import vitruvian.tissue as vtt
from vitruvian.tissue.case import MeshSpec, parse_case
from vitruvian.tissue.material import fibre_stress

EXAMPLES = Path(__file__).resolve().parents[2] / "examples" / "stress"


def _solve(name: str, elements=(2, 2, 10)):
    case = vtt.load_case(EXAMPLES / f"{name}.yaml")
    case = case.model_copy(update={"mesh": MeshSpec(degree=2, elements=elements)})
    problem = case.problem()
    return problem, problem.solve_static(steps=case.analysis.steps)


def test_full_isometric_activation_puts_the_highest_stress_in_the_tendons():
    _, result = _solve("biceps_active")
    field = result.field
    tendon_peak = field.von_mises[field.tendon].max()
    belly_peak = field.von_mises[~field.tendon].max()
    assert tendon_peak > 1.5 * belly_peak
    # Abdel-Malek et al. (2006), §9.2.2: "more than 150 N/cm2" (1.5 MPa) at the tendon
    assert tendon_peak > 1.5e6
    # the ends are clamped: the muscle-tendon unit keeps its length; the belly shortens
    mid_belly = np.abs(field.parametric[:, 2] - 0.5) < 0.05
    assert np.median(field.fibre_stretch[mid_belly]) < 0.9
    # tension runs through the tendons: mean fibre stress there is positive and large
    assert field.fibre_stress[field.tendon].mean() > 3e5


def test_passive_stretch_loads_the_tendons_and_stretches_the_belly():
    problem, result = _solve("biceps_passive")
    field = result.field
    assert result.activation == 0.0
    belly = ~field.tendon
    assert np.median(field.fibre_stretch[belly]) > 1.05  # insertion moved 3 cm on 30 cm
    assert field.von_mises[field.tendon].max() > field.von_mises[belly].max()
    # insertion face moved by the prescribed 3 cm along z
    face = problem.muscle.solid.face_indices("w1")
    np.testing.assert_allclose(result.displacement[face, 2], 0.03, rtol=1e-12)


def test_example_yaml_files_validate():
    for path in sorted(EXAMPLES.glob("*.yaml")):
        case = vtt.load_case(path)
        assert case.muscle.shape == "fusiform" and case.mesh.degree == 2


def test_strap_muscle_dynamic_case_follows_the_bone_motion(tmp_path):
    case = parse_case({
        "name": "strap_dyn",
        "muscle": {"shape": "strap", "length": 0.1, "width": 0.02, "thickness": 0.01},
        "mesh": {"degree": 2, "elements": [1, 1, 3]},
        "activation": 0.5,
        "insertion": {"translation": [0.0, 0.0, 0.005]},
        "analysis": {"type": "dynamic", "time_step": 0.005, "duration": 0.05, "ramp_time": 0.025},
        "output": {"vtu": False, "png": False},
    })
    outcome = vtt.run_case(case, tmp_path)
    assert outcome.dynamics is not None and len(outcome.dynamics.times) == 11
    assert outcome.summary["activation"] == pytest.approx(0.5)
    face = outcome.problem.muscle.solid.face_indices("w1")
    np.testing.assert_allclose(outcome.result.displacement[face, 2], 0.005, rtol=1e-12)
    # 5 % stretch and half activation: fibre stress of the order of the Blemker law's value
    expected = float(fibre_stress(1.05, 0.5))
    assert 0.5 * expected < np.median(outcome.result.field.fibre_stress) < 1.5 * expected
