"""Solver options and the typed result of a motion prediction."""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np

from vitruvian.errors import ProblemError
from vitruvian.motion.bspline import BSplineBasis
from vitruvian.posture.result import Status


@dataclass(frozen=True)
class MotionOptions:
    """Settings of the motion SQP (:mod:`vitruvian.motion.sqp`).

    Attributes:
        max_iterations: SQP iteration limit (a solve that meets every constraint at the
            limit is reported ACCEPTABLE).
        tolerance: Stop when every constraint is met and the QP model predicts less than
            this relative decrease of the objective (a KKT test; see
            :mod:`vitruvian.motion.sqp`).
    """

    max_iterations: int = 100
    tolerance: float = 1e-3

    def __post_init__(self) -> None:
        if not isinstance(self.max_iterations, int) or self.max_iterations < 1 or \
                not self.tolerance > 0:
            raise ProblemError("max_iterations must be a whole number ≥ 1 and tolerance > 0.")


@dataclass(frozen=True)
class MotionResult:
    """A predicted motion at its time steps, and the splines that define it everywhere.

    Attributes:
        status: See :class:`~vitruvian.posture.Status`.
        times: Time of each step (ts,) [s].
        q, dq, ddq: Joint values, velocities, accelerations (ts, n_dof) [rad, rad/s, rad/s²].
        control_points: B-spline control points (bc, n_dof) [rad] (fixed DOFs constant).
        duration: T [s].
        basis: The B-spline basis (normalised time).
        dof_names: DOF names (column order).
        tau: Joint torques (ts, n_dof) [N·m or N] with the problem's loads (and the feet
            carrying the ground reaction when the legs move).
        path_errors: ``{key: (ts,) distance from the path [m]}``.
        objective: Weighted objective (unscaled). costs: weighted value per objective term.
        max_violation: Largest violation of the (scaled) constraints.
        infeasible_steps: ``{key: [step indices]}`` where the path is not met (empty when ok).
        iterations, wall_time [s], message: solver report.
    """

    status: Status
    times: np.ndarray
    q: np.ndarray
    dq: np.ndarray
    ddq: np.ndarray
    control_points: np.ndarray
    duration: float
    basis: BSplineBasis
    dof_names: tuple[str, ...]
    tau: np.ndarray
    path_errors: Mapping[str, np.ndarray]
    objective: float
    costs: Mapping[str, float]
    max_violation: float
    infeasible_steps: Mapping[str, list[int]]
    iterations: int
    wall_time: float
    message: str

    def __post_init__(self) -> None:
        for name in ("times", "q", "dq", "ddq", "control_points", "tau"):
            array = np.array(getattr(self, name), dtype=float)
            array.setflags(write=False)
            object.__setattr__(self, name, array)

    @property
    def n_steps(self) -> int:
        return len(self.times)

    def evaluate(self, t: Any) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Joint values, velocities and accelerations at any times ``t`` [s] in
        [0, duration]: three (len(t), n_dof) arrays from the splines."""
        t = np.atleast_1d(np.asarray(t, dtype=float))
        if np.any(t < -1e-9) or np.any(t > self.duration + 1e-9):
            raise ProblemError(f"times must lie in [0, {self.duration:g}] s.")
        s = np.clip(t / self.duration, 0.0, 1.0)
        P = self.control_points
        T = self.duration
        return (self.basis.matrix(s) @ P, self.basis.matrix(s, 1) @ P / T,
                self.basis.matrix(s, 2) @ P / T**2)
