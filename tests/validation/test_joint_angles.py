"""Captured joint angles (marker IK of the reach's end on the scaled model) and the per-DOF
comparison with the prediction."""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pytest

from vitruvian.errors import InputError
from vitruvian.io.markers import read_markers
from vitruvian.kinematics import Kinematics
from vitruvian.validation import (
    Subject,
    capture_joint_angles,
    capture_reaches,
    run_reaching_study,
    scale_subject,
)
from vitruvian.validation.joint_angles import ArmIK
from vitruvian.validation.reaching import included_angle
from vitruvian.validation.report import errors_csv, joint_angle_table, summary_markdown

DATA = Path(__file__).resolve().parents[1] / "data" / "validation"
SUBJECT = Subject("female", 1.70, 96.0)
TRIALS = ("ADL001FR1", "ADL001FR3", "ADL001AR1", "ADL001AR4")


@pytest.fixture(scope="module")
def static():
    return read_markers(DATA / "ADL001_static.csv.gz")


@pytest.fixture(scope="module")
def trials():
    return {name: read_markers(DATA / f"{name}.csv.gz") for name in TRIALS}


@pytest.fixture(scope="module")
def captured(static, trials):
    return capture_reaches(static, trials)


@pytest.fixture(scope="module")
def scaled(static):
    return scale_subject(SUBJECT, static)


@pytest.fixture(scope="module")
def angles(scaled, trials, captured):
    return capture_joint_angles(scaled, trials, captured)


# ---------------------------------------------------------------------------- synthetic
def _synthetic_trial(scaled, arm: ArmIK, q: np.ndarray, origin: np.ndarray):
    """Markers of the scaled model at posture ``q`` written into a lab whose subject faces
    -x (body forward = lab -x, body left = lab -y), with the shoulder reference at ``origin``:
    p_lab = origin + Rᵀ (p_model − shoulder), R written out by hand."""
    R = np.array([[-1.0, 0.0, 0.0], [0.0, -1.0, 0.0], [0.0, 0.0, 1.0]])   # lab -> body
    kin = Kinematics(scaled.model, q)
    points = [*arm.points, *arm.trunk_points]
    model_xyz = np.array([np.asarray(kin.position(p.segment, p.offset)) for p in points])
    lab = origin + (model_xyz - arm.shoulder) @ R
    return SimpleNamespace(names=[p.name for p in points], positions=lab[None])


@pytest.mark.parametrize("place_trunk", [True, False])
def test_ik_recovers_a_known_arm_posture_from_synthetic_markers(scaled, captured, place_trunk):
    arm = ArmIK(scaled, place_trunk=place_trunk)
    model = scaled.model
    known = dict(zip(arm.dofs, np.radians([8.0, 6.0, 55.0, 12.0, -20.0, 45.0, 30.0, 10.0,
                                            -5.0]), strict=True))
    q = arm.seated.copy()
    for dof, value in known.items():
        q[model.dof_index(dof)] = value
    if place_trunk:        # the trunk 2 cm forward, 1 cm left and 1.5 cm down of the placement
        for name, shift in zip(("pelvis_tx", "pelvis_ty", "pelvis_tz"), (0.02, 0.01, -0.015),
                               strict=True):
            q[model.dof_index(name)] += shift
    origin = np.array([0.4, 1.1, 0.2])
    trial = _synthetic_trial(scaled, arm, q, origin)
    reach = replace(captured[0], trial="synthetic", end_frame=0, origin=origin, facing="-x")
    [got] = capture_joint_angles(scaled, {"synthetic": trial}, [reach],
                                 place_trunk=place_trunk)
    assert got.dofs == arm.dofs and got.converged
    np.testing.assert_allclose(got.angles, list(known.values()), atol=1e-6)
    assert got.marker_rms < 1e-6 and got.trunk_error < 1e-6


def test_ik_placement_needs_the_lab_reference(scaled, trials, captured):
    with pytest.raises(InputError, match="lab reference"):
        capture_joint_angles(scaled, trials, [replace(captured[0], origin=None)])
    with pytest.raises(InputError, match="no trial named"):
        capture_joint_angles(scaled, {}, captured[:1])


# ---------------------------------------------------------------------------- the data cut
def _direction_angle(a: np.ndarray, b: np.ndarray) -> float:
    return float(np.degrees(np.arccos(a @ b / np.linalg.norm(a) / np.linalg.norm(b))))


def test_ik_arm_follows_the_landmark_arm(scaled, captured, angles):
    # independent of the IK: the elbow and wrist centres rebuilt from the clusters (CAST);
    # the IK's humerus and forearm point the same way within a few degrees (measured
    # 0.7-5.3 and 3.9-7.3 deg), its elbow bends like the landmark arm (included angle
    # 3-8.4 deg more), and the residuals stay those of docs/validation.md (16-22 mm RMS)
    model = scaled.model
    for reach, got in zip(captured, angles, strict=True):
        assert got.trial == reach.trial and got.converged
        q = ArmIK(scaled).seated.copy()
        for dof, value in zip(got.dofs, got.angles, strict=True):
            q[model.dof_index(dof)] = value
        kin = Kinematics(model, q)
        s, e, w = (np.asarray(kin.position(f"right_{p}")) for p in ("shoulder", "elbow",
                                                                     "wrist"))
        c = reach.arm
        assert _direction_angle(e - s, c.elbow - c.shoulder) < 8.0, reach.trial
        assert _direction_angle(w - e, c.wrist - c.elbow) < 10.0, reach.trial
        bend = np.degrees(included_angle(s, e, w) - c.included_angle())
        assert 0.0 < bend < 10.0, (reach.trial, bend)
        assert got.angle("right_elbow_flexion") == pytest.approx(included_angle(s, e, w),
                                                                 abs=1e-6)
        assert 0.010 < got.marker_rms < 0.025 and got.trunk_error < 0.015, reach.trial


def test_ik_angles_do_not_depend_on_the_shoulder_reference(static, scaled, trials, angles):
    # with the trunk's translation solved, the placement only starts the IK
    tubercle = capture_reaches(static, trials, shoulder_reference="tubercle")
    other = capture_joint_angles(scaled, trials, tubercle)
    for a, b in zip(angles, other, strict=True):
        np.testing.assert_allclose(a.angles, b.angles, atol=1e-5)


def test_study_reports_predicted_minus_ik_per_dof(captured, angles):
    study = run_reaching_study(SUBJECT, captured, ["human_like"], captured_angles=angles)
    names = list(SUBJECT.model().dof_names)
    for k, (e, a) in enumerate(zip(study.errors, angles, strict=True)):
        q = study.predicted_q["human_like"][k]
        expected = {d: q[names.index(d)] - v for d, v in zip(a.dofs, a.angles, strict=True)}
        assert e.joint_errors == pytest.approx(expected, abs=1e-12)
        assert e.joint_rms == pytest.approx(np.sqrt(np.mean(np.square(list(expected.values())))))
        assert e.ik_marker_rms == a.marker_rms
    forward = study.summary()["human_like"]["forward"]
    pronation = [np.degrees(e.joint_errors["right_forearm_pronation"]) for e in study.errors
                 if e.task == "forward"]
    assert forward["right_forearm_pronation_error_deg"] == pytest.approx(np.median(pronation),
                                                                         abs=0.01)
    header = errors_csv(study).splitlines()[0].split(",")
    assert "right_elbow_flexion_error_deg" in header and "ik_marker_rms_mm" in header
    table = joint_angle_table(study)
    assert table.count("\n") == 1 + 3 and "elbow_flexion (deg)" in table
    assert "Marker IK of the captured end postures" in summary_markdown(study)


def test_angles_of_an_uncaptured_trial_are_refused(captured, angles):
    with pytest.raises(InputError, match="not captured"):
        run_reaching_study(SUBJECT, captured[:1], ["effort"], captured_angles=angles)
