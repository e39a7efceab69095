r"""Skin deformation: linear blend skinning (LBS) and dual-quaternion skinning (DQS).

For bone b with world pose :math:`T_b(q)` and bind pose :math:`T_b(q_{bind})`, the skinning
transform is :math:`S_b = T_b(q)\,T_b(q_{bind})^{-1}`. LBS blends the matrices,
:math:`v' = (\sum_b w_b S_b)\, v`; DQS (Kavan et al. 2008) blends the unit dual quaternions of
:math:`S_b` (antipodality fixed against the vertex's dominant bone) and normalises, which keeps
the volume of twisting limbs (no candy-wrapper collapse).
"""

from __future__ import annotations

from typing import Literal

import numpy as np

from vitruvian.geometry import quaternion_from_matrix

Method = Literal["lbs", "dqs"]


def skinning_transforms(bind_inverse: np.ndarray, poses: np.ndarray) -> np.ndarray:
    """``S_b = T_b(q) T_b(bind)^-1``, shape (B, 4, 4), from posed (B, 4, 4) transforms."""
    return poses @ bind_inverse


def lbs(vertices: np.ndarray, joints: np.ndarray, weights: np.ndarray,
        S: np.ndarray) -> np.ndarray:
    """Linear blend skinning of (n, 3) bind vertices with (n, 4) influences [m]."""
    A = S[:, :3, :].reshape(len(S), 12)                        # (B, 12)
    blended = np.einsum("nk,nkj->nj", weights, A[joints])      # (n, 12)
    blended = blended.reshape(-1, 3, 4)
    return np.einsum("nij,nj->ni", blended[:, :, :3], vertices) + blended[:, :, 3]


def _qmul(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    aw, ax, ay, az = np.moveaxis(a, -1, 0)
    bw, bx, by, bz = np.moveaxis(b, -1, 0)
    return np.stack([aw * bw - ax * bx - ay * by - az * bz,
                     aw * bx + ax * bw + ay * bz - az * by,
                     aw * by - ax * bz + ay * bw + az * bx,
                     aw * bz + ax * by - ay * bx + az * bw], -1)


def dual_quaternions(S: np.ndarray) -> np.ndarray:
    """Unit dual quaternions (B, 8) = (real wxyz, dual wxyz) of rigid transforms (B, 4, 4)."""
    qr = quaternion_from_matrix(S[:, :3, :3])
    t = np.concatenate([np.zeros((len(S), 1)), S[:, :3, 3]], axis=1)
    qd = 0.5 * _qmul(t, qr)
    return np.concatenate([qr, qd], axis=1)


def dqs(vertices: np.ndarray, joints: np.ndarray, weights: np.ndarray,
        S: np.ndarray) -> np.ndarray:
    """Dual-quaternion skinning of (n, 3) bind vertices with (n, 4) influences [m]."""
    dq = dual_quaternions(S)[joints]                           # (n, 4, 8)
    ref = dq[:, :1, :4]
    sign = np.where(np.einsum("nki,nki->nk", dq[:, :, :4], np.broadcast_to(ref, dq[:, :, :4].shape))
                    < 0, -1.0, 1.0)
    b = np.einsum("nk,nkj->nj", weights * sign, dq)            # (n, 8)
    norm = np.linalg.norm(b[:, :4], axis=1, keepdims=True)
    r, d = b[:, :4] / norm, b[:, 4:] / norm
    w, x, y, z = r.T
    # rotation matrix of r
    R = np.stack([
        np.stack([1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)], -1),
        np.stack([2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)], -1),
        np.stack([2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)], -1),
    ], 1)
    # translation t = 2 d r*
    rc = r * np.array([1.0, -1.0, -1.0, -1.0])
    t = 2.0 * _qmul(d, rc)[:, 1:]
    return np.einsum("nij,nj->ni", R, vertices) + t
