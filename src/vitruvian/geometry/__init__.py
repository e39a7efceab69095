"""Geometry at the bottom of the package: 3-vector validation, rotations, quaternions, frames.

Every other subpackage may import this one; it imports nothing of vitruvian but the errors.
Rotation matrices act on column vectors (``v_world = R_world_segment @ v_segment``);
quaternions are unit quaternions in the order (w, x, y, z) unless a name says otherwise.
All functions take a single value or a batch ``(..., 3, 3)`` / ``(..., 4)`` where stated.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from vitruvian.errors import ProblemError

__all__ = [
    "MAX_COORDINATE_M", "MAX_LOAD_COMPONENT", "as_vector3", "matrix_from_quaternion",
    "matrix_from_rotation_vector", "perpendicular_basis", "quaternion_from_matrix", "rotation_x",
    "rotation_xyz", "rotation_y", "rotation_z", "transform",
]

#: The largest coordinate magnitude accepted for a position [m]: a workplace, not a city
#: (larger numbers are nearly always millimetres or a typing error).
MAX_COORDINATE_M = 100.0
#: The largest force [N] or moment [N·m] component accepted for a load.
MAX_LOAD_COMPONENT = {"N": 1e5, "N·m": 1e4}


def as_vector3(value: Any, what: str, *, unit: str = "m", nonzero: bool = False
               ) -> tuple[float, float, float]:
    """A validated 3-vector: finite, of shape (3,), within a physical range for its unit.

    Args:
        value: Anything numpy turns into three numbers.
        what: The field's name, used in the error message (e.g. ``"target for 'right_hand'"``).
        unit: ``"m"`` (positions within ±100 m), ``"N"`` (±1e5), ``"N·m"`` (±1e4); any other
            unit is checked for shape and finiteness only.
        nonzero: Refuse the zero vector (directions).

    Returns:
        The three components as Python floats.

    Raises:
        ProblemError: naming ``what``, the value and what is allowed.
    """
    try:
        array = np.asarray(value, dtype=float)
    except (TypeError, ValueError) as err:
        raise ProblemError(f"{what} must be 3 numbers [{unit}]; got {value!r}.") from err
    if array.shape != (3,) or not np.all(np.isfinite(array)):
        raise ProblemError(f"{what} has shape {array.shape}; expected a 3-vector in {unit}, "
                           f"e.g. (0.55, -0.20, 1.10).")
    limit = MAX_COORDINATE_M if unit == "m" else MAX_LOAD_COMPONENT.get(unit)
    if limit is not None and np.max(np.abs(array)) > limit:
        hint = " Were millimetres given instead of metres?" if unit == "m" else ""
        raise ProblemError(f"{what} = {tuple(float(v) for v in array)} {unit} is out of range; "
                           f"each component must lie within ±{limit:g} {unit}.{hint}")
    if nonzero and np.linalg.norm(array) < 1e-12:
        raise ProblemError(f"{what} must not be the zero vector.")
    x, y, z = (float(v) for v in array)
    return x, y, z


def perpendicular_basis(direction: Any) -> tuple[np.ndarray, np.ndarray]:
    """Two unit vectors perpendicular to ``direction`` and to each other (right-handed:
    ``p1 × p2`` points along ``direction``)."""
    d = np.asarray(direction, dtype=float)
    d = d / np.linalg.norm(d)
    helper = np.array([1.0, 0, 0]) if abs(d[0]) < 0.9 else np.array([0, 1.0, 0])
    p1 = np.cross(d, helper)
    p1 /= np.linalg.norm(p1)
    return p1, np.cross(d, p1)


def rotation_x(angle: float) -> np.ndarray:
    """Rotation by ``angle`` [rad] about x."""
    c, s = math.cos(angle), math.sin(angle)
    return np.array([[1.0, 0.0, 0.0], [0.0, c, -s], [0.0, s, c]])


def rotation_y(angle: float) -> np.ndarray:
    """Rotation by ``angle`` [rad] about y."""
    c, s = math.cos(angle), math.sin(angle)
    return np.array([[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]])


def rotation_z(angle: float) -> np.ndarray:
    """Rotation by ``angle`` [rad] about z."""
    c, s = math.cos(angle), math.sin(angle)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def rotation_xyz(angles: Any) -> np.ndarray:
    """Rotation about the fixed x, then y, then z axis: ``R = Rz · Ry · Rx`` [rad]
    (URDF's roll-pitch-yaw)."""
    rx, ry, rz = (float(a) for a in angles)
    return rotation_z(rz) @ rotation_y(ry) @ rotation_x(rx)


def transform(rotation: Any = None, translation: Any = None) -> np.ndarray:
    """The 4×4 homogeneous transform of a rotation (3×3, default identity) and a
    translation [m] (default zero)."""
    T = np.eye(4)
    if rotation is not None:
        T[:3, :3] = np.asarray(rotation, dtype=float)
    if translation is not None:
        T[:3, 3] = np.asarray(translation, dtype=float)
    return T


def quaternion_from_matrix(R: Any) -> np.ndarray:
    """Unit quaternions (w, x, y, z) of rotation matrices ``(..., 3, 3)``, with w ≥ 0.

    Shepperd's method (Shepperd 1978, J Guid Control 1:223–224): the largest of the four
    squared components is taken from the diagonal, the others from off-diagonal sums, so the
    result is accurate for every rotation (including 180°).
    """
    R = np.asarray(R, dtype=float)
    m00, m11, m22 = R[..., 0, 0], R[..., 1, 1], R[..., 2, 2]
    trace = m00 + m11 + m22
    candidates = np.stack([trace, m00, m11, m22], -1)
    k = np.argmax(candidates, -1)
    s = 2.0 * np.sqrt(np.maximum(
        1.0 + 2.0 * np.take_along_axis(candidates, k[..., None], -1)[..., 0] - trace, 1e-300))
    d21, d02, d10 = R[..., 2, 1] - R[..., 1, 2], R[..., 0, 2] - R[..., 2, 0], \
        R[..., 1, 0] - R[..., 0, 1]
    s01, s02, s12 = R[..., 0, 1] + R[..., 1, 0], R[..., 0, 2] + R[..., 2, 0], \
        R[..., 1, 2] + R[..., 2, 1]
    q0 = np.stack([0.25 * s, d21 / s, d02 / s, d10 / s], -1)
    q1 = np.stack([d21 / s, 0.25 * s, s01 / s, s02 / s], -1)
    q2 = np.stack([d02 / s, s01 / s, 0.25 * s, s12 / s], -1)
    q3 = np.stack([d10 / s, s02 / s, s12 / s, 0.25 * s], -1)
    q = np.choose(k[..., None], [q0, q1, q2, q3])
    q = q / np.linalg.norm(q, axis=-1, keepdims=True)
    return np.where(q[..., :1] < 0, -q, q)


def matrix_from_quaternion(wxyz: Any) -> np.ndarray:
    """Rotation matrices ``(..., 3, 3)`` of quaternions (w, x, y, z) ``(..., 4)``
    (normalised here)."""
    q = np.asarray(wxyz, dtype=float)
    q = q / np.linalg.norm(q, axis=-1, keepdims=True)
    w, x, y, z = np.moveaxis(q, -1, 0)
    return np.stack([
        np.stack([1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)], -1),
        np.stack([2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)], -1),
        np.stack([2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)], -1),
    ], -2)


def matrix_from_rotation_vector(rotation_vector: Any) -> np.ndarray:
    """The rotation by ``|θ|`` [rad] about ``θ/|θ|`` of a rotation vector ``θ`` (3,)
    (Rodrigues' formula ``I + sin|θ| K + (1 − cos|θ|) K²``, K the cross-product matrix of
    the unit axis); the zero vector gives the identity."""
    theta = np.asarray(rotation_vector, dtype=float)
    angle = float(np.linalg.norm(theta))
    if angle == 0.0:
        return np.eye(3)
    k = theta / angle
    K = np.array([[0, -k[2], k[1]], [k[2], 0, -k[0]], [-k[1], k[0], 0]])
    return np.eye(3) + math.sin(angle) * K + (1 - math.cos(angle)) * K @ K
