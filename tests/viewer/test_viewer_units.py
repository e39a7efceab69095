"""Viewer pieces without a browser: the capsule fallback body, the quaternions sent to viser,
standard IK, the latest-wins IK loop, bad edits and the serve command's help."""

from __future__ import annotations

import numpy as np
import pytest

pytest.importorskip("viser", reason="the viewer needs viser (vitruvian[viewer])")

import vitruvian as vt  # noqa: E402
from vitruvian.geometry import quaternion_from_matrix  # noqa: E402
from vitruvian.kinematics import landmark_positions  # noqa: E402
from vitruvian.viewer import IKSession, capsule_body, standard_ik  # noqa: E402
from vitruvian.viewer.body import segment_discomfort  # noqa: E402

TASK = {"human": {"sex": "female", "percentile": 50}, "free": ["spine", "right_arm"],
        "targets": [{"point": "right_index_tip", "position": [0.40, -0.30, 1.10]}]}


@pytest.fixture(scope="module")
def model():
    return vt.Model.from_anthropometry()


def test_the_bone_quaternions_mean_the_same_rotations_to_viser():
    import viser.transforms as tf

    rng = np.random.default_rng(3)
    for _ in range(20):
        wxyz = rng.normal(size=4)
        wxyz /= np.linalg.norm(wxyz)
        R = tf.SO3(wxyz).as_matrix()
        back = tf.SO3(quaternion_from_matrix(R)).as_matrix()
        np.testing.assert_allclose(back, R, atol=1e-9)


def test_the_capsule_fallback_body_has_a_capsule_bound_to_every_segment(model):
    body = capsule_body(model)
    assert body.source == "capsules"
    assert set(np.unique(body.joints[:, 0])) == set(range(len(model.segments)))
    np.testing.assert_allclose(body.weights.sum(axis=1), 1.0)


def test_segment_discomfort_is_low_at_neutral_and_within_0_1(model):
    rng = np.random.default_rng(1)
    # at neutral only the joint-limit penalty remains (a knee's neutral sits near its limit)
    levels = segment_discomfort(model, model.neutral)
    assert np.median(list(levels.values())) < 1e-6 and max(levels.values()) < 0.5
    q = rng.uniform(model.lower, model.upper)
    levels = segment_discomfort(model, q)
    assert all(0.0 <= v <= 1.0 for v in levels.values())


def test_standard_ik_reaches_a_reachable_point():
    session = IKSession(TASK)
    try:
        problem = session.task.problem
        goal = (0.40, -0.30, 1.10)
        q, errors = standard_ik(session.model, session.q, problem, {"right_index_tip": goal})
        assert errors["right_index_tip"] < 1e-3
        assert np.all(q >= session.model.lower - 1e-12) and np.all(q <= session.model.upper)
    finally:
        session.close()


def test_the_ik_loop_keeps_only_the_latest_update_and_reports_bad_edits():
    frames, errors = [], []
    session = IKSession(TASK, publish=frames.append, on_error=errors.append)
    try:
        for k in range(20):
            session.update({"right_index_tip": (0.40, -0.30 + 0.005 * k, 1.10)})
        assert session.wait_idle(120)
        assert len(frames) < 20                       # coalesced, not queued
        tip = landmark_positions(session.model, session.q)["right_index_tip"]
        np.testing.assert_allclose(tip, (0.40, -0.205, 1.10), atol=1e-3)
        session.edit(lambda d: d.__setitem__("free", ["no_such_group"]))
        assert session.wait_idle(60)
        assert errors and "no_such_group" in errors[-1]
        session.update({"right_index_tip": (0.42, -0.30, 1.10)})   # still working
        assert session.wait_idle(60) and session.last.ok
    finally:
        session.close()


def test_serve_is_a_command_with_a_localhost_default():
    from typer.testing import CliRunner

    from vitruvian.cli import app

    result = CliRunner().invoke(app, ["serve", "--help"])
    assert result.exit_code == 0
    assert "127.0.0.1" in result.output


def test_serve_rejects_an_unknown_body_option():
    from typer.testing import CliRunner

    from vitruvian.cli import app

    result = CliRunner().invoke(app, ["serve", "--body", "robot"])
    assert result.exit_code == 2
