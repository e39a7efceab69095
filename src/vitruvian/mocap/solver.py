r"""Per-frame marker inverse kinematics: bounded weighted least squares, compiled derivatives.

For each frame the coordinates ``q`` minimise

.. math::

   f(q) = \sum_i w_i \,\lVert p_i(q) - \hat p_i \rVert^2
          + \sum_j c_j \,(s_j(q) - \hat s_j)^2
   \quad\text{subject to}\quad l \le q \le u,

where ``p_i(q)`` are the model's markers, ``\hat p_i`` the measured ones (a marker missing in
the frame is dropped from the sum, as OpenSim's IK does), ``s_j(q)`` the coordinate-task
quantities (``q`` itself unless told otherwise) and ``\hat s_j`` their targets.

The solver is Newton's method with Levenberg–Marquardt damping (Levenberg 1944; Marquardt
1963) on the exact Hessian of ``f`` (or its Gauss–Newton part ``2 JᵀWJ``), made bounded by the
projected-Newton active set of Bertsekas (1982): coordinates at a bound whose gradient pushes
outward are held, the others take the damped step, and the new point is projected back onto
the box. One C-compiled CasADi function returns f, ∇f, ∇²f and the markers, so an iteration is
one call plus a Cholesky solve. Each frame starts from the extrapolation of the previous two
solutions (or the previous one, whichever fits better), a few Newton steps from the optimum.
Convergence is declared on the coordinates (the distance still to go below ``tolerance`` [rad
or m]), not on the objective, so that the angles themselves are settled.

Equality constraints c(q) = 0 (closed loops such as a model's acromioclavicular point
constraint) are enforced by Newton–KKT (SQP) steps on the exact Hessian of the Lagrangian,
convexified by the same damping, limited to 0.5 rad (or m) per coordinate and backtracked on the
l1 merit function of Han (1977); or, with a finite weight, added to the objective.

References:
    Levenberg K (1944) A method for the solution of certain non-linear problems in least
    squares. Q Appl Math 2:164–168.
    Marquardt DW (1963) An algorithm for least-squares estimation of nonlinear parameters.
    J Soc Ind Appl Math 11:431–441.
    Bertsekas DP (1982) Projected Newton methods for optimization problems with simple
    constraints. SIAM J Control Optim 20:221–246.
    Han SP (1977) A globally convergent method for nonlinear programming. J Optim Theory Appl
    22:297–309.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any, Literal

import casadi
import numpy as np
from scipy.linalg.lapack import dposv as _dposv

from vitruvian._codegen import native_function
from vitruvian.errors import ProblemError
from vitruvian.status import Status


@dataclass(frozen=True)
class FrameSolution:
    """One frame's IK solution.

    Attributes:
        q: Coordinates, shape (n,) [rad or m].
        marker_errors: Distance of each model marker from its measured position, shape (m,)
            [m]; NaN where the marker is missing in the frame.
        rms: Root mean square of the observed markers' errors [m].
        max: Largest observed marker error [m].
        objective: The weighted objective f(q) [m² weighted].
        iterations: Levenberg–Marquardt iterations taken.
        status: How the solve ended.
    """

    q: np.ndarray
    marker_errors: np.ndarray
    rms: float
    max: float
    objective: float
    iterations: int
    status: Status

    @property
    def converged(self) -> bool:
        return self.status is Status.CONVERGED


@dataclass(frozen=True)
class TrialSolution:
    """A whole trial's IK solution, one row per frame.

    Attributes:
        q: Coordinates, shape (n_frames, n) [rad or m].
        errors: Marker errors, shape (n_frames, m) [m]; NaN where a marker is missing.
        rms: Per-frame RMS of the observed marker errors, shape (n_frames,) [m].
        max: Per-frame largest marker error, shape (n_frames,) [m].
        objective: Per-frame objective, shape (n_frames,).
        iterations: Per-frame iteration counts, shape (n_frames,).
        status: Per-frame outcome.
        wall_time: Per-frame solve time, shape (n_frames,) [s].
    """

    q: np.ndarray
    errors: np.ndarray
    rms: np.ndarray
    max: np.ndarray
    objective: np.ndarray
    iterations: np.ndarray
    status: tuple[Status, ...]
    wall_time: np.ndarray

    @property
    def converged(self) -> np.ndarray:
        """(n_frames,) bool: frames that converged (frames without markers count as not)."""
        return np.array([s is Status.CONVERGED for s in self.status], dtype=bool)


class MarkerIK:
    """A marker IK problem, compiled once and solved frame after frame.

    Args:
        q: The coordinates, a CasADi SX column of n symbols.
        markers: The model markers' positions as functions of ``q``, an SX of 3·m entries
            ordered (x₀, y₀, z₀, x₁, …) [m].
        lower: Lower bounds of ``q``, shape (n,) [rad or m]; ``-inf`` for none.
        upper: Upper bounds of ``q``, shape (n,); ``+inf`` for none.
        coordinate_targets: The quantities that coordinate tasks act on, an SX of k entries
            (functions of ``q``); default ``q`` itself (k = n).
        name: Name of the compiled functions (the compile cache is keyed by their code).
        hessian: ``"exact"`` (Newton, the default) or ``"gauss_newton"`` (2 JᵀWJ only).
        constraints: Equality constraints c(q) = 0 (e.g. a closed loop), an SX of e entries.
        constraint_weight: ``inf`` enforces the constraints (Newton–KKT steps); a finite
            weight adds ``constraint_weight·‖c‖²`` to the objective instead.
        compile: False evaluates through CasADi's virtual machine (same results, slower).

    Raises:
        ProblemError: inconsistent sizes or bounds.

    Example:
        >>> import casadi, numpy as np
        >>> q = casadi.SX.sym("q", 1)
        >>> ik = MarkerIK(q, casadi.vertcat(casadi.cos(q), casadi.sin(q), 0), [-3.0], [3.0],
        ...               compile=False)
        >>> sol = ik.solve_frame(np.array([[0.0, 2.0, 0.0]]), np.ones(1), np.zeros(1))
        >>> round(float(sol.q[0]), 6), round(sol.rms, 6)
        (1.570796, 1.0)
    """

    def __init__(self, q: casadi.SX, markers: casadi.SX, lower: np.ndarray | list[float],
                 upper: np.ndarray | list[float], *,
                 coordinate_targets: casadi.SX | None = None, name: str = "marker_ik",
                 hessian: Literal["exact", "gauss_newton"] = "exact",
                 constraints: casadi.SX | None = None, constraint_weight: float = math.inf,
                 compile: bool = True) -> None:
        q = casadi.SX(q)
        markers = casadi.vec(casadi.SX(markers))
        self.n = int(q.numel())
        if markers.numel() % 3:
            raise ProblemError(f"markers has {markers.numel()} entries; expected 3 per marker "
                               "(x, y, z of each, in order).")
        self.m = int(markers.numel()) // 3
        self.lower = np.asarray(lower, dtype=float).reshape(-1).copy()
        self.upper = np.asarray(upper, dtype=float).reshape(-1).copy()
        for label, bound in (("lower", self.lower), ("upper", self.upper)):
            if bound.shape != (self.n,):
                raise ProblemError(f"{label} bounds have shape {bound.shape}; expected "
                                   f"({self.n},), one per coordinate.")
        bad = np.flatnonzero(~(self.lower <= self.upper))
        if bad.size:
            i = int(bad[0])
            raise ProblemError(f"coordinate {i}: lower bound {self.lower[i]} is above the upper "
                               f"bound {self.upper[i]}.")
        targets = q if coordinate_targets is None else casadi.vec(casadi.SX(coordinate_targets))
        self.k = int(targets.numel())
        if hessian not in ("exact", "gauss_newton"):
            raise ProblemError(f"hessian={hessian!r}; expected 'exact' or 'gauss_newton'.")
        self.hessian = hessian
        # One compiled function gives everything an iteration needs: f, ∇f, ∇²f (exact, or its
        # Gauss–Newton part), the model markers.
        target = casadi.SX.sym("target", 3 * self.m)
        w3 = casadi.SX.sym("w3", 3 * self.m)
        values = casadi.SX.sym("values", self.k)
        cweights = casadi.SX.sym("cweights", self.k)
        r = markers - target
        e = targets - values
        f = casadi.dot(w3 * r, r) + casadi.dot(cweights * e, e)
        c = casadi.SX(0, 1) if constraints is None else casadi.vec(casadi.SX(constraints))
        if constraints is not None and not constraint_weight > 0:
            raise ProblemError(f"constraint_weight {constraint_weight}; expected > 0 (inf: "
                               "constraints enforced exactly).")
        self.n_constraints = int(c.numel())
        self.hard = self.n_constraints > 0 and math.isinf(constraint_weight)
        if self.n_constraints and not self.hard:
            f = f + constraint_weight * casadi.dot(c, c)          # a weighted goal
        lam = casadi.SX.sym("lam", self.n_constraints if self.hard else 0)
        lagrangian = f + casadi.dot(lam, c) if self.hard else f
        grad = casadi.gradient(f, q)
        if hessian == "exact":
            hess = casadi.hessian(lagrangian, q)[0]
        else:
            J, Jc = casadi.jacobian(markers, q), casadi.jacobian(targets, q)
            hess = 2.0 * (casadi.mtimes(J.T, casadi.diag(w3) @ J)
                          + casadi.mtimes(Jc.T, casadi.diag(cweights) @ Jc))
            if self.n_constraints and not self.hard:
                Jk = casadi.jacobian(c, q)
                hess = hess + 2.0 * constraint_weight * casadi.mtimes(Jk.T, Jk)
        inputs = [q, target, w3, values, cweights]
        outputs = [f, grad, hess, markers]
        if self.hard:
            inputs.append(lam)
            outputs += [c, casadi.jacobian(c, q)]
        function = casadi.Function(f"{name}_{hessian}", inputs, outputs)
        size = function.n_instructions()
        level = "-O2" if size < 15_000 else ("-O1" if size < 150_000 else "-O0")
        self._eval = native_function(function, enabled=compile, optimisation=level)
        self.compiled = self._eval.native
        self._markers = casadi.Function(f"{name}_markers", [q],
                                        [markers, casadi.jacobian(markers, q)])
        self._no_values = np.zeros(self.k)
        self._lam0 = (np.zeros(self.n_constraints),) if self.hard else ()
        self._constraints = casadi.Function(f"{name}_constraints", [q], [c])

    def constraint_values(self, q: np.ndarray) -> np.ndarray:
        """The constraints c(q), shape (e,) (zero when satisfied)."""
        return np.asarray(self._constraints(np.asarray(q, dtype=float)).full()).reshape(-1)

    # ------------------------------------------------------------------ evaluation
    def evaluate(self, q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Model marker positions (m, 3) [m] and their Jacobian (3m, n) at ``q``."""
        p, J = self._markers(np.asarray(q, dtype=float))
        return np.asarray(p.full()).reshape(self.m, 3), np.asarray(J.full())

    def objective(self, q: np.ndarray, measured: np.ndarray, weights: np.ndarray, *,
                  coordinate_values: np.ndarray | None = None,
                  coordinate_weights: np.ndarray | None = None) -> float:
        """The objective f(q) of one frame (missing markers dropped)."""
        data = self._frame_data(measured, weights, coordinate_values, coordinate_weights)
        return float(self._eval(np.asarray(q, dtype=float), *data, *self._lam0)[0][0, 0])

    def gradient(self, q: np.ndarray, measured: np.ndarray, weights: np.ndarray, *,
                 coordinate_values: np.ndarray | None = None,
                 coordinate_weights: np.ndarray | None = None) -> np.ndarray:
        """The exact gradient ∇f(q) of one frame, shape (n,)."""
        data = self._frame_data(measured, weights, coordinate_values, coordinate_weights)
        return self._eval(np.asarray(q, dtype=float), *data, *self._lam0)[1].reshape(-1).copy()

    def _frame_data(self, measured: np.ndarray, weights: np.ndarray,
                    coordinate_values: np.ndarray | None,
                    coordinate_weights: np.ndarray | None
                    ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """(target (3m,), per-coordinate weights w3 (3m,), values (k,), weights (k,)): missing
        markers and NaN coordinate targets get weight 0."""
        measured = np.asarray(measured, dtype=float)
        if measured.shape != (self.m, 3):
            raise ProblemError(f"measured markers have shape {measured.shape}; expected "
                               f"({self.m}, 3) [m].")
        weights = np.asarray(weights, dtype=float).reshape(-1)
        if weights.shape != (self.m,):
            raise ProblemError(f"marker weights have shape {weights.shape}; expected "
                               f"({self.m},).")
        if not np.all(np.isfinite(weights)) or np.any(weights < 0):
            raise ProblemError("marker weights must be finite and non-negative.")
        finite = np.isfinite(measured)
        seen = finite.all(axis=1)
        w3 = np.repeat(np.where(seen, weights, 0.0), 3)
        target = np.where(finite, measured, 0.0).reshape(-1)
        if coordinate_weights is None:
            return target, w3, self._no_values, self._no_values
        cw = np.asarray(coordinate_weights, dtype=float).reshape(-1)
        if cw.shape != (self.k,):
            raise ProblemError(f"coordinate weights have shape {cw.shape}; expected "
                               f"({self.k},).")
        if not np.all(np.isfinite(cw)) or np.any(cw < 0):
            raise ProblemError("coordinate weights must be finite and non-negative.")
        if coordinate_values is None:
            raise ProblemError("coordinate_weights given without coordinate_values.")
        cv = np.asarray(coordinate_values, dtype=float).reshape(-1)
        if cv.shape != (self.k,):
            raise ProblemError(f"coordinate values have shape {cv.shape}; expected "
                               f"({self.k},).")
        known = np.isfinite(cv)
        return target, w3, np.where(known, cv, 0.0), np.where(known, cw, 0.0)

    # ------------------------------------------------------------------ solving
    def solve_frame(self, measured: np.ndarray, weights: np.ndarray, q0: np.ndarray, *,
                    coordinate_values: np.ndarray | None = None,
                    coordinate_weights: np.ndarray | None = None,
                    tolerance: float = 1e-8, max_iterations: int = 100,
                    fallback: np.ndarray | None = None) -> FrameSolution:
        """Solve one frame.

        Args:
            measured: Measured marker positions, shape (m, 3) [m]; rows with NaN are missing.
            weights: Marker weights, shape (m,), ≥ 0.
            q0: Starting coordinates, shape (n,) (projected into the bounds).
            coordinate_values: Coordinate-task targets, shape (k,); NaN drops a task.
            coordinate_weights: Coordinate-task weights, shape (k,).
            tolerance: Converged when the coordinates are within this of the optimum [rad or
                m]: a full (undamped) step moved none of them more than this, or the
                contraction of the last two steps bounds the distance still to go below it.
            max_iterations: Iteration limit.
            fallback: A second starting point, shape (n,): the solve starts from whichever of
                ``q0`` and ``fallback`` has the lower objective.

        Returns:
            The frame's solution (a frame that did not converge keeps its last iterate; see
            ``status``).
        """
        data = self._frame_data(measured, weights, coordinate_values, coordinate_weights)
        q = np.asarray(q0, dtype=float).reshape(-1)
        if q.shape != (self.n,):
            raise ProblemError(f"q0 has shape {q.shape}; expected ({self.n},).")
        q = np.clip(q, self.lower, self.upper)
        if not np.any(data[1] > 0) and not np.any(data[3] > 0):
            p = self._eval(q, *data, *self._lam0)[3].reshape(-1)
            return FrameSolution(q, self._errors(p, measured), float("nan"), float("nan"), 0.0,
                                 0, Status.NO_MARKERS)
        first = None
        if fallback is not None:
            other = np.clip(np.asarray(fallback, dtype=float).reshape(-1), self.lower,
                            self.upper)
            here, there = self._point(q, data), self._point(other, data)
            q, first = (other, there) if there[0] < here[0] else (q, here)
        if self.hard:
            q, f, p, iterations, status = self._iterate_constrained(q, data, tolerance,
                                                                    max_iterations)
        else:
            q, f, p, iterations, status = self._iterate(q, data, tolerance, max_iterations,
                                                        first)
        errors = self._errors(p, measured)
        seen = np.isfinite(errors)
        rms = float(np.sqrt(np.mean(errors[seen] ** 2))) if seen.any() else float("nan")
        largest = float(np.max(errors[seen])) if seen.any() else float("nan")
        return FrameSolution(q, errors, rms, largest, f, iterations, status)

    def _errors(self, p: np.ndarray, measured: np.ndarray) -> np.ndarray:
        return np.linalg.norm(p.reshape(self.m, 3) - np.asarray(measured, float), axis=1)

    def _point(self, q: np.ndarray, data: tuple[np.ndarray, ...]
               ) -> tuple[float, np.ndarray, np.ndarray, np.ndarray]:
        out = self._eval(q, *data, *self._lam0)
        return float(out[0][0, 0]), out[1].reshape(-1).copy(), out[2].copy(), \
            out[3].reshape(-1).copy()

    def _iterate(self, q: np.ndarray, data: tuple[np.ndarray, ...], tolerance: float,
                 max_iterations: int,
                 first: tuple[float, np.ndarray, np.ndarray, np.ndarray] | None = None
                 ) -> tuple[np.ndarray, float, np.ndarray, int, Status]:
        lower, upper = self.lower, self.upper
        bounded = bool(np.isfinite(lower).any() or np.isfinite(upper).any())
        f, g, H, p = self._point(q, data) if first is None else first
        mu = 0.0                     # damping, relative to the Hessian's diagonal
        last_step = np.inf
        free = np.ones(self.n, dtype=bool)
        for iteration in range(1, max_iterations + 1):
            # Bertsekas' active set: coordinates at a bound with the gradient pushing outwards.
            if bounded:
                held = ((q <= lower) & (g > 0)) | ((q >= upper) & (g < 0))
                free = ~held
                any_held = bool(held.any())
            else:
                any_held = False
            Hf = H[np.ix_(free, free)] if any_held else H
            gf = g[free] if any_held else g
            if not np.any(gf):
                return q, f, p, iteration - 1, Status.CONVERGED
            scale = np.abs(np.diag(Hf)) + 1e-12
            while True:
                A = Hf + np.diag(mu * scale) if mu > 0 else Hf
                _, d_free, info = _dposv(A, -gf)
                if info != 0:                         # not positive definite: damp more
                    mu = max(mu * 10.0, 1e-8)
                    continue
                if any_held:
                    d = np.zeros(self.n)
                    d[free] = d_free
                else:
                    d = d_free
                q_new = np.clip(q + d, lower, upper) if bounded else q + d
                step = q_new - q
                largest = float(np.max(np.abs(step)))
                f_new, g_new, H_new, p_new = self._point(q_new, data)
                if f_new <= f:
                    break
                if largest < tolerance * 1e-3 or mu > 1e12:
                    # no decrease even along a negligible step: optimal to rounding
                    return q, f, p, iteration, Status.CONVERGED
                mu = max(mu * 10.0, 1e-8)
            undamped = mu < 1e-6
            q, f, g, H, p = q_new, f_new, g_new, H_new, p_new
            # Distance still to go, bounded from the contraction of the last two full steps
            # (ρ/(1 − ρ)·|d| for linear convergence, an overestimate for Newton's quadratic).
            rho = largest / last_step if np.isfinite(last_step) and last_step > 0 else 1.0
            remaining = largest * rho / (1.0 - rho) if rho < 0.5 else np.inf
            if undamped and (largest < tolerance or remaining < tolerance):
                return q, f, p, iteration, Status.CONVERGED
            last_step = largest if undamped else np.inf
            mu = mu * 0.1 if mu > 1e-8 else 0.0
        return q, f, p, max_iterations, Status.MAX_ITERATIONS

    def _iterate_constrained(self, q: np.ndarray, data: tuple[np.ndarray, ...],
                             tolerance: float, max_iterations: int
                             ) -> tuple[np.ndarray, float, np.ndarray, int, Status]:
        """Newton–KKT (SQP) steps on the exact Hessian of the Lagrangian for c(q) = 0, with
        the same bound handling and damping; steps limited to 0.5 (rad or m) per coordinate and
        backtracked on the l1 merit f + ρ‖c‖₁ (Han 1977), or taken in full once they are small
        (the quadratic-convergence region)."""
        lower, upper, n, e = self.lower, self.upper, self.n, self.n_constraints
        lam = np.zeros(e)
        max_step = 0.5                               # [rad or m] per iteration

        def point(x: np.ndarray, multipliers: np.ndarray) -> tuple[Any, ...]:
            out = self._eval(x, *data, multipliers)
            return (float(out[0][0, 0]), out[1].reshape(-1).copy(), out[2].copy(),
                    out[3].reshape(-1).copy(), out[4].reshape(-1).copy(), out[5].copy())

        f, g, H, p, c, A = point(q, lam)
        rho, mu = 1.0, 0.0
        for iteration in range(1, max_iterations + 1):
            gl = g + A.T @ lam
            held = ((q <= lower) & (gl > 0)) | ((q >= upper) & (gl < 0))
            free = ~held
            nf = int(free.sum())
            Hf, Af = H[np.ix_(free, free)], A[:, free]
            scale = np.abs(np.diag(Hf)) + 1e-12
            while True:
                damped = Hf + np.diag(mu * scale)
                if _dposv(damped, np.zeros(nf))[2] != 0:      # convexify: H + μD ≻ 0
                    mu = max(mu * 10.0, 1e-8)
                    continue
                K = np.zeros((nf + e, nf + e))
                K[:nf, :nf] = damped
                K[:nf, nf:] = Af.T
                K[nf:, :nf] = Af
                rhs = -np.concatenate([g[free], c])
                try:
                    sol = np.linalg.solve(K, rhs)
                except np.linalg.LinAlgError:
                    sol = np.linalg.lstsq(K, rhs, rcond=None)[0]
                d = np.zeros(n)
                d[free] = sol[:nf]
                lam_new = sol[nf:]
                size = float(np.max(np.abs(d)))
                if size > max_step:                  # a trust region on the coordinates
                    d *= max_step / size
                rho = max(rho, 1.5 * float(np.max(np.abs(lam_new), initial=0.0)))
                merit = f + rho * float(np.sum(np.abs(c)))
                accepted = False
                alpha = 1.0
                for _ in range(8):                   # backtracking on the l1 merit
                    q_new = np.clip(q + alpha * d, lower, upper)
                    largest = float(np.max(np.abs(q_new - q)))
                    f_new, g_new, H_new, p_new, c_new, A_new = point(q_new, lam_new)
                    merit_new = f_new + rho * float(np.sum(np.abs(c_new)))
                    if merit_new <= merit or largest < 1e-4:
                        accepted = True
                        break
                    alpha *= 0.5
                if accepted:
                    break
                if mu > 1e12:
                    return q, f, p, iteration, Status.MAX_ITERATIONS
                mu = max(mu * 10.0, 1e-8)
            undamped = mu < 1e-6 and alpha == 1.0
            q, f, g, H, p, c, A, lam = q_new, f_new, g_new, H_new, p_new, c_new, A_new, lam_new
            if undamped and largest < tolerance and float(np.max(np.abs(c))) < 1e-9:
                return q, f, p, iteration, Status.CONVERGED
            mu = mu * 0.1 if mu > 1e-8 else 0.0
        return q, f, p, max_iterations, Status.MAX_ITERATIONS

    def solve_trial(self, measured: np.ndarray, weights: np.ndarray, q0: np.ndarray, *,
                    coordinate_values: np.ndarray | None = None,
                    coordinate_weights: np.ndarray | None = None,
                    normalise_weights: bool = False,
                    tolerance: float = 1e-8, max_iterations: int = 100,
                    first_max_iterations: int = 500, extrapolate: bool = True,
                    progress: Callable[[int, int], None] | None = None) -> TrialSolution:
        """Solve every frame, each warm-started from the previous frame's solution.

        Args:
            measured: Marker positions, shape (n_frames, m, 3) [m]; NaN where missing.
            weights: Marker weights, shape (m,) or (n_frames, m).
            q0: Start of the first frame, shape (n,).
            coordinate_values: Coordinate-task targets, shape (k,) or (n_frames, k); NaN
                drops a task in a frame.
            coordinate_weights: Coordinate-task weights, shape (k,) or (n_frames, k).
            normalise_weights: Divide each frame's marker weights by twice their sum over the
                markers observed in that frame (the marker goal of Simbody's assembler that
                OpenSim's IK minimises: ½ Σ wᵢ‖eᵢ‖² / Σ wᵢ).
            tolerance: Step tolerance [rad or m] (see :meth:`solve_frame`).
            max_iterations: Iteration limit of a warm-started frame.
            first_max_iterations: Iteration limit of the first frame (cold start).
            extrapolate: Start each frame from the linear extrapolation of the two previous
                solutions (2 q₋₁ − q₋₂, projected into the bounds) or from the previous one,
                whichever has the lower objective: closer to the new optimum when the motion is
                smooth, and no worse when it is not.
            progress: Called as ``progress(frame_index, n_frames)`` after each frame.

        Returns:
            The per-frame solutions stacked.
        """
        measured = np.asarray(measured, dtype=float)
        if measured.ndim != 3 or measured.shape[1:] != (self.m, 3):
            raise ProblemError(f"measured markers have shape {measured.shape}; expected "
                               f"(n_frames, {self.m}, 3) [m].")
        n_frames = measured.shape[0]
        W = np.broadcast_to(np.asarray(weights, dtype=float), (n_frames, self.m))
        CV = CW = None
        if coordinate_weights is not None:
            if coordinate_values is None:
                raise ProblemError("coordinate_weights given without coordinate_values.")
            CV = np.broadcast_to(np.asarray(coordinate_values, float), (n_frames, self.k))
            CW = np.broadcast_to(np.asarray(coordinate_weights, float), (n_frames, self.k))
        Q = np.full((n_frames, self.n), np.nan)
        E = np.full((n_frames, self.m), np.nan)
        rms, largest, objective, wall = (np.full(n_frames, np.nan) for _ in range(4))
        iterations = np.zeros(n_frames, dtype=int)
        status: list[Status] = []
        q = np.asarray(q0, dtype=float).reshape(-1)
        previous: np.ndarray | None = None
        for i in range(n_frames):
            start = time.perf_counter()
            guess, fallback = q, None
            if extrapolate and previous is not None:
                guess, fallback = 2.0 * q - previous, q
            w = W[i]
            if normalise_weights:
                seen = np.all(np.isfinite(measured[i]), axis=1)
                total = float(np.sum(w[seen]))
                w = w / (2.0 * total) if total > 0 else w
            solution = self.solve_frame(
                measured[i], w, guess,
                coordinate_values=None if CV is None else CV[i],
                coordinate_weights=None if CW is None else CW[i], tolerance=tolerance,
                max_iterations=first_max_iterations if i == 0 else max_iterations,
                fallback=fallback)
            wall[i] = time.perf_counter() - start
            if solution.status is Status.NO_MARKERS:
                previous = None           # a gap: restart the extrapolation after it
            else:
                previous, q = (q if i > 0 else None), solution.q
            Q[i], E[i] = solution.q, solution.marker_errors
            rms[i], largest[i] = solution.rms, solution.max
            objective[i], iterations[i] = solution.objective, solution.iterations
            status.append(solution.status)
            if progress is not None:
                progress(i, n_frames)
        return TrialSolution(Q, E, rms, largest, objective, iterations, tuple(status), wall)


__all__ = ["FrameSolution", "MarkerIK", "TrialSolution"]
