"""Marker IK on vitruvian's model: synthetic trials against the noise's effect, the UE-ADL
reaching trial, and the motion file the viewer and exporters read."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from vitruvian.errors import InputError
from vitruvian.io.markers import read_markers
from vitruvian.mocap.ik import (
    VitruvianMarkerIK,
    base_posture,
    free_indices,
    marker_ik,
    model_points,
    motion_dict,
    point_positions,
)
from vitruvian.mocap.markerset import marker_set_from_dict, read_marker_set
from vitruvian.mocap.scaling import scale_to_static
from vitruvian.model import Model

DATA = Path(__file__).parent.parent / "data" / "mocap_adl"
SIGMA = 1.5e-3          # [m] marker noise of the synthetic trial


@pytest.fixture(scope="module")
def model() -> Model:
    return Model.from_anthropometry(sex="male", stature=1.78, body_mass=75.0)


@pytest.fixture(scope="module")
def synthetic_set():
    """Three markers on the thorax, four on each right-arm segment, random offsets."""
    rng = np.random.default_rng(15)
    markers = {}
    for segment, centre in (("upper_thorax", (0.08, 0.0, 0.0)),
                            ("right_clavicle", (-0.02, -0.12, 0.04)),
                            ("right_upper_arm", (0.0, -0.05, -0.15)),
                            ("right_forearm", (0.0, -0.04, -0.15)),
                            ("right_hand", (0.0, -0.02, -0.07))):
        for k in range(3 if segment == "upper_thorax" else 4):
            offset = np.array(centre) + rng.normal(scale=0.035, size=3)
            markers[f"{segment}_{k}"] = {"segment": segment, "offset": offset.tolist()}
    return marker_set_from_dict({"name": "synthetic", "markers": markers,
                                 "free": ["pelvis", "right_arm"]})


def _postures(model, free, n, rng):
    """A smooth synthetic motion: every free DOF swings about mid-range (a trial's frames)."""
    q = np.tile(base_posture(model), (n, 1))
    lo, hi = model.lower[free], model.upper[free]
    mid, half = 0.5 * (lo + hi), np.minimum(0.5 * (hi - lo), 1.0)
    phase = rng.uniform(0, 2 * np.pi, size=free.size)
    t = np.linspace(0.0, 1.0, n)[:, None]
    q[:, free] = mid + 0.4 * half * np.sin(np.pi * t + phase)
    for name, value in (("pelvis_tx", 0.3), ("pelvis_ty", -0.2), ("pelvis_tz", -0.1)):
        q[:, model.dof_index(name)] = value + 0.05 * np.sin(np.pi * t[:, 0])
    return q


def test_noise_free_markers_give_the_postures_back(model, synthetic_set, rng):
    free = free_indices(model, synthetic_set)
    truth = _postures(model, free, 4, rng)
    points = model_points(model, synthetic_set)
    measured = point_positions(model, truth, points)
    ik = VitruvianMarkerIK(model, points, free, base_posture(model))
    result = ik.solve(measured)
    assert result.converged.all()
    np.testing.assert_allclose(result.q, truth, atol=1e-6)
    assert np.max(result.rms) < 1e-8


def test_noisy_markers_give_angles_within_the_noise_effect(model, synthetic_set, rng):
    """σ = 1.5 mm Gaussian noise: the angle errors follow the least-squares covariance
    σ² (JᵀWJ)⁻¹ (W = I) at the true posture — their normalised squares average 1."""
    free = free_indices(model, synthetic_set)
    truth = _postures(model, free, 12, rng)
    points = model_points(model, synthetic_set)
    clean = point_positions(model, truth, points)
    measured = clean + rng.normal(scale=SIGMA, size=clean.shape)
    ik = VitruvianMarkerIK(model, points, free, base_posture(model))
    result = ik.solve(measured, q0=truth[0])
    assert result.converged.all()
    z2 = []
    for j in range(len(truth)):
        _, J = ik.solver.evaluate(truth[j, free])
        covariance = SIGMA ** 2 * np.linalg.inv(J.T @ J)
        error = result.q[j, free] - truth[j, free]
        sd = np.sqrt(np.diag(covariance))
        assert np.all(np.abs(error) < 5 * sd)          # no DOF beyond 5 standard deviations
        z2.append(error @ np.linalg.solve(covariance, error))   # χ² with n_free dof
    n_free = free.size
    mean_z2 = np.mean(z2) / n_free
    # χ²(12 · n_free)/(12 · n_free): mean 1, sd sqrt(2/(12 n_free)) ≈ 0.1.
    assert 0.6 < mean_z2 < 1.4
    # Residual RMS of the 3-D marker distances: σ·sqrt(3·(1 − n/(3m))) (fitted share removed).
    expected = SIGMA * np.sqrt(3 * (1 - n_free / (3 * len(points))))
    assert np.mean(result.rms) == pytest.approx(expected, rel=0.15)


def test_a_marker_missing_from_the_trial_is_named(model, synthetic_set):
    names = [n for n in synthetic_set.marker_names if n != "right_hand_2"]
    with pytest.raises(InputError, match="'right_hand_2'"):
        marker_ik(model, synthetic_set, names, np.zeros((2, len(names), 3)))
    names = list(synthetic_set.marker_names)
    positions = np.zeros((2, len(names), 3))
    positions[:, names.index("right_forearm_1")] = np.nan
    with pytest.raises(InputError, match="'right_forearm_1' .* no data in any frame"):
        marker_ik(model, synthetic_set, names, positions)


@pytest.fixture(scope="module")
def reach():
    the_set = read_marker_set("ue_adl_upper_limb")
    static = read_markers(DATA / "ADL001_static_cut.csv.gz")
    subject = scale_to_static(the_set, static.names, static.positions, sex="female",
                              stature=1.702, body_mass=96.0)
    trial = read_markers(DATA / "ADL001FR1_cut.csv.gz")
    result = marker_ik(subject.model, subject.marker_set, trial.names, trial.positions,
                       times=trial.time, initial=subject.static_q)
    return subject, trial, result


def test_ue_adl_reach_after_scaling(reach):
    subject, trial, result = reach
    assert result.converged.all()
    assert result.errors.shape == (trial.n_frames, 35)
    # Reported (docs/mocap.md): about 31 mm mean per-frame RMS on ADL001 FR1 — the model has
    # no scapula and a hinge elbow whose axis is 44° from the epicondyle line of this subject.
    assert 0.015 < np.mean(result.rms) < 0.04
    # The elbow extends during the forward reach, as the rebuilt landmarks show (independent
    # of the IK: the included angle between shoulder→elbow and elbow→wrist centres).
    from vitruvian.mocap.landmarks import (
        calibrate_landmarks,
        joint_centres,
        rebuild_landmarks,
        static_positions,
    )

    the_set = read_marker_set("ue_adl_upper_limb")
    static = read_markers(DATA / "ADL001_static_cut.csv.gz")
    calibration = calibrate_landmarks(the_set, static_positions(static.names, static.positions))
    centres = joint_centres(the_set, rebuild_landmarks(calibration, trial.names,
                                                       trial.positions))
    upper = centres["right_elbow"] - centres["right_shoulder"]
    fore = centres["right_wrist"] - centres["right_elbow"]
    included = np.degrees(np.arccos(np.sum(upper * fore, axis=1) / np.linalg.norm(upper, axis=1)
                                    / np.linalg.norm(fore, axis=1)))
    elbow = np.degrees(result.q[:, subject.model.dof_index("right_elbow_flexion")])
    assert np.all(np.abs(elbow - included) < 12.0)
    assert elbow[0] - elbow[-1] > 50.0


def test_motion_file_is_read_by_the_viewer_and_exporters(reach, tmp_path):
    from vitruvian.io.bvh import to_bvh
    from vitruvian.io.model_file import write_json
    from vitruvian.io.motion_file import read_motion

    subject, trial, result = reach
    data = motion_dict(subject.model, result, name="fr1")
    path = write_json(tmp_path / "fr1.json", data)
    motion = read_motion(path)
    np.testing.assert_allclose(motion.times, trial.time)
    np.testing.assert_allclose(motion.q, result.q)
    assert motion.model() is not None and motion.model().n_dof == subject.model.n_dof
    # The model's index fingertip (fingers held straight) follows the fingertip marker of the
    # trial to within the finger's own flexion, which the model does not track (about 6 cm).
    tip_gap = np.linalg.norm(motion.landmarks["right_index_tip"] - trial.marker("RFTP"), axis=1)
    assert np.max(tip_gap) < 0.08 and np.ptp(tip_gap) < 0.02
    frame = data["frames"][3]
    assert set(frame["marker_errors"]) == set(result.names)
    k = result.names.index("RFTP")
    assert frame["marker_errors"]["RFTP"] == pytest.approx(result.errors[3, k])
    assert frame["markers"]["RFTP"] == pytest.approx(list(trial.marker("RFTP")[3]))
    bvh = to_bvh(motion.model(), motion.times, motion.q)
    assert bvh.startswith("HIERARCHY") and f"Frames: {len(motion.times)}" in bvh
