r"""Ground reaction, zero-moment point, support polygon, joint power and mechanical work.

The ground reaction of a standing person is the wrench the root must supply
(:class:`~vitruvian.dynamics.rnea.RneaResult`). Its zero-moment point on the floor
:math:`z = h` is where the horizontal moment vanishes:

.. math:: p_x = \frac{-n_y + h f_x}{f_z},\qquad p_y = \frac{n_x + h f_y}{f_z}

(moments about the world origin). Balance needs ``f_z > 0`` and the ZMP inside the support
polygon of the feet.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np

from vitruvian import _backend as B
from vitruvian.dynamics.rnea import GRAVITY, rnea
from vitruvian.errors import ProblemError
from vitruvian.kinematics import Kinematics
from vitruvian.model import Model

FOOT_BREADTH_FRACTION = 0.38   # DEFAULT foot breadth / foot length (ANSUR-like ratio)


def zero_moment_point(force: Any, moment: Any, floor_height: float = 0.0) -> Any:
    """ZMP [m] on the floor plane of a ground wrench (force [N], moment about the world
    origin [N·m]); (..., 2) numbers or a 2×1 CasADi column."""
    fx, fy, fz = (force[k] if B.is_symbolic(force) else force[..., k] for k in range(3))
    nx, ny = (moment[k] if B.is_symbolic(moment) else moment[..., k] for k in range(2))
    px = (-ny + floor_height * fx) / fz
    py = (nx + floor_height * fy) / fz
    if B.is_symbolic(px):
        import casadi

        return casadi.vertcat(px, py)
    return np.stack([px, py], axis=-1)


def ground_reaction(model: Model, q: Any, dq: Any, ddq: Any, *, loads: Sequence = (),
                    gravity: float = GRAVITY) -> dict[str, Any]:
    """Whole-body ground reaction: ``force`` [N], ``moment`` about the origin [N·m] and
    ``zmp`` [m] (floor z = 0) for a motion state (numbers, batches allowed)."""
    result = rnea(model, q, dq, ddq, loads=loads, gravity=gravity)
    return {"force": result.root_force, "moment": result.root_moment,
            "zmp": zero_moment_point(result.root_force, result.root_moment)}


def foot_corners(model: Model, q: np.ndarray, side: str) -> np.ndarray:
    """Four floor corners (4, 2) [m] of one foot: heel to toe tip, breadth
    ``FOOT_BREADTH_FRACTION`` × foot length (DEFAULT), at posture ``q``."""
    kin = Kinematics(model, np.asarray(q, dtype=float))
    heel = np.asarray(kin.position(f"{side}_heel"))[:2]
    toe = np.asarray(kin.position(f"{side}_toe_tip"))[:2]
    along = toe - heel
    length = float(np.linalg.norm(along))
    if length < 1e-6:
        raise ProblemError(f"the {side} foot has zero length; cannot form a support polygon.")
    across = np.array([-along[1], along[0]]) / length * 0.5 * FOOT_BREADTH_FRACTION * length
    return np.array([heel - across, toe - across, toe + across, heel + across])


def support_polygon(model: Model, q: np.ndarray, feet: Sequence[str] = ("right", "left")
                    ) -> np.ndarray:
    """Convex hull (k, 2) [m], counter-clockwise, of the feet's floor corners at ``q``."""
    from scipy.spatial import ConvexHull

    points = np.vstack([foot_corners(model, q, side) for side in feet])
    hull = ConvexHull(points)
    return points[hull.vertices]


def polygon_halfplanes(polygon: np.ndarray, margin: float = 0.0) -> tuple[np.ndarray, np.ndarray]:
    """``A, b`` with ``A p ≤ b`` inside a counter-clockwise convex polygon shrunk by
    ``margin`` [m]."""
    A, b = [], []
    k = len(polygon)
    for j in range(k):
        p0, p1 = polygon[j], polygon[(j + 1) % k]
        edge = p1 - p0
        normal = np.array([edge[1], -edge[0]]) / np.linalg.norm(edge)   # outward (ccw)
        A.append(normal)
        b.append(float(normal @ p0) - margin)
    return np.array(A), np.array(b)


def joint_power(tau: np.ndarray, dq: np.ndarray) -> np.ndarray:
    """Joint powers τ_i q̇_i [W], (..., n_dof)."""
    return np.asarray(tau) * np.asarray(dq)


def mechanical_work(times: np.ndarray, power: np.ndarray, *, absolute: bool = False) -> Any:
    """Work [J] per joint: trapezoidal time integral of the joint power (..., n_t, n_dof) →
    (n_dof,); ``absolute`` integrates |P| (positive and negative work both cost)."""
    p = np.abs(power) if absolute else np.asarray(power)
    return np.trapezoid(p, np.asarray(times), axis=-2)


__all__ = [
    "FOOT_BREADTH_FRACTION",
    "foot_corners",
    "ground_reaction",
    "joint_power",
    "mechanical_work",
    "polygon_halfplanes",
    "support_polygon",
    "zero_moment_point",
]
