"""A dense SQP for motion problems that exploits their structure.

Every quantity at a time step depends on the design variables only through constant B-spline
basis matrices, so the derivatives are assembled from one small compiled per-step function
(value, gradient, constraint Jacobian, Hessian of the Lagrangian w.r.t. that step's joint
values; Gauss–Newton for the torque term) instead of differentiating one huge expression.
Each iteration solves a dense convex QP (``quadprog``) with an l1-merit line search.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

try:
    import quadprog
except ImportError:  # pragma: no cover - quadprog is a core dependency of the posture solver
    quadprog = None


@dataclass
class Outcome:
    x: np.ndarray
    lam: np.ndarray
    converged: bool
    iterations: int
    message: str


def _convexify(H: np.ndarray) -> np.ndarray:
    scale = max(1.0, float(np.max(np.abs(np.diag(H)))))
    try:
        np.linalg.cholesky(H + 1e-10 * scale * np.eye(len(H)))
        return H + 1e-10 * scale * np.eye(len(H))
    except np.linalg.LinAlgError:
        lowest = float(np.linalg.eigvalsh(H)[0])
        return H + (-lowest + 1e-6 * scale) * np.eye(len(H))


def structured_sqp(problem: Any, x0: np.ndarray, p: np.ndarray, *, max_iterations: int = 100,
                   tolerance: float = 1e-6) -> Outcome:
    """Solve ``problem`` (a :class:`~vitruvian.motion.MotionProblem`) from ``x0``."""
    if quadprog is None:  # pragma: no cover
        raise RuntimeError("quadprog is not installed")
    lbg, ubg, lbx, ubx = problem._lbg, problem._ubg, problem._lbx, problem._ubx
    lo = np.flatnonzero(np.isfinite(lbg))
    up = np.flatnonzero(np.isfinite(ubg))
    x = np.clip(np.asarray(x0, dtype=float), lbx, ubx)
    n = x.size
    lam = np.zeros(lbg.size)
    eye = np.eye(n)
    nu = 1.0

    def violation(g: np.ndarray) -> np.ndarray:
        return np.maximum(np.maximum(lbg - g, g - ubg), 0.0)

    f_prev = None
    history: list[float] = []
    quiet = 0          # consecutive feasible iterations with a negligible objective change
    for iteration in range(1, max_iterations + 1):
        f, grad, g, J, H = problem.derivatives(x, p, lam)
        G = _convexify(H)
        C = np.hstack([J[lo].T, -J[up].T, eye, -eye])
        b_lo, b_up = lbg[lo] - g[lo], g[up] - ubg[up]
        for theta in (1.0, 0.5, 0.1, 0.01):
            b = np.concatenate([np.where(b_lo > 0, theta * b_lo, b_lo),
                                np.where(b_up > 0, theta * b_up, b_up), lbx - x, x - ubx])
            try:
                d, _, _, _, multipliers, _ = quadprog.solve_qp(G, -grad, C, b, 0)
                break
            except ValueError as err:
                failure = str(err)
        else:
            return Outcome(x, lam, False, iteration, f"QP subproblem: {failure}")
        lam_new = np.zeros(lbg.size)
        lam_new[lo] -= multipliers[:lo.size]
        lam_new[up] += multipliers[lo.size:lo.size + up.size]
        viol = violation(g)
        step = float(np.max(np.abs(d), initial=0.0))
        worst = float(np.max(viol, initial=0.0))
        small = f_prev is not None and abs(f_prev - f) <= tolerance * max(abs(f), 1e-3)
        quiet = quiet + 1 if small and worst <= 1e-4 else 0
        if worst <= 1e-4 and (step <= 1e-7 or quiet >= 3):
            return Outcome(x, lam_new, True, iteration, "converged")
        nu = max(0.5 * nu, 1.1 * float(np.max(np.abs(lam_new), initial=0.0)), 1e-3)
        phi0 = f + nu * float(np.sum(viol))
        history.append(phi0)
        reference = max(history[-4:])          # non-monotone (Grippo) against the Maratos effect
        slope = float(grad @ d) - nu * float(np.sum(viol))
        t = 1.0
        while True:
            x_trial = np.clip(x + t * d, lbx, ubx)
            f_t, g_t, _ = problem.evaluate(x_trial, p)
            phi = f_t + nu * float(np.sum(violation(g_t)))
            if phi <= reference + 1e-4 * t * min(slope, 0.0) or t < 1e-3:
                break
            t *= 0.5
        f_prev = f
        x = x_trial
        lam = lam + t * (lam_new - lam)
    return Outcome(x, lam, False, max_iterations, "maximum iterations")
