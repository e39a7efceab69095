"""Tiny numpy/CasADi dispatch so that kinematics and dynamics are written once.

Numeric arrays carry any number of leading batch dimensions (``(..., 4, 4)`` transforms);
CasADi values are plain ``SX``/``MX`` matrices (one posture, symbolic). The functions below are
the only places that know the difference.
"""

from __future__ import annotations

import math
import threading
from typing import Any

import casadi
import numpy as np

_SYMBOLIC_TYPES = (casadi.SX, casadi.MX, casadi.DM)

#: Held while CasADi expressions are built (problems, derivatives, solvers). CasADi releases
#: Python's GIL inside its calls and its symbolic graph is not thread-safe: two threads
#: building problems at once abort the process (seen in a two-thread zone sweep). Evaluating
#: built functions needs no lock.
SYMBOLIC_LOCK = threading.RLock()


def holds_symbolic_lock(method: Any) -> Any:
    """Decorate a function that builds CasADi expressions or solvers: it runs under
    :data:`SYMBOLIC_LOCK`."""
    import functools

    @functools.wraps(method)
    def locked(*args: Any, **kwargs: Any) -> Any:
        with SYMBOLIC_LOCK:
            return method(*args, **kwargs)

    return locked


def is_symbolic(value: Any) -> bool:
    """True for CasADi SX/MX/DM values (DM counts: it goes down the CasADi path)."""
    return isinstance(value, _SYMBOLIC_TYPES)


def cos(x: Any) -> Any:
    return casadi.cos(x) if is_symbolic(x) else np.cos(x)


def sin(x: Any) -> Any:
    return casadi.sin(x) if is_symbolic(x) else np.sin(x)


def sqrt(x: Any) -> Any:
    return casadi.sqrt(x) if is_symbolic(x) else np.sqrt(x)


def matmul(a: Any, b: Any) -> Any:
    """Matrix product; numeric operands broadcast over leading batch dimensions."""
    if is_symbolic(a) or is_symbolic(b):
        return casadi.mtimes(a, b)
    return np.matmul(a, b)


def dh_transform(theta: Any, d: Any, a: float, alpha: float) -> Any:
    """Standard (distal) DH transform ``Rz(theta) Tz(d) Tx(a) Rx(alpha)`` from frame i-1 to i.

    Args:
        theta: Joint angle about z_{i-1} [rad]; a float, an array of shape (...,), or CasADi.
        d: Offset along z_{i-1} [m]; same kinds as ``theta`` (variable for prismatic joints).
        a: Common-normal length along x_i [m] (model constant; numeric calls may pass an
            array that broadcasts with ``theta``).
        alpha: Twist about x_i [rad] (model constant; likewise).

    Returns:
        A (..., 4, 4) numpy array, or a 4x4 CasADi matrix.
    """
    if is_symbolic(theta) or is_symbolic(d):
        ca, sa = math.cos(alpha), math.sin(alpha)
        ct, st = casadi.cos(theta), casadi.sin(theta)
        return casadi.vertcat(
            casadi.horzcat(ct, -st * ca, st * sa, a * ct),
            casadi.horzcat(st, ct * ca, -ct * sa, a * st),
            casadi.horzcat(0.0, sa, ca, d),
            casadi.horzcat(0.0, 0.0, 0.0, 1.0),
        )
    theta = np.asarray(theta, dtype=float)
    d = np.broadcast_to(np.asarray(d, dtype=float), theta.shape)
    ca, sa = np.cos(alpha), np.sin(alpha)      # a and alpha may be arrays broadcasting on theta
    ct, st = np.cos(theta), np.sin(theta)
    out = np.zeros(theta.shape + (4, 4))
    out[..., 0, 0] = ct
    out[..., 0, 1] = -st * ca
    out[..., 0, 2] = st * sa
    out[..., 0, 3] = a * ct
    out[..., 1, 0] = st
    out[..., 1, 1] = ct * ca
    out[..., 1, 2] = -ct * sa
    out[..., 1, 3] = a * st
    out[..., 2, 1] = sa
    out[..., 2, 2] = ca
    out[..., 2, 3] = d
    out[..., 3, 3] = 1.0
    return out


def translation(T: Any) -> Any:
    """The translation part of a homogeneous transform: shape (..., 3) or a 3x1 CasADi column."""
    if is_symbolic(T):
        return T[:3, 3]
    return T[..., :3, 3]


def rotation(T: Any) -> Any:
    """The rotation block: shape (..., 3, 3) or a 3x3 CasADi matrix."""
    if is_symbolic(T):
        return T[:3, :3]
    return T[..., :3, :3]


def column(R: Any, k: int) -> Any:
    """Column k of a rotation (axis k of the frame): (..., 3) or a 3x1 CasADi column."""
    if is_symbolic(R):
        return R[:, k]
    return R[..., :, k]


def transform_point(T: Any, p: np.ndarray) -> Any:
    """Apply a homogeneous transform to a constant point ``p`` (3,) given in the child frame."""
    p = np.asarray(p, dtype=float)
    if is_symbolic(T):
        return casadi.mtimes(T[:3, :3], casadi.DM(p)) + T[:3, 3]
    return T[..., :3, :3] @ p + T[..., :3, 3]


def rotate_vector(T_or_R: Any, v: np.ndarray) -> Any:
    """Rotate a constant vector by the rotation block of ``T_or_R``."""
    v = np.asarray(v, dtype=float)
    if is_symbolic(T_or_R):
        return casadi.mtimes(T_or_R[:3, :3], casadi.DM(v))
    return T_or_R[..., :3, :3] @ v


def cross(a: Any, b: Any) -> Any:
    """Cross product of two 3-vectors (numeric: along the last axis, broadcasting)."""
    if is_symbolic(a) or is_symbolic(b):
        return casadi.cross(casadi.vec(a), casadi.vec(b))
    a, b = np.asarray(a), np.asarray(b)
    # Written out: np.cross spends most of its time moving axes for small batches.
    return np.stack([a[..., 1] * b[..., 2] - a[..., 2] * b[..., 1],
                     a[..., 2] * b[..., 0] - a[..., 0] * b[..., 2],
                     a[..., 0] * b[..., 1] - a[..., 1] * b[..., 0]], axis=-1)


def hstack(columns: list[Any]) -> Any:
    """Stack 3-vectors as the columns of a (..., 3, n) array or a 3xn CasADi matrix."""
    if any(is_symbolic(c) for c in columns):
        return casadi.horzcat(*[casadi.vec(c) if is_symbolic(c) else casadi.DM(c) for c in columns])
    return np.stack(columns, axis=-1)


def zeros_like_vector(reference: Any) -> Any:
    """A zero 3-vector matching the batch shape of ``reference`` (a (..., 3) vector)."""
    if is_symbolic(reference):
        return casadi.DM.zeros(3, 1)
    return np.zeros(np.shape(reference))
