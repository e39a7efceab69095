"""Marker tracking as a protocol task, against known postures and against the dedicated
marker IK (vitruvian.mocap.MarkerIK) on the same weighted least-squares cost."""

from __future__ import annotations

import casadi
import numpy as np
import pytest

from vitruvian.errors import ProblemError, UnknownNameError
from vitruvian.kinematics import Kinematics, position
from vitruvian.mocap import MarkerIK
from vitruvian.posture import JointDisplacement, PostureProblem
from vitruvian.tasks.markers import Marker, MarkerTracking

#: Two markers per arm segment, off the segment axes (so every arm DOF is observable) [m].
MARKERS = (
    Marker("RACR", "right_clavicle", (0.02, 0.03, 0.10)),
    Marker("RCLA", "right_clavicle", (0.03, -0.02, 0.05)),
    Marker("RUA1", "right_upper_arm", (0.04, 0.0, -0.10)),
    Marker("RUA2", "right_upper_arm", (-0.03, 0.03, -0.20)),
    Marker("RFA1", "right_forearm", (0.03, 0.02, -0.08)),
    Marker("RFA2", "right_forearm", (-0.02, -0.03, -0.20)),
    Marker("RHA1", "right_hand", (0.03, 0.01, -0.05)),
    Marker("RHA2", "right_hand", (-0.02, 0.03, -0.08)),
)


def _known_posture(model) -> np.ndarray:
    q = np.array(model.neutral)
    for name, value in {"right_clavicle_elevation": 0.08, "right_clavicle_protraction": 0.05,
                        "right_shoulder_flexion": 0.7, "right_shoulder_abduction": 0.3,
                        "right_shoulder_rotation": 0.2, "right_elbow_flexion": 1.1,
                        "right_forearm_pronation": 0.4, "right_wrist_flexion": -0.2,
                        "right_wrist_deviation": 0.1}.items():
        q[model.dof_index(name)] = value
    return q


def _markers_at(model, q) -> np.ndarray:
    return np.array([np.asarray(position(model, q, m.segment, m.offset)).ravel()
                     for m in MARKERS])


@pytest.fixture(scope="module")
def tracking(full_body):
    task = MarkerTracking(MARKERS, weight=1e4)
    problem = PostureProblem(full_body, [task], [JointDisplacement(weight=1e-8)],
                             free=["right_arm"])
    return problem, task


def test_exact_markers_give_back_the_posture(full_body, tracking):
    problem, task = tracking
    q_true = _known_posture(full_body)
    result = problem.solve(values={"markers": task.frame_values(_markers_at(full_body, q_true))})
    arm = full_body.group_indices(["right_arm"])
    np.testing.assert_allclose(result.q[arm], q_true[arm], atol=2e-4)
    assert np.max(np.abs(_markers_at(full_body, result.q)
                         - _markers_at(full_body, q_true))) < 1e-4


def test_noisy_markers_match_the_dedicated_marker_ik(full_body, tracking):
    """With 5 mm of noise both solvers minimise the same Σ w‖p(q) − m‖²: same posture."""
    problem, task = tracking
    rng = np.random.default_rng(7)
    q_true = _known_posture(full_body)
    measured = _markers_at(full_body, q_true) + rng.normal(0, 0.005, (len(MARKERS), 3))
    ours = problem.solve(values={"markers": task.frame_values(measured)}).q

    arm = full_body.group_indices(["right_arm"])
    x = casadi.SX.sym("q_arm", len(arm))
    q = casadi.SX(np.array(full_body.neutral))
    for k, i in enumerate(arm):
        q[int(i)] = x[k]
    ik = MarkerIK(x, task.model_markers(Kinematics(full_body, q)), full_body.lower[arm],
                  full_body.upper[arm], compile=False)
    theirs = ik.solve_frame(measured, np.ones(len(MARKERS)), full_body.neutral[arm])
    assert theirs.converged
    np.testing.assert_allclose(ours[arm], theirs.q, atol=2e-3)


def test_a_marker_not_seen_is_ignored(full_body, tracking):
    problem, task = tracking
    q_true = _known_posture(full_body)
    measured = _markers_at(full_body, q_true)
    measured[3] = np.nan                      # RUA2 not seen in this frame
    values = task.frame_values(measured)
    assert values["weights"][3] == 0.0 and np.all(np.isfinite(values["positions"]))
    result = problem.solve(values={"markers": values})
    arm = full_body.group_indices(["right_arm"])
    np.testing.assert_allclose(result.q[arm], q_true[arm], atol=5e-4)


def test_trial_marker_ik_is_built_on_the_task(full_body):
    """The trial IK (mocap.ik.VitruvianMarkerIK) takes its cost from a MarkerTracking task:
    with per-marker weights, a whole trial solved frame by frame lands on the optimum the
    posture problem finds for the same task, frame by frame."""
    from vitruvian.mocap.ik import VitruvianMarkerIK

    weighted = tuple(Marker(m.name, m.segment, m.offset, weight=1.0 + 0.5 * k)
                     for k, m in enumerate(MARKERS))
    task = MarkerTracking(weighted, weight=1e4)
    arm = full_body.group_indices(["right_arm"])
    trial = VitruvianMarkerIK(full_body, task, arm, np.array(full_body.neutral))
    assert trial.task is task
    np.testing.assert_array_equal(trial.weights, [1.0 + 0.5 * k for k in range(len(MARKERS))])

    rng = np.random.default_rng(11)
    q_true = _known_posture(full_body)
    frames = []
    for k in range(3):                      # a short trial: the arm moves, markers are noisy
        q = q_true.copy()
        q[full_body.dof_index("right_elbow_flexion")] += 0.1 * k
        frames.append(_markers_at(full_body, q) + rng.normal(0, 0.004, (len(MARKERS), 3)))
    frames[1][2] = np.nan                   # RUA1 not seen in the middle frame
    solved = trial.solve(np.array(frames), tolerance=1e-10)
    assert np.all(solved.converged)

    problem = PostureProblem(full_body, [task], [JointDisplacement(weight=1e-12)],
                             free=["right_arm"])
    for k, measured in enumerate(frames):
        ours = problem.solve(values={"markers": task.frame_values(
            measured, task.marker_weights)}).q
        np.testing.assert_allclose(solved.q[k, arm], ours[arm], atol=2e-3)
    with pytest.raises(ProblemError, match="weight of marker 'A'"):
        Marker("A", "right_hand", weight=-1.0)


def test_bad_marker_input_names_the_field(full_body, tracking):
    problem, _ = tracking
    with pytest.raises(ProblemError, match=r"shape \(8, 3\)"):
        problem.solve(values={"markers": {"positions": np.zeros((7, 3))}})
    with pytest.raises(ProblemError, match="weight 0"):
        problem.solve(values={"markers": {"positions": np.full((8, 3), np.nan)}})
    with pytest.raises(ProblemError, match="millimetres"):
        problem.solve(values={"markers": {"positions": np.full((8, 3), 900.0)}})
    with pytest.raises(UnknownNameError):
        PostureProblem(full_body, [MarkerTracking((Marker("X", "right_humerus"),))],
                       free=["right_arm"])
