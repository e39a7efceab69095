"""Solver sessions of a posture problem: the state that solving creates.

A :class:`~vitruvian.posture.PostureProblem` is a description; a :class:`PostureSession` owns
what changes as it is solved:

- the **warm start**: the last converged free-DOF values and multipliers (the next solve
  without ``initial`` starts there: advanced IK),
- the mesh contacts queried at that solution,
- the **solver objects** (IPOPT instances per option set, the compiled SQP with its remembered
  regularisation and QP active set, the compiled report function).

Reset semantics: :meth:`PostureSession.reset` forgets all of it but the compiled code, so the
next solve is exactly a first solve. A solve given ``initial`` is a cold start: it uses no
warm start and clears the SQP's remembered regularisation and active set, so the same solve
from the same start gives the same answer, bit for bit, whatever the session solved before.
The numeric path depends only on the call (``initial``, ``options``), never on how many solves
came before.

Threads: a session is used by one thread at a time; a second thread calling :meth:`solve`
while a solve runs gets a :class:`~vitruvian.errors.ProblemError` (never a wrong answer). Use
one session per thread — ``problem.solve`` does that for you with a default session per thread.
"""

from __future__ import annotations

import threading
import time
from collections.abc import Mapping
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any

import casadi
import numpy as np

from vitruvian import _backend as B
from vitruvian.errors import NotConverged, ProblemError
from vitruvian.model import State
from vitruvian.posture.result import IPOPT_STATUS, PostureResult, SolverOptions, Status
from vitruvian.posture.spheres import COLLISION_TOLERANCE, collisions

__all__ = ["PostureSession", "WarmStart"]


@dataclass(frozen=True)
class WarmStart:
    """A converged solution to start the next solve from.

    Attributes:
        x: Free-DOF values (n_free,) [rad or m].
        lam_x: Bound multipliers (n_free,), CasADi's sign convention (L = f + λᵀg).
        lam_g: Constraint multipliers (n_g,), same convention.
    """

    x: np.ndarray
    lam_x: np.ndarray
    lam_g: np.ndarray

    def __getitem__(self, index: int) -> np.ndarray:     # the former (x, lam_x, lam_g) tuple
        return (self.x, self.lam_x, self.lam_g)[index]


@dataclass(frozen=True)
class _Outcome:
    x: np.ndarray
    lam_g: np.ndarray
    lam_x: np.ndarray
    converged: bool
    iterations: int
    message: str


class _DenseSQPStrategy:
    """The default warm-start strategy: :class:`vitruvian.posture.sqp.DenseSQP`."""

    name = "sqp"

    def __init__(self, problem: Any, compile: bool) -> None:
        from vitruvian.posture.sqp import DenseSQP

        self.sqp = DenseSQP(problem._nlp, problem._lbg, problem._ubg, compile=compile)
        self._lbx, self._ubx = problem._lbx, problem._ubx

    @property
    def compiled(self) -> bool:
        return bool(self.sqp.compiled)

    def reset(self) -> None:
        self.sqp.reset()

    def run(self, x0: np.ndarray, p: np.ndarray, lam_g0: np.ndarray | None,
            options: SolverOptions) -> _Outcome:
        # The SQP uses L = f − λᵀg; sessions keep CasADi's L = f + λᵀg.
        out = self.sqp.solve(x0, p, self._lbx, self._ubx,
                             lam0=-lam_g0 if lam_g0 is not None else None,
                             constraint_tolerance=options.constraint_tolerance * 0.1)
        return _Outcome(out.x, -out.lam_g, np.zeros_like(out.x), bool(out.converged),
                        int(out.iterations), f"SQP {out.message}")


class _InjectedStrategy:
    """A warm-start solver given to :meth:`PostureProblem.session` (e.g. a compiled SQP)."""

    def __init__(self, factory: Any, problem: Any) -> None:
        self.solver = factory(problem._nlp, problem._lbx, problem._ubx, problem._lbg,
                              problem._ubg)
        self.name = str(getattr(self.solver, "name", "sqp"))
        self.compiled = bool(getattr(self.solver, "compiled", True))
        self._ng = len(problem._lbg)

    def reset(self) -> None:
        reset = getattr(self.solver, "reset", None)
        if reset is not None:
            reset()

    def run(self, x0: np.ndarray, p: np.ndarray, lam_g0: np.ndarray | None,
            options: SolverOptions) -> _Outcome:
        out = self.solver(x0, p, lam_g0, None)
        if isinstance(out, tuple):
            x, lam_g, lam_x, converged, iterations = out
        else:
            x, lam_g, lam_x = out.x, out.lam_g, getattr(out, "lam_x", None)
            converged, iterations = out.converged, out.iterations
        x = np.asarray(x, dtype=float).ravel()
        lam_g = np.zeros(self._ng) if lam_g is None else np.asarray(lam_g, dtype=float).ravel()
        lam_x = np.zeros_like(x) if lam_x is None else np.asarray(lam_x, dtype=float).ravel()
        return _Outcome(x, lam_g, lam_x, bool(converged), int(iterations),
                        f"{self.name} {'converged' if converged else 'did not converge'}")


class PostureSession:
    """Solves one :class:`~vitruvian.posture.PostureProblem` again and again, warm-started.

    Made by :meth:`PostureProblem.session`. See the module for what it holds and when it is
    reset.

    >>> import vitruvian as vt
    >>> model = vt.Model.from_anthropometry()
    >>> problem = vt.posture.PostureProblem(model, [vt.posture.Reach("right_index_tip")],
    ...                                     free=["spine", "right_arm"])
    >>> session = problem.session()
    >>> first = session.solve(targets={"right_index_tip": (0.45, -0.25, 1.20)})
    >>> nearby = session.solve(targets={"right_index_tip": (0.46, -0.25, 1.20)})  # warm
    >>> nearby.solver, session.warm is not None
    ('sqp', True)
    """

    def __init__(self, problem: Any, *, warm_solver: Any = None) -> None:
        self.problem = problem
        self._warm_solver_factory = warm_solver
        self._warm: WarmStart | None = None
        self._warm_contacts: np.ndarray | None = None
        self._solvers: dict[str, Any] = {}
        self._busy = threading.Lock()

    # ------------------------------------------------------------------ state
    @property
    def warm(self) -> WarmStart | None:
        """The warm start of the next solve without ``initial`` (None: a cold start)."""
        return self._warm

    @property
    def previous(self) -> np.ndarray | None:
        """The whole posture of the last converged solve (n_dof,), or None."""
        return None if self._warm is None else self.problem.full_q(self._warm.x)

    def reset(self) -> None:
        """Forget the previous solution and the solvers' memory (regularisation, active set):
        the next solve is exactly a first solve. Compiled code is kept."""
        with self._guard():
            self._warm = None
            self._warm_contacts = None
            for solver in self._solvers.values():
                if hasattr(solver, "reset"):
                    solver.reset()

    def _guard(self) -> Any:
        session = self

        class _Guard:
            def __enter__(self) -> None:
                if not session._busy.acquire(blocking=False):
                    raise ProblemError(
                        "this PostureSession is solving in another thread; a session serves "
                        "one thread at a time: give each thread its own problem.session() "
                        "(problem.solve does so by itself).")

            def __exit__(self, *exc: Any) -> None:
                session._busy.release()

        return _Guard()

    def _forget_ipopt(self, kinds: set[str]) -> None:
        """Drop the IPOPT solvers of these kinds (rebuilt from compiled libraries)."""
        for key in [k for k in self._solvers if k.split(":")[0] in kinds]:
            self._solvers.pop(key, None)

    # ------------------------------------------------------------------ solving
    def solve(self, targets: Mapping[str, Any] | None = None, *,
              orientations: Mapping[str, Any] | None = None, look_at: Any = None,
              initial: Any = None, options: SolverOptions | None = None,
              allow_failure: bool = False,
              values: Mapping[str, Mapping[str, Any]] | None = None) -> PostureResult:
        """Predict the posture; arguments as :meth:`PostureProblem.solve`, warm-started from
        this session's previous solution when ``initial`` is None.

        Raises:
            NotConverged: unless ``allow_failure``.
            ProblemError: bad arguments, or the session is solving in another thread.
        """
        with self._guard():
            return self._solve(targets, orientations, look_at, initial, options,
                               allow_failure, values)

    def _solve(self, targets: Mapping[str, Any] | None, orientations: Mapping[str, Any] | None,
               look_at: Any, initial: Any, options: SolverOptions | None,
               allow_failure: bool, values: Mapping[str, Mapping[str, Any]] | None
               ) -> PostureResult:
        problem = self.problem
        options = options or SolverOptions()
        started = time.perf_counter()
        if not problem._refreshed.size:
            p = problem.parameters(targets, orientations, look_at, contacts=np.zeros(0),
                                   values=values)
            result = self._solve_once(p, initial, options)
        else:
            # Refreshed parameters (mesh contacts): solve with the clearance linearised at
            # the start, re-query the witness points and normals at the solution, and
            # re-solve (warm) until every sphere is clear or the rounds run out.
            from vitruvian.posture.problem import CONTACT_ROUNDS

            if initial is None and self._warm is not None and self._warm_contacts is not None:
                contacts = self._warm_contacts
            else:
                start = problem.start_posture(initial) if initial is not None else \
                    problem.full_q(self._warm.x if self._warm is not None
                                   else problem.q_initial[problem.free_indices])
                start[problem.rest_indices] = problem.rest_values
                contacts = problem.contact_parameters(start)
            p = problem.parameters(targets, orientations, look_at, contacts=contacts,
                                   values=values)
            iterations = 0
            for round_ in range(CONTACT_ROUNDS):
                p = p.copy()
                p[problem._contact_slice()] = contacts
                result = self._solve_once(p, initial if round_ == 0 else None, options)
                iterations += result.iterations
                contacts = problem.contact_parameters(result.q)
                self._warm_contacts = contacts if result.status.ok else None
                p_new = p.copy()
                p_new[problem._contact_slice()] = contacts
                worst = problem._refresh_margin(result.q[problem.free_indices], p_new)
                if worst >= -COLLISION_TOLERANCE / 10 or not result.status.ok:
                    break
            result = replace(result, iterations=iterations, message=result.message + (
                f" (mesh contacts re-queried {round_ + 1}×)" if round_ else ""))
        result = self._check_clearance(result, time.perf_counter() - started)
        if not result.status.ok and not allow_failure:
            raise NotConverged(f"posture {result.status.value}: {result.message}", result)
        return result

    def _check_clearance(self, result: PostureResult, wall_time: float) -> PostureResult:
        """Every body sphere against every obstacle at the solution: what was moved, what
        rests, what is still inside (never silent)."""
        problem = self.problem
        if not problem.obstacles:
            return replace(result, wall_time=wall_time)
        left = collisions(problem.model, result.q, problem.spheres, problem.obstacles,
                          centres=problem.sphere_centres(result.q))
        names = tuple(problem.model.dofs[int(j)].name for j in problem.extra_indices)
        warnings = tuple(f"{c.describe()}: not cleared" for c in left)
        message = result.message
        if names:
            message += f"; extra DOFs moved to clear the body from obstacles: {', '.join(names)}"
        if warnings:
            message += "; " + "; ".join(warnings)
        return replace(result, wall_time=wall_time, extra_dofs=names,
                       contacts=tuple(c.to_dict() for c in problem.resting_contacts),
                       collisions=tuple(c.to_dict() for c in left), warnings=warnings,
                       message=message)

    def _store(self, x: np.ndarray, lam_x: np.ndarray, lam_g: np.ndarray) -> None:
        self._warm = WarmStart(np.array(x), np.array(lam_x), np.array(lam_g))

    def _solve_once(self, p: np.ndarray, initial: Any, options: SolverOptions
                    ) -> PostureResult:
        problem = self.problem
        started = time.perf_counter()
        if problem.track_previous and self._warm is not None:
            p = p.copy()
            p[problem._initial_slice()] = problem.full_q(self._warm.x)
        warm_start = self._warm if initial is None else None
        warm = warm_start is not None
        if initial is not None:
            x0 = np.asarray(initial.q if isinstance(initial, State) else initial,
                            dtype=float)[problem.free_indices]
        elif warm_start is not None:
            x0 = warm_start.x
        else:
            x0 = problem.q_initial[problem.free_indices]
        x0 = np.clip(x0, problem._lbx, problem._ubx)
        args: dict[str, Any] = {"x0": x0, "p": p, "lbx": problem._lbx, "ubx": problem._ubx,
                                "lbg": problem._lbg, "ubg": problem._ubg}
        if warm_start is not None:
            args.update(lam_x0=warm_start.lam_x, lam_g0=warm_start.lam_g)
        iterations, used = 0, "ipopt"
        status = Status.FAILED
        message = ""
        x = x0
        # The fast SQP is for warm starts (advanced IK); cold solves go to IPOPT, which is
        # robust far from the solution. "sqp" forces it. A given ``initial`` is a cold start
        # for the SQP too: its remembered regularisation and active set are cleared first.
        tried_sqp = options.solver == "sqp" or (options.solver in ("auto", "compiled") and
                                                (warm or initial is not None))
        if tried_sqp:
            strategy = self._warm_strategy(options)
            if initial is not None:
                strategy.reset()
            outcome = strategy.run(x0, p, warm_start.lam_g if warm_start is not None
                                   else None, options)
            iterations, used, message = outcome.iterations, strategy.name, outcome.message
            if outcome.converged:
                x, status = outcome.x, Status.CONVERGED
                self._store(x, outcome.lam_x, outcome.lam_g)
        if not status.ok and (options.solver != "sqp" or not problem.has_targets):
            # After a failed SQP attempt, IPOPT starts afresh (its warm-start settings suit
            # only starts close to the solution).
            fresh = warm and tried_sqp
            solver = self._ipopt("main", options, warm and not fresh)
            if fresh:
                args.pop("lam_x0", None)
                args.pop("lam_g0", None)
            out = solver(**args)
            stats = solver.stats()
            x = out["x"].full().ravel()
            message = stats.get("return_status", "unknown")
            status = IPOPT_STATUS.get(message, Status.FAILED)
            iterations += int(stats.get("iter_count", 0))
            used = "ipopt"
            violation = problem._violation(x, p)
            if status.ok and violation > 10 * options.constraint_tolerance:
                status = Status.FAILED
                message += f" (constraint violation {violation:.3g} above tolerance)"
            if status.ok:
                self._store(x, out["lam_x"].full().ravel(), out["lam_g"].full().ravel())
        if not status.ok and problem.has_targets and (options.closest or
                                                      status is not Status.INFEASIBLE):
            x_near, status, message, extra_iterations = self._closest(x0, p, options, message)
            iterations += extra_iterations
            used = "ipopt"
            x = x_near
            if status is Status.FAILED:
                # The targets can be met: restart the main solve from the closest posture.
                solver = self._ipopt("main", options, False)
                out = solver(**{**args, "x0": x_near})
                stats = solver.stats()
                iterations += int(stats.get("iter_count", 0))
                retry = IPOPT_STATUS.get(stats.get("return_status", ""), Status.FAILED)
                if retry.ok and problem._violation(out["x"].full().ravel(), p) <= \
                        10 * options.constraint_tolerance:
                    x, status = out["x"].full().ravel(), retry
                    message = stats["return_status"] + " (restarted from the closest posture)"
                    self._store(x, out["lam_x"].full().ravel(), out["lam_g"].full().ravel())
        if options.starts > 1 and status.ok:
            x, message = self._multistart(x, args, options, message)
        # IPOPT relaxes bounds by ~1e-8 internally: return a posture exactly within limits.
        x = np.clip(x, problem._lbx, problem._ubx)
        # The compiled report serves the warm-started (SQP) solves, where its speed matters;
        # the choice depends on this call only, never on how many solves came before.
        return self._result(x, p, status, iterations, time.perf_counter() - started, used,
                            message, compile=options.compile and tried_sqp)

    def _multistart(self, x: np.ndarray, args: dict, options: SolverOptions,
                    message: str) -> tuple[np.ndarray, str]:
        """Global search: IPOPT from ``starts − 1`` random postures; keep the best optimum."""
        problem = self.problem
        rng = np.random.default_rng(options.seed)
        solver = self._ipopt("main", options, False)
        best_x = x
        best_f = float(problem._terms_fn(x, args["p"])[0].full().sum())
        for _ in range(options.starts - 1):
            x0 = rng.uniform(problem._lbx, problem._ubx)
            out = solver(**{**args, "x0": x0})
            if IPOPT_STATUS.get(solver.stats().get("return_status", ""), Status.FAILED).ok:
                xs = out["x"].full().ravel()
                if problem._violation(xs, args["p"]) <= 10 * options.constraint_tolerance:
                    f = float(problem._terms_fn(xs, args["p"])[0].full().sum())
                    if f < best_f:
                        best_x, best_f = xs, f
                        self._store(xs, out["lam_x"].full().ravel(),
                                    out["lam_g"].full().ravel())
        return best_x, message + f" (best of {options.starts} starts)"

    def _closest(self, x0: np.ndarray, p: np.ndarray, options: SolverOptions,
                 main_message: str) -> tuple[np.ndarray, Status, str, int]:
        problem = self.problem
        solver = self._ipopt("closest", options, False)
        lbg, ubg = problem._closest_bounds
        out = solver(x0=x0, p=p, lbx=problem._lbx, ubx=problem._ubx, lbg=lbg, ubg=ubg)
        stats = solver.stats()
        x = out["x"].full().ravel()
        errors = problem._target_errors(x, p)
        worst = max(errors.values()) if errors else 0.0
        if worst > 1e-4:
            text = ("target out of reach: the closest posture leaves "
                    + ", ".join(f"{k} {v * 1000:.1f} mm" for k, v in errors.items())
                    + f" (main solve: {main_message})")
            return x, Status.INFEASIBLE, text, int(stats.get("iter_count", 0))
        return x, Status.FAILED, f"main solve failed ({main_message}); targets reachable", \
            int(stats.get("iter_count", 0))

    # ------------------------------------------------------------------ solver objects
    def _ipopt(self, kind: str, options: SolverOptions, warm: bool) -> Any:
        problem = self.problem
        # every setting that reaches IPOPT is part of the key (extra options included)
        key = (f"{kind}:{warm}:{options.max_iterations}:{options.tolerance}:"
               f"{options.constraint_tolerance}:{options.print_level}:"
               f"{sorted((str(k), repr(v)) for k, v in options.extra.items())}")
        if key not in self._solvers:
            # only building takes the lock (CasADi graphs); a cached solver does not
            with B.SYMBOLIC_LOCK:
                opts: dict[str, Any] = {
                    "ipopt.print_level": options.print_level, "print_time": False,
                    "ipopt.sb": "yes", "ipopt.max_iter": options.max_iterations,
                    "ipopt.tol": options.tolerance,
                    "ipopt.constr_viol_tol": options.constraint_tolerance,
                    "error_on_fail": False}
                lbg, ubg = (problem._lbg, problem._ubg) if kind == "main" else \
                    problem._closest_bounds
                if np.any(lbg != ubg):
                    # many clearance inequalities: the adaptive barrier update needs far fewer
                    # iterations (measured ≈ 2× on the self-collision reaches)
                    opts["ipopt.mu_strategy"] = "adaptive"
                if warm:
                    opts.update({"ipopt.warm_start_init_point": "yes", "ipopt.mu_init": 1e-4,
                                 "ipopt.warm_start_bound_push": 1e-9,
                                 "ipopt.warm_start_mult_bound_push": 1e-9})
                opts.update({f"ipopt.{k}": v for k, v in options.extra.items()})
                nlp = problem._nlp if kind == "main" else problem._closest_nlp
                library = getattr(problem, "_ipopt_libraries", {}).get(kind)
                if library is not None and Path(library).exists():    # see compile_ipopt
                    self._solvers[key] = casadi.nlpsol(f"posture_{kind}", "ipopt", str(library),
                                                       opts)
                else:
                    self._solvers[key] = casadi.nlpsol(f"posture_{kind}", "ipopt", nlp, opts)
        return self._solvers[key]

    def _warm_strategy(self, options: SolverOptions) -> Any:
        factory = self._warm_solver_factory
        compiled = factory is None and options.solver == "compiled" and options.compile
        key = "sqp:injected" if factory is not None else \
            ("sqp:compiled" if compiled else f"sqp:{options.compile}")
        if key not in self._solvers:
            # only building takes the lock (CasADi graphs); a cached solver does not
            with B.SYMBOLIC_LOCK:
                if compiled:
                    from vitruvian import solvers

                    # without a C compiler: the Python SQP (its functions on CasADi's VM)
                    factory = solvers.CompiledSQP if solvers.available() else None
                self._solvers[key] = _DenseSQPStrategy(self.problem, options.compile) \
                    if factory is None else _InjectedStrategy(factory, self.problem)
        return self._solvers[key]

    def _reporter(self, compile: bool) -> Any:
        key = f"report:{compile}"
        if key not in self._solvers:
            # only building takes the lock (CasADi graphs); a cached solver does not
            with B.SYMBOLIC_LOCK:
                from vitruvian._codegen import native_function

                self._solvers[key] = native_function(self.problem._report_expr, enabled=compile,
                                                     optimisation="-O1")
        return self._solvers[key]

    def _result(self, x: np.ndarray, p: np.ndarray, status: Status, iterations: int,
                wall_time: float, solver: str, message: str,
                compile: bool = True) -> PostureResult:
        from vitruvian.measures.core import REPORTED_MEASURES

        problem = self.problem
        model = problem.model
        q = problem.full_q(x, p)
        terms, g, values, landmarks, errors = (np.array(v) for v in
                                               self._reporter(compile)(x, p))
        terms, g, values, errors = terms.ravel(), g.ravel(), values.ravel(), errors.ravel()
        violation = float(max(np.max(problem._lbg - g, initial=0.0),
                              np.max(g - problem._ubg, initial=0.0), 0.0))
        return PostureResult(
            state=State(q), status=status, joints=model.joints_dict(q),
            objective=float(np.sum(terms)),
            costs={name: float(v) for name, v in zip(problem._cost_names, terms, strict=True)},
            measures={name: float(v) for name, v in zip(REPORTED_MEASURES, values,
                                                        strict=True)},
            landmarks={name: landmarks[:, k] for k, name in enumerate(model.landmark_names)},
            target_errors=problem._split_errors(errors),
            max_violation=violation, iterations=iterations, wall_time=wall_time,
            solver=solver, message=message)
