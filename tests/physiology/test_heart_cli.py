"""``vitruvian heart``, the example, and the optional matplotlib dependency."""

from __future__ import annotations

import csv
import importlib.util
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from typer.testing import CliRunner

from vitruvian.cli import app

ROOT = Path(__file__).resolve().parents[2]
EXAMPLE = ROOT / "examples" / "heart" / "rest_cycle_rest.yaml"
runner = CliRunner()


def _read_csv(path: Path) -> tuple[list[str], np.ndarray]:
    with path.open(newline="", encoding="utf-8") as handle:
        rows = list(csv.reader(handle))
    return rows[0], np.array(rows[1:], dtype=float)


def test_heart_command_writes_csv_plot_and_totals(tmp_path):
    out, png = tmp_path / "heart.csv", tmp_path / "heart.png"
    result = runner.invoke(app, ["heart", str(EXAMPLE), "-o", str(out), "--plot", str(png)])
    assert result.exit_code == 0, result.output
    header, data = _read_csv(out)
    assert header[:5] == ["t", "vo2", "stroke_volume", "heart_rate", "energy"]
    t, vo2, sv, hr, energy = data[:, :5].T
    np.testing.assert_array_equal(t, np.arange(841))          # one row per second, 0..840 s
    assert np.all(np.diff(energy) > 0) and energy[0] == 0
    # a physiologist's plausibility check of rest -> 6 min at 100 W -> rest
    assert 60 <= hr[0] <= 80 and hr[-1] == pytest.approx(hr[0], abs=1)
    assert 115 <= hr[480] <= 140 and np.argmax(hr) <= 481
    assert 1.4 <= vo2[480] <= 1.8 and sv.max() <= 110
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and png.stat().st_size > 20_000
    assert "energy expended" in result.stdout and "cycling 100 W" in result.stdout
    assert "peak 129 bpm" in result.stdout


def test_heart_command_seed_form_for_comparison(tmp_path):
    out = tmp_path / "seed.csv"
    result = runner.invoke(app, ["heart", str(EXAMPLE), "-o", str(out), "--venous", "constant"])
    assert result.exit_code == 0, result.output
    _, data = _read_csv(out)
    hr = data[:, 3]
    assert hr[0] < 55 and hr[480] == pytest.approx(187.0)    # capped at 208 - 0.7 x 30


@pytest.mark.parametrize(("text", "message"), [
    (("person: {sex: male, age: 30, mass: 75, stature: 1.76}\n"
     "phases:\n  - {activity: rest, duration: -5}\n"), "phases[0].duration: -5 — must be > 0 s"),
    (("person: {sex: male, age: 30, mass: 75, stature: 1.76}\n"
     "phases:\n  - {activity: dancing, duration: 5}\n"), "unknown activity"),
])
def test_heart_command_bad_profile_exits_2_with_one_line(tmp_path, text, message):
    path = tmp_path / "bad.yaml"
    path.write_text(text, encoding="utf-8")
    result = runner.invoke(app, ["heart", str(path), "-o", str(tmp_path / "x.csv")])
    assert result.exit_code == 2
    assert message in result.stderr
    assert len(result.stderr.strip().splitlines()) == 1
    assert not (tmp_path / "x.csv").exists()


def test_heart_command_help_teaches_the_format():
    result = runner.invoke(app, ["heart", "--help"])
    assert result.exit_code == 0
    shown = " ".join(result.stdout.split())      # rich wraps to the terminal's width
    for text in ("activity: cycling", "stroke_volume [mL]", "heart_rate [bpm]", "Example"):
        assert text in shown


def test_example_script_runs(tmp_path):
    spec = importlib.util.spec_from_file_location("run_heart",
                                                  ROOT / "examples" / "heart" / "run_heart.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    result = module.main([str(tmp_path)])
    assert (tmp_path / "heart.csv").exists() and (tmp_path / "heart.png").exists()
    assert result.summary().peak_heart_rate == pytest.approx(129, abs=1)


def test_physiology_imports_without_matplotlib_and_plot_says_what_to_install():
    code = (
        "import sys; sys.modules['matplotlib'] = None\n"
        "import vitruvian.physiology as ph\n"
        "from vitruvian.errors import MissingDependency\n"
        "man = ph.Person(sex='male', age=30, body_mass=75, stature=1.76)\n"
        "r = ph.simulate(ph.TaskProfile(man, (ph.Rest(10),)))\n"
        "try:\n"
        "    ph.plot_heart_rate(r)\n"
        "except MissingDependency as err:\n"
        "    print(err)\n"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         check=True, timeout=60)
    assert 'pip install "vitruvian[plot]"' in out.stdout
    assert "heart-rate plots" in out.stdout


def test_importing_physiology_does_not_import_matplotlib():
    code = ("import sys, vitruvian.physiology, vitruvian.cli.heart\n"
            "print('matplotlib' in sys.modules)")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         check=True, timeout=60)
    assert out.stdout.strip() == "False"
