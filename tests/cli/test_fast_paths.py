"""The fast solver paths on the command line: ``vitruvian start-library`` builds a start
library, ``vitruvian posture --start-library`` / ``--solver compiled`` use it.

Checked against things the fast path does not compute itself: IPOPT's optimum of the same task
(``--solver ipopt``), forward kinematics of the written joints against the task's target, and
forward kinematics of the library's postures against its keys for the body it was built for.
"""

from __future__ import annotations

import itertools
import json
from collections.abc import Iterator
from pathlib import Path

import numpy as np
import pytest
from typer.testing import CliRunner

import vitruvian as vt
from vitruvian.cli import app
from vitruvian.solvers import StartLibrary

runner = CliRunner()
SAMPLES = 40
TARGETS = ((0.45, -0.30, 1.35), (0.30, -0.45, 1.05))
TASK = """name: arm reach
human: {{sex: male, percentile: 50}}
free: [{free}]
targets:
  - {{point: {point}, position: [{x}, {y}, {z}]}}
measures: {{joint_displacement: 1.0, discomfort: 1.0}}
"""


def write_task(folder: Path, name: str, target: tuple[float, float, float] = TARGETS[0], *,
               free: str = "right_arm", point: str = "right_index_tip") -> Path:
    path = folder / name
    x, y, z = target
    path.write_text(TASK.format(free=free, point=point, x=x, y=y, z=z), encoding="utf-8")
    return path


def invoke(*args: object):
    return runner.invoke(app, [str(a) for a in args])


@pytest.fixture(scope="module")
def built(tmp_path_factory: pytest.TempPathFactory) -> Iterator[tuple[Path, Path, Path]]:
    """(folder, library, cache folder): a start library of the 9-DOF right-arm task, built
    from the command line for another body (1.62 m) than the task's 50th-percentile male."""
    folder = tmp_path_factory.mktemp("fast_paths")
    cache = folder / "cache"
    task = write_task(folder, "reach.yaml")
    library = folder / "out" / "reach.npz"
    with pytest.MonkeyPatch.context() as patch:
        patch.setenv("VITRUVIAN_START_LIBRARY_DIR", str(cache))
        result = invoke("start-library", task, "-o", library, "--samples", SAMPLES,
                        "--seed", 3, "--stature", 1.62)
        assert result.exit_code == 0, result.output
        assert "built in" in result.stdout and f"wrote {library}" in result.stdout
        # the progress bar is on stderr, and reached the end (samples + one refinement pass)
        assert f"{2 * SAMPLES}/{2 * SAMPLES}" in result.stderr
        yield folder, library, cache


@pytest.fixture(autouse=True)
def _cache(built: tuple[Path, Path, Path], monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setenv("VITRUVIAN_START_LIBRARY_DIR", str(built[2]))


def joints_q(model: vt.Model, joints: dict[str, float]) -> np.ndarray:
    """Full joint vector: the written joints on the neutral posture [rad or m]."""
    q = np.array(model.neutral, dtype=float)
    for name, value in joints.items():
        q[model.dof_index(name)] = value
    return q


def test_start_library_is_built_for_the_body_options(built):
    folder, path, cache = built
    library = StartLibrary.load(path)
    assert 0.8 * SAMPLES <= len(library) <= SAMPLES
    assert library.layout is not None and len(library.layout["free"]) == 9
    assert all(name.startswith("right_") for name in library.layout["free"])
    # each entry solves its key (the reach target) exactly: forward kinematics of the entry's
    # posture on the 1.62 m body reaches the key; on the task's own 1.755 m body it does not
    short = vt.Model.from_anthropometry(sex="male", stature=1.62)
    tall = vt.Model.from_anthropometry(sex="male", percentile=50)
    free = [short.dof_index(name) for name in library.layout["free"]]

    def reached(model: vt.Model) -> np.ndarray:
        q = np.tile(joints_q(model, {}), (len(library), 1))
        q[:, free] = library.x
        return np.asarray(vt.kinematics.position(model, q, "right_index_tip")).reshape(-1, 3)

    np.testing.assert_allclose(reached(short), library.keys, atol=1e-6)
    assert np.linalg.norm(reached(tall) - library.keys, axis=1).min() > 0.01
    assert list(cache.glob("starts_*.npz")), "the build was not kept in the cache folder"


def test_second_build_loads_from_the_cache_and_gives_the_same_bytes(built):
    folder, path, _ = built
    again = folder / "again.npz"
    result = invoke("start-library", folder / "reach.yaml", "-o", again, "--samples", SAMPLES,
                    "--seed", 3, "--stature", 1.62)
    assert result.exit_code == 0, result.output
    assert "loaded from the cache" in result.stdout and result.stderr == ""
    assert again.read_bytes() == path.read_bytes()


def test_a_build_in_two_worker_processes_gives_the_same_library_bit_for_bit(built):
    """Every sample is a cold solve from a reset session, so solving the samples in two
    spawned worker processes (--workers 2, the cache bypassed) writes the same file as the
    single-process build of the fixture."""
    folder, path, _ = built
    parallel = folder / "parallel.npz"
    result = invoke("start-library", folder / "reach.yaml", "-o", parallel, "--samples",
                    SAMPLES, "--seed", 3, "--stature", 1.62, "--workers", 2, "--no-cache")
    assert result.exit_code == 0, result.output
    assert "built in" in result.stdout
    assert f"{2 * SAMPLES}/{2 * SAMPLES}" in result.stderr
    assert parallel.read_bytes() == path.read_bytes()


@pytest.mark.parametrize("target", TARGETS)
def test_start_library_posture_is_no_worse_than_ipopt_and_meets_the_target(built, target):
    folder, library, _ = built
    task = write_task(folder, f"t{target[0]}.yaml", target)
    fast, slow = folder / f"fast{target[0]}.json", folder / f"slow{target[0]}.json"
    result = invoke("posture", task, "-o", fast, "--start-library", library)
    assert result.exit_code == 0, result.output
    assert "solved by compiled SQP: start library: " in result.stdout
    reference = invoke("posture", task, "-o", slow, "--solver", "ipopt")
    assert reference.exit_code == 0, reference.output
    got, ipopt = json.loads(fast.read_text()), json.loads(slow.read_text())
    assert got["solver"] == "compiled SQP" and got["message"].startswith("start library: ")
    assert ipopt["solver"] == "ipopt"
    assert got["objective"] <= ipopt["objective"] * (1 + 1e-6) + 1e-12
    # the target is met: forward kinematics of the written joints, on the task's body
    model = vt.Model.from_anthropometry(sex="male", percentile=50)
    hand = vt.kinematics.position(model, joints_q(model, got["joints"]), "right_index_tip")
    np.testing.assert_allclose(np.asarray(hand).ravel(), target, atol=1e-6)


def test_solver_compiled_alone_is_ipopts_cold_solve(built):
    folder, _, _ = built
    task, out, ref = folder / "reach.yaml", folder / "compiled.json", folder / "ipopt.json"
    result = invoke("posture", task, "-o", out, "--solver", "compiled")
    assert result.exit_code == 0, result.output
    assert "without --start-library" in result.stderr
    assert invoke("posture", task, "-o", ref, "--solver", "ipopt").exit_code == 0
    got, ipopt = json.loads(out.read_text()), json.loads(ref.read_text())
    assert got["solver"] == "ipopt"
    assert got["objective"] == pytest.approx(ipopt["objective"], rel=1e-9)


@pytest.mark.parametrize(("free", "point", "field"), [
    ("left_arm", "left_index_tip", "free DOFs differ"),
    ("spine, right_arm", "right_index_tip", "free DOF count differs (library 9, problem 21)"),
])
def test_library_of_another_layout_exits_2_naming_what_differs(built, free, point, field):
    folder, library, _ = built
    task = write_task(folder, f"other_{free[:4]}.yaml", (0.45, 0.30, 1.35), free=free,
                      point=point)
    out = folder / "other.json"
    result = invoke("posture", task, "-o", out, "--start-library", library)
    assert result.exit_code == 2, result.output
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1 and field in lines[0] and str(library) in lines[0]
    assert "vitruvian start-library" in lines[0]
    assert not out.exists()


def test_missing_or_corrupt_library_exits_2_naming_the_file(built, tmp_path):
    folder, _, _ = built
    task = folder / "reach.yaml"
    garbage = tmp_path / "garbage.npz"
    garbage.write_text("not a library\n", encoding="utf-8")
    empty = tmp_path / "empty.npz"
    np.savez(empty, something=np.zeros(3))
    for path in (tmp_path / "missing.npz", garbage, empty):
        result = invoke("posture", task, "-o", tmp_path / "r.json", "--start-library", path)
        assert result.exit_code == 2, result.output
        lines = result.stderr.strip().splitlines()
        assert len(lines) == 1 and path.name in lines[0], lines
    assert not (tmp_path / "r.json").exists()


@pytest.mark.parametrize("solver", ["ipopt", "sqp"])
def test_start_library_with_another_solver_is_refused(built, solver, tmp_path):
    folder, library, _ = built
    result = invoke("posture", folder / "reach.yaml", "-o", tmp_path / "r.json",
                    "--start-library", library, "--solver", solver)
    assert result.exit_code == 2, result.output
    assert f"--solver {solver}" in result.stderr and "--start-library" in result.stderr


def test_unknown_solver_lists_the_allowed_values(built, tmp_path):
    result = invoke("posture", built[0] / "reach.yaml", "-o", tmp_path / "r.json",
                    "--solver", "fast")
    assert result.exit_code == 2
    assert "expected auto, compiled, sqp or ipopt" in result.stderr


def test_start_library_refuses_bad_options_and_keeps_inputs(built, tmp_path):
    folder, _, _ = built
    task = folder / "reach.yaml"
    before = task.read_bytes()
    assert invoke("start-library", task, "-o", tmp_path / "x.npz",
                  "--samples", 0).exit_code == 2
    over = invoke("start-library", task, "-o", task, "--samples", 5)
    assert over.exit_code == 2 and "also an input" in over.stderr
    body = invoke("start-library", task, "-o", tmp_path / "x.npz", "--stature", 3.0)
    assert body.exit_code == 2 and "--stature" in body.stderr
    assert task.read_bytes() == before and not (tmp_path / "x.npz").exists()


def test_help_teaches_with_examples_and_units():
    shown = " ".join(invoke("start-library", "--help").output.split())
    assert "Example: vitruvian start-library" in shown and "(m)" in shown
    assert "--samples" in shown and "--seed" in shown and "--stature" in shown
    posture = " ".join(invoke("posture", "--help").output.split())
    assert "--start-library" in posture and "compiled" in posture
    batch = " ".join(invoke("posture-batch", "--help").output.split())
    assert "Example: vitruvian posture-batch" in batch and "(m)" in batch and "x,y,z" in batch


# ---------------------------------------------------------------------------- motions
MOTION = """name: arm reach motion
human: {{sex: male, percentile: 50}}
free: [{free}]
targets:
  - {{point: {point}, position: [{x}, {y}, {z}]}}
measures: {{joint_displacement: 1.0, discomfort: 1.0}}
duration: 1.0
time_steps: 9
"""
CENTRE = (0.45, -0.30, 1.30)


def write_motion_task(folder: Path, name: str, target: tuple[float, float, float] = CENTRE,
                      *, free: str = "right_arm", point: str = "right_index_tip") -> Path:
    path = folder / name
    x, y, z = target
    path.write_text(MOTION.format(free=free, point=point, x=x, y=y, z=z), encoding="utf-8")
    return path


@pytest.fixture(scope="module")
def motions(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, Path]:
    """(folder, library): a 2 × 2 × 2 motion library of the 9-step right-arm reach."""
    folder = tmp_path_factory.mktemp("motion_paths")
    task = write_motion_task(folder, "reach.yaml")
    library = folder / "out" / "motions.json"
    result = invoke("motion-library", task, "-o", library, "--points", 2, "--half-width",
                    0.04)
    assert result.exit_code == 0, result.output
    assert "8 solved motions of 8 targets" in result.stdout and f"wrote {library}" in result.stdout
    return folder, library


def test_motion_library_holds_the_cube_of_targets(motions):
    _, library = motions
    data = json.loads(library.read_text())
    assert data["format"] == "vitruvian-motion-library" and len(data["entries"]) == 8
    got = sorted(tuple(round(c, 9) for c in e["targets"]["right_index_tip"])
                 for e in data["entries"])
    corners = sorted(tuple(round(c + s * 0.04, 9) for c, s in zip(CENTRE, signs, strict=True))
                     for signs in itertools.product((-1, 1), repeat=3))
    assert got == corners


def test_motion_from_the_library_is_within_1_percent_of_ipopt(motions):
    from vitruvian.motion.taskfile import load_motion_task

    folder, library = motions
    target = (0.47, -0.29, 1.31)
    task = write_motion_task(folder, "near.yaml", target)
    out = folder / "near.json"
    result = invoke("motion", task, "-o", out, "--library", library)
    assert result.exit_code == 0, result.output
    totals = json.loads(out.read_text())["totals"]
    assert "nearest of the 8 motions of the motion library" in totals["message"]
    problem = load_motion_task(task).problem
    reference = problem.ipopt_reference()        # IPOPT, exact derivatives, same NLP
    assert reference["success"]
    assert totals["objective"] <= reference["objective"] * 1.01
    assert max(totals["max_path_error"].values()) <= problem.path_tolerance * (1 + 1e-3)


@pytest.mark.parametrize(("extra", "free", "point", "field"), [
    (["--time-steps", "11"], "right_arm", "right_index_tip", "time steps: library 9, "
                                                              "problem 11"),
    ([], "left_arm", "left_index_tip", "free DOFs: item 1 is 'right_clavicle_elevation' in "
                                       "the library, 'left_clavicle_elevation' in the problem"),
])
def test_motion_library_of_another_layout_exits_2_naming_what_differs(motions, extra, free,
                                                                      point, field):
    folder, library = motions
    task = write_motion_task(folder, f"other_{free}.yaml", (0.45, 0.30, 1.30), free=free,
                             point=point)
    out = folder / "other.json"
    result = invoke("motion", task, "-o", out, "--library", library, *extra)
    assert result.exit_code == 2, result.output
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1 and field in lines[0] and str(library) in lines[0], lines
    assert not out.exists()


def test_missing_or_corrupt_motion_library_exits_2_naming_the_file(motions, tmp_path):
    folder, _ = motions
    task = folder / "reach.yaml"
    not_json = tmp_path / "broken.json"
    not_json.write_text("{not json\n", encoding="utf-8")
    other = tmp_path / "other.json"
    other.write_text('{"format": "vitruvian-motion-library"}\n', encoding="utf-8")
    for path in (tmp_path / "missing.json", not_json, other):
        result = invoke("motion", task, "-o", tmp_path / "m.json", "--library", path)
        assert result.exit_code == 2, result.output
        lines = result.stderr.strip().splitlines()
        assert len(lines) == 1 and path.name in lines[0], lines
    assert not (tmp_path / "m.json").exists()


def test_motion_library_refuses_an_unknown_key(motions, tmp_path):
    folder, _ = motions
    result = invoke("motion-library", folder / "reach.yaml", "-o", tmp_path / "l.json",
                    "--key", "left_index_tip")
    assert result.exit_code == 2 and "right_index_tip" in result.stderr
    assert not (tmp_path / "l.json").exists()
    help_text = " ".join(invoke("motion-library", "--help").output.split())
    assert "Example: vitruvian motion-library" in help_text and "(m)" in help_text


# ---------------------------------------------------------------------------- batches
OUT_OF_REACH = (0.95, -0.30, 1.20)        # 0.95 m in front of the feet: beyond the arm


def read_rows(path: Path) -> list[dict[str, str]]:
    import csv

    with path.open(newline="", encoding="utf-8") as handle:
        return list(csv.DictReader(handle))


def test_posture_batch_with_a_library_matches_ipopt_row_by_row(built, tmp_path):
    folder, library, _ = built
    targets = tmp_path / "targets.csv"
    targets.write_text("x,y,z\n" + "".join(f"{x},{y},{z}\n"
                                           for x, y, z in (*TARGETS, OUT_OF_REACH)))
    fast, slow = tmp_path / "fast.csv", tmp_path / "slow.csv"
    result = invoke("posture-batch", folder / "reach.yaml", "--targets", targets, "-o", fast,
                    "--start-library", library)
    assert result.exit_code == 1, result.output          # the out-of-reach row
    assert "2 of 3 converged" in result.stdout and "(row 3)" in result.stderr
    reference = invoke("posture-batch", folder / "reach.yaml", "--targets", targets, "-o", slow,
                       "--solver", "ipopt")
    assert reference.exit_code == 1, reference.output
    got, ipopt = read_rows(fast), read_rows(slow)
    assert [r["status"] for r in got] == ["converged", "converged", "infeasible"]
    assert [r["solver"] for r in got[:2]] == ["compiled SQP"] * 2
    assert all(r["solver"] == "ipopt" for r in ipopt)
    model = vt.Model.from_anthropometry(sex="male", percentile=50)
    for row, reference_row, target in zip(got[:2], ipopt[:2], TARGETS, strict=True):
        assert float(row["objective"]) <= float(reference_row["objective"]) * (1 + 1e-6) + 1e-12
        q = joints_q(model, {k: float(v) for k, v in row.items()
                             if k.startswith("right_") and k != "right_index_tip"})
        hand = vt.kinematics.position(model, q, "right_index_tip")
        np.testing.assert_allclose(np.asarray(hand).ravel(), target, atol=1e-6)
    # the closest posture of the unreachable target stops short of it by centimetres
    assert float(got[2]["error_right_index_tip"]) > 0.05
    # a row is the posture 'vitruvian posture' finds for its target on its own
    single = tmp_path / "single.json"
    alone = invoke("posture", write_task(tmp_path, "alone.yaml", TARGETS[1]), "-o", single,
                   "--start-library", library)
    assert alone.exit_code == 0, alone.output
    joints = json.loads(single.read_text())["joints"]
    assert all(float(got[1][k]) == pytest.approx(joints[k], abs=1e-9)
               for k in got[1] if k.startswith("right_"))


@pytest.mark.parametrize(("text", "words"), [
    ("x,y,w\n0.4,-0.3,1.2\n", "column 'w' is not known"),
    ("x,y\n0.4,-0.3\n", "needs all three columns"),
    ("x,y,z\n0.4,-0.3,abc\n", "line 2, column 'z'"),
    ("x,y,z\n", "no targets"),
])
def test_posture_batch_refuses_a_bad_targets_file(built, tmp_path, text, words):
    targets = tmp_path / "targets.csv"
    targets.write_text(text, encoding="utf-8")
    result = invoke("posture-batch", built[0] / "reach.yaml", "--targets", targets, "-o",
                    tmp_path / "out.csv")
    assert result.exit_code == 2, result.output
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1 and words in lines[0] and "targets.csv" in lines[0], lines
    assert not (tmp_path / "out.csv").exists()


def test_worker_counts_below_one_are_refused(built, tmp_path):
    folder, _, _ = built
    result = invoke("start-library", folder / "reach.yaml", "-o", tmp_path / "l.npz",
                    "--workers", 0)
    assert result.exit_code == 2 and "--workers" in result.output
    assert not (tmp_path / "l.npz").exists()
    from vitruvian.errors import ProblemError
    from vitruvian.posture.taskfile import load_task

    problem = load_task(folder / "reach.yaml").problem
    with pytest.raises(ProblemError, match="workers is 0; expected a whole number ≥ 1"):
        StartLibrary.for_problem(problem, samples=2, workers=0, cache=False)
