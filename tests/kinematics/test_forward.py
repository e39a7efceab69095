from __future__ import annotations

import math

import casadi
import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st
from tests.conftest import ARM3_LINKS, PLANAR_LINKS, random_postures

from vitruvian import kinematics


def test_planar_two_link_arm_matches_closed_form(planar_arm, rng):
    L1, L2 = PLANAR_LINKS
    q = rng.uniform(-math.pi, math.pi, size=(50, 2))
    tip = kinematics.position(planar_arm, q, "tip")
    expected = np.column_stack([L1 * np.cos(q[:, 0]) + L2 * np.cos(q[:, 0] + q[:, 1]),
                                L1 * np.sin(q[:, 0]) + L2 * np.sin(q[:, 0] + q[:, 1]),
                                np.zeros(len(q))])
    np.testing.assert_allclose(tip, expected, atol=1e-14)


def test_textbook_elbow_arm_matches_closed_form(arm3, rng):
    # Spong, Hutchinson & Vidyasagar, "Robot Modeling and Control", elbow manipulator:
    # x = c1 (a2 c2 + a3 c23), y = s1 (a2 c2 + a3 c23), z = d1 + a2 s2 + a3 s23.
    d1, a2, a3 = ARM3_LINKS
    for q in rng.uniform(-math.pi, math.pi, size=(50, 3)):
        reach = a2 * math.cos(q[1]) + a3 * math.cos(q[1] + q[2])
        expected = [math.cos(q[0]) * reach, math.sin(q[0]) * reach,
                    d1 + a2 * math.sin(q[1]) + a3 * math.sin(q[1] + q[2])]
        np.testing.assert_allclose(kinematics.position(arm3, q, "tip"), expected, atol=1e-14)


def test_hand_jacobian_matches_central_differences(full_body, rng):
    h = 1e-6
    for q in random_postures(full_body, rng, 5):
        for name in ("right_index_tip", "left_thumb_tip", "head_top", "right_toe_tip"):
            J = kinematics.position_jacobian(full_body, q, name)
            J_fd = np.column_stack([
                (kinematics.position(full_body, q + h * e, name)
                 - kinematics.position(full_body, q - h * e, name)) / (2 * h)
                for e in np.eye(full_body.n_dof)])
            np.testing.assert_allclose(J, J_fd, atol=1e-8)


def test_orientation_jacobian_matches_finite_rotation(full_body, rng):
    h = 1e-6
    q = random_postures(full_body, rng, 1)[0]
    J = kinematics.orientation_jacobian(full_body, q, "right_hand")
    R = kinematics.orientation(full_body, q, "right_hand")
    for j in range(full_body.n_dof):
        e = np.zeros(full_body.n_dof)
        e[j] = h
        dR = (kinematics.orientation(full_body, q + e, "right_hand")
              - kinematics.orientation(full_body, q - e, "right_hand")) / (2 * h)
        W = dR @ R.T                       # skew(ω) for a unit joint rate
        omega = np.array([W[2, 1], W[0, 2], W[1, 0]])
        np.testing.assert_allclose(J[:, j], omega, atol=1e-8)


def test_com_jacobian_matches_central_differences(full_body, rng):
    h = 1e-6
    q = random_postures(full_body, rng, 1)[0]
    J = kinematics.com_jacobian(full_body, q)
    J_fd = np.column_stack([(kinematics.center_of_mass(full_body, q + h * e)
                             - kinematics.center_of_mass(full_body, q - h * e)) / (2 * h)
                            for e in np.eye(full_body.n_dof)])
    np.testing.assert_allclose(J, J_fd, atol=1e-8)


def test_symbolic_kinematics_equals_numeric(full_body, rng):
    q_sym = casadi.SX.sym("q", full_body.n_dof)
    names = ["right_index_tip", "left_little_tip", "eye_mid", "left_heel"]
    kin = kinematics.Kinematics(full_body, q_sym)
    fk = casadi.Function("fk", [q_sym], [casadi.horzcat(*[kin.position(n) for n in names]),
                                         kin.center_of_mass(),
                                         kin.position_jacobian("right_index_tip"),
                                         kin.orientation("right_hand")])
    for q in random_postures(full_body, rng, 20):
        positions, com, J, R = (x.full() for x in fk(q))
        num = kinematics.Kinematics(full_body, q)
        for k, name in enumerate(names):
            np.testing.assert_allclose(positions[:, k], num.position(name), atol=1e-12)
        np.testing.assert_allclose(com.ravel(), num.center_of_mass(), atol=1e-12)
        np.testing.assert_allclose(J, num.position_jacobian("right_index_tip"), atol=1e-12)
        np.testing.assert_allclose(R, num.orientation("right_hand"), atol=1e-12)


def test_batch_equals_one_posture_at_a_time(full_body, rng):
    q = random_postures(full_body, rng, 7).reshape(7, full_body.n_dof)
    batch = kinematics.landmark_positions(full_body, q)
    for k in range(len(q)):
        single = kinematics.landmark_positions(full_body, q[k])
        for name in ("right_index_tip", "c7", "left_toe_tip"):
            np.testing.assert_allclose(batch[name][k], single[name], atol=1e-14)


@settings(max_examples=40, deadline=None)
@given(st.integers(min_value=0, max_value=2**32 - 1))
def test_segment_rotations_are_orthonormal(full_body, seed):
    q = random_postures(full_body, np.random.default_rng(seed), 1)[0]
    for name, T in kinematics.segment_poses(full_body, q).items():
        R = T[:3, :3]
        np.testing.assert_allclose(R @ R.T, np.eye(3), atol=1e-12, err_msg=name)
        assert abs(np.linalg.det(R) - 1.0) < 1e-12
        np.testing.assert_allclose(T @ np.linalg.inv(T), np.eye(4), atol=1e-12)


def test_bad_q_shape_is_a_clear_error(full_body):
    import pytest

    from vitruvian.errors import ModelError

    with pytest.raises(ModelError, match=r"expected \(\.\.\., 105\)"):
        kinematics.position(full_body, np.zeros(7), "right_index_tip")
