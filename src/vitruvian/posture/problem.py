"""PostureProblem: one posture, one NLP, built once and re-solved for new targets.

minimise   S · Σ_k w_k f_k(q) + Σ task costs    (weighted sum of measures, Marler & Arora 2004)
subject to the terms of every task (:mod:`vitruvian.tasks`): reach x_p(q) − x_p^target = 0
           (Abdel-Malek et al. 2006, Eq. 4), orientation (§3.2), clearance(body sphere,
           obstacle) ≥ 0, ‖c_i(q) − c_j(q)‖² − (R_i + R_j)² ≥ 0 (self-collision, Eq. 7), and
           any user-defined task;
           q^L ≤ q ≤ q^U over the free DOFs; the other DOFs are parameters.

The problem is a *description*: it holds the model, the tasks, the measures, the DOF split and
the NLP built from them, and nothing that changes when it is solved. Solving state (the warm
start, the solver objects, the mesh contacts of the last solution) lives in a
:class:`~vitruvian.posture.session.PostureSession`: ``problem.session()`` makes one, and
``problem.solve(...)`` uses one default session per thread.

Targets, directions, the looked-at point and the values of the non-free DOFs are NLP
parameters: ``solve(targets=...)`` only changes numbers (advanced IK, §3.4). S is an internal
scale (G = 1e6 when discomfort is optimised) that keeps the solver well conditioned; reported
objectives are unscaled.

NLP parameter vector (``_p_sizes`` gives the block sizes): the tasks' ``"target"`` parameters
(task order), the tasks' other parameters, the looked-at point (3), the non-free DOFs, the
initial posture (n_dof), the tasks' refreshed parameters (mesh contacts).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import casadi
import numpy as np

from vitruvian import measures
from vitruvian._sessions import SessionOwner
from vitruvian.errors import ProblemError, UnknownNameError
from vitruvian.measures.core import DEFAULT_LOOK_AT, MEASURES, REPORTED_MEASURES, Measure
from vitruvian.model import Model, State
from vitruvian.posture.objectives import Effort, HumanLike
from vitruvian.posture.result import PostureResult, SolverOptions
from vitruvian.posture.spheres import (
    BodySphere,
    Contact,
    body_spheres,
    collision_pairs,
    collisions,
    extra_dofs_for_clearance,
)
from vitruvian.tasks.assembly import (
    Assembly,
    ParameterSet,
    check_objectives,
    check_tasks,
    moving_pairs,
    posture_symbol,
    select_dofs,
)
from vitruvian.tasks.base import Context, Task
from vitruvian.tasks.kinematic import Orientation, Reach
from vitruvian.tasks.obstacles import Obstacle, ObstacleClearance, SelfCollision

#: Weight of the squared displacement of an extra DOF [1/m² or 1/rad²] (whole-body clearance):
#: large against the scaled measures, so extra DOFs move only as far as the clearance needs.
EXTRA_DOF_WEIGHT = 1e4
#: Rounds of mesh re-query and re-solve before a remaining penetration is reported.
CONTACT_ROUNDS = 6

class PostureProblem(SessionOwner):
    """A posture-prediction problem (Abdel-Malek et al. 2006, §3): tasks, weighted measures,
    free DOFs, obstacles.

    Args:
        model: The human model.
        tasks: Tasks (:class:`~vitruvian.tasks.Task`): :class:`Reach`, :class:`Orientation`,
            :class:`~vitruvian.tasks.LookAt` or your own.
        objectives: Weighted measures (:class:`~vitruvian.measures.Measure`; default
            :class:`HumanLike`, the human-like measure calibrated on captured reaches;
            ``[Discomfort()]`` gives Santos).
        free: DOF groups (or single DOF names) that may move; default all. The other DOFs
            keep their ``fixed`` value, else the ``initial`` posture's, else neutral.
        fixed: ``{dof: value}`` held fixed [rad or m] (removed from the free set).
        initial: Starting posture (State, array or posture-file path): the effort reference
            and the first solve's start.
        obstacles: Environment obstacles kept clear of the body spheres.
        self_collision: Keep the body's own spheres apart (Abdel-Malek et al. 2006, Eq. 7).
        targets: Default target positions ``{key: (x, y, z)}`` [m] for ``solve()``.
        look_at: The point the vision measure looks at [m]; default the first reach target.

    >>> import vitruvian as vt
    >>> model = vt.Model.from_anthropometry()
    >>> problem = vt.posture.PostureProblem(model, tasks=[vt.posture.Reach("right_index_tip")],
    ...                                     free=["spine", "right_arm"])
    >>> result = problem.solve(targets={"right_index_tip": (0.45, -0.25, 1.2)})
    >>> result.status.value, result.target_errors["right_index_tip"] < 1e-6
    ('converged', True)
    """

    def __init__(self, model: Model, tasks: Sequence[Task] = (),
                 objectives: Sequence[Measure] = (HumanLike(),), *,
                 free: Sequence[str] | None = None, fixed: Mapping[str, float] | None = None,
                 initial: Any = None, obstacles: Sequence[Obstacle] = (),
                 self_collision: bool = False, move_extra: bool = True,
                 targets: Mapping[str, Any] | None = None, look_at: Any = None) -> None:
        self.model = model
        self.tasks = tuple(tasks)
        self.objectives = tuple(objectives)
        self.obstacles = tuple(obstacles)
        self.self_collision = bool(self_collision)
        # The tasks the problem adds for its obstacles and self-collision keywords.
        implicit: list[Task] = []
        if self.obstacles:
            implicit.append(ObstacleClearance(self.obstacles))
        if self.self_collision:
            implicit.append(SelfCollision())
        self.all_tasks: tuple[Task, ...] = self.tasks + tuple(implicit)
        check_tasks(model, self.all_tasks)
        #: Callers read the reach and orientation tasks by these names (viewer, files).
        self.reaches = tuple(t for t in self.tasks if isinstance(t, Reach))
        self.orientations = tuple(t for t in self.tasks if isinstance(t, Orientation))
        check_objectives(self.objectives, problem="posture", example="Discomfort(weight=1.0)")

        self.q_initial = initial_posture(model, initial)
        self.free_indices, fixed_idx, fixed_q = select_dofs(model, free, fixed)
        rest = np.array(self.q_initial)
        rest[fixed_idx] = fixed_q[fixed_idx]
        # Whole-body clearance: obstacles constrain every body part. Non-free parts that start
        # inside an obstacle get the fewest extra DOFs that clear them (kept near their start
        # by a penalty), or are reported as collisions in the result.
        self.spheres: list[BodySphere] = []
        self.pairs: list[tuple[int, int]] = []
        if self.self_collision or self.obstacles:
            self.spheres = body_spheres(model)
        #: The free DOFs the measures are taken over (the extra DOFs are not among them).
        self.objective_indices = self.free_indices
        self.extra_indices = np.zeros(0, dtype=int)
        self.resting_contacts: list[Contact] = []
        self.start_collisions: list[Contact] = []
        steps: dict[int, float] = {}
        if self.obstacles:
            extra, steps, self.resting_contacts, self.start_collisions = \
                extra_dofs_for_clearance(model, rest, self.spheres, self.obstacles,
                                         self.free_indices, locked=fixed_idx) if move_extra \
                else ([], {}, [], collisions(model, rest, self.spheres, self.obstacles))
            self.extra_indices = np.array(extra, dtype=int)
            self.free_indices = np.union1d(self.free_indices, self.extra_indices).astype(int)
        self.rest_indices = np.setdiff1d(np.arange(model.n_dof), self.free_indices)
        self.rest_values = rest[self.rest_indices]
        #: The extra DOFs' starting values: the penalty's reference. The first solve starts
        #: from the cleared posture (the line-searched steps), the penalty pulls them back
        #: until the body part rests on the obstacle's surface.
        self.extra_start = rest[self.extra_indices]
        for j, step in steps.items():
            self.q_initial[j] = rest[j] + step
        if self.self_collision:
            self.pairs = moving_pairs(model, self.spheres, collision_pairs(model, self.spheres),
                                      self.free_indices)
        self._given_targets = dict(targets or {})
        self._given_look_at = look_at
        #: Standard IK: re-reference the effort measure to the previous solution (a mode of
        #: the problem, set by :meth:`standard_ik`).
        self.track_previous = False
        self._init_sessions()
        self._build_from_description()


    # ------------------------------------------------------------------ construction
    @classmethod
    def standard_ik(cls, model: Model, tasks: Sequence[Task], **kwargs: Any
                    ) -> PostureProblem:
        """Standard IK as a mode of the same problem: meet the tasks with the smallest joint
        change from the previous posture (the effort measure, re-referenced to the last
        solution at every solve) instead of predicting a comfortable posture."""
        problem = cls(model, tasks, [Effort(weight=1.0)], **kwargs)
        problem.track_previous = True
        return problem

    @classmethod
    def from_file(cls, path: str | Path) -> PostureProblem:
        """A problem from a task file (YAML or JSON; see :mod:`vitruvian.posture.taskfile`)."""
        from vitruvian.posture.taskfile import load_task

        return load_task(path).problem

    def _build(self) -> None:
        model = self.model
        nf = len(self.free_indices)
        x = casadi.SX.sym("q_free", nf)
        p_look = casadi.SX.sym("look_at", 3)
        p_rest = casadi.SX.sym("q_rest", len(self.rest_indices))
        p_initial = casadi.SX.sym("q_initial", model.n_dof)
        q = posture_symbol(model, x, self.free_indices, p_rest, self.rest_indices)
        context = Context(model, q, free=self.free_indices, spheres=self.spheres,
                          pairs=self.pairs)
        self._context = context
        declared = [(task, task.parameters(context)) for task in self.all_tasks]
        given = [p for _, ps in declared for p in ps if p.refresh is None]
        targets_first = [(t, [p for p in ps if p.refresh is None and p.name == "target"])
                         for t, ps in declared]
        others = [(t, [p for p in ps if p.refresh is None and p.name != "target"])
                  for t, ps in declared]
        self._params = ParameterSet(targets_first + others, name="task_parameters")
        self._refreshed = ParameterSet([(t, [p for p in ps if p.refresh is not None])
                                        for t, ps in declared], name="refreshed")
        assert self._params.size == sum(p.size for p in given)

        # terms of every task, in task order
        assembly = Assembly()
        for task in self.all_tasks:
            params = {**self._params.symbols(task), **self._refreshed.symbols(task)}
            assembly.add_task(task, context, params)
        self._assembly = assembly
        dofs = self.objective_indices
        terms = [o.weight * o.value(model, q, dofs=dofs, q_initial=p_initial, look_at=p_look)
                 for o in self.objectives]
        measures_objective = sum(terms[1:], terms[0])
        self._cost_names = [o.name for o in self.objectives] + \
            [f"{key}:{label}" if label else key for key, label, _ in assembly.costs]
        terms += [c for _, _, c in assembly.costs]
        task_cost = assembly.cost()
        self.objective_scale = max(o.solver_scale for o in self.objectives)
        # the extra DOFs (whole-body clearance) move only as far as the clearance needs
        extra_at = [int(np.flatnonzero(self.free_indices == j)[0]) for j in self.extra_indices]
        penalty = sum((EXTRA_DOF_WEIGHT * (x[k] - float(v)) ** 2
                       for k, v in zip(extra_at, self.extra_start, strict=True)), casadi.SX(0))

        p = casadi.vertcat(self._params.symbol, p_look, p_rest, p_initial,
                           self._refreshed.symbol)
        n_targets = sum(e.parameter.size for e in self._params.entries
                        if e.parameter.name == "target")
        self._p_sizes = [n_targets, self._params.size - n_targets, 3, p_rest.numel(),
                         model.n_dof, self._refreshed.size]
        g_all, lbg, ubg = assembly.constraints()
        self._nlp = {"x": x, "p": p,
                     "f": self.objective_scale * measures_objective + task_cost + penalty,
                     "g": g_all}
        self._lbg, self._ubg = lbg, ubg
        self._layout = assembly.layout
        self._lbx = model.lower[self.free_indices]
        self._ubx = model.upper[self.free_indices]
        errors = [e for _, e in assembly.errors]
        self._error_keys = [k for k, _ in assembly.errors]
        error_expr = casadi.vertcat(*errors) if errors else casadi.SX(0, 1)
        self._error_sizes = [int(e.numel()) for e in errors]
        self._error_fn = casadi.Function("target_errors", [x, p], [error_expr])
        self._terms_fn = casadi.Function("terms", [x, p], [casadi.vertcat(*terms), g_all])
        # Rows whose parameters the solver loop refreshes (mesh contacts).
        refreshing = {e.key for e in self._refreshed.entries}
        self._refresh_rows = np.concatenate(
            [np.arange(s.start, s.stop) for key, _, _, s in assembly.layout if key in refreshing]
            or [np.zeros(0, dtype=int)]).astype(int)
        q_all = casadi.SX.sym("q_all", model.n_dof)
        from vitruvian.kinematics import Kinematics

        kin_all = Kinematics(model, q_all)
        self._centres_fn = casadi.Function("vt_sphere_centres", [q_all], [casadi.horzcat(*[
            kin_all.position(s.segment, s.offset) for s in self.spheres])]) \
            if self.spheres else None
        self._contact_spheres = list(context.moving_spheres)
        # Everything a result reports, in one function (compiled per session on first use).
        reported = {}
        for name in REPORTED_MEASURES:
            try:
                reported[name] = MEASURES[name]().value(model, q, dofs=dofs,
                                                        q_initial=p_initial, look_at=p_look)
            except UnknownNameError:        # a model without the parts (e.g. no neck)
                reported[name] = casadi.SX(np.nan)
        landmarks = casadi.horzcat(*[context.kinematics.position(name)
                                     for name in model.landmark_names])
        self._report_expr = casadi.Function(
            "vt_posture_report", [x, p],
            [casadi.vertcat(*terms), g_all,
             casadi.vertcat(*[reported[name] for name in REPORTED_MEASURES]), landmarks,
             error_expr])
        # The closest-posture problem (used when the targets cannot all be met): the tasks
        # with a target error are relaxed into Σ‖error‖², the other terms stay.
        distance = casadi.sumsqr(error_expr) if errors else casadi.SX(0)
        with_error = set(self._error_keys)
        g_rest, lbg_rest, ubg_rest = assembly.constraints(
            keep=lambda entry: not (entry[0] in with_error and entry[2] == "equality"))
        self._closest_nlp = {"x": x, "p": p, "g": g_rest,
                             "f": 1e4 * distance + 1e-6 * (self.objective_scale
                                                           * measures_objective + task_cost)
                             + 1e-2 * penalty}
        self._closest_bounds = (lbg_rest, ubg_rest)
        # default targets and looked-at point (validated once the parameters are known)
        self.default_targets: dict[str, tuple[float, float, float]] = {}
        target_keys = self._params.keys("target")
        for key, value in self._given_targets.items():
            entry = self._params.find(key, "target")
            if entry is None:
                raise UnknownNameError("target", key, target_keys)
            tx, ty, tz = (float(v) for v in entry.parameter.value(value, f"target for {key!r}"))
            self.default_targets[key] = (tx, ty, tz)
        from vitruvian.geometry import as_vector3

        self.look_at = None if self._given_look_at is None else \
            as_vector3(self._given_look_at, "look_at")

    # ------------------------------------------------------------------ description
    @property
    def n_free(self) -> int:
        return len(self.free_indices)

    @property
    def has_targets(self) -> bool:
        """Whether some task has a target error (a goal that may be out of reach)."""
        return bool(self._error_keys)

    def parameters(self, targets: Mapping[str, Any] | None = None,
                   orientations: Mapping[str, Any] | None = None,
                   look_at: Any = None, *, contacts: np.ndarray | None = None,
                   values: Mapping[str, Mapping[str, Any]] | None = None) -> np.ndarray:
        """The NLP parameter vector for these values (validated).

        Args:
            targets: ``{key: (x, y, z)}`` [m]: the ``"target"`` parameter of each task.
            orientations: ``{key: direction}``: the ``"direction"`` parameter.
            look_at: The point the vision measure looks at [m].
            contacts: The refreshed parameters (mesh contacts); default: evaluated at the
                initial posture.
            values: ``{key: {parameter name: value}}`` for any other task parameter.
        """
        given: dict[tuple[str, str], Any] = {}
        for key, value in (targets or {}).items():
            given[(key, "target")] = value
        for key, value in (orientations or {}).items():
            given[(key, "direction")] = value
        for key, named in (values or {}).items():
            for name, value in named.items():
                given[(key, name)] = value
        defaults = {(k, "target"): np.array(v) for k, v in self.default_targets.items()}
        p_tasks = self._params.values(given, defaults=defaults)
        if look_at is not None:
            from vitruvian.geometry import as_vector3

            look = np.array(as_vector3(look_at, "look_at"))
        elif self.look_at is not None:
            look = np.array(self.look_at)
        elif self._p_sizes[0]:
            look = p_tasks[:3]
        else:
            look = np.array(DEFAULT_LOOK_AT)
        if contacts is None:
            contacts = self.contact_parameters(self.start_posture())
        return np.concatenate([p_tasks, look, self.rest_values, self.q_initial,
                               np.asarray(contacts, dtype=float).ravel()])

    def start_posture(self, initial: Any = None) -> np.ndarray:
        """The whole posture a cold solve starts from (``initial``, else the problem's initial
        posture), with the non-free DOFs at their held values."""
        q = initial_posture(self.model, initial) if initial is not None else \
            self.full_q(self.q_initial[self.free_indices])
        q[self.rest_indices] = self.rest_values
        return q

    def sphere_centres(self, q: np.ndarray) -> np.ndarray:
        """World centres of all body spheres at posture ``q`` (n_dof,), shape (n, 3) [m]."""
        fn: Any = self._centres_fn
        if fn is None:
            return np.zeros((0, 3))
        return np.asarray(fn(np.asarray(q, dtype=float))).reshape(3, -1).T

    def contact_parameters(self, q: np.ndarray) -> np.ndarray:
        """The refreshed parameters (mesh obstacles' linearised clearance) at posture ``q``
        (n_dof,)."""
        if not self._refreshed.size:
            return np.zeros(0)
        q = np.asarray(q, dtype=float)
        return np.concatenate([np.asarray(e.parameter.refresh(q), dtype=float).ravel()
                               for e in self._refreshed.entries
                               if e.parameter.refresh is not None])

    def _contact_slice(self) -> slice:
        start = sum(self._p_sizes[:5])
        return slice(start, start + self._p_sizes[5])

    def _initial_slice(self) -> slice:
        start = sum(self._p_sizes[:4])
        return slice(start, start + self.model.n_dof)

    def full_q(self, x: np.ndarray, p: np.ndarray | None = None) -> np.ndarray:
        """The whole posture for free-DOF values ``x``."""
        q = np.empty(self.model.n_dof)
        q[self.free_indices] = x
        q[self.rest_indices] = self.rest_values if p is None else \
            p[sum(self._p_sizes[:3]):sum(self._p_sizes[:4])]
        return q

    def _target_errors(self, x: np.ndarray, p: np.ndarray) -> dict[str, float]:
        return self._split_errors(np.asarray(self._error_fn(x, p)).ravel())

    def _split_errors(self, error: np.ndarray) -> dict[str, float]:
        out, start = {}, 0
        for key, size in zip(self._error_keys, self._error_sizes, strict=True):
            out[key] = float(np.linalg.norm(error[start:start + size]))
            start += size
        return out

    def _violation(self, x: np.ndarray, p: np.ndarray) -> float:
        _, g = self._terms_fn(x, p)
        g = g.full().ravel()
        if g.size == 0:
            return 0.0
        return float(max(np.max(self._lbg - g), np.max(g - self._ubg), 0.0))

    def _refresh_margin(self, x: np.ndarray, p: np.ndarray) -> float:
        """The smallest margin ``g − lbg`` of the rows with refreshed parameters (the mesh
        clearances [m]; exact when the contacts were queried at this posture)."""
        if not self._refresh_rows.size:
            return np.inf
        _, g = self._terms_fn(x, p)
        g = g.full().ravel()
        rows = self._refresh_rows
        return float(np.min(g[rows] - self._lbg[rows]))

    def compile_ipopt(self, *, closest: bool = True) -> bool:
        """Evaluate IPOPT's functions (objective, constraints and their derivatives) from
        compiled C instead of the CasADi VM: the same iterates, several times faster
        evaluations. Compiling takes tens of seconds the first time on a machine (cached
        on disk afterwards), so call it only for problems solved many times (sweeps).
        Sessions made afterwards (and the default sessions' next IPOPT solvers) use it.

        Args:
            closest: Also compile the closest-posture problem (used when a target is out
                of reach).

        Returns:
            True if the main problem's functions are compiled (False without a C compiler).
        """
        from vitruvian._codegen import compile_nlp

        libraries = {"main": compile_nlp(self._nlp, name="vt_posture_main")}
        if closest and self.has_targets:
            libraries["closest"] = compile_nlp(self._closest_nlp, name="vt_posture_closest")
        self._ipopt_libraries = {k: v for k, v in libraries.items() if v is not None}
        for session in self._live_sessions():
            session._forget_ipopt(set(libraries))
        return "main" in self._ipopt_libraries

    # ------------------------------------------------------------------ solving
    def session(self, *, warm_solver: Any = None) -> Any:
        """A new solver session: it owns the warm start and the solver objects.

        Args:
            warm_solver: Optional strategy for warm-started solves (default the compiled
                dense SQP): a factory ``(nlp, lbx, ubx, lbg, ubg) -> solver`` whose solver is
                called as ``solver(x0, p, lam_g0, lam_x0)`` and returns ``(x, lam_g, lam_x,
                converged, iterations)`` (or an object with those attributes), multipliers
                in CasADi's sign convention ``L = f + λᵀg``.

        Returns:
            A :class:`~vitruvian.posture.session.PostureSession`.
        """
        from vitruvian.posture.session import PostureSession

        return self._register_session(PostureSession(self, warm_solver=warm_solver))

    def solve(self, targets: Mapping[str, Any] | None = None, *,
              orientations: Mapping[str, Any] | None = None, look_at: Any = None,
              initial: Any = None, options: SolverOptions | None = None,
              allow_failure: bool = False,
              values: Mapping[str, Mapping[str, Any]] | None = None) -> PostureResult:
        """Predict the posture for these targets (with the calling thread's default session).

        Args:
            targets: ``{key: (x, y, z)}`` [m], world frame; defaults from the problem.
            orientations: ``{key: direction}`` overriding the tasks' directions.
            look_at: Point looked at by the vision measure [m].
            initial: Start posture (State or (n_dof,) array); default the previous solution
                of this thread's session (warm start), else the problem's initial posture.
            options: :class:`SolverOptions`.
            allow_failure: Return non-converged results instead of raising.
            values: ``{task key: {parameter name: value}}`` for other task parameters.

        Returns:
            A :class:`PostureResult` with status CONVERGED or ACCEPTABLE.

        Raises:
            NotConverged: the solve did not converge (``.result`` holds the closest posture and
                its status, e.g. INFEASIBLE for a target out of reach), unless
                ``allow_failure``.

        Threads: each thread solves in its own default session (its own warm start), so
        threads never share solver state; a solve from the same start gives the same answer
        whatever was solved before. For control over warm starts use :meth:`session`.
        """
        return self.default_session().solve(targets, orientations=orientations,
                                            look_at=look_at, initial=initial,
                                            options=options, allow_failure=allow_failure,
                                            values=values)


def initial_posture(model: Model, initial: Any) -> np.ndarray:
    """A full posture vector (n_dof,) from None (neutral), a State, a PostureResult, a posture
    file path or an array."""
    if initial is None:
        return np.array(model.neutral)
    if isinstance(initial, State):
        return np.array(initial.q)
    if isinstance(initial, (str, Path)):
        from vitruvian.io import read_posture

        return np.array(read_posture(model, initial).q)
    if isinstance(getattr(initial, "state", None), State):      # a PostureResult
        return np.array(initial.state.q)
    q = np.asarray(initial, dtype=float)
    if q.shape != (model.n_dof,):
        raise ProblemError(f"initial posture has shape {q.shape}; expected ({model.n_dof},).")
    return q


def measure_values(model: Model, q: np.ndarray, *, dofs: Any = None,
                   q_initial: Any = None, look_at: Any = None) -> dict[str, float]:
    """All reported measures (:data:`vitruvian.measures.REPORTED_MEASURES`) at a posture
    (discomfort/displacement/effort over ``dofs``)."""
    values = measures.reported_measures(model, np.asarray(q, dtype=float), dofs=dofs,
                                        q_initial=q_initial, look_at=look_at)
    return {name: float(v) for name, v in values.items()}


__all__ = ["PostureProblem", "initial_posture", "measure_values"]
