"""The motion strategy of the shared SQP (:mod:`vitruvian._sqp`), exploiting the structure.

Every quantity at a time step depends on the design variables only through constant B-spline
basis matrices, so the derivatives are assembled from one small compiled per-step function
(value, gradient, constraint Jacobian, Hessian of the Lagrangian w.r.t. that step's joint
values; Gauss–Newton for the torque term), evaluated at every step in one native call
(:meth:`MotionProblem.derivatives`), instead of differentiating one huge expression. The
shared loop solves a dense convex QP per iteration (DAQP, warm-started from the previous
active set; ``quadprog`` when DAQP is missing) with Levenberg–Marquardt damping, a
second-order correction and a non-monotone l1-merit line search.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from vitruvian._qp import WarmStartedQP
from vitruvian._sqp import Iterate, SQPOutcome, SQPSettings, sqp

__all__ = ["Outcome", "structured_sqp"]

#: The outcome of a motion SQP (``lam_g``: multipliers of f + λᵀg).
Outcome = SQPOutcome


def _convexify(H: np.ndarray) -> np.ndarray:
    scale = max(1.0, float(np.max(np.abs(np.diag(H)))))
    try:
        np.linalg.cholesky(H + 1e-10 * scale * np.eye(len(H)))
        return H + 1e-10 * scale * np.eye(len(H))
    except np.linalg.LinAlgError:
        lowest = float(np.linalg.eigvalsh(H)[0])
        return H + (-lowest + 1e-6 * scale) * np.eye(len(H))


class _MotionStrategy:
    """A :class:`~vitruvian.motion.MotionProblem` seen by the shared SQP loop."""

    def __init__(self, problem: Any, tolerance: float, feasibility: float) -> None:
        self.problem = problem
        self.lbg, self.ubg = problem._lbg, problem._ubg
        self.n = int(problem._lbx.size)
        # Equality rows are kept as ranges: Powell's relaxation then shrinks only the
        # violated side, which the thin path tube needs.
        self.equality = np.zeros(self.lbg.size, dtype=bool)
        self.tolerance = tolerance
        self.feasibility = feasibility

    def derivatives(self, x: np.ndarray, p: np.ndarray, lam: np.ndarray
                    ) -> tuple[float, np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        f, grad, g, J, H = self.problem.derivatives(x, p, lam)
        return float(f), grad, g, J, H

    def evaluate(self, x: np.ndarray, p: np.ndarray) -> tuple[float, np.ndarray]:
        f, g, _ = self.problem.evaluate(x, p)
        return float(f), g

    def convexify(self, H: np.ndarray, J: np.ndarray) -> tuple[np.ndarray | None, float]:
        return _convexify(H), 0.0

    def converged_before_step(self, it: Iterate) -> bool:
        # KKT test: feasible, and the (barely damped) QP model of the Lagrangian predicts
        # less than ``tolerance`` relative decrease, so no nearby feasible point is better.
        return it.violation <= self.feasibility and (it.step <= 1e-9 or (
            it.damping <= 1e-4 and it.accepted_full >= 1
            and it.predicted <= self.tolerance * max(abs(it.f), 1e-9)))

    def converged_after_step(self, it: Iterate, full_step: bool, violation_after: float
                             ) -> bool:
        return False


def structured_sqp(problem: Any, x0: np.ndarray, p: np.ndarray, *, max_iterations: int = 100,
                   tolerance: float = 1e-3, feasibility: float = 0.02,
                   use_quadprog: bool = False, damping: float = 1e-3) -> SQPOutcome:
    """Solve ``problem`` (a :class:`~vitruvian.motion.MotionProblem`) from ``x0``.

    Each iteration solves the QP of the exact (per-step convexified) Hessian of the
    Lagrangian plus a Levenberg–Marquardt damping μ I: μ grows when the line search has to
    shorten a step (the thin path tube is strongly curved in joint space, so long steps
    leave it) and shrinks when full steps are accepted. Stops when every constraint is met
    within ``feasibility`` (scaled units of the constraints: 1 is the whole path tolerance,
    so 0.02 is 2 % of it), full steps are being accepted with little damping, and the
    objective changes by less than ``tolerance`` (relative) per iteration.

    Args:
        use_quadprog: Solve the QP subproblems with quadprog (the fallback used when DAQP
            is missing) instead of DAQP.
        damping: The initial Levenberg–Marquardt μ (DEFAULT 1e-3; measured on the benchmark
            reach, also the fastest from a :class:`~vitruvian.motion.MotionLibrary` start:
            1e-4 to 1e-6 take more iterations, their long full steps leave the tube).
    """
    strategy = _MotionStrategy(problem, tolerance, feasibility)
    qp = None if use_quadprog or not WarmStartedQP.available else \
        WarmStartedQP(strategy.n, strategy.equality)
    return sqp(strategy, x0, p, problem._lbx, problem._ubx, qp=qp,
               settings=SQPSettings(max_iterations=max_iterations,
                                    powell=(1.0, 0.5, 0.1, 0.01), nonmonotone=4,
                                    second_order_correction=True, damping=float(damping)))
