"""``vitruvian mocap scale`` and ``vitruvian mocap ik`` through typer's CliRunner."""

from __future__ import annotations

import gzip
import json
from pathlib import Path

import numpy as np
import pytest
from typer.testing import CliRunner

from vitruvian.cli import app
from vitruvian.io.model_file import load_model
from vitruvian.io.motion_file import read_motion

DATA = Path(__file__).resolve().parents[1] / "data" / "mocap_adl"
STATIC = DATA / "ADL001_static_cut.csv.gz"
REACH = DATA / "ADL001FR1_cut.csv.gz"
GAIT = Path(__file__).resolve().parents[1] / "data" / "mocap_osim" / "gait2354"

runner = CliRunner()


@pytest.fixture(scope="module")
def subject(tmp_path_factory) -> Path:
    out = tmp_path_factory.mktemp("subject") / "subject.json"
    result = runner.invoke(app, ["mocap", "scale", str(STATIC), "--marker-set",
                                 "ue_adl_upper_limb", "--sex", "female", "--stature", "1.702",
                                 "--mass", "96", "-o", str(out)])
    assert result.exit_code == 0, result.output
    assert "upper_arm" in result.stdout and f"wrote {out}" in result.stdout
    return out


def test_scale_writes_a_model_file_every_command_reads(subject, tmp_path):
    model = load_model(subject)
    assert model.anthropometry.stature == 1.702
    measured = dict(model.anthropometry.measured_lengths)
    assert set(measured) == {"upper_arm", "forearm", "shoulder_width"}
    data = json.loads(subject.read_text())
    assert data["scaling"]["lengths"]["forearm"] == pytest.approx(measured["forearm"])
    assert len(data["marker_set"]["markers"]) == 35
    # Another command takes the file with --model.
    result = runner.invoke(app, ["model", "--model", str(subject), "--json"])
    assert result.exit_code == 0, result.output
    assert json.loads(result.stdout)["stature"] == 1.702
    # --json prints the same report.
    again = runner.invoke(app, ["mocap", "scale", str(STATIC), "--marker-set",
                                "ue_adl_upper_limb", "--sex", "female", "--stature", "1.702",
                                "--mass", "96", "-o", str(tmp_path / "s.json"), "--json",
                                "--marker-set-out", str(tmp_path / "s.yaml")])
    assert again.exit_code == 0, again.output
    report = json.loads(again.stdout)
    assert report["lengths"] == pytest.approx(data["scaling"]["lengths"])
    assert "calibrated: true" in (tmp_path / "s.yaml").read_text()


def test_ik_writes_a_motion_the_viewer_and_gltf_export_read(subject, tmp_path):
    """The viewer's and 'export gltf --motion''s readers take the file (the export itself,
    skinning included, is run in docs/mocap.md: it takes 13 s for 339 frames)."""
    from vitruvian.io.gltf import read_motion as read_gltf_motion

    out = tmp_path / "fr1.json"
    result = runner.invoke(app, ["mocap", "ik", str(REACH), "--model", str(subject), "-o",
                                 str(out), "--end", "0.5", "--quiet"])
    assert result.exit_code == 0, result.output
    assert "marker RMS per frame" in result.stdout
    motion = read_motion(out)
    assert motion.times[-1] <= 0.5 + 1e-9 and len(motion.times) == 9
    frame = json.loads(out.read_text())["frames"][0]
    assert len(frame["marker_errors"]) == 35 and "virtual_markers" in frame
    times, q = read_gltf_motion(load_model(subject), out)   # checks the landmarks to 0.1 mm
    np.testing.assert_allclose(times, motion.times)
    np.testing.assert_allclose(q, motion.q)


def test_ik_free_groups_and_json_summary(subject, tmp_path):
    out = tmp_path / "right.json"
    result = runner.invoke(app, ["mocap", "ik", str(REACH), "--model", str(subject), "-o",
                                 str(out), "--end", "0.2", "--free", "pelvis,right_arm",
                                 "--json"])
    assert result.exit_code == 0, result.output
    summary = json.loads(result.stdout)
    assert len(summary["free_dofs"]) == 15 and summary["frames"] == 4
    motion = read_motion(out)
    k = motion.dof_names.index("left_elbow_flexion")
    np.testing.assert_allclose(motion.q[:, k], motion.q[0, k])      # held fixed


def test_marker_missing_from_the_trial_exits_2_and_writes_nothing(subject, tmp_path):
    with gzip.open(REACH, "rt", encoding="utf-8-sig") as handle:
        lines = handle.read().splitlines()
    lines[2] = lines[2].replace("ADL001:RHAN3", "ADL001:RHANX")
    broken = tmp_path / "broken.csv"
    broken.write_text("\n".join(lines) + "\n", encoding="utf-8")
    out = tmp_path / "never.json"
    result = runner.invoke(app, ["mocap", "ik", str(broken), "--model", str(subject), "-o",
                                 str(out), "--quiet"])
    assert result.exit_code == 2
    assert "'RHAN3'" in result.output and "RHANX" in result.output
    assert not out.exists()


def test_bad_inputs_exit_2(subject, tmp_path):
    cases = [
        (["mocap", "scale", str(STATIC), "-o", str(tmp_path / "a.json")], "--marker-set"),
        (["mocap", "scale", str(STATIC), "--marker-set", str(tmp_path / "none.yaml"), "-o",
          str(tmp_path / "a.json")], "does not exist"),
        (["mocap", "ik", str(REACH), "-o", str(tmp_path / "a.json")], "--model"),
        (["mocap", "ik", str(REACH), "--model", str(subject), "-o", str(subject)],
         "also an input"),
        (["mocap", "ik", str(REACH), "--model", str(subject), "-o", str(tmp_path / "a.json"),
          "--free", "pelvis,rihgt_arm"], "Did you mean 'right_arm'"),
    ]
    for args, message in cases:
        result = runner.invoke(app, args)
        assert result.exit_code == 2, (args, result.output)
        assert message in result.output, (args, result.output)


def test_osim_setup_runs_opensims_ik(tmp_path):
    out = tmp_path / "walk.mot"
    result = runner.invoke(app, ["mocap", "ik", "--osim-setup",
                                 str(GAIT / "subject01_Setup_IK.xml"), "-o", str(out),
                                 "--start", "0.4", "--end", "0.45", "--quiet"])
    assert result.exit_code == 0, result.output
    text = out.read_text()
    assert "inDegrees=yes" in text and "pelvis_tilt" in text
    rows = [line.split() for line in text.split("endheader")[1].splitlines()[2:] if line.strip()]
    assert len(rows) == 4 and float(rows[0][0]) == pytest.approx(0.40)   # 0.40–0.45 s, 60 Hz
    assert (tmp_path / "subject01_ik_marker_errors.sto").exists()
    missing = runner.invoke(app, ["mocap", "ik", "--osim-setup", str(tmp_path / "no.xml"),
                                  "-o", str(out)])
    assert missing.exit_code == 2
