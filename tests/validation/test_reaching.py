"""The seated-reaching validation: metric geometry, the capture, the default model, the CLI."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

import vitruvian as vt
from vitruvian.errors import InputError, ProblemError
from vitruvian.io.markers import read_markers
from vitruvian.measures.human_like import THORACOSCAPULAR_PROTRACTION_RHYTHM
from vitruvian.validation import (
    SEATED_JOINTS,
    Subject,
    capture_reaches,
    posture_model,
    run_reaching_study,
)
from vitruvian.validation.reaching import (
    included_angle,
    lab_to_body,
    predict_reach,
    reach_problem,
    seated_state,
    swivel_angle,
    task_of,
)
from vitruvian.validation.report import STUDY_FILES, meets_targets

DATA = Path(__file__).resolve().parents[1] / "data" / "validation"
ROOT = Path(__file__).resolve().parents[2]
SUBJECT = Subject("female", 1.70, 96.0)
TRIALS = [f"ADL001{task}{i}" for task in ("FR", "AR") for i in range(1, 6)]


@pytest.fixture(scope="module")
def static():
    return read_markers(DATA / "ADL001_static.csv.gz")


@pytest.fixture(scope="module")
def trials():
    return {name: read_markers(DATA / f"{name}.csv.gz") for name in TRIALS}


@pytest.fixture(scope="module")
def captured(static, trials):
    return capture_reaches(static, trials)


# ---------------------------------------------------------------------------- geometry
@pytest.mark.parametrize("bend_deg", [0.0, 30.0, 90.0, 135.0])
def test_included_angle_is_the_bend_between_upper_arm_and_forearm(bend_deg):
    theta = np.radians(bend_deg)
    shoulder, elbow = np.zeros(3), np.array([0.3, 0.0, 0.0])
    wrist = elbow + 0.25 * np.array([np.cos(theta), 0.0, -np.sin(theta)])
    assert included_angle(shoulder, elbow, wrist) == pytest.approx(theta, abs=1e-12)


@pytest.mark.parametrize("phi_deg", [-120.0, -30.0, 0.0, 20.0, 90.0, 170.0])
def test_swivel_is_zero_below_the_line_and_positive_outward(phi_deg):
    # arm reaching forward along +x; the elbow on a circle about the shoulder-wrist line:
    # straight below at 0, toward the body's right (outward for the right arm) at +90
    phi = np.radians(phi_deg)
    shoulder, wrist = np.zeros(3), np.array([0.5, 0.0, 0.0])
    elbow = np.array([0.25, -0.1 * np.sin(phi), -0.1 * np.cos(phi)])
    assert swivel_angle(shoulder, elbow, wrist, side="right") == pytest.approx(phi, abs=1e-12)
    mirrored = elbow * np.array([1.0, -1.0, 1.0])
    assert swivel_angle(shoulder, mirrored, wrist, side="left") == pytest.approx(phi, abs=1e-12)


def test_swivel_is_invariant_to_arm_length_along_a_tilted_line():
    # a line sloping down and to the left (an across reach): zero still means "lowest point"
    shoulder = np.array([0.1, -0.2, 1.0])
    axis = np.array([0.6, 0.3, -0.3])
    axis = axis / np.linalg.norm(axis)
    down = np.array([0.0, 0.0, -1.0])
    u = down - down @ axis * axis
    u /= np.linalg.norm(u)
    elbow = shoulder + 0.3 * axis + 0.07 * u
    assert swivel_angle(shoulder, elbow, shoulder + 0.6 * axis) == pytest.approx(0.0, abs=1e-12)


def test_swivel_of_a_vertical_line_is_refused():
    with pytest.raises(ProblemError, match="vertical"):
        swivel_angle(np.zeros(3), np.array([0.1, 0.0, -0.2]), np.array([0.0, 0.0, -0.5]))


def test_lab_to_body_for_a_subject_facing_plus_y():
    R = lab_to_body("+y")
    np.testing.assert_allclose(R @ [0, 1, 0], [1, 0, 0])      # facing: forward
    np.testing.assert_allclose(R @ [1, 0, 0], [0, -1, 0])     # lab +x: the subject's right
    np.testing.assert_allclose(R @ R.T, np.eye(3))
    assert np.linalg.det(R) == pytest.approx(1.0)
    with pytest.raises(InputError, match="facing"):
        lab_to_body("north")


def test_tasks_are_read_from_trial_names():
    assert [task_of(n) for n in ("ADL001FR1", "ADL001AR5.csv.gz", "ADL001_static", "x")] == \
        ["forward", "across", "other", "other"]


def test_seated_posture_is_the_example_task_posture():
    example = json.loads((ROOT / "examples" / "tasks" / "seated.json").read_text())
    assert dict(SEATED_JOINTS) == example["joints"]


# ---------------------------------------------------------------------------- capture
def _kabsch(reference: np.ndarray, measured: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Independent rigid fit (scipy's Rotation.align_vectors on centred points)."""
    a0, b0 = reference.mean(axis=0), measured.mean(axis=0)
    rotation, _ = Rotation.align_vectors(measured - b0, reference - a0)
    R = rotation.as_matrix()
    return R, b0 - R @ a0


def _mean(trial, name):
    return np.nanmean(trial.positions[:, list(trial.names).index(name)], axis=0)


def _rebuilt(static, trial, frame, cluster, point):
    reference = np.array([_mean(static, m) for m in cluster])
    index = [list(trial.names).index(m) for m in cluster]
    R, t = _kabsch(reference, trial.positions[frame, index])
    return R @ point + t


def test_captured_fingertip_is_placed_relative_to_the_rebuilt_tubercle(static, trials):
    upper_arm = [f"RUAR{k}" for k in range(1, 5)]
    tubercle = capture_reaches(static, {n: trials[n] for n in TRIALS[:2]},
                               shoulder_reference="tubercle")
    for reach in tubercle:
        trial = trials[reach.trial]
        gth_start = _rebuilt(static, trial, reach.start_frame, upper_arm, _mean(static, "RGTH"))
        tip = trial.positions[reach.end_frame, list(trial.names).index("RFTP")]
        np.testing.assert_allclose(reach.arm.fingertip, lab_to_body("+y") @ (tip - gth_start),
                                   atol=1e-6)


def test_shoulder_centre_rides_on_the_acromion_cluster(static, trials, captured):
    # static: the centre 31 mm from the tubercle toward the other tubercle (the marker set);
    # in the reach it is rebuilt from the shoulder (acromion) cluster
    gth, lgth = _mean(static, "RGTH"), _mean(static, "LGTH")
    centre = gth + 0.031 * (lgth - gth) / np.linalg.norm(lgth - gth)
    acromion = [f"RSHO{k}" for k in range(1, 5)]
    R = lab_to_body("+y")
    for reach in captured[4:6]:
        trial = trials[reach.trial]
        start = _rebuilt(static, trial, reach.start_frame, acromion, centre)
        end = _rebuilt(static, trial, reach.end_frame, acromion, centre)
        np.testing.assert_allclose(reach.arm.shoulder_start, 0.0, atol=1e-12)
        np.testing.assert_allclose(reach.arm.shoulder, R @ (end - start), atol=1e-6)
        tip = trial.positions[reach.end_frame, list(trial.names).index("RFTP")]
        np.testing.assert_allclose(reach.arm.fingertip, R @ (tip - start), atol=1e-6)
    # the arm itself does not depend on the reference
    tubercle = capture_reaches(static, {"ADL001FR1": trials["ADL001FR1"]},
                               shoulder_reference="tubercle")[0].arm
    np.testing.assert_allclose(captured[0].arm.elbow - captured[0].arm.shoulder,
                               tubercle.elbow - tubercle.shoulder, atol=1e-12)


def test_captured_tasks_and_frames(captured):
    assert [c.task for c in captured] == ["forward"] * 5 + ["across"] * 5
    assert all(c.start_frame == 0 and c.end_frame == 5 for c in captured)


def test_a_trial_without_a_cluster_marker_is_refused(static, trials):
    trial = trials["ADL001FR1"]
    keep = [k for k, n in enumerate(trial.names) if not n.startswith("RUAR")]
    cut = trial.select([trial.names[k] for k in keep])
    with pytest.raises(InputError, match="RUAR"):
        capture_reaches(static, {"ADL001FR1": cut})


# ---------------------------------------------------------------------------- prediction
def test_prediction_meets_the_target_and_measures_from_the_model_shoulder(captured):
    model = SUBJECT.model()
    seated = seated_state(model)
    problem = reach_problem(model, posture_model("discomfort"), seated=seated)
    arm, result = predict_reach(problem, seated, captured[0])
    np.testing.assert_allclose(arm.fingertip, captured[0].arm.fingertip, atol=1e-5)
    np.testing.assert_allclose(arm.shoulder_start, 0.0, atol=1e-12)
    # only the right arm moved
    moved = np.flatnonzero(np.abs(result.state.q - seated.q) > 1e-12)
    assert set(moved) <= set(model.group_indices(["right_arm"]))


def test_posture_model_specs():
    combo = posture_model("effort:0.5+joint_displacement")
    assert [(o.name, o.weight) for o in combo.objectives] == \
        [("effort", 0.5), ("joint_displacement", 1.0)]
    for bad, match in (("discomfrt", "Did you mean 'discomfort'"), ("effort:x", "not a number"),
                       ("vision", "looked-at"), ("", "empty")):
        with pytest.raises(InputError, match=match):
            posture_model(bad)


def test_default_model_beats_santos_discomfort_on_the_cut(captured):
    study = run_reaching_study(SUBJECT, captured, ["human_like", "discomfort"])
    summary = study.summary()
    ours, santos = summary["human_like"], summary["discomfort"]
    for task in ("forward", "across"):
        score = {name: s[task]["elbow_error_cm"] / 3 + s[task]["included_angle_error_deg"] / 10
                 + s[task]["swivel_error_deg"] / 10 for name, s in summary.items()}
        assert score["human_like"] < score["discomfort"], (task, ours[task], santos[task])
    # issue 16, done when: median elbow error <= 3 cm, |included-angle| and |swivel| errors
    # <= 10 deg, forward and across separately
    assert meets_targets(study, "human_like") == {"forward": True, "across": True}, ours


# ---------------------------------------------------------------------------- Santos
def _santos_discomfort(model, q, dofs):
    """The discomfort written out from Abdel-Malek & Arora 2013 Eqs. 3.13-3.16, Table 3.3."""
    G = 1e6
    total = 0.0
    for i in dofs:
        dof = model.dofs[i]
        gamma = 1e8 if "clavicle" in dof.joint else \
            (1e4 if dof.group in ("spine", "neck", "pelvis", "right_leg", "left_leg") else 1.0)
        span = model.upper[i] - model.lower[i]
        dq = (q[i] - model.neutral[i]) / span
        qu = (0.5 * np.sin(5 * (model.upper[i] - q[i]) / span + 1.571) + 0.5) ** 100
        ql = (0.5 * np.sin(5 * (q[i] - model.lower[i]) / span + 1.571) + 0.5) ** 100
        total += gamma * dq**2 / G + qu + ql
    return total


def test_naming_discomfort_still_gives_the_santos_objective(rng):
    model = vt.Model.from_anthropometry()
    free = model.group_indices(["spine", "right_arm"])
    problem = vt.posture.PostureProblem(model, [vt.posture.Reach("right_index_tip")],
                                        [vt.posture.Discomfort()], free=["spine", "right_arm"])
    result = problem.solve(targets={"right_index_tip": (0.45, -0.25, 1.2)})
    expected = _santos_discomfort(model, result.state.q, free)
    assert result.costs["discomfort"] == pytest.approx(expected, rel=1e-9)
    q = rng.uniform(model.lower, model.upper)
    assert vt.measures.discomfort(model, q, dofs=free) == pytest.approx(
        _santos_discomfort(model, q, free), rel=1e-12)


def test_human_like_reduces_to_discomfort_with_santos_parameters(rng):
    model = vt.Model.from_anthropometry()
    free = model.group_indices(["spine", "right_arm", "left_arm"])
    q = rng.uniform(model.lower, model.upper, size=(4, model.n_dof))
    ours = vt.measures.human_like(model, q, girdle_weight=1e8, initial_share=0.0,
                                  elevation_rhythm=0.0, limit_weight=1.0,
                                  girdle_limit_weight=None, dofs=free)
    np.testing.assert_allclose(ours, vt.measures.discomfort(model, q, dofs=free), rtol=1e-12)


def test_human_like_symbolic_equals_numeric(rng):
    import casadi

    model = vt.Model.from_anthropometry()
    free = model.group_indices(["right_arm"])
    q, q0 = rng.uniform(model.lower, model.upper), rng.uniform(model.lower, model.upper)
    x = casadi.SX.sym("q", model.n_dof)
    kwargs = {"initial_share": 0.4, "elevation_rhythm": 0.17, "girdle_weight": 30.0}
    f = casadi.Function("f", [x], [vt.measures.human_like(model, x, q0, dofs=free, **kwargs)])
    assert float(f(q)) == pytest.approx(
        float(vt.measures.human_like(model, q, q0, dofs=free, **kwargs)), rel=1e-12)


def test_protraction_rhythm_refers_the_clavicle_protraction_to_the_humeral_elevation(rng):
    # written out: γ_g ((q_p − k_p θ_HT) / span)² / G / λ for the protraction DOF alone (its
    # limit penalty weighted 0 by default)
    model = vt.Model.from_anthropometry()
    i = model.dof_index("right_clavicle_protraction")
    q = rng.uniform(model.lower, model.upper, size=(3, model.n_dof))
    k_p, girdle, lam = THORACOSCAPULAR_PROTRACTION_RHYTHM, 3.0, 1e3
    theta = vt.measures.humerothoracic_elevation(model, q)
    span = model.upper[i] - model.lower[i]
    expected = girdle * ((q[:, i] - k_p * theta) / span) ** 2 / 1e6 / lam
    got = vt.measures.human_like(model, q, girdle_weight=girdle, limit_weight=lam,
                                 protraction_rhythm=k_p, dofs=[i])
    np.testing.assert_allclose(got, expected, rtol=1e-12)


def test_humerothoracic_elevation_of_pure_flexion_is_the_flexion():
    model = vt.Model.from_anthropometry()
    hanging = vt.measures.humerothoracic_elevation(model, model.neutral)
    for flexion in (0.5, 1.2):
        q = model.neutral.copy()
        q[model.dof_index("right_shoulder_flexion")] = flexion
        elevation = vt.measures.humerothoracic_elevation(model, q)
        assert elevation - hanging == pytest.approx(flexion, abs=np.radians(3))


def test_task_file_default_is_human_like_and_named_discomfort_is_santos(tmp_path):
    from vitruvian.posture.taskfile import load_task

    base = {"human": {"sex": "female", "percentile": 50}, "free": ["right_arm"],
            "targets": [{"point": "right_index_tip", "position": [0.4, -0.25, 1.1]}]}
    (tmp_path / "default.json").write_text(json.dumps(base))
    (tmp_path / "santos.json").write_text(json.dumps({**base, "measures": {"discomfort": 1.0}}))
    default = load_task(tmp_path / "default.json").problem
    santos = load_task(tmp_path / "santos.json").problem
    assert [type(o).__name__ for o in default.objectives] == ["HumanLike"]
    assert santos.objectives == (vt.posture.Discomfort(weight=1.0),)
    problem = vt.posture.PostureProblem(default.model, [vt.posture.Reach("right_index_tip")])
    assert [o.name for o in problem.objectives] == ["human_like"]


# ---------------------------------------------------------------------------- CLI
@pytest.fixture(scope="module")
def runner():
    from typer.testing import CliRunner

    return CliRunner()


def _app():
    from vitruvian.cli import app

    return app


def _args(out: Path, *extra: str) -> list[str]:
    return ["validate", "reaching", str(DATA / "ADL001FR1.csv.gz"),
            str(DATA / "ADL001AR1.csv.gz"), "--static", str(DATA / "ADL001_static.csv.gz"),
            "--sex", "female", "--stature", "1.70", "--mass", "96", "-o", str(out), *extra]


def test_cli_writes_the_study(runner, tmp_path):
    out = tmp_path / "study"
    result = runner.invoke(_app(), _args(out, "--model", "human_like", "--model", "effort",
                                         "--json"))
    assert result.exit_code == 0, result.output
    assert sorted(p.name for p in out.iterdir()) == sorted(STUDY_FILES)
    summary = json.loads(result.stdout)["medians"]
    assert set(summary) == {"human_like", "effort"}
    assert set(summary["effort"]) == {"forward", "across", "all"}
    rows = (out / "errors.csv").read_text().splitlines()
    assert len(rows) == 1 + 2 * 2 and rows[0].startswith("trial,task,model,elbow_error_cm")
    # --joint-angles (default): the per-DOF comparison with the marker IK of the scaled model
    assert "right_shoulder_flexion_error_deg" in rows[0] and "ik_marker_rms_mm" in rows[0]
    assert summary["human_like"]["forward"]["joint_rms_deg"] > 0.0
    assert "Marker IK of the captured end postures" in (out / "summary.md").read_text()
    trials = json.loads((out / "trials.json").read_text())["trials"]
    assert [t["task"] for t in trials] == ["forward", "across"]
    assert (out / "arms.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


@pytest.mark.parametrize("extra, message", [
    (["--stature", "170"], "stature 170.0 m"),
    (["--model", "discomfrt"], "Did you mean 'discomfort'"),
    (["--facing", "north"], "--facing 'north'"),
    (["--side", "middle"], "--side 'middle'"),
])
def test_cli_bad_input_exits_2_with_one_line(runner, tmp_path, extra, message):
    result = runner.invoke(_app(), _args(tmp_path / "o", *extra, "--no-pictures"))
    assert result.exit_code == 2, result.output
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1 and message in lines[0], result.stderr


def test_cli_missing_static_exits_2(runner, tmp_path):
    args = _args(tmp_path / "o", "--no-pictures")
    args[args.index("--static") + 1] = str(tmp_path / "nope.csv")
    result = runner.invoke(_app(), args)
    assert result.exit_code == 2
    assert "static trial" in result.stderr and len(result.stderr.strip().splitlines()) == 1


def test_cli_check_exits_1_when_the_first_model_misses_a_target(runner, tmp_path):
    # on AR1 alone the default model's swivel error is 13.6 deg (> 10): the across task fails
    result = runner.invoke(_app(), _args(tmp_path / "o", "--model", "human_like", "--check",
                                         "--no-pictures", "--no-joint-angles"))
    assert result.exit_code == 1, result.output
    assert "misses the targets on: across" in result.stderr
    summary = json.loads((tmp_path / "o" / "summary.json").read_text())["medians"]
    assert summary["human_like"]["across"]["swivel_error_deg"] > 10.0
    assert summary["human_like"]["forward"]["swivel_error_deg"] <= 10.0
    assert "joint_rms_deg" not in summary["human_like"]["forward"]      # --no-joint-angles
