"""Muscle paths on vitruvian's arm: moment arms are −∂L/∂q, paths are continuous across wrap
contact changes, and the model has the size, sources and scaling the issue asks for."""

from __future__ import annotations

import math

import casadi
import numpy as np
import pytest

import vitruvian as vt
from vitruvian.muscles import (
    MuscleGeometry,
    WrapCylinder,
    WrapEllipsoid,
    WrapSphere,
    muscle_activations,
    static_torques,
    upper_extremity,
)
from vitruvian.muscles.upper_extremity import SIGMA_MAX


@pytest.fixture(scope="module")
def body():
    return vt.Model.from_anthropometry()


@pytest.fixture(scope="module")
def arm(body):
    msk = upper_extremity(body)
    return msk, MuscleGeometry(msk, coordinates=body.group("right_arm"))


def test_model_has_21_muscles_as_34_lines_with_sources_and_fmax_from_pcsa(arm):
    msk, _ = arm
    assert len(msk.muscles) >= 34 and len({m.muscle for m in msk.muscles}) >= 21
    for m in msk.muscles:
        assert m.max_isometric_force == pytest.approx(SIGMA_MAX * m.pcsa)
        assert m.source.startswith("F_max ")
    assert {w.__class__ for w in msk.wrap_objects.values()} == {WrapSphere, WrapCylinder}
    assert msk.muscle("deltoid_middle").wraps and msk.muscle("deltoid_anterior").wraps


def test_moment_arms_equal_central_differences_of_length(body, arm, rng):
    _msk, geometry = arm
    idx = geometry.coordinate_index
    for _ in range(5):
        q = np.array(body.neutral)
        q[idx] = rng.uniform(body.lower[idx], body.upper[idx])
        R = geometry.moment_arms(q)
        h = 1e-6
        for row, j in enumerate(idx):
            dq = np.zeros(body.n_dof)
            dq[j] = h
            fd = -(geometry.lengths(q + dq) - geometry.lengths(q - dq)) / (2 * h)
            np.testing.assert_allclose(R[row], fd, atol=2e-7)


def test_lengths_and_moment_arms_are_continuous_at_tenth_degree_steps(body, arm):
    """Across each DOF's range at 0.1°, no neighbour-to-neighbour jump above 1 % (of the
    line's largest moment arm over the sweep; 1 % of its length for lengths), wrap contact
    changes included."""
    msk, geometry = arm
    for row, j in enumerate(geometry.coordinate_index):
        angles = np.arange(body.lower[j], body.upper[j], math.radians(0.1))
        Q = np.tile(body.neutral, (angles.size, 1))
        Q[:, j] = angles
        L, R = geometry.evaluate(Q)
        r = R[:, row, :]
        jump_r = np.max(np.abs(np.diff(r, axis=0)), axis=0)
        scale = np.maximum(np.max(np.abs(r), axis=0), 1e-3)
        assert np.all(jump_r <= 0.01 * scale), (body.dofs[j].name, np.array(
            msk.muscle_names)[jump_r > 0.01 * scale])
        assert np.all(np.max(np.abs(np.diff(L, axis=0)), axis=0) <= 0.01 * L.min(axis=0))


def test_elbow_wrap_starts_inside_the_flexion_range(body, arm):
    """The triceps touch the posterior elbow cylinder over part of the range only."""
    import dataclasses

    from vitruvian.muscles import MusculoskeletalModel

    msk, geometry = arm
    bare = MusculoskeletalModel(msk.skeleton, [dataclasses.replace(m, wraps=()) for m in
                                               msk.muscles], msk.wrap_objects)
    j = body.dof_index("right_elbow_flexion")
    Q = np.tile(body.neutral, (151, 1))
    Q[:, j] = np.linspace(0, body.upper[j], 151)
    touching = geometry.lengths(Q) - MuscleGeometry(bare).lengths(Q) > 1e-7
    k = msk.muscle_names.index("triceps_long")
    assert touching[:, k].any() and not touching[:, k].all()


def test_moment_arm_signs_follow_anatomy(body, arm):
    msk, geometry = arm
    R = dict(zip(geometry.coordinate_names, geometry.moment_arms(body.neutral), strict=True))
    col = {n: i for i, n in enumerate(msk.muscle_names)}
    assert R["right_elbow_flexion"][col["brachialis"]] > 0.01
    assert R["right_elbow_flexion"][col["triceps_lateral"]] < -0.015
    assert R["right_shoulder_abduction"][col["deltoid_middle"]] > 0.015
    assert R["right_shoulder_flexion"][col["deltoid_anterior"]] > 0.01
    assert R["right_forearm_pronation"][col["pronator_teres"]] > 0
    assert R["right_forearm_pronation"][col["supinator"]] < 0
    assert R["right_wrist_flexion"][col["flexor_carpi_ulnaris"]] > 0
    assert R["right_wrist_flexion"][col["extensor_carpi_ulnaris"]] < 0


def test_geometry_scales_with_anthropometry():
    small = upper_extremity(vt.Model.from_anthropometry(sex="female", percentile=5))
    large = upper_extremity(vt.Model.from_anthropometry(sex="male", percentile=95))
    L_small = MuscleGeometry(small).lengths(small.skeleton.default_q)
    L_large = MuscleGeometry(large).lengths(large.skeleton.default_q)
    assert np.all(L_large > L_small)


def test_left_arm_mirrors_the_right(body):
    right = upper_extremity(body, side="right")
    left = upper_extremity(body, side="left")
    L_r = MuscleGeometry(right).lengths(body.neutral)
    L_l = MuscleGeometry(left).lengths(body.neutral)
    np.testing.assert_allclose(L_l, L_r, atol=1e-9)


def test_velocity_and_force_components(body, arm, rng):
    msk, geometry = arm
    q = np.array(body.neutral)
    dq = np.zeros(body.n_dof)
    dq[body.dof_index("right_elbow_flexion")] = 1.0
    v = geometry.lengthening_velocities(q, dq)
    k = msk.muscle_names.index("brachialis")
    assert v[k] < 0                                  # a flexor shortens while flexing
    parts = geometry.force_components(q, "right_elbow_flexion")
    unit = parts.rotational ** 2 + parts.stabilising ** 2 + parts.axial ** 2
    np.testing.assert_allclose(unit, 1.0, atol=1e-9)


@pytest.mark.parametrize("obstacle", [
    WrapSphere("s", "x", np.eye(4), 0.03),
    WrapCylinder("c", "x", np.eye(4), 0.03, "+y"),
    WrapEllipsoid("e", "x", np.eye(4), (0.03, 0.04, 0.05)),
])
def test_wrap_length_is_c1_when_contact_starts(obstacle):
    """Slide a straight piece past the obstacle (never through its centre): the length is
    continuous and so is its derivative where contact starts."""
    s = casadi.SX.sym("s")
    P = casadi.vertcat(0.1, s, -0.1)
    S = casadi.vertcat(-0.1, s, 0.1)
    res = obstacle.wrap(P, S)
    f = casadi.Function("f", [s], [res.length, casadi.jacobian(res.length, s), res.wrapped])
    values = np.array([[float(v) for v in f(x)] for x in np.linspace(0.005, 0.08, 1501)])
    assert values[:, 2].min() == 0 and values[:, 2].max() == 1      # contact starts/stops
    assert np.max(np.abs(np.diff(values[:, 0]))) < 1e-4
    assert np.max(np.abs(np.diff(values[:, 1]))) < 0.05


def test_example_lift_is_met_by_muscles(body):
    msk = upper_extremity(body)
    q = body.state_from_joints({"right_shoulder_flexion": 0.6, "right_elbow_flexion": 1.4}).q
    tau = static_torques(body, q, load_mass=5.0)
    result = muscle_activations(msk, q, tau, dofs=body.group("right_arm"))
    assert result.status.value == "converged"
    assert result.activation("brachialis")[0] > 0.05
    assert np.all((result.activations >= 0) & (result.activations <= 1))


def test_single_posture_buffer_path_equals_the_batched_path(body, arm, rng):
    _msk, geometry = arm
    idx = geometry.coordinate_index
    Q = np.tile(body.neutral, (4, 1))
    Q[:, idx] = rng.uniform(body.lower[idx], body.upper[idx], size=(4, idx.size))
    L, R = geometry.evaluate(Q)
    for k in range(4):
        L1, R1 = geometry.evaluate(Q[k])
        np.testing.assert_allclose(L1, L[k], atol=1e-14)
        np.testing.assert_allclose(R1, R[k], atol=1e-14)


def test_strength_scales_with_body_mass():
    small_body = vt.Model.from_anthropometry(sex="female", percentile=5)
    small = upper_extremity(small_body)
    reference = upper_extremity(vt.Model.from_anthropometry())
    ratio = (small_body.total_mass / reference.skeleton.model.total_mass) ** (2 / 3)
    np.testing.assert_allclose(small.max_forces(), reference.max_forces() * ratio, rtol=1e-9)
    assert reference.muscle("brachialis").max_isometric_force == pytest.approx(987.26)  # arm26
