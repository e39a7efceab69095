"""A dense SQP for motion problems that exploits their structure.

Every quantity at a time step depends on the design variables only through constant B-spline
basis matrices, so the derivatives are assembled from one small compiled per-step function
(value, gradient, constraint Jacobian, Hessian of the Lagrangian w.r.t. that step's joint
values; Gauss–Newton for the torque term), evaluated at every step in one native call,
instead of differentiating one huge expression. Each iteration solves a dense convex QP
(DAQP, warm-started from the previous active set; ``quadprog`` when DAQP is missing) with
Levenberg–Marquardt damping, a second-order correction and an l1-merit line search.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

try:
    import quadprog
except ImportError:  # pragma: no cover - quadprog is a core dependency of the posture solver
    quadprog = None

from vitruvian._qp import WarmStartedQP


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


def _qp_quadprog(G, grad, J, lower, upper, dlo, dup):
    """The QP step with quadprog (fallback when DAQP is missing): returns (d, λ_g, λ_x) or
    None when the linearised constraints are inconsistent."""
    n = G.shape[0]
    lo = np.flatnonzero(np.isfinite(lower))
    up = np.flatnonzero(np.isfinite(upper))
    C = np.hstack([J[lo].T, -J[up].T, np.eye(n), -np.eye(n)])
    b = np.concatenate([lower[lo], -upper[up], dlo, -dup])
    try:
        d, _, _, _, multipliers, _ = quadprog.solve_qp(G, -grad, C, b, 0)
    except ValueError:
        return None
    lam = np.zeros(len(lower))
    lam[lo] -= multipliers[:lo.size]
    lam[up] += multipliers[lo.size:lo.size + up.size]
    return d, lam


def _second_order_correction(problem, x, d, g, J, g_trial, lam, p, lbg, ubg, lbx, ubx):
    """Bring the active and the newly violated constraints back to what the QP predicted
    (least-norm correction with the same Jacobian): the path tube is thin and curved in
    joint space, so a full QP step leaves it by its second-order term."""
    predicted = np.clip(g + J @ d, lbg, ubg)
    rows = np.flatnonzero((lam != 0) | (g_trial < lbg) | (g_trial > ubg))
    if rows.size == 0:
        return None
    A = J[rows]
    r = predicted[rows] - g_trial[rows]
    try:
        c = A.T @ np.linalg.solve(A @ A.T + 1e-9 * np.eye(rows.size), r)
    except np.linalg.LinAlgError:
        return None
    x_c = np.clip(x + d + c, lbx, ubx)
    f_c, g_c, _ = problem.evaluate(x_c, p)
    return x_c, f_c, g_c


def structured_sqp(problem: Any, x0: np.ndarray, p: np.ndarray, *, max_iterations: int = 100,
                   tolerance: float = 1e-3, feasibility: float = 0.02) -> Outcome:
    """Solve ``problem`` (a :class:`~vitruvian.motion.MotionProblem`) from ``x0``.

    Each iteration solves the QP of the exact (per-step convexified) Hessian of the
    Lagrangian plus a Levenberg–Marquardt damping μ I: μ grows when the line search has to
    shorten a step (the thin path tube is strongly curved in joint space, so long steps
    leave it) and shrinks when full steps are accepted. Stops when every constraint is met
    within ``feasibility`` (scaled units of the constraints: 1 is the whole path tolerance,
    so 0.02 is 2 % of it), full steps are being accepted with little damping, and the
    objective changes by less than ``tolerance`` (relative) per iteration.
    """
    if quadprog is None and not WarmStartedQP.available:  # pragma: no cover
        raise RuntimeError("neither daqp nor quadprog is installed")
    lbg, ubg, lbx, ubx = problem._lbg, problem._ubg, problem._lbx, problem._ubx
    x = np.clip(np.asarray(x0, dtype=float), lbx, ubx)
    n = x.size
    lam = np.zeros(lbg.size)
    qp = WarmStartedQP(n, np.zeros(lbg.size, bool)) if WarmStartedQP.available else None
    nu = 1.0
    damping = 1e-3
    accepted_full = 0

    def violation(g: np.ndarray) -> np.ndarray:
        return np.maximum(np.maximum(lbg - g, g - ubg), 0.0)

    history: list[float] = []
    for iteration in range(1, max_iterations + 1):
        f, grad, g, J, H = problem.derivatives(x, p, lam)
        G = _convexify(H) + damping * np.eye(n)
        viol = violation(g)
        worst = float(np.max(viol, initial=0.0))
        solution = None
        for theta in (1.0, 0.5, 0.1, 0.01):         # Powell relaxation of violated rows
            lower, upper = lbg - g, ubg - g
            lower = np.where(lower > 0, theta * lower, lower)
            upper = np.where(upper < 0, theta * upper, upper)
            solution = qp.solve(G, grad, J, lower, upper, lbx - x, ubx - x) if qp else \
                _qp_quadprog(G, grad, J, lower, upper, lbx - x, ubx - x)
            if solution is not None:
                break
        if solution is None:
            return Outcome(x, lam, False, iteration, "QP subproblem infeasible")
        d, lam_new = solution
        # KKT test: feasible, and the (barely damped) QP model of the Lagrangian predicts
        # less than ``tolerance`` relative decrease, so no nearby feasible point is better.
        predicted = -(float(grad @ d) + 0.5 * float(d @ G @ d))
        if worst <= feasibility and (float(np.max(np.abs(d), initial=0.0)) <= 1e-9 or (
                damping <= 1e-4 and accepted_full >= 1 and
                predicted <= tolerance * max(abs(f), 1e-9))):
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
            if t == 1.0:
                corrected = _second_order_correction(problem, x, d, g, J, g_t, lam_new, p,
                                                     lbg, ubg, lbx, ubx)
                if corrected is not None:
                    x_c, f_c, g_c = corrected
                    if f_c + nu * float(np.sum(violation(g_c))) <= \
                            reference + 1e-4 * min(slope, 0.0):
                        x_trial, f_t, g_t = x_c, f_c, g_c
                        break
            t *= 0.5
        if t == 1.0:
            accepted_full += 1
            damping = max(damping / 3.0, 1e-8)
        else:
            accepted_full = 0
            damping = min(damping * 4.0 / t, 1e6)
        x = x_trial
        lam = lam + t * (lam_new - lam)
    return Outcome(x, lam, False, max_iterations, "maximum iterations")
