"""``vitruvian stress``: both command shapes, files written, exit codes, help text."""

from __future__ import annotations

import json
import xml.etree.ElementTree as ET
from pathlib import Path

import pytest
import yaml
from typer.testing import CliRunner

from vitruvian.cli import app

EXAMPLES = Path(__file__).resolve().parents[2] / "examples" / "stress"
runner = CliRunner()


def _coarse_case(tmp_path: Path, name: str, **changes) -> Path:
    data = yaml.safe_load((EXAMPLES / f"{name}.yaml").read_text(encoding="utf-8"))
    data["mesh"] = {"degree": 2, "elements": [1, 1, 5]}
    data.update(changes)
    path = tmp_path / f"{name}.yaml"
    path.write_text(yaml.safe_dump(data), encoding="utf-8")
    return path


def test_verify_uniaxial_prints_json_matching_the_incompressible_limit():
    result = runner.invoke(app, ["stress", "verify", "uniaxial", "--stretch", "1.5",
                                 "--bulk-modulus", "1e9", "--json"])
    assert result.exit_code == 0, result.output
    data = json.loads(result.stdout)
    assert {"stretch", "shear_modulus", "bulk_modulus", "sigma_computed",
            "sigma_exact"} <= set(data)
    assert data["stretch"] == 1.5 and data["shear_modulus"] == 1000.0
    assert data["bulk_modulus"] == 1e9
    # κ/μ = 1e6: the incompressible closed form μ(λ² − 1/λ) holds to ~1e-6
    assert data["sigma_computed"] == pytest.approx(1000.0 * (1.5**2 - 1 / 1.5), rel=1e-5)
    assert data["passed"] is True


def test_stress_case_writes_vtu_png_and_summary(tmp_path):
    case = _coarse_case(tmp_path, "biceps_active")
    out = tmp_path / "out"
    result = runner.invoke(app, ["stress", str(case), "-o", str(out)])
    assert result.exit_code == 0, result.output
    assert "peak von Mises, tendon" in result.stdout and "Newton" in result.stdout
    vtu = out / "biceps_active.vtu"
    png = out / "biceps_active_section.png"
    assert png.stat().st_size > 10_000 and png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    piece = ET.parse(vtu).getroot().find("UnstructuredGrid/Piece")
    n_points, n_cells = int(piece.get("NumberOfPoints")), int(piece.get("NumberOfCells"))
    names = {a.get("Name") for a in piece.iter("DataArray")}
    assert {"von_mises", "cauchy_stress", "displacement", "fibre_stress"} <= names
    von_mises = piece.find("PointData/DataArray[@Name='von_mises']").text.split()
    assert len(von_mises) == n_points
    assert len(piece.find("Cells/DataArray[@Name='types']").text.split()) == n_cells
    summary = json.loads((out / "biceps_active_summary.json").read_text())
    assert summary["max_von_mises_tendon_Pa"] > summary["max_von_mises_belly_Pa"]


def test_passive_case_runs_through_the_run_subcommand_with_json(tmp_path):
    case = _coarse_case(tmp_path, "biceps_passive", output={"vtu": False, "png": False})
    result = runner.invoke(app, ["stress", "run", str(case), "-o", str(tmp_path), "--json"])
    assert result.exit_code == 0, result.output
    summary = json.loads(result.stdout)
    assert summary["activation"] == 0.0 and summary["max_von_mises_Pa"] > 0


def test_bad_case_exits_2_naming_the_field(tmp_path):
    case = _coarse_case(tmp_path, "biceps_active", activation=1.5)
    result = runner.invoke(app, ["stress", str(case), "-o", str(tmp_path)])
    assert result.exit_code == 2
    assert "activation" in result.stderr and "1.5" in result.stderr
    assert len(result.stderr.strip().splitlines()) == 1


def test_missing_case_file_exits_2(tmp_path):
    result = runner.invoke(app, ["stress", str(tmp_path / "nope.yaml")])
    assert result.exit_code == 2
    assert "cannot read stress case" in result.stderr


def test_newton_failure_exits_1(tmp_path):
    case = _coarse_case(tmp_path, "biceps_active",
                        analysis={"type": "quasi_static", "steps": 1, "max_iterations": 1})
    result = runner.invoke(app, ["stress", str(case), "-o", str(tmp_path)])
    assert result.exit_code == 1
    assert "not converged" in result.stderr and "residual" in result.stderr
    summary = json.loads((tmp_path / "biceps_active_summary.json").read_text())
    assert summary["converged"] is False and summary["load_factor"] < 1.0
    assert summary["status"] == "failed"           # the one status vocabulary (vitruvian.Status)


def test_help_teaches_both_command_shapes():
    result = runner.invoke(app, ["stress", "--help"])
    assert result.exit_code == 0
    assert "CASE.yaml -o OUT/" in result.stdout and "verify uniaxial --stretch" in result.stdout
    run_help = runner.invoke(app, ["stress", "run", "--help"]).stdout
    assert "von_mises" in run_help and "Exit codes" in run_help
    verify_help = runner.invoke(app, ["stress", "verify", "uniaxial", "--help"]).stdout
    assert "--stretch" in verify_help and "sigma_exact" in verify_help
