"""Case-file validation messages, VTU structure, optional matplotlib."""

from __future__ import annotations

import subprocess
import sys
import textwrap
import xml.etree.ElementTree as ET

import numpy as np
import pytest

import vitruvian.tissue as vtt
from vitruvian.errors import InputError, ModelError
from vitruvian.tissue.case import parse_case
from vitruvian.tissue.geometry import block


def test_case_errors_name_the_field_and_value():
    with pytest.raises(InputError, match=r"activation: .*less than or equal to 1 .*got 1.2"):
        parse_case({"muscle": {"length": 0.3, "belly_radius": 0.02, "tendon_radius": 0.005,
                               "tendon_length": 0.05}, "activation": 1.2})
    with pytest.raises(InputError, match=r"muscle.length: .*greater than 0"):
        parse_case({"muscle": {"length": 0.0, "belly_radius": 0.02, "tendon_radius": 0.005,
                               "tendon_length": 0.05}})
    with pytest.raises(InputError, match=r"needs belly_radius"):
        parse_case({"muscle": {"length": 0.3, "tendon_radius": 0.005, "tendon_length": 0.05}})
    with pytest.raises(InputError, match=r"mesh.elemnts: unknown field; allowed: degree, "
                                         r"volumetric, elements \(got \[1, 1, 1\]\)"):
        parse_case({"muscle": {"shape": "strap", "length": 0.1, "width": 0.01,
                               "thickness": 0.01},
                    "mesh": {"elemnts": [1, 1, 1]}})


def test_case_errors_use_the_task_file_format():
    """One line naming the file, each field path with list indices, at most three problems."""
    strap = {"shape": "strap", "length": 0.1, "width": 0.01, "thickness": 0.01}
    with pytest.raises(InputError) as info:
        parse_case({"muscle": strap, "activation": -1, "origin": {"translation": [0, 0]},
                    "analysis": {"type": "x"}, "output": {"foo": 1}}, source="case 'a.yaml'")
    message = str(info.value)
    assert "\n" not in message
    assert message.startswith("case 'a.yaml': activation: Input should be greater than or "
                              "equal to 0 (got -1); origin.translation[2]: Field required; ")
    assert "analysis.type: Input should be 'quasi_static' or 'dynamic' (got 'x')" in message
    assert message.endswith("(+1 more)")
    with pytest.raises(InputError, match=r"^case: muscle: a fusiform muscle needs belly_radius"):
        parse_case({"muscle": {"length": 0.3, "tendon_radius": 0.005}})


def test_non_positive_modulus_in_a_case_is_a_model_error():
    case = parse_case({"muscle": {"shape": "strap", "length": 0.1, "width": 0.01,
                                  "thickness": 0.01},
                       "material": {"bulk_modulus": 0.0}})
    with pytest.raises(ModelError, match=r"bulk_modulus must be finite and > 0 \[Pa\]; got 0.0"):
        case.problem()


def test_load_case_reports_bad_yaml(tmp_path):
    path = tmp_path / "broken.yaml"
    path.write_text("muscle: [unclosed\n", encoding="utf-8")
    with pytest.raises(InputError, match="not valid YAML"):
        vtt.load_case(path)


def test_vtu_has_consistent_hexahedra(tmp_path):
    muscle = block((1.0, 1.0, 2.0)).refine(degree=2, elements=(1, 2, 3))
    problem = vtt.StressProblem(muscle, vtt.MuscleMaterial.neo_hookean(1e3, 1e6),
                                [vtt.FaceMotion("w0"),
                                 vtt.FaceMotion("w1", translation=(0, 0, 0.2))])
    result = problem.solve_static(steps=2)
    path = vtt.write_vtu(tmp_path / "block.vtu", problem, result, per_element=2)
    piece = ET.parse(path).getroot().find("UnstructuredGrid/Piece")
    n_points = int(piece.get("NumberOfPoints"))
    n_cells = int(piece.get("NumberOfCells"))
    assert n_points == 3 * 6 * 9 and n_cells == 2 * 5 * 8
    connectivity = np.array(piece.find("Cells/DataArray[@Name='connectivity']").text.split(), int)
    assert connectivity.size == 8 * n_cells and connectivity.max() == n_points - 1
    points = np.array(piece.find("Points/DataArray").text.split(), float).reshape(-1, 3)
    assert points[:, 2].max() == pytest.approx(2.2)  # deformed configuration
    cauchy = np.array(piece.find("PointData/DataArray[@Name='cauchy_stress']").text.split(), float)
    assert cauchy.size == 9 * n_points


def test_tissue_imports_without_optional_packages_and_plot_says_what_is_missing(tmp_path):
    code = textwrap.dedent(f"""
        import sys
        for name in ("matplotlib", "typer", "rich", "skfem", "click"):
            sys.modules[name] = None
        import vitruvian.tissue as vtt
        from vitruvian.errors import MissingDependency
        from vitruvian.tissue.geometry import block
        muscle = block().refine(degree=1, elements=(1, 1, 1))
        problem = vtt.StressProblem(muscle, vtt.MuscleMaterial(), [vtt.FaceMotion("w0")])
        result = problem.solve_static(steps=1)
        try:
            vtt.plot_section({str(tmp_path / 'x.png')!r}, problem, result)
        except MissingDependency as err:
            print("MISSING:", err)
    """)
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120,
                         check=False)
    assert out.returncode == 0, out.stderr
    assert 'MISSING: stress pictures needs the optional plot dependencies' in out.stdout
    assert 'pip install "vitruvian[plot]"' in out.stdout
