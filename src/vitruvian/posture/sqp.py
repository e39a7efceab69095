"""The posture strategy of the shared SQP (:mod:`vitruvian._sqp`) for advanced IK.

Each iteration makes one call to a compiled function that returns f, ∇f, g, ∂g/∂x and the
exact Hessian of the Lagrangian; the Hessian is made positive definite first by adding
``ρ J_eqᵀJ_eq`` (an augmented-Lagrangian term that leaves the step unchanged on the
equality-feasible set) and, as the last resort, by the smallest diagonal shift that lets a
Cholesky factorisation succeed; the shared loop solves the QP subproblem (DAQP, warm-started
from the last active set; ``quadprog`` when DAQP is missing) and line-searches the l1 merit.
Warm-started from the previous posture and multipliers it typically converges in 2–5
iterations. Anything it cannot solve (an infeasible QP, a target out of reach) is reported so
that the caller falls back to IPOPT.
"""

from __future__ import annotations

import casadi
import numpy as np

from vitruvian import _backend as B
from vitruvian._codegen import native_function
from vitruvian._qp import WarmStartedQP
from vitruvian._sqp import Iterate, SQPOutcome, SQPSettings, sqp

__all__ = ["DenseSQP", "SQPOutcome"]


class DenseSQP:
    """SQP over the NLP ``{x, p, f, g}`` with bounds ``lbg ≤ g ≤ ubg``, ``lbx ≤ x ≤ ubx``."""

    def __init__(self, nlp: dict, lbg: np.ndarray, ubg: np.ndarray, *, compile: bool = True,
                 name: str = "vt_sqp") -> None:
        with B.SYMBOLIC_LOCK:
            self._setup(nlp, lbg, ubg, compile, name)

    def _setup(self, nlp: dict, lbg: np.ndarray, ubg: np.ndarray, compile: bool,
               name: str) -> None:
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
        self.equality = self.lbg == self.ubg
        self._rho = 0.0          # the last regularisation that worked (tried first)
        # Warm-started QPs: the equality rows first, then the inequalities
        self._qp = WarmStartedQP(self.n, np.arange(self.lbg.size) < self.eq.size) \
            if WarmStartedQP.available else None
        self._step_tolerance = 1e-9
        self._constraint_tolerance = 1e-9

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

    # ------------------------------------------------------------ the strategy
    def derivatives(self, x: np.ndarray, p: np.ndarray, lam: np.ndarray
                    ) -> tuple[float, np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        # the compiled Hessian is that of f − μᵀg (μ = −λ)
        f, grad, g, J, H = self._eval(x, p, -lam)
        ng = self.lbg.size
        J = J.reshape(ng, self.n) if ng else np.zeros((0, self.n))
        return float(f[0, 0]), grad.ravel().copy(), g.ravel().copy(), J, 0.5 * (H + H.T)

    def evaluate(self, x: np.ndarray, p: np.ndarray) -> tuple[float, np.ndarray]:
        f, g = self._fg(x, p)
        return float(f[0, 0]), g.ravel()

    def convexify(self, H: np.ndarray, J: np.ndarray) -> tuple[np.ndarray | None, float]:
        return self._convexify(H, J[self.eq])

    def converged_before_step(self, it: Iterate) -> bool:
        return it.step <= self._step_tolerance and it.violation <= self._constraint_tolerance

    def converged_after_step(self, it: Iterate, full_step: bool, violation_after: float
                             ) -> bool:
        # Quadratic convergence: a full step this small leaves an error of its square.
        return full_step and it.step <= 1e-6 and violation_after <= self._constraint_tolerance

    def solve(self, x0: np.ndarray, p: np.ndarray, lbx: np.ndarray, ubx: np.ndarray, *,
              lam0: np.ndarray | None = None, max_iterations: int = 12,
              step_tolerance: float = 1e-9, constraint_tolerance: float = 1e-9,
              use_quadprog: bool = False) -> SQPOutcome:
        """Solve from ``x0``. Multipliers in and out use the sign of ``L = f − λᵀg``.

        Args:
            use_quadprog: Solve the QP subproblems with quadprog (the fallback used when DAQP
                is missing) instead of the warm-started DAQP.
        """
        self._step_tolerance = step_tolerance
        self._constraint_tolerance = constraint_tolerance
        outcome = sqp(self, x0, p, lbx, ubx,
                      lam0=None if lam0 is None else -np.asarray(lam0, dtype=float),
                      qp=None if use_quadprog else self._qp,
                      settings=SQPSettings(max_iterations=max_iterations))
        outcome.lam_g = -outcome.lam_g
        return outcome
