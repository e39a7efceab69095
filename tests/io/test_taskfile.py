"""The one task-file reader: every shipped example reads as it did before the readers were
merged (problem descriptions of the posture, motion and scene consumers against those of the
old readers), agrees with the raw file, and every consumer reports a bad field the same way."""

from __future__ import annotations

import dataclasses
import json
import math
from functools import cache
from pathlib import Path
from typing import Any

import numpy as np
import pytest
import yaml
from typer.testing import CliRunner

from vitruvian.cli import app
from vitruvian.errors import InputError
from vitruvian.io.taskfile import (
    MOTION_FIELDS,
    MotionTaskSpec,
    TaskSpec,
    read_obstacles,
    read_task_file,
    task_kind,
    validate_task,
)
from vitruvian.motion.taskfile import build_motion_task, load_motion_task, parse_motion_task
from vitruvian.posture.taskfile import build_task, load_task, parse_task
from vitruvian.skin.scene import read_scene, scene_meshes

ROOT = Path(__file__).resolve().parents[2]
EXAMPLES = ROOT / "src" / "vitruvian" / "data" / "examples"
GOLDEN = Path(__file__).resolve().parents[1] / "data" / "taskfile" / "problems.json"
#: Every shipped task file (posture, motion, zone, workplace, picture scene) and the test one.
TASK_FILES = sorted([*EXAMPLES.glob("tasks/*.yaml"), *EXAMPLES.glob("motion/*.yaml"),
                     *EXAMPLES.glob("workspace/*.yaml"), *EXAMPLES.glob("workplaces/*.yaml"),
                     *EXAMPLES.glob("postures/*.yaml"), ROOT / "tests/study/data/arm_reach.yaml"])
runner = CliRunner()


# --------------------------------------------------------------------------- descriptions
def _plain(value: Any) -> Any:
    if isinstance(value, np.ndarray):
        return _plain(value.tolist())
    if isinstance(value, (list, tuple)):
        return [_plain(v) for v in value]
    if isinstance(value, dict):
        return {str(k): _plain(v) for k, v in sorted(value.items())}
    if isinstance(value, (float, np.floating)):
        return round(float(value), 9)
    if isinstance(value, np.integer):
        return int(value)
    if isinstance(value, Path):
        return value.name
    return value


def _obj(o: Any) -> dict:
    """A task, objective, obstacle or load: its class and its dataclass fields."""
    out: dict[str, Any] = {"class": type(o).__name__}
    if dataclasses.is_dataclass(o):
        for f in dataclasses.fields(o):
            v = getattr(o, f.name)
            if f.name.startswith("_") or callable(v):
                continue
            if isinstance(v, np.ndarray) and v.size > 64:
                v = {"shape": list(v.shape), "sum": float(v.sum())}
            if isinstance(v, str) and ("/" in v or "\\" in v):
                v = Path(v).name
            out[f.name] = v
    else:
        for name in ("weight", "point", "key"):
            if hasattr(o, name):
                out[name] = getattr(o, name)
    return _plain(out)


def _model(model: Any) -> dict:
    a = model.anthropometry
    return _plain({"n_dof": model.n_dof, "stature": a.stature, "body_mass": a.body_mass,
                   "sex": a.sex})


def describe_posture(problem: Any) -> dict:
    """What a posture problem was built from: body, tasks, objectives, obstacles, DOFs."""
    return _plain({
        "model": _model(problem.model), "tasks": [_obj(t) for t in problem.tasks],
        "objectives": [_obj(o) for o in problem.objectives],
        "obstacles": [_obj(o) for o in problem.obstacles],
        "self_collision": problem.self_collision,
        "free": [problem.model.dof_names[i] for i in problem.free_indices],
        "q_initial": problem.q_initial, "targets": problem.default_targets,
        "look_at": problem.look_at})


def describe_motion(problem: Any) -> dict:
    """What a motion problem was built from (the posture parts plus timing and dynamics)."""
    return _plain({
        "model": _model(problem.model), "tasks": [_obj(t) for t in problem.reaches],
        "objectives": [_obj(o) for o in problem.objectives],
        "obstacles": [_obj(o) for o in problem.obstacles],
        "loads": [_obj(o) for o in problem.loads], "self_collision": problem.self_collision,
        "free": [problem.model.dof_names[i] for i in problem.free_indices],
        "q_initial": problem.q_initial, "targets": problem.default_targets,
        "via": problem.via, "look_at": problem.look_at, "duration": problem.duration,
        "time_steps": problem.time_steps, "control_points": problem.basis.n_control,
        "path_tolerance": problem.path_tolerance, "stop_at_via": problem.stop_at_via,
        "torque_limits": problem.torque_limits, "balance": problem.balance,
        "zmp_margin": problem.zmp_margin})


def describe_scene(meshes: list) -> list:
    """Each scene mesh: its size, bounding box [m] and colour."""
    out = []
    for m in meshes:
        v = np.asarray(m.vertices, float)
        out.append(_plain({"n_vertices": len(v), "n_faces": len(m.faces),
                           "lower": v.min(axis=0), "upper": v.max(axis=0), "color": m.color}))
    return out


def _assert_same(got: Any, expected: Any, where: str = "") -> None:
    if isinstance(expected, dict):
        assert isinstance(got, dict) and sorted(got) == sorted(expected), where
        for k in expected:
            _assert_same(got[k], expected[k], f"{where}.{k}")
    elif isinstance(expected, list):
        assert isinstance(got, list) and len(got) == len(expected), where
        for k, (g, e) in enumerate(zip(got, expected, strict=True)):
            _assert_same(g, e, f"{where}[{k}]")
    elif isinstance(expected, float) and not isinstance(got, bool):
        assert math.isclose(got, expected, rel_tol=1e-7, abs_tol=1e-9), (where, got, expected)
    else:
        assert got == expected, (where, got, expected)


@cache
def _golden() -> dict:
    return json.loads(GOLDEN.read_text())


@cache
def _body(human: str) -> Any:
    """One model per distinct ``human`` block (building a model is the slow part)."""
    from vitruvian.io.taskfile import HumanSpec

    return HumanSpec.model_validate_json(human).build()


def _rel(path: Path) -> str:
    return str(path.relative_to(ROOT))


# --------------------------------------------------------------------------- the examples
def test_the_golden_descriptions_cover_every_shipped_task_file():
    assert sorted(_golden()) == [_rel(p) for p in TASK_FILES]


@cache
def _consumer_problem(path: Path) -> Any:
    """The problem the posture or motion consumer builds from a shipped file (built once)."""
    task = read_task_file(path)
    model = _body(task.spec.human.model_dump_json())
    if task.kind == "motion":
        return load_motion_task(path, model=model).problem
    return load_task(path, model=model).problem


@pytest.mark.parametrize("path", TASK_FILES, ids=lambda p: p.stem)
def test_every_shipped_task_file_builds_the_problem_and_scene_of_the_old_readers(path):
    expected = _golden()[_rel(path)]
    task = read_task_file(path)
    problem = _consumer_problem(path)
    if task.kind == "motion":
        assert isinstance(task.spec, MotionTaskSpec) and "posture" not in expected
        _assert_same(describe_motion(problem), expected["motion"], "motion")
    else:
        assert "motion" not in expected
        _assert_same(describe_posture(problem), expected["posture"], "posture")
    _assert_same(describe_scene(read_scene(path)), expected["scene"], "scene")


def test_building_from_a_read_task_file_equals_loading_it():
    path = EXAMPLES / "tasks" / "seated_dashboard_reach.yaml"
    task = read_task_file(path, kind="posture")
    model = _body(task.spec.human.model_dump_json())
    _assert_same(describe_posture(build_task(task, model=model).problem),
                 describe_posture(_consumer_problem(path)))
    path = EXAMPLES / "motion" / "car_trunk_reach.yaml"
    _assert_same(describe_motion(build_motion_task(read_task_file(path), model=model).problem),
                 describe_motion(_consumer_problem(path)))


@pytest.mark.parametrize("path", TASK_FILES, ids=lambda p: p.stem)
def test_the_reader_agrees_with_the_raw_file(path):
    """Independent of any reader: the YAML read with PyYAML alone, defaults by hand."""
    raw = yaml.safe_load(path.read_text())
    task = read_task_file(path)
    assert task.kind == ("motion" if {"duration", "time_steps", "dynamics", "path"} & set(raw)
                         else "posture")
    spec = task.spec
    assert [t.model_dump(exclude_none=True) for t in spec.targets] == [
        {**t, "position": tuple(t["position"])} for t in raw.get("targets", [])]
    assert [o.fields() for o in spec.obstacles] == [
        {k: tuple(v) if isinstance(v, list) else v for k, v in o.items()}
        for o in raw.get("obstacles", [])]
    assert spec.free == raw.get("free", ["spine", "right_arm"] if task.kind == "motion"
                                else None)
    assert spec.measures == raw.get("measures", {"discomfort": 1.0} if task.kind == "motion"
                                    else {"human_like": 1.0})
    assert spec.human.sex == raw.get("human", {}).get("sex", "male")
    assert task.initial == (path.parent / raw["initial"] if "initial" in raw else None)
    # boxes are drawn exactly over center ± size/2, targets as 18 mm spheres
    meshes = read_scene(path)
    targets, obstacles = meshes[:len(spec.targets)], meshes[len(spec.targets):]
    for mesh, target in zip(targets, raw.get("targets", []), strict=True):
        np.testing.assert_allclose(np.asarray(mesh.vertices).mean(axis=0), target["position"],
                                   atol=1e-12)
        np.testing.assert_allclose(np.ptp(mesh.vertices, axis=0), 0.036, atol=1e-12)
    for mesh, obstacle in zip(obstacles, raw.get("obstacles", []), strict=True):
        if obstacle["type"] == "box":
            c, s = np.array(obstacle["center"]), np.array(obstacle["size"])
            np.testing.assert_allclose(np.min(mesh.vertices, axis=0), c - s / 2, atol=1e-12)
            np.testing.assert_allclose(np.max(mesh.vertices, axis=0), c + s / 2, atol=1e-12)


@pytest.mark.parametrize("path", [p for p in TASK_FILES if "motion" in p.parts],
                         ids=lambda p: p.stem)
def test_the_posture_part_of_a_motion_file_is_the_posture_task_of_its_common_fields(path):
    """The common schema: a motion file without its motion fields is a posture task with the
    same targets, obstacles, DOFs and start (the viewer shows motion files this way)."""
    data = yaml.safe_load(path.read_text())
    motion = _consumer_problem(path)
    common = {k: v for k, v in data.items() if k not in MOTION_FIELDS}
    common.setdefault("free", ["spine", "right_arm"])
    posture = parse_task(common, base=path.parent, model=motion.model)
    m, p = describe_motion(motion), describe_posture(posture.problem)
    for key in ("tasks", "obstacles", "free", "q_initial", "targets", "self_collision"):
        _assert_same(p[key], m[key], key)


# --------------------------------------------------------------------------- the schema
def test_kinds_are_told_apart_by_the_motion_fields():
    assert {"duration", "time_steps", "control_points", "path", "dynamics"} == MOTION_FIELDS
    assert MOTION_FIELDS.isdisjoint(TaskSpec.model_fields)
    assert task_kind({"targets": []}) == "posture"
    assert task_kind({"targets": [], "duration": 2.0}) == "motion"
    assert task_kind([1, 2]) == "posture"


def test_yaml_and_json_give_the_same_spec(tmp_path):
    source = EXAMPLES / "motion" / "box_lift.yaml"
    (tmp_path / "box_at_knee.json").write_bytes((source.parent / "box_at_knee.json")
                                                .read_bytes())
    copy = tmp_path / "box_lift.json"
    copy.write_text(json.dumps(yaml.safe_load(source.read_text())))
    assert read_task_file(copy).spec == read_task_file(source).spec


BAD = [
    ("obstacles: [{type: box, center: [0, 0, 1], size: [.1, .1, .1]},"
     " {type: box, center: [0, 0, 1], size: [.1, .1, .1]}, {type: sphere, center: [0, 0, 1],"
     " radius: -0.1}]",
     "obstacles[2].radius: Input should be greater than 0 (got -0.1)"),
    ("obstacles: [{type: capsule, start: [0, 0, 1], end: [0, 0, 2], radius: 0.1}]",
     "obstacles[0].start: unknown field; allowed: type, a, b, radius "
     "(capsule ends are 'a' and 'b') (got [0, 0, 1])"),
    ("obstacles: [{type: box, center: [0, 0, 1], size: [.1, .1, .1], radius: 0.1}]",
     "obstacles[0]: 'radius' is not a field of a box obstacle; a box takes center, size"),
    ("obstacles: [{type: sphere, center: [0, 0, 1]}]",
     "obstacles[0]: a sphere obstacle needs 'radius' (it takes center, radius)"),
    ("obstacles: [{type: cone, center: [0, 0, 1]}]",
     "obstacles[0].type: Input should be 'sphere', 'capsule', 'box', 'plane' or 'mesh' "
     "(got 'cone')"),
    ("targts: []", "targts: unknown field; allowed: name, description, human, free, fixed"),
    ("targets: [{point: right_index_tip, position: [0.5, .nan, 1]}]",
     "targets[0].position[1]: Input should be a finite number (got nan)"),
    ("human: {sex: alien}", "human.sex: Input should be 'male' or 'female' (got 'alien')"),
]


@pytest.mark.parametrize(("text", "message"), BAD)
def test_errors_name_the_file_the_field_the_value_and_what_is_allowed(tmp_path, text, message):
    path = tmp_path / "task.yaml"
    path.write_text(text)
    with pytest.raises(InputError) as info:
        read_task_file(path)
    line = str(info.value)
    assert line.startswith(f"task file {str(path)!r}: ") and "\n" not in line
    assert message in line


@pytest.mark.parametrize(("text", "message"), BAD[:3])
def test_every_command_reports_a_bad_task_file_in_the_same_words(tmp_path, text, message):
    path = tmp_path / "task.yaml"
    path.write_text(text)
    posture = tmp_path / "neutral.json"
    posture.write_bytes((EXAMPLES / "postures" / "neutral.json").read_bytes())
    lines = []
    for args in (["posture", str(path), "-o", str(tmp_path / "r.json")],
                 ["render", str(posture), "-o", str(tmp_path / "r.png"), "--scene", str(path)]):
        result = runner.invoke(app, args)
        assert result.exit_code == 2, (args, result.output)
        assert len(result.stderr.strip().splitlines()) == 1
        lines.append(result.stderr.strip())
    assert message in lines[0]
    assert lines[0] == lines[1]


def test_the_same_bad_field_reads_the_same_in_a_motion_task_and_a_scene(tmp_path):
    data = {"targets": [{"point": "right_palm", "position": [0.3, -0.2, 1.2]}],
            "obstacles": [{"type": "capsule", "a": [0, 0, 1], "b": [0, 0, 1.5],
                           "radius": 0.0}], "duration": 1.0}
    messages = []
    for read in (lambda: parse_motion_task(data, where="t"), lambda: scene_meshes(
            data, where="t"), lambda: validate_task(data, where="t")):
        with pytest.raises(InputError) as info:
            read()
        messages.append(str(info.value))
    assert messages[0] == messages[1] == messages[2]
    assert messages[0] == "t: obstacles[0].radius: Input should be greater than 0 (got 0.0)"


def test_motion_only_and_posture_only_blocks_are_refused_in_the_other_kind():
    with pytest.raises(InputError, match=r"'seat' is a posture-task block"):
        validate_task({"seat": {"h_point": [0, 0, 0.45]}, "duration": 1.0})
    with pytest.raises(InputError, match=r"duration: unknown field; allowed: name"):
        parse_task({"duration": 1.0})


def test_syntax_errors_name_the_file_and_line(tmp_path):
    bad_yaml, bad_json = tmp_path / "t.yaml", tmp_path / "t.json"
    bad_yaml.write_text("targets:\n  - {point: x\n")
    bad_json.write_text('{"targets": [}')
    with pytest.raises(InputError, match=r"task file '.*t.yaml' is not valid YAML: .* line 3"):
        read_task_file(bad_yaml)
    with pytest.raises(InputError, match=r"task file '.*t.json' is not valid JSON: .* line 1, "
                                         r"column 14"):
        read_task_file(bad_json)


def test_an_obstacle_list_alone_is_read_with_the_same_rules():
    specs = read_obstacles([{"type": "plane"}, {"type": "box", "center": [1, 0, 0],
                                                "size": [1, 1, 1]}], where="env")
    assert [s.type for s in specs] == ["plane", "box"]
    with pytest.raises(InputError, match=r"^env: obstacles\[1\]: a box obstacle needs 'size' "
                                         r"\(it takes center, size\)$"):
        read_obstacles([{"type": "plane"}, {"type": "box", "center": [1, 0, 0]}], where="env")


def test_obstacle_objects_in_a_scene_mapping_keep_their_place():
    from vitruvian.posture import SphereObstacle

    ball = SphereObstacle(center=(0.0, 0.0, 2.0), radius=0.2)
    meshes = scene_meshes({"obstacles": [{"type": "box", "center": [1, 0, 0],
                                          "size": [0.2, 0.2, 0.2]}, ball,
                                         {"type": "plane"}]})
    assert len(meshes) == 3
    np.testing.assert_allclose(np.max(meshes[1].vertices, axis=0), [0.2, 0.2, 2.2], atol=1e-9)
    assert meshes[2].opacity == 0.85 and meshes[0].opacity == 1.0


if __name__ == "__main__":        # rewrite the golden file (only for an intended change)
    from vitruvian.motion.taskfile import load_motion_task as _motion

    records = {}
    for file in TASK_FILES:
        loaded = read_task_file(file)
        key = "motion" if loaded.kind == "motion" else "posture"
        problem = (_motion(file) if key == "motion" else load_task(file)).problem
        records[_rel(file)] = {key: (describe_motion if key == "motion" else describe_posture)(
            problem), "scene": describe_scene(read_scene(file))}
    GOLDEN.write_text(json.dumps(records, indent=1, sort_keys=True))
