"""Solver sessions of a motion problem: the state that solving creates.

A :class:`~vitruvian.motion.MotionProblem` is a description (tasks, measures, the per-step
functions and their compiled code). A :class:`MotionSession` owns what a solve writes to:

- its own instances of the compiled per-step functions (the generated C code is shared, the
  input, output and work buffers are the session's),
- the last solution (``session.last``), a start for the next solve only when asked:
  ``solve(..., warm_start=True)``.

So a solve never depends on what was solved before unless ``warm_start`` or ``initial_guess``
says so: the same call gives the same motion, bit for bit. :meth:`MotionSession.reset` forgets
the last solution.

Threads: a session is used by one thread at a time; a second thread calling :meth:`solve`
while a solve runs gets a :class:`~vitruvian.errors.ProblemError` (never a wrong answer). Use
one session per thread; ``problem.solve`` does that for you with a default session per thread.
"""

from __future__ import annotations

import threading
import time
from collections.abc import Iterator, Mapping
from contextlib import contextmanager
from dataclasses import replace
from typing import Any

import numpy as np

from vitruvian.errors import NotConverged, ProblemError
from vitruvian.kinematics import Kinematics
from vitruvian.motion.result import MotionOptions, MotionResult
from vitruvian.posture.result import Status

__all__ = ["MotionSession"]

#: Rounds of mesh re-query and re-solve before a remaining penetration is reported.
CONTACT_ROUNDS = 6


def _instance(native: Any) -> Any:
    """A fresh instance of a compiled function (same library, its own buffers)."""
    from vitruvian._codegen import NativeFunction

    if not getattr(native, "native", False):
        return native
    return NativeFunction(native.function, native.library)


def _is_library(value: Any) -> bool:
    """Whether ``value`` is a :class:`~vitruvian.motion.MotionLibrary` (by its interface, so
    a module imported twice, as doctest collection does, still counts)."""
    return callable(getattr(value, "nearest", None)) and callable(getattr(value, "check", None))


class MotionSession:
    """Solves one :class:`~vitruvian.motion.MotionProblem`, one solve at a time.

    Args:
        problem: The problem.

    >>> import vitruvian as vt
    >>> model = vt.Model.from_anthropometry()
    >>> problem = vt.motion.MotionProblem(model, [vt.posture.Reach("right_index_tip")],
    ...                                   time_steps=11)
    >>> session = problem.session()
    >>> a = session.solve(targets={"right_index_tip": (0.45, -0.25, 1.2)})
    >>> b = session.solve(targets={"right_index_tip": (0.45, -0.25, 1.2)})
    >>> bool((a.q == b.q).all())
    True
    """

    def __init__(self, problem: Any) -> None:
        self.problem = problem
        self._step = _instance(problem._step_native)
        self._value = _instance(problem._value_native)
        self._track = _instance(problem._track_native)
        self._report: Any = None
        self._errors = _instance(problem._errors_native)
        self._busy = threading.Lock()
        self._last: MotionResult | None = None
        # what the shared SQP loop reads (motion/sqp.py)
        self._lbg, self._ubg = problem._lbg, problem._ubg
        self._lbx, self._ubx = problem._lbx, problem._ubx

    @property
    def last(self) -> MotionResult | None:
        """The last motion this session found (converged or not), or None."""
        return self._last

    def reset(self) -> None:
        """Forget the last solution (the next ``warm_start=True`` solve starts cold)."""
        self._last = None

    @contextmanager
    def _guard(self) -> Iterator[None]:
        if not self._busy.acquire(blocking=False):
            raise ProblemError("this MotionSession is solving in another thread; a session "
                               "serves one thread at a time: give each thread its own "
                               "problem.session() (problem.solve does so by itself).")
        try:
            yield
        finally:
            self._busy.release()

    # ------------------------------------------------------------------ evaluation
    def _mapped_inputs(self, x: np.ndarray, p: np.ndarray) -> tuple[Any, Any, Any]:
        """(z, per-step parameters, q_start) of every step, side by side (a column a step)."""
        problem = self.problem
        P, _ = problem.unpack(p)
        return (problem._z(x).T, P.T,
                np.broadcast_to(problem.q_initial[:, None], (problem.model.n_dof,
                                                             problem.time_steps)))

    def evaluate(self, x: np.ndarray, p: np.ndarray) -> tuple[float, np.ndarray, np.ndarray]:
        """Scaled objective, constraint vector and the unscaled weighted terms at ``x``."""
        problem = self.problem
        terms, g = self._value(*self._mapped_inputs(x, p))
        total = np.sum(problem._step_weights * terms, axis=1)
        g_kept = np.ravel(g, order="F")[problem._rows_kept]
        return float(p[-1]) * float(total.sum()), g_kept, total

    def derivatives(self, x: np.ndarray, p: np.ndarray, lam: np.ndarray) -> tuple:
        """f, ∇f, g, ∂g/∂x and the (structured, Gauss–Newton for residual measures) Hessian
        of the Lagrangian f + λᵀg at ``x``."""
        problem = self.problem
        nf, R, ts = problem.n_free, problem.n_rows, problem.time_steps
        m = problem._n_rows_step
        rows = problem._rows_kept
        W = float(p[-1]) * problem._step_weights                       # (n_terms, ts)
        lam_flat = np.zeros(m * ts)
        lam_flat[rows] = lam
        lam_steps = lam_flat.reshape(ts, m).T
        terms, g, gz, Jg, H_exact, H_con, _, Jr = self._step(
            *self._mapped_inputs(x, p), W, lam_steps)
        f = float(np.sum(W * terms))
        grad_z = gz.T                                                  # (ts, 3 nf)
        k = problem._hessian_blocks
        hess_exact = H_exact.reshape(k * nf, ts, k * nf).transpose(1, 0, 2)
        hess_con = H_con.reshape(nf, ts, nf).transpose(1, 0, 2)
        if problem._has_exact_terms:
            # Measures: convexify each step's whole Hessian of the Lagrangian (clip negative
            # eigenvalues; the joint-limit penalties are concave in places). With residual
            # measures only, the constraints' curvature is kept exact: measured on the
            # benchmark reaches, each choice reaches the better optimum for its kind.
            hess = hess_exact.copy()
            hess[:, :nf, :nf] += hess_con
            w_eig, V = np.linalg.eigh(0.5 * (hess + hess.transpose(0, 2, 1)))
            hess = np.matmul(V * np.maximum(w_eig, 0.0)[:, None, :], V.transpose(0, 2, 1))
        else:
            hess = np.zeros((ts, k * nf, k * nf))
            hess[:, :nf, :nf] = hess_con
        # chain rule through the constant basis matrices: x index = r + R·a
        NS = problem._NS_stack                                         # (3, ts, R)
        KK = problem._basis_products                                   # (3, 3, ts, R·R)
        G = sum(NS[d].T @ grad_z[:, d * nf:(d + 1) * nf] for d in range(3))   # (R, nf)
        grad = np.ravel(G, order="F")
        Jz = Jg.reshape(m, ts, 3 * nf).transpose(1, 0, 2).reshape(ts * m, 3 * nf)[rows]
        steps = problem._row_steps
        J = np.zeros((len(Jz), nf, R))
        for d in range(3):
            J += Jz[:, d * nf:(d + 1) * nf, None] * NS[d][steps][:, None, :]
        J_blocks = J.reshape(len(Jz), nf * R)
        H = np.zeros((nf, R, nf, R))
        blocks = [hess]
        if problem._n_residual:
            owner = problem._residual_owner
            wr = W[owner]                                              # (n_res, ts)
            Jr_steps = Jr.reshape(problem._n_residual, ts, 3 * nf).transpose(1, 0, 2)
            gn = 2.0 * np.einsum("jra,rj,jrb->jab", Jr_steps, wr, Jr_steps)
            blocks.append(gn)
        for block in blocks:
            size = block.shape[1] // nf
            for d in range(size):
                for e in range(size):
                    part = block[:, d * nf:(d + 1) * nf, e * nf:(e + 1) * nf].reshape(ts, nf * nf)
                    H += (KK[d, e].T @ part).reshape(R, R, nf, nf).transpose(2, 0, 3, 1)
        H = H.reshape(nf * R, nf * R)
        g_kept = np.ravel(g, order="F")[rows]
        return f, grad, g_kept, J_blocks, 0.5 * (H + H.T)

    def initial_guess(self, P: np.ndarray) -> np.ndarray:
        """The IK track of the tasks' targets (:meth:`MotionProblem.initial_guess`)."""
        return self.problem.initial_guess(P, track=self._track)

    def torques(self, q: np.ndarray, dq: np.ndarray, ddq: np.ndarray) -> np.ndarray:
        """Joint torques (ts, n_dof) [N·m] of a motion with the problem's loads and support."""
        problem = self.problem
        q, dq, ddq = (np.atleast_2d(v) for v in (q, dq, ddq))
        if q.shape[0] == problem.time_steps:
            if self._report is None:
                self._report = _instance(problem._report_template())
            if self._report.native:
                tau, _, _ = self._report(q.T, dq.T, ddq.T)
                return np.array(tau.T)
        kin = Kinematics(problem.model, q)
        tau, _, _ = problem._dynamics(q, dq, ddq, kin)
        return np.asarray(tau)

    # ------------------------------------------------------------------ solving
    def solve(self, targets: Mapping[str, Any] | None = None, *,
              options: MotionOptions | None = None, initial_guess: Any = None,
              allow_failure: bool = False, orientations: Mapping[str, Any] | None = None,
              values: Mapping[str, Mapping[str, Any]] | None = None, look_at: Any = None,
              warm_start: bool = False) -> MotionResult:
        """Predict the motion to these targets (see :meth:`MotionProblem.solve`).

        Args:
            warm_start: Start from this session's last motion (when there is one and no
                ``initial_guess`` is given) instead of the IK track of the paths.

        Raises:
            ProblemError: another thread is solving with this session.
            NotConverged: as :meth:`MotionProblem.solve`.
        """
        with self._guard():
            if initial_guess is None and warm_start and self._last is not None:
                initial_guess = self._last
            result = self._solve(targets, options, initial_guess, orientations, values,
                                 look_at)
            self._last = result
        if not result.status.ok and not allow_failure:
            raise NotConverged(self.problem.failure_text(result), result)
        return result

    def design_variables(self, result: MotionResult) -> np.ndarray:
        """The design variables (``problem.n_variables``,) of a motion of this problem."""
        problem = self.problem
        C = result.control_points[:, problem.free_indices]
        if C.shape[0] != problem.basis.n_control:
            raise ProblemError(f"initial_guess has {C.shape[0]} control points; this "
                               f"problem uses {problem.basis.n_control}.")
        rows = [int(np.flatnonzero(problem._S[:, c])[0]) for c in range(problem.n_rows)]
        return np.ravel(C[rows], order="F")

    def _start(self, initial_guess: Any, P: np.ndarray,
               parameters: np.ndarray | None = None) -> np.ndarray:
        problem = self.problem
        if initial_guess is None:
            x0 = self.initial_guess(P)
        elif isinstance(initial_guess, MotionResult):
            x0 = self.design_variables(initial_guess)
        elif _is_library(initial_guess):
            initial_guess.check(problem)
            if parameters is None:
                raise ProblemError("a MotionLibrary start needs the task parameters.")
            x0 = np.array(initial_guess.nearest(parameters).x)
        else:
            x0 = np.asarray(initial_guess, dtype=float)
            if x0.shape != (problem.n_variables,):
                raise ProblemError(f"initial_guess has shape {x0.shape}; expected "
                                   f"({problem.n_variables},).")
        return np.clip(x0, problem._lbx, problem._ubx)

    def _solve(self, targets: Mapping[str, Any] | None, options: MotionOptions | None,
               initial_guess: Any, orientations: Mapping[str, Any] | None,
               values: Mapping[str, Mapping[str, Any]] | None, look_at: Any) -> MotionResult:
        from vitruvian.motion.sqp import structured_sqp

        problem = self.problem
        options = options or MotionOptions()
        started = time.perf_counter()
        P, paths = problem.step_parameters(targets, orientations=orientations, values=values,
                                           look_at=look_at)
        from_library = _is_library(initial_guess)
        parameters = problem.library_parameters(targets, orientations=orientations,
                                                values=values) if from_library else None
        x0 = self._start(initial_guess, P, parameters)
        # mesh contacts linearised at the start guess's postures, not the start's
        P = problem.with_contacts(P, problem.step_postures(x0))
        f0, _, _ = self.evaluate(x0, problem.pack(P, 1.0))
        scale = 1.0 / max(abs(f0), 1e-12)
        p = problem.pack(P, scale)
        outcome = structured_sqp(self, x0, p, max_iterations=options.max_iterations,
                                 tolerance=options.tolerance)
        rounds = 1
        while problem._n_refresh and outcome.converged and rounds < CONTACT_ROUNDS:
            # re-query the mesh at the solution; re-solve from it until every sphere is clear
            x = np.clip(outcome.x, problem._lbx, problem._ubx)
            P = problem.with_contacts(P, problem.step_postures(x))
            p = problem.pack(P, scale)
            _, g, _ = self.evaluate(x, p)
            rows = problem._refresh_rows
            if rows.size == 0 or float(np.min(g[rows] - problem._lbg[rows])) >= -1e-4:
                break
            outcome = structured_sqp(self, x, p, max_iterations=options.max_iterations,
                                     tolerance=options.tolerance)
            rounds += 1
        x = np.clip(outcome.x, problem._lbx, problem._ubx)
        message = outcome.message + (f" (mesh contacts re-queried {rounds - 1}×)"
                                     if rounds > 1 else "")
        status = Status.CONVERGED if outcome.converged else (
            Status.MAX_ITERATIONS if outcome.message == "maximum iterations" else Status.FAILED)
        result = self._result(x, p, status, int(outcome.iterations), started, message)
        warnings = problem.collision_warnings(result.q)
        if warnings:       # whole-body clearance: never silent about a part left inside
            result = replace(result, message=result.message + "; " + "; ".join(warnings))
        return result

    def _result(self, x: np.ndarray, p: np.ndarray, status: Status, iterations: int,
                started: float, message: str) -> MotionResult:
        problem = self.problem
        model = problem.model
        C = problem.control_points(x)
        q, dq, ddq = (N @ C for N in problem._N)
        _, g, terms = self.evaluate(x, p)
        # target errors (numerically, all steps), checked where each task applies
        P, _ = problem.unpack(p)
        errors: dict[str, np.ndarray] = {}
        bad: dict[str, list[int]] = {}
        if problem._errors:
            values = np.array(self._errors(q[:, problem.free_indices].T, P.T, np.broadcast_to(
                problem.q_initial[:, None], (model.n_dof, problem.time_steps)))[0]).T
            offset = 0
            for key, size, _, mask in problem._errors:
                err = np.linalg.norm(values[:, offset:offset + size], axis=1)
                errors[key] = err
                offset += size
                steps = np.flatnonzero(mask & (err > problem.path_tolerance * (1 + 1e-3)))
                if steps.size:
                    kind = "path:" if key in problem._followers else "target:"
                    bad[kind + key] = steps.tolist()
        violation = np.maximum(problem._lbg - g, g - problem._ubg) if g.size else np.zeros(0)
        for k in np.flatnonzero(violation > 1e-3):
            kind, step = problem._kinds[k]
            if kind.startswith(("path:", "target:")):
                continue
            bad.setdefault(kind, [])
            if step not in bad[kind]:
                bad[kind].append(int(step))
        max_violation = float(np.max(violation, initial=0.0))
        feasible = not bad
        if status.ok and not feasible:
            status = Status.FAILED
            message += f" (constraint violation {max_violation:.3g})"
        elif not status.ok and feasible:
            status = Status.ACCEPTABLE      # every constraint met; objective not fully settled
            message += " (all constraints met)"
        if not status.ok and any(k.startswith(("path:", "target:")) for k in bad):
            status = Status.INFEASIBLE
        tau = self.torques(q, dq, ddq)
        weighted = {name: float(v) for name, v in zip(problem._term_names, terms, strict=True)}
        return MotionResult(
            status=status, times=problem.times, q=q, dq=dq, ddq=ddq, control_points=C,
            duration=problem.duration, basis=problem.basis, dof_names=model.dof_names,
            tau=tau, path_errors=errors, objective=float(np.sum(terms)), costs=weighted,
            max_violation=max_violation, infeasible_steps=bad if not status.ok else {},
            iterations=iterations, wall_time=time.perf_counter() - started, message=message)
