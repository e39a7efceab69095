"""A small dense SQP for advanced IK: compiled CasADi derivatives + a dual active-set QP.

Each iteration makes one call to a compiled function that returns f, ∇f, g, ∂g/∂x and the
exact Hessian of the Lagrangian; the Hessian is made positive definite by the smallest
diagonal shift that lets a Cholesky factorisation succeed; the QP subproblem (equalities,
inequalities and bounds) is solved by DAQP (dual active set, warm-started from the last active
set; ``quadprog`` when DAQP is missing); an l1 merit
line search globalises the steps. Warm-started from the previous posture and multipliers it
typically converges in 2–5 iterations. Anything it cannot solve (an infeasible QP, a target
out of reach) is reported so that the caller falls back to IPOPT.
"""

from __future__ import annotations

from dataclasses import dataclass

import casadi
import numpy as np

from vitruvian._codegen import native_function

try:
    import quadprog
except ImportError:  # pragma: no cover - quadprog is a core dependency
    quadprog = None

from vitruvian._qp import WarmStartedQP


@dataclass
class SQPOutcome:
    x: np.ndarray
    lam_g: np.ndarray
    converged: bool
    iterations: int
    message: str


class DenseSQP:
    """SQP over the NLP ``{x, p, f, g}`` with bounds ``lbg ≤ g ≤ ubg``, ``lbx ≤ x ≤ ubx``."""

    def __init__(self, nlp: dict, lbg: np.ndarray, ubg: np.ndarray, *, compile: bool = True,
                 name: str = "vt_sqp") -> None:
        if quadprog is None:  # pragma: no cover
            raise RuntimeError("quadprog is not installed")
        x, p, f, g = nlp["x"], nlp["p"], nlp["f"], nlp["g"]
        ng = int(g.numel())
        lbg, ubg = np.asarray(lbg, float), np.asarray(ubg, float)
        lam = casadi.SX.sym("lam", ng)
        # Curvature of the objective and of the equality constraints (reach, orientation);
        # the many clearance inequalities enter through their gradients only, which keeps the
        # Hessian small to evaluate and to compile (superlinear convergence is kept while they
        # are inactive, the usual case).
        equality = [i for i in range(ng) if lbg[i] == ubg[i]]
        lagrangian = f
        for i in equality:
            lagrangian = lagrangian - lam[i] * g[i]
        hessian = casadi.hessian(lagrangian, x)[0]
        jac = casadi.jacobian(g, x) if ng else casadi.SX(0, x.numel())
        evaluate = casadi.Function(f"{name}_eval", [x, p, lam],
                                   [f, casadi.gradient(f, x), g, jac, hessian])
        merit = casadi.Function(f"{name}_fg", [x, p], [f, g])
        size = evaluate.n_instructions()
        level = "-O2" if size < 20_000 else ("-O1" if size < 80_000 else "-O0")
        self._eval = native_function(evaluate, enabled=compile, optimisation=level)
        self._fg = native_function(merit, enabled=compile, optimisation=level)
        self.compiled = self._eval.native
        self.n = int(x.numel())
        self.lbg, self.ubg = lbg, ubg
        self.eq = np.flatnonzero(self.lbg == self.ubg)
        self.lo = np.flatnonzero((self.lbg != self.ubg) & np.isfinite(self.lbg))
        self.up = np.flatnonzero((self.lbg != self.ubg) & np.isfinite(self.ubg))
        # QP constraint matrix [J_eqᵀ, J_loᵀ, −J_upᵀ, I, −I]: the bound columns never change
        rows = self.eq.size + self.lo.size + self.up.size
        self._C = np.zeros((self.n, rows + 2 * self.n))
        self._C[:, rows:rows + self.n] = np.eye(self.n)
        self._C[:, rows + self.n:] = -np.eye(self.n)
        self._rows = rows
        self._rho = 0.0          # the last regularisation that worked (tried first)
        # Warm-started QPs: the equality rows first, then the inequalities
        self._ineq = np.flatnonzero(self.lbg != self.ubg)
        self._qp = WarmStartedQP(self.n, np.arange(self.eq.size + self._ineq.size)
                                 < self.eq.size) if WarmStartedQP.available else None

    def _convexify(self, H: np.ndarray, J_eq: np.ndarray) -> tuple[np.ndarray | None, float]:
        """A positive-definite matrix with the same QP solution where possible.

        First H + ρ J_eqᵀ J_eq (unchanged on the equality-feasible set, so the step is the
        exact-Hessian SQP step whenever the reduced Hessian is positive definite), then a
        diagonal shift as the last resort.
        """
        JtJ = J_eq.T @ J_eq if J_eq.size else None
        if self._rho > 0.0 and JtJ is not None:
            try:
                G = H + self._rho * JtJ
                np.linalg.cholesky(G)
                return G, self._rho
            except np.linalg.LinAlgError:
                pass
        try:
            np.linalg.cholesky(H)
            self._rho = 0.0
            return H, 0.0
        except np.linalg.LinAlgError:
            pass
        scale = max(1.0, float(np.max(np.abs(np.diag(H)))))
        if JtJ is not None:
            rho = scale / max(float(np.max(np.diag(JtJ))), 1e-12) * 1e-3
            for _ in range(4):   # beyond this Cholesky "succeeds" only by round-off
                G = H + rho * JtJ
                try:
                    np.linalg.cholesky(G)
                    self._rho = rho
                    return G, rho
                except np.linalg.LinAlgError:
                    rho *= 10.0
        lowest = float(np.linalg.eigvalsh(H)[0])
        shift = -lowest + 1e-6 * scale
        return H + shift * np.eye(H.shape[0]), 0.0

    def reset(self) -> None:
        """Forget the remembered regularisation and active set."""
        self._rho = 0.0
        if self._qp is not None:
            self._qp.reset()

    def _violation(self, g: np.ndarray) -> np.ndarray:
        return np.maximum(np.maximum(self.lbg - g, g - self.ubg), 0.0)

    def solve(self, x0: np.ndarray, p: np.ndarray, lbx: np.ndarray, ubx: np.ndarray, *,
              lam0: np.ndarray | None = None, max_iterations: int = 12,
              step_tolerance: float = 1e-9, constraint_tolerance: float = 1e-9) -> SQPOutcome:
        x = np.clip(np.asarray(x0, dtype=float), lbx, ubx)
        ng = self.lbg.size
        lam = np.zeros(ng) if lam0 is None or len(lam0) != ng else np.array(lam0, dtype=float)
        nu = 1.0
        eq = self.eq
        for iteration in range(1, max_iterations + 1):
            f, grad, g, J, H = self._eval(x, p, lam)
            f = float(f[0, 0])
            grad, g = grad.ravel().copy(), g.ravel().copy()
            J = J.reshape(ng, self.n) if ng else np.zeros((0, self.n))
            G, rho = self._convexify(0.5 * (H + H.T), J[eq])
            if G is None:
                return SQPOutcome(x, lam, False, iteration, "Hessian regularisation failed")
            if self._qp is not None:
                solution = self._qp_daqp(G, grad, J, g, x, lbx, ubx, rho)
                if solution is None:
                    return SQPOutcome(x, lam, False, iteration, "QP subproblem infeasible")
                d, lam_new = solution
            else:
                solution = self._qp_quadprog(G, grad, J, g, x, lbx, ubx, rho)
                if isinstance(solution, str):
                    return SQPOutcome(x, lam, False, iteration, f"QP subproblem: {solution}")
                d, lam_new = solution
            violation = self._violation(g)
            step = float(np.max(np.abs(d), initial=0.0))
            if step <= step_tolerance and np.max(violation, initial=0.0) <= constraint_tolerance:
                return SQPOutcome(x, lam_new, True, iteration, "converged")
            # l1 merit line search
            # penalty above the multipliers; allowed to fall again after a spurious spike
            nu = max(0.5 * nu, 1.1 * float(np.max(np.abs(lam_new), initial=0.0)), 1e-3)
            phi0 = f + nu * float(np.sum(violation))
            slope = float(grad @ d) - nu * float(np.sum(violation))
            t = 1.0
            while True:
                x_trial = np.clip(x + t * d, lbx, ubx)
                f_t, g_t = self._fg(x_trial, p)
                violation_t = self._violation(g_t.ravel())
                phi = float(f_t[0, 0]) + nu * float(np.sum(violation_t))
                if phi <= phi0 + 1e-4 * t * min(slope, 0.0) or t < 1e-3:
                    break
                t *= 0.5
            x = x_trial
            lam = lam + t * (lam_new - lam)
            # Quadratic convergence: a full step this small leaves an error of its square.
            if t == 1.0 and step <= 1e-6 and np.max(violation_t, initial=0.0) <= \
                    constraint_tolerance:
                return SQPOutcome(x, lam, True, iteration, "converged")
        return SQPOutcome(x, lam, False, max_iterations, "maximum iterations")

    def _qp_daqp(self, G, grad, J, g, x, lbx, ubx, rho):
        """The QP step by the warm-started dual active-set solver; returns (d, λ) with the
        sign convention of the quadprog path, or None."""
        eq, ineq = self.eq, self._ineq
        A = np.vstack([J[eq], J[ineq]])
        for theta in (1.0, 0.5, 0.25, 0.1, 0.03, 0.01):   # Powell relaxation, as quadprog's
            lower_g = self.lbg[ineq] - g[ineq]
            upper_g = self.ubg[ineq] - g[ineq]
            lower_g = np.where(lower_g > 0, theta * lower_g, lower_g)
            upper_g = np.where(upper_g < 0, theta * upper_g, upper_g)
            solution = self._qp.solve(G, grad, A, np.concatenate([-theta * g[eq], lower_g]),
                                      np.concatenate([-theta * g[eq], upper_g]),
                                      lbx - x, ubx - x)
            if solution is not None:
                break
        else:
            return None
        d, mult = solution
        lam_new = np.zeros(self.lbg.size)
        # the ρ J_eqᵀJ_eq term adds ρ·J_eq d = −ρ·θ·g_eq to the equality multipliers
        lam_new[eq] = -mult[:eq.size] + rho * theta * g[eq]
        lam_new[ineq] = -mult[eq.size:]
        return d, lam_new

    def _qp_quadprog(self, G, grad, J, g, x, lbx, ubx, rho):
        eq, lo, up = self.eq, self.lo, self.up
        meq = eq.size
        # quadprog: min ½ dᵀG d − aᵀd  s.t.  Cᵀd ≥ b, the first meq rows as equalities
        C = self._C
        if lo.size or up.size:
            C[:, :self._rows] = np.hstack([J[eq].T, J[lo].T, -J[up].T])
        else:
            C[:, :meq] = J.T
        b_lo, b_up = self.lbg[lo] - g[lo], g[up] - self.ubg[up]
        # Far from the targets the linearised constraints may be inconsistent with the
        # bounds: relax them (Powell) by theta until the QP has a solution.
        failure = ""
        for theta in (1.0, 0.5, 0.25, 0.1, 0.03, 0.01):
            b = np.concatenate([-theta * g[eq], np.where(b_lo > 0, theta * b_lo, b_lo),
                                np.where(b_up > 0, theta * b_up, b_up), lbx - x, x - ubx])
            try:
                d, _, _, _, multipliers, _ = quadprog.solve_qp(G, -grad, C, b, meq)
                break
            except ValueError as err:
                failure = str(err)
        else:
            return failure
        lam_new = np.zeros(self.lbg.size)
        # the ρ J_eqᵀJ_eq term adds ρ·J_eq d = −ρ·θ·g_eq to the equality multipliers
        lam_new[eq] = multipliers[:meq] + rho * theta * g[eq]
        lam_new[lo] += multipliers[meq:meq + lo.size]
        lam_new[up] -= multipliers[meq + lo.size:meq + lo.size + up.size]
        return d, lam_new
