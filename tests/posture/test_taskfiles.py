"""Task files, the posture command and the examples."""

from __future__ import annotations

import json
from pathlib import Path

import pytest
import yaml
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from typer.testing import CliRunner

from vitruvian import posture as P
from vitruvian.cli import app
from vitruvian.errors import InputError, VitruvianError
from vitruvian.posture.taskfile import load_task, parse_task

EXAMPLES = Path(__file__).resolve().parents[2] / "examples" / "tasks"
runner = CliRunner()


@pytest.mark.parametrize("name", ["seated_dashboard_reach", "steering_wheel",
                                  "standing_overhead_reach", "reach_around_obstacle",
                                  "elbow_on_armrest"])
def test_examples_converge_from_the_cli(tmp_path, name):
    out = tmp_path / "result.json"
    png = tmp_path / "picture.png"
    result = runner.invoke(app, ["posture", str(EXAMPLES / f"{name}.yaml"), "-o", str(out),
                                 "--png", str(png)])
    assert result.exit_code == 0, result.output
    data = json.loads(out.read_text())
    assert data["status"] == "converged"
    assert max(data["target_errors"].values()) < 1e-4
    assert {"joints", "landmarks", "measures", "objective", "max_violation", "iterations",
            "wall_time"} <= set(data)
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_out_of_reach_example_exits_1_and_still_writes_the_closest_posture(tmp_path):
    out = tmp_path / "result.json"
    result = runner.invoke(app, ["posture", str(EXAMPLES / "out_of_reach.yaml"), "-o", str(out)])
    assert result.exit_code == 1
    assert "out of reach" in result.stderr
    data = json.loads(out.read_text())
    assert data["status"] == "infeasible" and data["target_errors"]["right_index_tip"] > 0.05


def test_examples_run_from_the_api():
    problem = P.PostureProblem.from_file(EXAMPLES / "steering_wheel.yaml")
    result = problem.solve()
    assert result.status.ok and max(result.target_errors.values()) < 1e-6
    seated = load_task(EXAMPLES / "seated_dashboard_reach.yaml")
    # DOFs that are not free keep the seated initial posture
    q_initial = seated.problem.q_initial
    result = seated.problem.solve()
    rest = seated.problem.rest_indices
    assert (result.q[rest] == q_initial[rest]).all()


@pytest.mark.parametrize(("text", "message"), [
    ("targets: [{point: right_index_tip, position: [1, 2]}]", "targets[0].position"),
    ("targets: [{point: right_index_tipp, position: [0.5, 0, 1]}]", "right_index_tip"),
    ("human: {sex: alien}", "human.sex"),
    ("human: {percentile: 120}", "human.percentile"),
    ("measures: {discomfort: -1}", "measures"),
    ("measures: {comfort: 1}", "Did you mean 'discomfort'"),
    ("free: [rigth_arm]", "right_arm"),
    ("obstacles: [{type: cube, center: [0, 0, 0]}]", "obstacles[0].type"),
    ("fixed: {right_elbow_flexion: 9}", "outside its limits"),
    ("targets: [{point: right_index_tip, position: [0.5, 0, 1], extra: 1}]", "targets[0].extra"),
    ("[1, 2, 3]", "expected a mapping"),
    ("targets: [{point: right_index_tip, position: [0.5, 0, 1]}\n  bad: [", "not valid YAML"),
])
def test_bad_task_files_name_the_field(tmp_path, text, message):
    path = tmp_path / "task.yaml"
    path.write_text(text)
    result = runner.invoke(app, ["posture", str(path), "-o", str(tmp_path / "r.json")])
    assert result.exit_code == 2, result.output
    assert message in result.stderr
    assert len(result.stderr.strip().splitlines()) == 1


_scalars = st.one_of(st.none(), st.booleans(), st.integers(-5, 5), st.floats(-3, 3),
                     st.text(max_size=12))
_values = st.recursive(_scalars, lambda children: st.one_of(
    st.lists(children, max_size=4), st.dictionaries(st.text(max_size=10), children, max_size=4)),
    max_leaves=12)
_keys = st.sampled_from(["human", "free", "fixed", "initial", "targets", "orientations",
                         "obstacles", "self_collision", "measures", "look_at", "name", "other"])
_fields = {
    "targets": st.lists(st.fixed_dictionaries({"point": st.sampled_from(["right_index_tip",
                                                                         "x", "head"]),
                                               "position": st.lists(st.floats(-2, 2),
                                                                    max_size=4)}), max_size=2),
    "measures": st.dictionaries(st.sampled_from(["discomfort", "vision", "effort", "bad"]),
                                st.floats(-1, 2), max_size=3),
    "free": st.lists(st.sampled_from(["spine", "right_arm", "nope"]), max_size=3),
}


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(st.one_of(st.dictionaries(_keys, _values, max_size=5), st.fixed_dictionaries(
    {}, optional=_fields), _values))
def test_task_loader_never_raises_anything_but_a_clear_error(data):
    try:
        task = parse_task(data)
    except VitruvianError as err:
        assert str(err)          # a message, no traceback in the CLI
        return
    assert isinstance(task.problem, P.PostureProblem)


def test_yaml_and_json_task_files_are_equivalent(tmp_path):
    spec = yaml.safe_load((EXAMPLES / "standing_overhead_reach.yaml").read_text())
    path = tmp_path / "task.json"
    path.write_text(json.dumps(spec))
    a = load_task(EXAMPLES / "standing_overhead_reach.yaml").problem.solve()
    b = load_task(path).problem.solve()
    assert a.objective == pytest.approx(b.objective, rel=1e-12)


def test_missing_task_file_is_a_clear_error(tmp_path):
    with pytest.raises(InputError, match="does not exist"):
        load_task(tmp_path / "nope.yaml")
