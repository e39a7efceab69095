"""Motion files, BVH export, plots and the ``vitruvian motion`` command on every example."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from typer.testing import CliRunner

from vitruvian.cli import app
from vitruvian.errors import InputError
from vitruvian.io.bvh import to_bvh
from vitruvian.motion import MotionProblem, read_motion, write_motion
from vitruvian.posture import Reach

EXAMPLES = Path(__file__).resolve().parents[2] / "examples" / "motion"


@pytest.fixture(scope="module")
def small_motion(full_body):
    problem = MotionProblem(full_body, [Reach("right_index_tip")], free=["spine", "right_arm"],
                            time_steps=7)
    return problem, problem.solve(targets={"right_index_tip": (0.45, -0.25, 1.2)})


def test_motion_file_round_trip(full_body, small_motion, tmp_path):
    problem, result = small_motion
    path = write_motion(tmp_path / "m.json", full_body, result, problem=problem)
    data = read_motion(path)
    np.testing.assert_allclose(data.times, result.times)
    np.testing.assert_allclose(data.q, result.q)
    np.testing.assert_allclose(data.tau, result.tau)
    assert data.torque("right_elbow_flexion").shape == (7,)
    assert data.landmarks["right_index_tip"].shape == (7, 3)
    assert data.totals["status"] == result.status.value
    assert "right_shoulder_flexion" in data.totals["peak_torque"]
    np.testing.assert_allclose(data.at(data.times[3]), result.q[3])


def test_motion_file_records_its_body(tmp_path):
    """A motion of a 5th-percentile woman carries her model: rebuilt, it reproduces the
    file's landmarks, and 'export gltf --motion' without body options animates her."""
    import vitruvian as vt
    from vitruvian.kinematics import Kinematics

    female = vt.Model.from_anthropometry(sex="female", percentile=5)
    problem = MotionProblem(female, [Reach("right_index_tip")], free=["spine", "right_arm"],
                            time_steps=5)
    result = problem.solve(targets={"right_index_tip": (0.40, -0.22, 1.05)})
    data = read_motion(write_motion(tmp_path / "f5.json", female, result, problem=problem))
    rebuilt = data.model()
    assert rebuilt is not None and rebuilt.total_mass == pytest.approx(female.total_mass)
    tip = np.asarray(Kinematics(rebuilt, data.q).position("right_index_tip"))
    np.testing.assert_allclose(tip, data.landmarks["right_index_tip"], atol=1e-9)
    from vitruvian.io.gltf import read_motion as read_gltf_motion

    with pytest.raises(InputError, match="landmarks do not match"):
        read_gltf_motion(vt.Model.from_anthropometry(), tmp_path / "f5.json")


def test_reading_a_bad_motion_file_says_why(tmp_path):
    with pytest.raises(InputError, match="does not exist"):
        read_motion(tmp_path / "none.json")
    bad = tmp_path / "bad.json"
    bad.write_text('{"joints": {}}')
    with pytest.raises(InputError, match="no 'frames'"):
        read_motion(bad)


def test_bvh_has_hierarchy_and_one_line_per_frame(full_body, small_motion):
    _, result = small_motion
    text = to_bvh(full_body, result.times, result.q)
    header, motion = text.split("MOTION")
    assert header.startswith("HIERARCHY") and "ROOT pelvis" in header
    lines = motion.strip().splitlines()
    assert lines[0] == "Frames: 7"
    channels = sum(int(line.split()[1]) for line in header.splitlines() if "CHANNELS" in line)
    assert all(len(line.split()) == channels for line in lines[2:])


@pytest.mark.parametrize("example", sorted(p.name for p in EXAMPLES.glob("*.yaml")))
def test_every_example_runs_from_the_cli(example, tmp_path):
    out = tmp_path / "motion.json"
    plot = tmp_path / "motion.png"
    bvh = tmp_path / "motion.bvh"
    result = CliRunner().invoke(app, ["motion", str(EXAMPLES / example), "-o", str(out),
                                      "--plot", str(plot), "--bvh", str(bvh),
                                      "--time-steps", "5"])
    assert result.exit_code in (0, 1), result.output
    assert out.exists() and plot.exists() and bvh.exists()
    data = read_motion(out)
    assert len(data.times) == 5


def test_cli_bad_input_exits_2_with_one_line(tmp_path):
    task = tmp_path / "bad.yaml"
    task.write_text("targets:\n  - {point: right_index_tip, position: [0.4, -0.2, 1.2]}\n"
                    "duration: -1.0\n")
    result = CliRunner().invoke(app, ["motion", str(task), "-o", str(tmp_path / "m.json")])
    assert result.exit_code == 2
    assert "duration must be a positive number" in result.output
