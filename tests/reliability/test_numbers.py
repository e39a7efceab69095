"""Non-finite and absurd numbers are refused before any work: field, value, allowed range."""

from __future__ import annotations

from pathlib import Path

import pytest

from .conftest import run

REACH = "targets:\n  - {point: right_index_tip, position: [0.45, -0.25, 1.2]}\n"


def _refused(result, *words: str) -> str:
    assert result.exit_code == 2, (result.output, result.exception)
    text = result.output.strip()
    assert len(text.splitlines()) == 1 and text.startswith("error: "), text
    for word in words:
        assert word in text, (word, text)
    return text


@pytest.mark.parametrize("args, words", [
    (["model", "--stature", "1e308"], ["--stature", "0.5–2.5"]),
    (["model", "--mass", "nan"], ["--mass", "nan"]),
    (["model", "--percentile", "inf"], ["--percentile"]),
    (["serve", "--port", "70000"], ["--port", "1–65535"]),
    (["serve", "--port", "0"], ["--port"]),
    (["muscles", "forces", "P", "--load-kg", "1e308"], ["--load-kg", "1e+308"]),
    (["stress", "verify", "uniaxial", "--stretch", "inf"], ["--stretch"]),
])
def test_option_values(args: list[str], words: list[str], posture: Path) -> None:
    _refused(run(*[posture if a == "P" else a for a in args]), *words)


def test_picture_and_mesh_options(tmp_path: Path, posture: Path) -> None:
    _refused(run("render", posture, "-o", tmp_path / "x.png", "--width", "100000"),
             "--width", "100000", "8192")
    _refused(run("export", "obj", tmp_path / "x.obj", "--scale", "inf"), "--scale", "inf")
    _refused(run("export", "stl", tmp_path / "x.stl", "--scale", "-1"), "--scale")
    assert not list(tmp_path.glob("x.*"))


def test_grid_sizes(tmp_path: Path, task: Path) -> None:
    _refused(run("zones", task, "-o", tmp_path / "z", "--shape", "100000"), "--shape", "100000")
    _refused(run("zones", task, "-o", tmp_path / "z", "--resolution", "1e-9"), "--resolution")
    _refused(run("reach", "-o", tmp_path / "r.glb", "--resolution", "0"), "--resolution")
    _refused(run("population", "-o", tmp_path / "p", "--shape", "100000"), "--shape")


@pytest.mark.parametrize("text, words", [
    (REACH.replace("1.2]", "1e308]"), ["position", "1e308", "100"]),
    (REACH.replace("1.2]", ".nan]"), ["position"]),
    ("human: {stature: 1.0e308}\n" + REACH, ["stature"]),
    ("human: {mass: .inf}\n" + REACH, ["mass"]),
    ("targets:\n" + "".join(f"  - {{point: right_index_tip, position: [0.4, -0.2, 1.{k}], "
                            f"key: k{k}}}\n" for k in range(101)), ["targets", "100"]),
    (REACH + "obstacles:\n" + "  - {type: sphere, center: [2, 2, 2], radius: 0.1}\n" * 1001,
     ["obstacles", "1000"]),
    (REACH + "measures: {discomfort: 1e308}\n", ["discomfort"]),
])
def test_posture_task_numbers(tmp_path: Path, text: str, words: list[str]) -> None:
    task = tmp_path / "t.yaml"
    task.write_text(text, encoding="utf-8")
    _refused(run("posture", task, "-o", tmp_path / "r.json"), *words)
    assert not (tmp_path / "r.json").exists()


@pytest.mark.parametrize("extra, words", [
    ("time_steps: 10000000\n", ["time_steps", "2000"]),
    ("duration: .nan\n", ["duration"]),
    ("dynamics: {loads: [{mass: 1.0e308, at: right_palm}]}\n", ["mass", "1000"]),
    ("dynamics: {loads: [{force: [0, 0, 1.0e308], at: right_palm}]}\n", ["force"]),
])
def test_motion_task_numbers(tmp_path: Path, extra: str, words: list[str]) -> None:
    task = tmp_path / "m.yaml"
    task.write_text(REACH + extra, encoding="utf-8")
    _refused(run("motion", task, "-o", tmp_path / "m.json"), *words)
    _refused(run("motion", tmp_path / "m.yaml", "-o", tmp_path / "m.json", "--time-steps",
                 "10000000"), "time_steps")


@pytest.mark.parametrize("motion, words", [
    ('{"fps": NaN, "frames": [{"joints": {}}, {"joints": {}}]}', ["NaN"]),
    ('{"fps": 1e400, "frames": [{"joints": {}}, {"joints": {}}]}', ["1e400"]),
    ('{"fps": 0, "frames": [{"joints": {}}, {"joints": {}}]}', ["fps"]),
    ('{"times": [0, Infinity], "frames": [{"joints": {}}, {"joints": {}}]}', ["Infinity"]),
])
def test_motion_file_numbers(tmp_path: Path, motion: str, words: list[str]) -> None:
    path = tmp_path / "motion.json"
    path.write_text(motion, encoding="utf-8")
    _refused(run("export", "gltf", tmp_path / "a.glb", "--motion", path), "motion.json", *words)
    assert not (tmp_path / "a.glb").exists()


def test_non_finite_results_are_not_written_as_json(tmp_path: Path) -> None:
    from vitruvian.errors import ProblemError
    from vitruvian.io.model_file import write_json

    with pytest.raises(ProblemError, match="non-finite"):
        write_json(tmp_path / "x.json", {"torque": float("nan")})
    assert not (tmp_path / "x.json").exists()
