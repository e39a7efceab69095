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

Cold solves (no warm start, no ``initial``) start at the problem's initial posture with IPOPT,
unless ``SolverOptions(start_library=...)`` gives a
:class:`~vitruvian.solvers.library.StartLibrary` made for this problem
(``StartLibrary.for_problem(problem)``): then the SQP (compiled with ``solver="compiled"``)
runs from the library's nearest solved postures (nearest by target), each a cold start, until
``neighbours`` (default 3) have converged or 3 × as many were tried, and the converged posture
with the lowest objective is kept; IPOPT from the initial posture runs only when none
converges, or when fewer than ``neighbours`` did (then the lower optimum of the two is kept).
``result.message`` starts with ``"start library: "`` in the first case and ends with
``"(start library: none of the k nearest postures converged; IPOPT from the problem's initial
posture)"`` in the second. A library made
for another problem (other free DOFs, constraints, parameter layout or targets) is refused with
a :class:`~vitruvian.errors.ProblemError` naming what differs.

Threads: a session is used by one thread at a time; a second thread calling :meth:`solve`
while a solve runs gets a :class:`~vitruvian.errors.ProblemError` (never a wrong answer). Use
one session per thread — ``problem.solve`` does that for you with a default session per thread.
"""

from __future__ import annotations

import hashlib
import threading
import time
from collections.abc import Mapping, Sequence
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
from vitruvian.solvers.library import Progress, StartLibrary
from vitruvian.tasks.kinematic import Reach

__all__ = ["PostureSession", "WarmStart"]

#: Entries whose solutions each refinement pass of a start library tries as starts.
REFINE_NEIGHBOURS = 4
#: A cold solve tries at most this many times the library's ``neighbours`` nearest starts
#: (it stops once ``neighbours`` have converged).
LIBRARY_TRIES = 3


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
    f: float | None = None      # the NLP objective at x, where the strategy knows it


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
            options: SolverOptions, lam_x0: np.ndarray | None = None) -> _Outcome:
        # The SQP uses L = f − λᵀg; sessions keep CasADi's L = f + λᵀg. It keeps no bound
        # multipliers (lam_x0 is not used).
        out = self.sqp.solve(x0, p, self._lbx, self._ubx,
                             lam0=-lam_g0 if lam_g0 is not None else None,
                             constraint_tolerance=options.constraint_tolerance * 0.1)
        f = self.sqp.evaluate(out.x, p)[0] if out.converged else None
        return _Outcome(out.x, -out.lam_g, np.zeros_like(out.x), bool(out.converged),
                        int(out.iterations), f"SQP {out.message}", f)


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
            options: SolverOptions, lam_x0: np.ndarray | None = None) -> _Outcome:
        out = self.solver(x0, p, lam_g0, lam_x0)
        f = None
        if isinstance(out, tuple):
            x, lam_g, lam_x, converged, iterations = out
        else:
            x, lam_g, lam_x = out.x, out.lam_g, getattr(out, "lam_x", None)
            converged, iterations = out.converged, out.iterations
            f = getattr(out, "f", None)
        x = np.asarray(x, dtype=float).ravel()
        lam_g = np.zeros(self._ng) if lam_g is None else np.asarray(lam_g, dtype=float).ravel()
        lam_x = np.zeros_like(x) if lam_x is None else np.asarray(lam_x, dtype=float).ravel()
        return _Outcome(x, lam_g, lam_x, bool(converged), int(iterations),
                        f"{self.name} {'converged' if converged else 'did not converge'}",
                        None if f is None else float(f))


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
        self._layout: dict[str, Any] | None = None
        self._checked_library: StartLibrary | None = None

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
            self._reset_unguarded()

    def _reset_unguarded(self) -> None:
        self._warm = None
        self._warm_contacts = None
        for solver in self._solvers.values():
            if hasattr(solver, "reset"):
                solver.reset()

    def _guard(self) -> _Busy:
        return _Busy(self._busy)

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
            result = self._solve_once(p, initial, options, started=started)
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
        result = self._check_clearance(result, started)
        if not result.status.ok and not allow_failure:
            raise NotConverged(f"posture {result.status.value}: {result.message}", result)
        return result

    def _check_clearance(self, result: PostureResult, started: float) -> PostureResult:
        """Every body sphere against every obstacle at the solution: what was moved, what
        rests, what is still inside (never silent). Without obstacles the result is returned
        as it is (its wall time, from ``started``, already covers the whole solve)."""
        problem = self.problem
        if not problem.obstacles:
            if problem._refreshed.size:
                return replace(result, wall_time=time.perf_counter() - started)
            return result
        wall_time = time.perf_counter() - started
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

    def _solve_once(self, p: np.ndarray, initial: Any, options: SolverOptions, *,
                    started: float | None = None) -> PostureResult:
        problem = self.problem
        started = time.perf_counter() if started is None else started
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
        # robust far from the solution, unless a start library is given: then the SQP starts
        # from the library's nearest solved postures and IPOPT is only the fallback. "sqp"
        # forces the SQP. A given ``initial`` is a cold start for the SQP too: its remembered
        # regularisation and active set are cleared first.
        library = options.start_library
        from_library = library is not None and not warm and initial is None and \
            options.solver != "ipopt"
        library_note = ""
        library_converged = 0
        if from_library and library is not None:
            self._check_library(library)         # before any solver is built
        tried_sqp = from_library or options.solver == "sqp" or (
            options.solver in ("auto", "compiled") and (warm or initial is not None))
        if tried_sqp:
            strategy = self._warm_strategy(options)
            if from_library and library is not None:
                outcome, library_note, library_converged = self._from_library(
                    strategy, library, p, options)
            else:
                if initial is not None:
                    strategy.reset()
                outcome = strategy.run(x0, p, warm_start.lam_g if warm_start is not None
                                       else None, options)
            iterations, used, message = outcome.iterations, strategy.name, outcome.message
            if outcome.converged:
                x, status = outcome.x, Status.CONVERGED
                self._store(x, outcome.lam_x, outcome.lam_g)
        # Fewer library starts converged than asked for: the library is thin here and its
        # one optimum may be a poor one, so IPOPT from the initial posture runs as well and
        # the lower optimum is kept.
        candidate = None
        if library is not None and from_library and options.solver != "sqp" and \
                0 < library_converged < library.neighbours:
            candidate = (x, self._warm, used, message, iterations)
            status = Status.FAILED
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
        if candidate is not None and library is not None:
            x_sqp, warm_sqp, used_sqp, message_sqp, _ = candidate
            objective = self._nlp_objective(options.compile)
            also = (f"; fewer than {library.neighbours} converged, so IPOPT from the "
                    f"problem's initial posture also ran")
            if status.ok and objective(np.clip(x, problem._lbx, problem._ubx), p) < \
                    objective(x_sqp, p):
                message = f"{message} ({library_note}{also} and found the lower optimum)"
            else:
                x, status, used = x_sqp, Status.CONVERGED, used_sqp
                message = f"{message_sqp}{also} and found no lower optimum ({message})"
                self._warm = warm_sqp
            library_note = ""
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
        if library_note and used == "ipopt":
            message += f" ({library_note}; IPOPT from the problem's initial posture)"
        if options.starts > 1 and status.ok:
            x, message = self._multistart(x, args, options, message)
        # IPOPT relaxes bounds by ~1e-8 internally: return a posture exactly within limits.
        x = np.clip(x, problem._lbx, problem._ubx)
        # The compiled report serves the warm-started (SQP) solves, where its speed matters;
        # the choice depends on this call only, never on how many solves came before.
        return self._result(x, p, status, iterations, time.perf_counter() - started, used,
                            message, compile=options.compile and tried_sqp)

    # ------------------------------------------------------------------ start library
    def _from_library(self, strategy: Any, library: StartLibrary, p: np.ndarray,
                      options: SolverOptions) -> tuple[_Outcome, str, int]:
        """The SQP from the library's nearest solved postures, nearest first, until
        ``library.neighbours`` have converged (at most :data:`LIBRARY_TRIES` × as many tried:
        where the library is sparse, the nearest starts may fail); the converged one with
        the lowest objective (the nearest such on a tie), or the last failure."""
        key = p[:self.problem._p_sizes[0]]
        order = library.nearest(key, LIBRARY_TRIES * library.neighbours)
        best: tuple[float, int, _Outcome] | None = None
        last: _Outcome | None = None
        iterations = converged = tried = 0
        for rank, i in enumerate(order):
            if converged == library.neighbours:
                break
            tried += 1
            # every start is a cold start: the same call gives the same answer
            strategy.reset()
            last = strategy.run(library.x[i], p, library.lam_g[i], options,
                                lam_x0=library.lam_x[i])
            iterations += last.iterations
            if not last.converged:
                continue
            converged += 1
            f = last.f if last.f is not None else \
                float(self.problem._terms_fn(last.x, p)[0].full().sum())
            if best is None or f < best[0]:
                best = (f, rank, last)
        assert last is not None
        if best is None:
            note = f"start library: none of the {tried} nearest postures converged"
            return replace(last, iterations=iterations, message=note), note, 0
        note = (f"start library: {strategy.name} from nearest posture {best[1] + 1} of "
                f"{tried} tried ({converged} converged, the lowest objective kept)")
        return replace(best[2], iterations=iterations, message=note), note, converged

    def _check_library(self, library: StartLibrary) -> None:
        if self._checked_library is library:
            return
        library.check(self.start_layout())
        self._checked_library = library

    def start_layout(self, *, digest: bool = False) -> dict[str, Any]:
        """What a start library must share with this problem (see
        :meth:`vitruvian.solvers.library.StartLibrary.check`).

        Args:
            digest: Also ``"digest"``: a hash of the problem's whole description (NLP,
                bounds, fixed values, default parameters), the key of the library cache.
        """
        problem = self.problem
        if self._layout is None:
            model = problem.model
            self._layout = {
                "n_dof": int(model.n_dof),
                "free": [model.dofs[int(i)].name for i in problem.free_indices],
                "constraints": int(len(problem._lbg)),
                "parameters": [int(s) for s in problem._p_sizes],
                "targets": [e.key for e in problem._params.entries
                            if e.parameter.name == "target"],
                "key_size": int(problem._p_sizes[0])}
        layout = dict(self._layout)
        if digest:
            layout["digest"] = _problem_digest(problem)
        return layout

    def solve_samples(self, *, samples: int, seed: int = 0, options: SolverOptions | None
                      = None, progress: Progress | None = None, refine: int = 1,
                      from_initial: bool = True, workers: int = 1
                      ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """Solve the problem at random reachable targets, for a start library (used by
        :meth:`~vitruvian.solvers.library.StartLibrary.for_problem`).

        ``samples`` postures uniform within the free DOFs' limits (seeded) give the reach
        targets; each is solved from its own sample (a cold start, the session reset first)
        and the converged solutions are kept; with ``from_initial`` each is also solved by
        IPOPT from the problem's initial posture (what a cold solve without a library does)
        and the lower optimum kept. Then ``refine`` passes re-solve every entry from its
        nearest entries' solutions and keep a lower optimum.

        With ``workers`` > 1 the samples are solved in that many worker processes (each
        rebuilds the problem from its description; the compiled functions come from the disk
        cache, filled by this process's first sample). Every sample is a cold solve from a
        reset session, so the library is the same, bit for bit, for any number of workers;
        the refinement passes, which update the library in place, run here.

        Returns:
            ``(keys, x, lam_g, lam_x)`` of the converged samples, one row each: the targets
            (concatenated in task order) [m], free-DOF values, multipliers (CasADi sign).

        Raises:
            ProblemError: the problem has a target that is not a reach target (a posture does
                not determine it), or no sample converged.
        """
        problem = self.problem
        reaches: list[Reach] = []
        for entry in problem._params.entries:
            if entry.parameter.name != "target":
                continue
            if not isinstance(entry.task, Reach):
                raise ProblemError(
                    f"a start library is keyed by reach targets sampled from random postures;"
                    f" the target of task {entry.key!r} ({type(entry.task).__name__}) is not "
                    f"one. Build the library with StartLibrary.build instead.")
            reaches.append(entry.task)
        if not reaches:
            raise ProblemError("a start library is keyed by the reach targets; this problem "
                               "has no Reach task.")
        options = options or SolverOptions(solver="compiled")
        if options.start_library is not None:
            options = replace(options, start_library=None)
        ipopt = replace(options, solver="ipopt")
        from vitruvian import kinematics

        rng = np.random.default_rng(seed)
        lower = np.where(np.isfinite(problem._lbx), problem._lbx, -1.0)
        upper = np.where(np.isfinite(problem._ubx), problem._ubx, 1.0)
        xs = rng.uniform(lower, upper, size=(samples, problem.n_free))
        postures = np.tile(problem.full_q(problem.q_initial[problem.free_indices]),
                           (samples, 1))
        postures[:, problem.free_indices] = xs
        reached = [np.asarray(kinematics.position(problem.model, postures, task.point,
                                                  task.offset)).reshape(samples, 3)
                   for task in reaches]
        if not isinstance(workers, (int, np.integer)) or isinstance(workers, bool) or \
                workers < 1:
            raise ProblemError(f"workers is {workers!r}; expected a whole number ≥ 1 of "
                               "processes.")
        keys_of = [task.task_key for task in reaches]
        targets_at = [np.stack([r[k] for r in reached]) for k in range(samples)]
        rows: list[tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]] = []
        parameters: list[np.ndarray] = []
        total = samples * (1 + refine)
        with self._guard():
            # the first sample here: it compiles (or loads) every function the workers use
            first = min(samples, 1 if workers > 1 else samples)
            for k in range(first):
                found = self._solve_sample(keys_of, targets_at[k], postures[k], options, ipopt,
                                           from_initial)
                if found is not None:
                    rows.append(found[0])
                    parameters.append(found[1])
                if progress is not None:
                    progress(k + 1, total)
            if first < samples:
                for found in _samples_in_workers(problem, keys_of, targets_at[first:],
                                                 postures[first:], options, ipopt,
                                                 from_initial, int(workers), progress,
                                                 done=first, total=total):
                    rows.append(found[0])
                    parameters.append(found[1])
            if not rows:
                raise ProblemError(f"none of the {samples} samples of the start library "
                                   "converged; check the problem.")
            keys, x, lam_g, lam_x = (np.array([row[i] for row in rows]) for i in range(4))
            for round_ in range(refine):
                self._refine(keys, x, lam_g, lam_x, parameters, options, progress,
                             done=samples * (1 + round_), steps=samples, total=total)
            self._reset_unguarded()
        return keys, x, lam_g, lam_x

    def _solve_sample(self, keys: Sequence[str], targets: np.ndarray, posture: np.ndarray,
                      options: SolverOptions, ipopt: SolverOptions, from_initial: bool
                      ) -> tuple[_SampleRow, np.ndarray] | None:
        """One sample of :meth:`solve_samples` (the session reset first, so that the answer
        depends on the sample only): ``((key, x, lam_g, lam_x), parameters)``, or None when
        no solve converged. Call with the session's guard held."""
        problem = self.problem
        self._reset_unguarded()
        goal = {key: targets[j] for j, key in enumerate(keys)}
        result = self._solve(goal, None, None, posture, options, True, None)
        warm = self._warm if result.status.ok else None
        if from_initial:
            self._reset_unguarded()
            other = self._solve(goal, None, None, None, ipopt, True, None)
            if other.status.ok and self._warm is not None and (
                    warm is None or other.objective < result.objective):
                result, warm = other, self._warm
        if warm is None:
            return None
        row = (np.concatenate(list(targets)), np.clip(warm.x, problem._lbx, problem._ubx),
               warm.lam_g.copy(), warm.lam_x.copy())
        return row, problem.parameters(goal, contacts=problem.contact_parameters(result.q))

    def _refine(self, keys: np.ndarray, x: np.ndarray, lam_g: np.ndarray, lam_x: np.ndarray,
                parameters: list[np.ndarray], options: SolverOptions,
                progress: Progress | None, *, done: int, steps: int, total: int) -> None:
        """One pass over the library: re-solve each entry from its nearest entries'
        solutions and keep a lower optimum (in place, in entry order). A random posture
        often lands in a poor local optimum; its neighbours' better ones spread this way."""
        problem = self.problem
        strategy = self._warm_strategy(options)
        objective = self._nlp_objective(options.compile)
        tree = StartLibrary(keys, x, lam_g, lam_x)
        count = len(keys)
        for i in range(count):
            p = parameters[i]
            best = float(objective(x[i], p))
            for j in tree.nearest(keys[i], REFINE_NEIGHBOURS + 1):
                if j == i:
                    continue
                strategy.reset()
                out = strategy.run(x[j], p, lam_g[j], options, lam_x0=lam_x[j])
                if not out.converged:
                    continue
                x_new = np.clip(out.x, problem._lbx, problem._ubx)
                f = float(objective(x_new, p))
                if f < best - 1e-9 * abs(best) and \
                        problem._violation(x_new, p) <= 10 * options.constraint_tolerance:
                    best = f
                    x[i], lam_g[i], lam_x[i] = x_new, out.lam_g, out.lam_x
            if progress is not None and (i + 1 == count or (i + 1) % 50 == 0):
                # a pass counts as many steps as there were samples
                progress(done + (i + 1) * steps // count, total)

    def _nlp_objective(self, compile: bool) -> Any:
        """The NLP objective f(x, p) (scaled, as the solvers see it), compiled once."""
        if f"objective:{compile}" not in self._solvers:
            with B.SYMBOLIC_LOCK:
                from vitruvian._codegen import native_function

                nlp = self.problem._nlp
                self._solvers[f"objective:{compile}"] = native_function(casadi.Function(
                    "vt_posture_objective", [nlp["x"], nlp["p"]], [nlp["f"]]),
                    optimisation="-O1", enabled=compile)
        function = self._solvers[f"objective:{compile}"]
        return lambda x, p: float(np.asarray(function(x, p)).ravel()[0])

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


class _Busy:
    """Holds a session's busy lock for one call; a second thread gets a clear error."""

    __slots__ = ("_lock",)

    def __init__(self, lock: threading.Lock) -> None:
        self._lock = lock

    def __enter__(self) -> None:
        if not self._lock.acquire(blocking=False):
            raise ProblemError(
                "this PostureSession is solving in another thread; a session serves one "
                "thread at a time: give each thread its own problem.session() (problem.solve "
                "does so by itself).")

    def __exit__(self, *exc: Any) -> None:
        self._lock.release()


def _problem_digest(problem: Any) -> str:
    """A hash of a posture problem's description: its NLP (objective and constraints as
    CasADi serialises them), bounds, held values, default parameters and cost names."""
    with B.SYMBOLIC_LOCK:
        nlp = problem._nlp
        text = casadi.Function("vt_digest", [nlp["x"], nlp["p"]],
                               [nlp["f"], nlp["g"]]).serialize()
    digest = hashlib.sha256(text.encode())
    for array in (problem._lbx, problem._ubx, problem._lbg, problem._ubg,
                  problem.rest_values, problem.q_initial, problem.free_indices):
        digest.update(np.ascontiguousarray(array, dtype=float).tobytes())
    defaults = [(e.key, e.parameter.name, None if e.parameter.default is None else
                 np.asarray(e.parameter.default, dtype=float).tolist())
                for e in problem._params.entries]
    digest.update(repr((defaults, sorted(problem.default_targets.items()),
                        None if problem.look_at is None else list(problem.look_at),
                        list(problem._cost_names), bool(problem.track_previous))).encode())
    return digest.hexdigest()[:24]


#: One converged sample of a start library: (key, x, lam_g, lam_x).
_SampleRow = tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]
#: Samples per job of a start library's parallel build (progress is reported per job).
SAMPLES_PER_JOB = 25


def _sample_job(problem: Any, keys: Sequence[str], targets: np.ndarray, postures: np.ndarray,
                options: SolverOptions, ipopt: SolverOptions, from_initial: bool
                ) -> list[tuple[_SampleRow, np.ndarray] | None]:
    """Samples of a start library solved in a worker process (see ``solve_samples``)."""
    session = problem.session()
    with session._guard():
        return [session._solve_sample(keys, t, q, options, ipopt, from_initial)
                for t, q in zip(targets, postures, strict=True)]


def _samples_in_workers(problem: Any, keys: Sequence[str], targets: Sequence[np.ndarray],
                        postures: np.ndarray, options: SolverOptions, ipopt: SolverOptions,
                        from_initial: bool, workers: int, progress: Progress | None, *,
                        done: int, total: int
                        ) -> list[tuple[_SampleRow, np.ndarray]]:
    """The converged samples, in sample order, solved by ``workers`` processes (spawned: a
    fresh interpreter each, never a fork of this one)."""
    import multiprocessing
    from concurrent.futures import ProcessPoolExecutor

    starts = range(0, len(postures), SAMPLES_PER_JOB)
    results: dict[int, list] = {}
    finished = done
    context = multiprocessing.get_context("spawn")
    with ProcessPoolExecutor(max_workers=workers, mp_context=context) as pool:
        futures = {pool.submit(_sample_job, problem, keys,
                               np.asarray(targets[a:a + SAMPLES_PER_JOB]),
                               postures[a:a + SAMPLES_PER_JOB], options, ipopt,
                               from_initial): a for a in starts}
        from concurrent.futures import as_completed

        for future in as_completed(futures):
            a = futures[future]
            results[a] = future.result()
            finished += len(results[a])
            if progress is not None:
                progress(finished, total)
    return [found for a in starts for found in results[a] if found is not None]
