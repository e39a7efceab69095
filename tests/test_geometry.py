"""vitruvian.geometry against scipy's Rotation (an independent implementation)."""

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from vitruvian import geometry
from vitruvian.errors import ProblemError


def test_quaternions_round_trip_against_scipy() -> None:
    rotations = Rotation.random(500, random_state=3)
    # include the 180-degree turns, where the trace method alone fails
    extra = Rotation.from_rotvec(np.pi * np.eye(3))
    rotations = Rotation.concatenate([rotations, extra])
    R = rotations.as_matrix()
    q = geometry.quaternion_from_matrix(R)
    xyzw = rotations.as_quat()
    expected = np.concatenate([xyzw[:, 3:], xyzw[:, :3]], axis=1)
    expected *= np.where(expected[:, :1] < 0, -1.0, 1.0)
    np.testing.assert_allclose(np.abs(np.sum(q * expected, axis=1)), 1.0, atol=1e-12)
    np.testing.assert_allclose(geometry.matrix_from_quaternion(q), R, atol=1e-12)
    assert np.all(q[:, 0] >= 0)


def test_rotations_against_scipy() -> None:
    angles = (0.3, -1.1, 2.4)
    np.testing.assert_allclose(geometry.rotation_xyz(angles),
                               Rotation.from_euler("xyz", angles).as_matrix(), atol=1e-14)
    for axis, fn in zip("xyz", (geometry.rotation_x, geometry.rotation_y, geometry.rotation_z),
                        strict=True):
        np.testing.assert_allclose(fn(0.7), Rotation.from_euler(axis, 0.7).as_matrix(),
                                   atol=1e-14)


def test_rotation_vectors_against_scipy() -> None:
    for theta in ([0.3, -1.1, 2.4], [0.0, 0.0, np.pi], [1e-9, 0.0, 0.0]):
        np.testing.assert_allclose(geometry.matrix_from_rotation_vector(theta),
                                   Rotation.from_rotvec(theta).as_matrix(), atol=1e-14)
    np.testing.assert_array_equal(geometry.matrix_from_rotation_vector([0, 0, 0]), np.eye(3))


def test_perpendicular_basis_is_right_handed() -> None:
    for d in ([0, 0, 1], [1, 0, 0], [0.3, -2, 0.5]):
        p1, p2 = geometry.perpendicular_basis(d)
        unit = np.asarray(d, float) / np.linalg.norm(d)
        np.testing.assert_allclose(np.cross(p1, p2), unit, atol=1e-12)
        assert abs(p1 @ unit) < 1e-12 and abs(p2 @ unit) < 1e-12


def test_as_vector3_names_the_field() -> None:
    assert geometry.as_vector3([1, 2, 3], "target") == (1.0, 2.0, 3.0)
    with pytest.raises(ProblemError, match="target for 'hand'.*millimetres"):
        geometry.as_vector3([550, 0, 1000], "target for 'hand'")
    with pytest.raises(ProblemError, match="direction must not be the zero vector"):
        geometry.as_vector3([0, 0, 0], "direction", nonzero=True)
    with pytest.raises(ProblemError, match="force.*±100000 N"):
        geometry.as_vector3([2e5, 0, 0], "force", unit="N")
