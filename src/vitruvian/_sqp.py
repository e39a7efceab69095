"""The one SQP loop of vitruvian, shared by posture prediction and motion prediction.

Each iteration (Nocedal & Wright 2006, *Numerical Optimization*, 2nd ed., Alg. 18.3):

1. the strategy evaluates ``f``, ``∇f``, ``g``, ``∂g/∂x`` and the Hessian of the Lagrangian
   ``L = f + λᵀg`` and makes it positive definite (its own way: posture adds ``ρ J_eqᵀJ_eq``
   first, motion clips each time step's eigenvalues);
2. a dense convex QP gives the step (DAQP, warm-started from the last active set, or
   ``quadprog`` when DAQP is missing), with Powell's relaxation of the linearised constraints
   (Powell 1978, *Lecture Notes in Mathematics* 630:144–157) when they are inconsistent with
   the bounds;
3. an l1 merit function ``f + ν Σ violation`` is line-searched (Han 1977, J Optim Theory
   Appl 22:297–309), optionally non-monotone (Grippo, Lampariello & Lucidi 1986, SIAM J
   Numer Anal 23:707–716) with a second-order correction against the Maratos effect, and
   optionally with Levenberg–Marquardt damping of the QP's Hessian.

The problem-specific parts are a :class:`SQPStrategy`; the loop, the QP step and the line
search are here once. Multipliers follow DAQP's sign: ``λ > 0`` where a row's upper side is
active, ``λ < 0`` where its lower side is (the Lagrangian ``f + λᵀg``).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Protocol

import numpy as np

from vitruvian._qp import WarmStartedQP

try:
    import quadprog
except ImportError:  # pragma: no cover - quadprog is a core dependency
    quadprog = None

__all__ = ["SQPOutcome", "SQPSettings", "SQPStrategy", "qp_step", "sqp"]


@dataclass
class SQPOutcome:
    """What an SQP run ended with.

    Attributes:
        x: The last iterate.
        lam_g: Multipliers of the general constraints (DAQP's sign, see the module).
        converged: Whether the strategy's convergence test was met.
        iterations: Iterations taken.
        message: ``"converged"``, ``"maximum iterations"`` or why it stopped.
    """

    x: np.ndarray
    lam_g: np.ndarray
    converged: bool
    iterations: int
    message: str


@dataclass(frozen=True)
class SQPSettings:
    """How the shared loop runs (the strategy decides the numbers).

    Attributes:
        max_iterations: Iterations before giving up.
        powell: The relaxation factors θ tried in turn when the QP is infeasible.
        nonmonotone: Merit values the line search compares against (1: monotone).
        second_order_correction: Try a least-norm correction when a full step is rejected.
        damping: Initial Levenberg–Marquardt damping μ added to the Hessian (None: off).
    """

    max_iterations: int = 12
    powell: tuple[float, ...] = (1.0, 0.5, 0.25, 0.1, 0.03, 0.01)
    nonmonotone: int = 1
    second_order_correction: bool = False
    damping: float | None = None


@dataclass
class Iterate:
    """The quantities of one iteration a convergence test looks at."""

    f: float
    step: float                 # max |d|
    violation: float            # max constraint violation at x
    predicted: float            # the QP model's predicted decrease −(∇fᵀd + ½ dᵀGd)
    damping: float              # μ (0 when damping is off)
    accepted_full: int          # consecutive full steps accepted before this iteration


class SQPStrategy(Protocol):
    """The problem-specific parts of an SQP."""

    n: int
    lbg: np.ndarray
    ubg: np.ndarray
    #: (m,) bool, rows kept as equalities in the QP (the others are ranges)
    equality: np.ndarray

    def derivatives(self, x: np.ndarray, p: np.ndarray, lam: np.ndarray
                    ) -> tuple[float, np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """f, ∇f (n,), g (m,), ∂g/∂x (m, n), Hessian of f + λᵀg (n, n)."""
        ...

    def evaluate(self, x: np.ndarray, p: np.ndarray) -> tuple[float, np.ndarray]:
        """f and g at ``x`` (for the line search)."""
        ...

    def convexify(self, H: np.ndarray, J: np.ndarray) -> tuple[np.ndarray | None, float]:
        """A positive-definite QP Hessian and the weight ρ of a ``ρ J_eqᵀJ_eq`` term in it
        (0 if none), or (None, 0) if none was found."""
        ...

    def converged_before_step(self, it: Iterate) -> bool:
        """Convergence test on the QP step (before the line search)."""
        ...

    def converged_after_step(self, it: Iterate, full_step: bool, violation_after: float
                             ) -> bool:
        """Convergence test after the line search accepted a step."""
        ...


def _relaxed(lower: np.ndarray, upper: np.ndarray, theta: float
             ) -> tuple[np.ndarray, np.ndarray]:
    """Powell's relaxation: the violated sides of ``lower ≤ J d ≤ upper`` are asked to be
    corrected only by the fraction θ."""
    return (np.where(lower > 0, theta * lower, lower),
            np.where(upper < 0, theta * upper, upper))


@dataclass(frozen=True)
class _RowLayout:
    """Where the equality rows are (computed once per solve, not per iteration)."""

    eq: np.ndarray
    rest: np.ndarray
    #: The equality rows come first, so ``J`` is already in the QP's row order (no copy).
    ordered: bool

    @classmethod
    def of(cls, equality: np.ndarray) -> _RowLayout:
        equality = np.asarray(equality, dtype=bool)
        eq, rest = np.flatnonzero(equality), np.flatnonzero(~equality)
        return cls(eq, rest, bool(np.all(equality[:eq.size])))


def qp_step(qp: WarmStartedQP | None, G: np.ndarray, grad: np.ndarray, J: np.ndarray,
            g: np.ndarray, lbg: np.ndarray, ubg: np.ndarray, equality: np.ndarray,
            d_lo: np.ndarray, d_up: np.ndarray, rho: float, powell: tuple[float, ...],
            layout: _RowLayout | None = None) -> tuple[np.ndarray, np.ndarray] | str:
    """The SQP step: minimise ½dᵀGd + ∇fᵀd subject to the linearised constraints
    (equality rows ``J d = −θ (g − lbg)``, the others ``lbg − g ≤ J d ≤ ubg − g`` relaxed) and
    ``d_lo ≤ d ≤ d_up``.

    Args:
        qp: The warm-started DAQP solver for this problem's row layout (equality rows first,
            then the others), or None for the quadprog fallback.
        rho: The weight of a ``ρ J_eqᵀJ_eq`` term in G (its multiplier share is removed).
        layout: ``_RowLayout.of(equality)``, when the caller keeps it across iterations.

    Returns:
        (d, λ) with DAQP's multiplier sign, or the reason the QP had no solution.
    """
    rows = _RowLayout.of(equality) if layout is None else layout
    eq, rest = rows.eq, rows.rest
    failure = "infeasible"
    if rows.ordered:
        J_qp, lbg_qp, ubg_qp, g_qp = J, lbg, ubg, g
    else:
        order = np.concatenate([eq, rest])
        J_qp, lbg_qp, ubg_qp, g_qp = J[order], lbg[order], ubg[order], g[order]
    k = eq.size
    residual = g_qp[:k] - lbg_qp[:k]
    lower_all, upper_all = lbg_qp - g_qp, ubg_qp - g_qp
    for theta in powell:
        target = -theta * residual
        lower, upper = _relaxed(lower_all[k:], upper_all[k:], theta)
        if qp is not None:
            solution = qp.solve(G, grad, J_qp, np.concatenate([target, lower]),
                                np.concatenate([target, upper]), d_lo, d_up)
            if solution is None:
                continue
            d, mult = solution
            lam = np.empty(lbg.size)
            lam[eq] = mult[:k] - rho * theta * residual
            lam[rest] = mult[k:]
            return d, lam
        result = _quadprog_step(G, grad, J_qp[:k], J_qp[k:], target, lower, upper, d_lo,
                                d_up)
        if isinstance(result, str):
            failure = result
            continue
        d, mult_eq, mult_rest = result
        lam = np.empty(lbg.size)
        lam[eq] = mult_eq - rho * theta * residual
        lam[rest] = mult_rest
        return d, lam
    return failure


def _quadprog_step(G: np.ndarray, grad: np.ndarray, J_eq: np.ndarray, J_rest: np.ndarray,
                   target: np.ndarray, lower: np.ndarray, upper: np.ndarray,
                   d_lo: np.ndarray, d_up: np.ndarray
                   ) -> tuple[np.ndarray, np.ndarray, np.ndarray] | str:
    """The same QP by quadprog (Goldfarb & Idnani 1983, Math Program 27:1–33):
    min ½dᵀGd − aᵀd s.t. Cᵀd ≥ b, the first ``meq`` rows equalities."""
    if quadprog is None:  # pragma: no cover
        return "neither daqp nor quadprog is installed"
    n = G.shape[0]
    lo = np.flatnonzero(np.isfinite(lower))
    up = np.flatnonzero(np.isfinite(upper))
    C = np.hstack([J_eq.T, J_rest[lo].T, -J_rest[up].T, np.eye(n), -np.eye(n)])
    b = np.concatenate([target, lower[lo], -upper[up], d_lo, -d_up])
    try:
        d, _, _, _, multipliers, _ = quadprog.solve_qp(G, -grad, C, b, J_eq.shape[0])
    except ValueError as err:
        return str(err)
    meq = J_eq.shape[0]
    mult_rest = np.zeros(J_rest.shape[0])
    mult_rest[lo] -= multipliers[meq:meq + lo.size]
    mult_rest[up] += multipliers[meq + lo.size:meq + lo.size + up.size]
    # quadprog's equality multipliers have the opposite sign of DAQP's
    return d, -multipliers[:meq], mult_rest


def _violation(g: np.ndarray, lbg: np.ndarray, ubg: np.ndarray) -> np.ndarray:
    return np.maximum(np.maximum(lbg - g, g - ubg), 0.0)


def _largest(v: np.ndarray) -> float:
    """max(v), 0 for an empty v (the ndarray method: no numpy wrapper in the hot loop)."""
    return float(v.max()) if v.size else 0.0


def _second_order_correction(strategy: SQPStrategy, x: np.ndarray, d: np.ndarray,
                             g: np.ndarray, J: np.ndarray, g_trial: np.ndarray,
                             lam: np.ndarray, p: np.ndarray, lbx: np.ndarray,
                             ubx: np.ndarray) -> tuple[np.ndarray, float, np.ndarray] | None:
    """Bring the active and the newly violated constraints back to what the QP predicted
    (least-norm correction with the same Jacobian; Nocedal & Wright 2006, §18.3)."""
    lbg, ubg = strategy.lbg, strategy.ubg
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
    f_c, g_c = strategy.evaluate(x_c, p)
    return x_c, f_c, g_c


def sqp(strategy: SQPStrategy, x0: np.ndarray, p: np.ndarray, lbx: np.ndarray,
        ubx: np.ndarray, *, lam0: np.ndarray | None = None, qp: WarmStartedQP | None = None,
        settings: SQPSettings = SQPSettings()) -> SQPOutcome:
    """Run the SQP of ``strategy`` from ``x0`` with parameters ``p`` and bounds [lbx, ubx].

    Args:
        qp: A warm-started DAQP solver whose rows are the strategy's equality rows followed
            by the others (kept by the caller to warm-start the next solve); None uses
            quadprog.
        lam0: Starting multipliers (DAQP's sign); zeros when missing or of another size.
    """
    lbg, ubg = strategy.lbg, strategy.ubg
    layout = _RowLayout.of(strategy.equality)
    x = np.clip(np.asarray(x0, dtype=float), lbx, ubx)
    lam = np.zeros(lbg.size) if lam0 is None or len(lam0) != lbg.size \
        else np.array(lam0, dtype=float)
    nu = 1.0
    damping = settings.damping
    accepted_full = 0
    history: list[float] = []
    for iteration in range(1, settings.max_iterations + 1):
        f, grad, g, J, H = strategy.derivatives(x, p, lam)
        G, rho = strategy.convexify(H, J)
        if G is None:
            return SQPOutcome(x, lam, False, iteration, "Hessian regularisation failed")
        if damping is not None:
            G = G + damping * np.eye(strategy.n)
        solution = qp_step(qp, G, grad, J, g, lbg, ubg, strategy.equality, lbx - x, ubx - x,
                           rho, settings.powell, layout)
        if isinstance(solution, str):
            return SQPOutcome(x, lam, False, iteration, f"QP subproblem infeasible "
                              f"({solution})" if solution != "infeasible"
                              else "QP subproblem infeasible")
        d, lam_new = solution
        violation = _violation(g, lbg, ubg)
        it = Iterate(f=f, step=_largest(np.abs(d)), violation=_largest(violation),
                     predicted=-(float(grad @ d) + 0.5 * float(d @ G @ d)),
                     damping=0.0 if damping is None else damping, accepted_full=accepted_full)
        if strategy.converged_before_step(it):
            return SQPOutcome(x, lam_new, True, iteration, "converged")
        # the penalty stays above the multipliers; it may fall again after a spurious spike
        nu = max(0.5 * nu, 1.1 * _largest(np.abs(lam_new)), 1e-3)
        total_violation = float(violation.sum())
        phi0 = f + nu * total_violation
        history.append(phi0)
        reference = max(history[-settings.nonmonotone:])
        slope = float(grad @ d) - nu * total_violation
        t = 1.0
        while True:
            x_trial = np.clip(x + t * d, lbx, ubx)
            f_t, g_t = strategy.evaluate(x_trial, p)
            phi = f_t + nu * float(_violation(g_t, lbg, ubg).sum())
            if phi <= reference + 1e-4 * t * min(slope, 0.0) or t < 1e-3:
                break
            if t == 1.0 and settings.second_order_correction:
                corrected = _second_order_correction(strategy, x, d, g, J, g_t, lam_new, p,
                                                     lbx, ubx)
                if corrected is not None:
                    x_c, f_c, g_c = corrected
                    if f_c + nu * float(_violation(g_c, lbg, ubg).sum()) <= \
                            reference + 1e-4 * min(slope, 0.0):
                        x_trial, f_t, g_t = x_c, f_c, g_c
                        break
            t *= 0.5
        if t == 1.0:
            accepted_full += 1
            if damping is not None:
                damping = max(damping / 3.0, 1e-8)
        else:
            accepted_full = 0
            if damping is not None:
                damping = min(damping * 4.0 / t, 1e6)
        x = x_trial
        lam = lam + t * (lam_new - lam)
        if strategy.converged_after_step(it, t == 1.0, _largest(_violation(g_t, lbg, ubg))):
            return SQPOutcome(x, lam, True, iteration, "converged")
    return SQPOutcome(x, lam, False, settings.max_iterations, "maximum iterations")

