r"""MotionProblem: a whole motion as one NLP over B-spline control points
(Abdel-Malek et al. 2006, Eq. 8).

.. code-block:: text

   find        P_k^i   (free DOFs i, control points k not fixed by the boundary conditions)
   minimise    S · [ Σ_m w_m (1/ts) Σ_j f_m(q(t_j))  +  Σ_n w_n ∫ f_n(t) dt  + task costs ]
   subject to  the terms of every task (vitruvian.tasks) at the steps where it applies:
               ‖x_e(q(t_j)) − x_e^path(t_j)‖² / ε² ≤ 1     a reach follows its path, j = 2..ts
               clearance(body sphere, obstacle) ≥ 0, self-collision, look-at, your own tasks
               |τ_i(t_j)| ≤ τ_i^max;  ZMP(t_j) inside the feet's support polygon, f_z > 0
               feet within ε_foot of where they stand (when the legs move)
               q^L ≤ P_k^i ≤ q^U                               (convex hull: holds at all t)

with ``q(t) = N(t/T) P`` (:class:`~vitruvian.motion.bspline.BSplineBasis`), ``P_1`` the start
posture, ``P_2 = P_1`` and ``P_bc = P_{bc−1}`` for rest at both ends. Every quantity at the time
steps is linear in the design variables through constant basis matrices, so the NLP is built
once from one per-step function; the task parameters at each step (targets along their paths,
mesh contacts) and the objective scale S are parameters.

The tasks are the protocol objects of :mod:`vitruvian.tasks`, applied at every time step
through a :class:`~vitruvian.motion.steps.MotionContext` (:class:`~vitruvian.motion.steps.At`
applies one at chosen times). The builder knows no task kind; it reads only what the protocol
says about a task:

- **where it applies**: :meth:`Task.active` at each step; a constraint on the posture alone is
  left out at the start step (the start posture is given);
- **equality terms** become a tube ``|e_i| ≤ 0.95 ε/√3`` (ε = ``path_tolerance``; the per-step
  rows are scaled so that 1 is the tube's half-width), since a spline with a few control
  points cannot meet an equality exactly at every step;
- **a task with a target error and a target that applies at every step follows a path**: its
  target at step j is the minimum-jerk path (Flash & Hogan 1985) from where its point is at the
  start posture to the target, through the ``via`` points; with ``path="end"`` only the last
  step is constrained;
- **cost terms** are averaged over the steps where the task applies, as the posture measures;
- a constraint that reads the joint rates or torques (torque limits, balance) is linearised
  (no curvature in the Hessian of the Lagrangian), as the torque measure is (Gauss–Newton).

The problem is a description and holds nothing that changes when it is solved. A
:class:`~vitruvian.motion.session.MotionSession` (``problem.session()``) owns the compiled
functions' buffers and the last solution; ``problem.solve(...)`` uses one default session per
thread.
"""

from __future__ import annotations

import threading
from collections.abc import Mapping, Sequence
from typing import Any

import casadi
import numpy as np

from vitruvian import measures
from vitruvian._sessions import SessionOwner
from vitruvian.dynamics.balance import polygon_halfplanes, support_polygon
from vitruvian.dynamics.loads import Load, load_segment
from vitruvian.dynamics.rnea import GRAVITY, rnea
from vitruvian.errors import ProblemError, UnknownNameError
from vitruvian.geometry import as_vector3
from vitruvian.kinematics import Kinematics
from vitruvian.measures.core import DEFAULT_LOOK_AT, Measure
from vitruvian.model import Model
from vitruvian.motion.bspline import BSplineBasis
from vitruvian.motion.objectives import MotionMeasure
from vitruvian.motion.path import MinimumJerkPath, minimum_jerk_profile
from vitruvian.motion.result import MotionOptions, MotionResult
from vitruvian.motion.steps import (
    DEFAULT_TORQUE_LIMIT,
    Balance,
    FeetInPlace,
    MotionContext,
    TorqueLimits,
)
from vitruvian.posture.objectives import Discomfort
from vitruvian.posture.problem import initial_posture
from vitruvian.posture.spheres import body_spheres, collision_pairs
from vitruvian.tasks.assembly import (
    ParameterSet,
    check_objectives,
    check_tasks,
    moving_pairs,
    select_dofs,
)
from vitruvian.tasks.base import Task
from vitruvian.tasks.kinematic import Reach
from vitruvian.tasks.obstacles import Obstacle, ObstacleClearance, SelfCollision

FOOT_POINTS = ("heel", "toe_tip", "ankle")
#: Half-width of an equality tube per component, as a share of ε/√3 (a margin for the solver).
TUBE_SHARE = 0.95


def _check_positive(value: Any, what: str, unit: str) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not np.isfinite(value) \
            or value <= 0:
        raise ProblemError(f"{what} must be a positive number [{unit}]; got {value!r}.")
    return float(value)


class MotionProblem(SessionOwner):
    """Kinematic or dynamic motion prediction (Abdel-Malek et al. 2006, §4–5; motion.md).

    Args:
        model: The human model.
        tasks: Tasks of :mod:`vitruvian.tasks` applied at every time step (a
            :class:`~vitruvian.posture.Reach` follows a minimum-jerk path from where the start
            posture puts it to its target, optionally through ``via`` points; several: both
            hands on a box), or at chosen times with :class:`~vitruvian.motion.At`;
            :class:`~vitruvian.tasks.Orientation`, :class:`~vitruvian.tasks.LookAt`, obstacle
            tasks and your own tasks work the same way.
        objectives: Measures (:class:`~vitruvian.measures.Measure`: posture measures averaged
            over the steps) and/or motion measures (:class:`~vitruvian.motion.MotionMeasure`,
            e.g. :class:`TorqueEffort`, integrated over time).
        free: DOF groups or DOF names that move (default spine and right arm).
        fixed: ``{dof: value}`` held fixed [rad or m].
        initial: Start posture (State, (n_dof,) array or posture-file path); default neutral.
        duration: T [s], > 0.
        time_steps: ts ≥ 3 (DEFAULT 43, the example of Abdel-Malek et al. 2006).
        control_points: bc per DOF (DEFAULT 8, docs/assumptions.md).
        targets: ``{key: (x, y, z)}`` end positions [m] (may be given to ``solve`` instead).
        via: ``{key: [(x, y, z), ...]}`` via points [m] of a task that follows a path: by
            DEFAULT the end-effector passes them smoothly on Flash & Hogan's minimum-jerk
            via-point path (optimal via times).
        stop_at_via: Stop at each via point instead (straight minimum-jerk legs).
        path_tolerance: ε [m]: largest distance from the path at a step (DEFAULT 0.5 mm); the
            tube of every equality term.
        path: ``"minimum-jerk"`` (follow the path at every step) or ``"end"`` (reach the
            target at the last step only).
        rest_start, rest_end: Zero joint velocity at the start / end (keyword-only).
        obstacles: Environment obstacles kept clear of the body spheres at every step.
        self_collision: Keep the body's own spheres apart at every step.
        loads: External loads (:class:`~vitruvian.dynamics.PointMass`, ...).
        torque_limits: ``{dof: τ_max}`` [N·m]: constraints ``|τ| ≤ τ_max`` at every step.
        balance: Keep the ZMP inside the support polygon of the feet (shrunk by
            ``zmp_margin`` [m]) with f_z > 0, at every step.
        feet_tolerance: When a leg or pelvis DOF is free, the heel, toe tip and ankle of both
            feet stay within this distance [m] of where they start (DEFAULT 5 mm), and the
            ground reaction is shared between the feet (ZMP-based split) for the joint torques.
        gravity: [m/s²] along −z.
        look_at: Vision target [m] (default the first target).
    """

    def __init__(self, model: Model, tasks: Sequence[Task] = (),
                 objectives: Sequence[Measure] = (Discomfort(),), *,
                 free: Sequence[str] | None = ("spine", "right_arm"),
                 fixed: Mapping[str, float] | None = None, initial: Any = None,
                 duration: float = 1.0, time_steps: int = 43, control_points: int = 8,
                 targets: Mapping[str, Any] | None = None,
                 via: Mapping[str, Sequence[Any]] | None = None,
                 path_tolerance: float = 5e-4, path: str = "minimum-jerk",
                 stop_at_via: bool = False,
                 rest_start: bool = True, rest_end: bool = True,
                 obstacles: Sequence[Obstacle] = (), self_collision: bool = False,
                 loads: Sequence[Load] = (), torque_limits: Mapping[str, float] | None = None,
                 balance: bool = False, zmp_margin: float = 0.0,
                 feet_tolerance: float = 5e-3, gravity: float = GRAVITY,
                 look_at: Any = None) -> None:
        self.model = model
        self.duration = _check_positive(duration, "duration", "s")
        if isinstance(time_steps, bool) or not isinstance(time_steps, int) or time_steps < 3:
            raise ProblemError(f"time_steps must be a whole number ≥ 3; got {time_steps!r}.")
        self.time_steps = time_steps
        self.basis = BSplineBasis(control_points)
        if self.basis.n_control < 4 + int(rest_start) + int(rest_end) - 2:
            raise ProblemError("too few control points for the boundary conditions.")
        self.path_tolerance = _check_positive(path_tolerance, "path_tolerance", "m")
        self.feet_tolerance = _check_positive(feet_tolerance, "feet_tolerance", "m")
        self.rest_start, self.rest_end = bool(rest_start), bool(rest_end)
        if path not in ("minimum-jerk", "end"):
            raise ProblemError(f"path {path!r} is not known; expected 'minimum-jerk' (follow "
                               f"the path at every step) or 'end' (reach the target at the end "
                               f"only).")
        self.path_mode = path
        self.stop_at_via = bool(stop_at_via)
        self.gravity = float(gravity)
        self.tasks = tuple(tasks)
        #: The reach tasks among ``tasks`` (read by motion files and the viewer).
        self.reaches = tuple(t for t in self.tasks if isinstance(t, Reach))
        self.objectives = tuple(objectives)
        check_objectives(self.objectives, problem="motion",
                         example="Discomfort() or TorqueEffort()")
        self.obstacles = tuple(obstacles)
        self.self_collision = bool(self_collision)
        self.loads = tuple(loads)
        for load in self.loads:
            load_segment(model, load)      # validates names
        self.q_initial = np.array(initial_posture(model, initial), dtype=float)   # own copy
        self.free_indices, fixed_idx, fixed_q = select_dofs(model, free, fixed)
        self.q_initial[fixed_idx] = fixed_q[fixed_idx]
        outside = [model.dofs[i].name for i in range(model.n_dof)
                   if not model.lower[i] - 1e-9 <= self.q_initial[i] <= model.upper[i] + 1e-9]
        if outside:
            raise ProblemError(f"the start posture is outside the joint limits at {outside[:3]}; "
                               f"clamp it first.")
        self.torque_limits: dict[str, float] = {}
        for name, value in (torque_limits or {}).items():
            model.dof_index(name)
            self.torque_limits[name] = _check_positive(value, f"torque limit of {name!r}", "N·m")
        self.balance = bool(balance)
        self.zmp_margin = float(zmp_margin)
        legs = set(model.group_indices([g for g in ("pelvis", "right_leg", "left_leg")
                                        if g in model.groups]).tolist()) \
            if "pelvis" in model.groups else set()
        self.feet_supported = bool(legs & set(self.free_indices.tolist()))
        kin0 = Kinematics(model, self.q_initial)
        self.feet_start = {f"{side}_{pt}": np.asarray(kin0.position(f"{side}_{pt}"), dtype=float)
                           for side in ("right", "left") for pt in FOOT_POINTS} \
            if (self.balance or self.feet_supported) else {}
        self.support = support_polygon(model, self.q_initial) if (
            self.balance or self.feet_supported) else None
        self.spheres = body_spheres(model) if (self.obstacles or self.self_collision) else []
        self.pairs = moving_pairs(model, self.spheres, collision_pairs(model, self.spheres),
                                  self.free_indices) if self.self_collision else []
        self.all_tasks: tuple[Task, ...] = self.tasks + self._keyword_tasks()
        check_tasks(model, self.all_tasks)
        self.look_at = None if look_at is None else np.array(as_vector3(look_at, "look_at"))
        # Time grid (normalised) and basis matrices mapping the design variables to q, q', q''.
        self.s = np.linspace(0.0, 1.0, time_steps)
        self.times = self.s * self.duration
        self._layout()
        self._init_sessions()
        self._build_from_description()
        # the problem's default targets and via points, validated against the tasks
        self.default_targets: dict[str, np.ndarray] = {}
        for key, value in (targets or {}).items():
            entry = self._params.find(key, "target")
            if entry is None:
                raise UnknownNameError("target", key, self._params.keys("target"))
            self.default_targets[key] = entry.parameter.value(value, f"target for {key!r}")
        self.via: dict[str, list[np.ndarray]] = {}
        for key, points in (via or {}).items():
            if key not in self._followers:
                raise UnknownNameError("target", key, list(self._followers),
                                       where="via points")
            self.via[key] = [np.array(as_vector3(v, f"via point of {key!r}")) for v in points]

    def _keyword_tasks(self) -> tuple[Task, ...]:
        """The tasks the problem's keywords add (obstacles, self-collision, feet, dynamics)."""
        out: list[Task] = []
        if self.obstacles:
            out.append(ObstacleClearance(self.obstacles))
        if self.self_collision:
            out.append(SelfCollision())
        if self.feet_supported:
            out.append(FeetInPlace(tuple((n, tuple(p)) for n, p in self.feet_start.items()),
                                   self.feet_tolerance))
        if self.torque_limits:
            out.append(TorqueLimits(tuple(self.torque_limits.items())))
        if self.balance:
            assert self.support is not None     # set whenever balance is on
            A, b = polygon_halfplanes(self.support, self.zmp_margin)
            weight = (self.model.total_mass + sum(getattr(ld, "mass", 0.0)
                                                  for ld in self.loads)) * max(self.gravity, 1.0)
            out.append(Balance(tuple((float(A[k, 0]), float(A[k, 1]), float(b[k]))
                                     for k in range(len(b))), weight))
        return tuple(out)

    # ------------------------------------------------------------------ sessions
    _SESSION_ATTRIBUTES = (*SessionOwner._SESSION_ATTRIBUTES, "_cache_lock")

    def _init_sessions(self) -> None:
        super()._init_sessions()
        self._cache_lock = threading.Lock()

    def session(self) -> Any:
        """A new solver session: it owns the compiled functions' buffers and the last
        solution (:class:`~vitruvian.motion.session.MotionSession`)."""
        from vitruvian.motion.session import MotionSession

        return self._register_session(MotionSession(self))

    # ------------------------------------------------------------------ construction helpers
    def _layout(self) -> None:
        """Which control-point rows are variables; P = S X + P0 (rows = control points)."""
        bc = self.basis.n_control
        first = 2 if self.rest_start else 1
        last = bc - 2 if self.rest_end else bc - 1      # last variable row
        rows = list(range(first, last + 1))
        S = np.zeros((bc, len(rows)))
        for c, r in enumerate(rows):
            S[r, c] = 1.0
        if self.rest_end:
            S[bc - 1, len(rows) - 1] = 1.0
        fixed_rows = np.zeros(bc)
        fixed_rows[0] = 1.0
        if self.rest_start:
            fixed_rows[1] = 1.0
        self._S = S
        self._fixed_rows = fixed_rows                     # P0 = fixed_rows ⊗ q0
        self.n_rows = len(rows)
        T = self.duration
        self._N = [self.basis.matrix(self.s, d) / T**d for d in range(3)]
        self._NS = [N @ S for N in self._N]
        self._N0 = [N @ fixed_rows for N in self._N]      # (ts,) weights of q0
        self._NS_stack = np.stack(self._NS)                                  # (3, ts, R)
        # _z in one product: [NS_q NS_dq NS_ddq] (ts, 3R) times blockdiag(X, X, X)
        self._NS_wide = np.hstack(self._NS)
        q0 = self.q_initial[self.free_indices]
        self._Z0 = np.hstack([np.outer(N0, q0) for N0 in self._N0])          # (ts, 3 nf)
        R = self.n_rows
        self._basis_products = np.einsum("djr,ejs->dejrs", self._NS_stack,
                                         self._NS_stack).reshape(3, 3, len(self.s), R * R)

    @property
    def n_free(self) -> int:
        return len(self.free_indices)

    @property
    def n_variables(self) -> int:
        return self.n_rows * self.n_free

    @property
    def dynamic(self) -> bool:
        """Whether a task or measure reads the joint torques (inverse dynamics per step)."""
        return self._uses_dynamics

    @property
    def start_positions(self) -> dict[str, np.ndarray]:
        """Where the point of each task with a target is at the start posture [m] (where the
        path of a path-following task starts)."""
        return {k: v.copy() for k, v in self._starts.items()}

    def control_points(self, x: np.ndarray) -> np.ndarray:
        """All control points (bc, n_dof) [rad] for design variables ``x``."""
        X = np.reshape(x, (self.n_rows, self.n_free), order="F")
        P = np.tile(self.q_initial, (self.basis.n_control, 1))
        P[:, self.free_indices] = self._S @ X + np.outer(self._fixed_rows,
                                                         self.q_initial[self.free_indices])
        return P

    def _torque_scale(self) -> np.ndarray:
        names = self.model.dof_names
        return np.array([self.torque_limits.get(n, DEFAULT_TORQUE_LIMIT) for n in names])

    def _full(self, values: Any, q_start: Any) -> Any:
        """A CasADi column of all DOFs: free entries from ``values``, the rest from the start
        posture ``q_start`` (a parameter, so a new start posture reuses the compiled code)."""
        q = casadi.SX(q_start)
        for k, i in enumerate(self.free_indices):
            q[int(i)] = values[k]
        return q

    def _full_rate(self, values: Any) -> Any:
        q = casadi.SX.zeros(self.model.n_dof, 1)
        for k, i in enumerate(self.free_indices):
            q[int(i)] = values[k]
        return q

    def _dynamics(self, q: Any, dq: Any, ddq: Any, kin: Kinematics) -> tuple[Any, Any, Any]:
        """Torques (with the feet carrying the ground reaction when the legs move), ground
        force and moment about the origin (what the floor must supply)."""
        result = rnea(self.model, q, dq, ddq, loads=self.loads, gravity=self.gravity,
                      kinematics=kin)
        tau, f, n = result.tau, result.root_force, result.root_moment
        if self.feet_supported:
            tau = self._feet_correction(tau, f, n, kin)
        return tau, f, n

    def _feet_correction(self, tau: Any, f: Any, n: Any, kin: Kinematics) -> Any:
        """Apply the ground wrench at the feet, split by the ZMP's position between the ankles
        (DEFAULT linear split, clipped to [0, 1]); the root residual becomes zero."""
        model = self.model
        symbolic = not isinstance(tau, np.ndarray)
        right = self.feet_start["right_ankle"][:2]
        left = self.feet_start["left_ankle"][:2]
        axis = right - left
        if symbolic:
            zx, zy = -n[1] / f[2], n[0] / f[2]
        else:
            zx, zy = -n[..., 1] / f[..., 2], n[..., 0] / f[..., 2]
        share = ((zx - left[0]) * axis[0] + (zy - left[1]) * axis[1]) / float(axis @ axis)
        share = casadi.fmin(casadi.fmax(share, 0.0), 1.0) if symbolic else \
            np.clip(share, 0.0, 1.0)
        prismatic = model._index["prismatic"]
        for side, weight in (("right", share), ("left", 1.0 - share)):
            foot = model.segment(f"{side}_foot")
            for i in model.ancestors(foot.parent_dof):
                P = kin.axis_frame(i)
                z = P[:3, 2] if symbolic else P[..., :3, 2]
                a = P[:3, 3] if symbolic else P[..., :3, 3]
                corr = _dot(z, f) if prismatic[i] else _dot(z, n - _cross(a, f))
                if symbolic:
                    tau[i] = tau[i] - weight * corr
                else:
                    tau[..., i] = tau[..., i] - weight * corr
        return tau

    # ------------------------------------------------------------------ the NLP
    def _build(self) -> None:
        """The per-step function (every task's terms and every measure at one step), the
        rows kept at each step, the parameter layout and the compiled code."""
        model, ts, nf = self.model, self.time_steps, self.n_free
        qf, dqf, ddqf = (casadi.SX.sym(name, nf) for name in ("q", "dq", "ddq"))
        rates = casadi.vertcat(dqf, ddqf)
        q_start = casadi.SX.sym("q_start", model.n_dof)
        q = self._full(qf, q_start)
        kin = Kinematics(model, q)
        context = MotionContext(model, q, dq=self._full_rate(dqf), ddq=self._full_rate(ddqf),
                                free=self.free_indices, times=self.times,
                                dynamics=self._dynamics, torque_scale=self._torque_scale(),
                                q_start=q_start, kinematics=kin, spheres=self.spheres,
                                pairs=self.pairs)
        steps = [context.at_step(j) for j in range(ts)]
        # where each task applies, and its step of reference for parameters and terms
        active = []
        for task in self.all_tasks:
            mask = np.array([bool(task.active(c)) for c in steps])
            if not mask.any():
                raise ProblemError(f"task {task.task_key!r} applies at no time step of the "
                                   f"motion.")
            active.append(mask)
        first = [int(np.flatnonzero(mask)[0]) for mask in active]
        declared = [(t, tuple(t.parameters(steps[j])))
                    for t, j in zip(self.all_tasks, first, strict=True)]
        self._params = ParameterSet([(t, [p for p in ps if p.refresh is None])
                                     for t, ps in declared], name="task_parameters")
        self._refreshed = ParameterSet([(t, [p for p in ps if p.refresh is not None])
                                        for t, ps in declared], name="refreshed")
        look = casadi.SX.sym("look_at", 3)
        p_step = casadi.vertcat(self._params.symbol, self._refreshed.symbol, look)
        self._n_given, self._n_refresh = self._params.size, self._refreshed.size

        # constraint rows: expression, bounds, report name, steps where they apply
        g_rows: list[Any] = []
        lbg: list[float] = []
        ubg: list[float] = []
        names: list[str] = []
        row_mask: list[np.ndarray] = []
        rate_free: list[bool] = []      # rows of q alone (exact curvature; left out at step 0)
        cost_terms: list[tuple[str, Any, np.ndarray]] = []
        errors: list[tuple[str, Any, int, np.ndarray]] = []   # key, error, task index, mask
        tube = np.sqrt(3.0) / (TUBE_SHARE * self.path_tolerance)
        self._followers: dict[str, int] = {}
        for index, (task, mask, j0) in enumerate(zip(self.all_tasks, active, first,
                                                     strict=True)):
            key = task.task_key
            params = {**self._params.symbols(task), **self._refreshed.symbols(task)}
            error = task.target_error(steps[j0], params)
            target = self._params.find(key, "target")
            follows = error is not None and target is not None and bool(mask[1:].all()) \
                and int(casadi.vec(error).numel()) == target.parameter.size
            if follows:
                self._followers[key] = index
                if self.path_mode == "end":
                    mask = np.arange(ts) == ts - 1
            if error is not None:
                errors.append((key, casadi.vec(error), index, mask))
            for term in task.terms(steps[j0], params):
                if term.kind == "cost":
                    label = f"{key}:{term.label}" if term.label else key
                    cost_terms.append((label, term.weight * casadi.sum1(term.expr), mask))
                    continue
                if term.kind == "equality":
                    expr = (term.expr - term.lower) * tube
                    lower, upper = -1.0, 1.0
                    name = (("path:" if follows else "target:") + key) if error is not None \
                        else key
                else:
                    expr, lower, upper = term.expr, float(term.lower), float(term.upper)
                    name = key
                for r in range(term.size):
                    row = expr[r]
                    on_q = not casadi.depends_on(row, rates)
                    g_rows.append(row)
                    lbg.append(lower)
                    ubg.append(upper)
                    names.append(name)
                    rate_free.append(on_q)
                    row_mask.append(mask & (np.arange(ts) > 0) if on_q else mask)

        # objective terms: measures, then the tasks' costs
        term_names: list[str] = []
        term_exprs: list[Any] = []
        step_weights: list[np.ndarray] = []
        residuals: list[Any] = []
        residual_owner: list[int] = []
        average = np.full(ts, 1.0 / ts)
        trapezoid = np.full(ts, 1.0 / (ts - 1)) * self.duration
        trapezoid[[0, -1]] *= 0.5
        for o in self.objectives:
            term_names.append(o.name)
            if isinstance(o, MotionMeasure):     # the motion form of a measure: an integral
                r = o.residual(context)
                value = casadi.sumsqr(r) if r is not None else o.integrand(context)
                if r is not None:
                    residuals.append(casadi.vec(r))
                    residual_owner.extend([len(term_exprs)] * int(casadi.vec(r).numel()))
                term_exprs.append(value)
                step_weights.append(o.weight * trapezoid)
            else:                                # a posture measure: the mean over the steps
                term_exprs.append(o.value(model, q, dofs=self.free_indices,
                                          q_initial=q_start, look_at=look))
                step_weights.append(o.weight * average)
        for label, expr, mask in cost_terms:
            term_names.append(label)
            term_exprs.append(expr)
            step_weights.append(np.where(mask, 1.0 / ts, 0.0))
        self._term_names = term_names
        self._step_weights = np.array(step_weights)                  # (n_terms, ts)
        self._uses_dynamics = context.uses_dynamics

        # the per-step function
        n_terms = len(term_exprs)
        terms_v = casadi.vertcat(*term_exprs)
        empty = casadi.SX(0, 1)
        g = casadi.vertcat(*g_rows) if g_rows else empty
        z = casadi.vertcat(qf, dqf, ddqf)
        wts = casadi.SX.sym("weights", n_terms)
        lam = casadi.SX.sym("lam", g.numel())
        gn = set(residual_owner)
        phi = casadi.dot(wts, terms_v)
        exact = sum((wts[k] * term_exprs[k] for k in range(n_terms) if k not in gn),
                    casadi.SX(0))
        curved = [k for k in range(len(g_rows)) if rate_free[k]]
        constraint_term = sum((lam[k] * g_rows[k] for k in curved), casadi.SX(0))
        # The measures' curvature (convexified per step outside) and the constraints'
        # curvature (kept exact: the path tube bends, and its curvature is what keeps full
        # steps inside it) as two outputs; w.r.t. q only unless a measure reads the rates.
        self._hessian_blocks = 3 if casadi.depends_on(exact, rates) else 1
        wrt = qf if self._hessian_blocks == 1 else z
        residual = casadi.vertcat(*residuals) if residuals else empty
        self._n_residual = int(residual.numel())
        self._residual_owner = np.array(residual_owner, dtype=int)
        self._has_exact_terms = len(gn) < n_terms
        outputs = [terms_v, g, casadi.gradient(phi, z),
                   casadi.jacobian(g, z) if g.numel() else casadi.SX(0, z.numel()),
                   casadi.hessian(exact, wrt)[0], casadi.hessian(constraint_term, qf)[0],
                   residual,
                   casadi.jacobian(residual, z) if residual.numel() else casadi.SX(0, z.numel())]
        self._step = casadi.Function("vt_motion_step", [z, p_step, q_start, wts, lam], outputs)
        self._step_value = casadi.Function("vt_motion_value", [z, p_step, q_start], [terms_v, g])

        # rows kept at each step (row-major: step j, then row k)
        m = len(g_rows)
        mask_matrix = np.array(row_mask, dtype=bool).reshape(m, ts)
        kept = [(j, k) for j in range(ts) for k in range(m) if mask_matrix[k, j]]
        self._n_rows_step = m
        self._rows_kept = np.array([j * m + k for j, k in kept], dtype=int)
        self._row_steps = np.array([j for j, _ in kept], dtype=int)
        self._kinds = [(names[k], j) for j, k in kept]
        self._lbg = np.array([lbg[k] for _, k in kept], dtype=float)
        self._ubg = np.array([ubg[k] for _, k in kept], dtype=float)
        refreshing = {e.key for e in self._refreshed.entries}
        self._refresh_rows = np.array([i for i, (j, k) in enumerate(kept)
                                       if names[k] in refreshing], dtype=int)
        self._lbx = np.repeat(model.lower[self.free_indices], self.n_rows)  # DOF-major blocks
        self._ubx = np.repeat(model.upper[self.free_indices], self.n_rows)

        # target errors: reported per task, tracked by the initial guess
        self._errors = [(key, int(e.numel()), index, mask) for key, e, index, mask in errors]
        error_expr = casadi.vertcat(*[e for _, e, _, _ in errors]) if errors else empty
        self._error_fn = casadi.Function("vt_motion_errors", [qf, p_step, q_start],
                                         [error_expr, casadi.jacobian(error_expr, qf)])
        # where each path starts: the point at the start posture (error = point − target)
        zero = np.zeros(p_step.numel())
        e0 = np.asarray(self._error_fn(self.q_initial[self.free_indices], zero,
                                       self.q_initial)[0]).ravel()
        self._starts: dict[str, np.ndarray] = {}
        offset = 0
        for key, size, _, _ in self._errors:
            entry = self._params.find(key, "target")
            if entry is not None and entry.parameter.size == size:
                self._starts[key] = e0[offset:offset + size].copy()
            offset += size

        from vitruvian._codegen import mapped_native_function, native_function

        size = self._step.n_instructions()
        level = "-O1" if size < 200_000 else "-O0"
        # One native call evaluates every time step (a serial map over the steps). These are
        # templates: each session makes its own instances (its own buffers) from them.
        self._step_native = mapped_native_function(self._step, ts, optimisation=level)
        self._value_native = mapped_native_function(self._step_value, ts, optimisation=level)
        self._track_native = native_function(self._error_fn, optimisation="-O1")
        self._report_native: Any = None
        # the target errors of every step in one call (the result's path errors)
        self._errors_native = mapped_native_function(self._error_fn, ts, optimisation="-O1")

    def _report_template(self) -> Any:
        """Compiled report of every step in one call: torques (n_dof, ts) [N·m], ground force
        and moment from (q, dq, ddq) side by side (built on first use, shared by sessions)."""
        with self._cache_lock:
            if self._report_native is None:
                from vitruvian._codegen import mapped_native_function

                n = self.model.n_dof
                q, dq, ddq = (casadi.SX.sym(name, n) for name in ("q", "dq", "ddq"))
                kin = Kinematics(self.model, q)
                tau, f, m = self._dynamics(q, dq, ddq, kin)
                self._report_native = mapped_native_function(casadi.Function(
                    "vt_motion_report", [q, dq, ddq], [tau, f, m]), self.time_steps,
                    optimisation="-O1")
            return self._report_native

    # ------------------------------------------------------------------ parameters
    def _given(self, targets: Mapping[str, Any] | None, orientations: Mapping[str, Any] | None,
               values: Mapping[str, Mapping[str, Any]] | None) -> dict[tuple[str, str], Any]:
        given: dict[tuple[str, str], Any] = {}
        for key, value in (targets or {}).items():
            given[(key, "target")] = value
        for key, value in (orientations or {}).items():
            given[(key, "direction")] = value
        for key, entries in (values or {}).items():
            if not isinstance(entries, Mapping):
                raise ProblemError(f"values[{key!r}] must be a mapping {{parameter name: "
                                   f"value}}; got {entries!r}.")
            for name, value in entries.items():
                given[(key, str(name))] = value
        return given

    def _base_parameters(self, targets: Mapping[str, Any] | None = None,
                         orientations: Mapping[str, Any] | None = None,
                         values: Mapping[str, Mapping[str, Any]] | None = None) -> np.ndarray:
        defaults = {(k, "target"): v for k, v in self.default_targets.items()}
        return self._params.values(self._given(targets, orientations, values),
                                   defaults=defaults)

    def library_parameters(self, targets: Mapping[str, Any] | None = None, *,
                           orientations: Mapping[str, Any] | None = None,
                           values: Mapping[str, Mapping[str, Any]] | None = None
                           ) -> np.ndarray:
        """The task-parameter vector of these targets (validated; defaults filled in), the
        space in which a :class:`~vitruvian.motion.MotionLibrary` finds the nearest motion."""
        return np.array(self._base_parameters(targets, orientations, values), dtype=float)

    def paths(self, targets: Mapping[str, Any] | None = None) -> dict[str, MinimumJerkPath]:
        """The paths of the path-following tasks for these targets (validated)."""
        return self._paths(self._base_parameters(targets))

    def _paths(self, base: np.ndarray) -> dict[str, MinimumJerkPath]:
        out = {}
        for key in self._followers:
            entry = self._params.find(key, "target")
            assert entry is not None
            out[key] = MinimumJerkPath.between(self._starts[key], base[entry.rows],
                                               self.via.get(key, ()), smooth=not self.stop_at_via)
        return out

    def _look(self, base: np.ndarray, look_at: Any) -> np.ndarray:
        if look_at is not None:
            return np.array(as_vector3(look_at, "look_at"))
        if self.look_at is not None:
            return np.array(self.look_at)
        for key, _, _, _ in self._errors:          # the first task with a target
            entry = self._params.find(key, "target")
            if entry is not None:
                return np.array(base[entry.rows])
        return np.array(DEFAULT_LOOK_AT)

    def step_parameters(self, targets: Mapping[str, Any] | None = None, *,
                        orientations: Mapping[str, Any] | None = None,
                        values: Mapping[str, Mapping[str, Any]] | None = None,
                        look_at: Any = None) -> tuple[np.ndarray, dict[str, MinimumJerkPath]]:
        """The task parameters at every step, shape (time_steps, n), and the paths.

        Columns: the given parameters (a path-following task's target replaced by its path at
        each step), the refreshed ones (mesh contacts, filled by the solver loop), the
        looked-at point.
        """
        base = self._base_parameters(targets, orientations, values)
        paths = self._paths(base)
        P = np.zeros((self.time_steps, self._n_given + self._n_refresh + 3))
        P[:, :self._n_given] = base
        for key, path in paths.items():
            entry = self._params.find(key, "target")
            assert entry is not None
            P[:, entry.rows] = path.evaluate(self.s)
        P[:, self._n_given + self._n_refresh:] = self._look(base, look_at)
        return P, paths

    def with_contacts(self, P: np.ndarray, postures: np.ndarray) -> np.ndarray:
        """``P`` with the refreshed parameters (mesh contacts) queried at each step's posture
        (time_steps, n_dof)."""
        if not self._n_refresh:
            return P
        out = np.array(P)
        start = self._n_given
        for j, q in enumerate(postures):
            refreshed = self._refreshed.refreshed(np.asarray(q, dtype=float))
            out[j, start:start + self._n_refresh] = self._refreshed.values({},
                                                                           refreshed=refreshed)
        return out

    @staticmethod
    def pack(P: np.ndarray, scale: float) -> np.ndarray:
        """The parameter vector the solver passes around: per-step parameters, then S."""
        return np.concatenate([np.ravel(P), [float(scale)]])

    def unpack(self, p: np.ndarray) -> tuple[np.ndarray, float]:
        """``(per-step parameters (time_steps, n), objective scale S)`` of a vector."""
        return np.reshape(p[:-1], (self.time_steps, -1)), float(p[-1])

    # ------------------------------------------------------------------ numbers
    def _z(self, x: np.ndarray) -> np.ndarray:
        """(ts, 3 nf): q, q̇, q̈ of the free DOFs at every step."""
        X = np.reshape(x, (self.n_rows, self.n_free), order="F")
        return self._NS_wide @ np.kron(np.eye(3), X) + self._Z0

    def step_postures(self, x: np.ndarray) -> np.ndarray:
        """The whole posture at every time step, shape (time_steps, n_dof)."""
        Q = np.tile(self.q_initial, (self.time_steps, 1))
        Q[:, self.free_indices] = self._z(x)[:, :self.n_free]
        return Q

    def initial_guess(self, P: np.ndarray, *, track: Any = None) -> np.ndarray:
        """Design variables that track the tasks' targets by damped least-squares IK from the
        start posture (a path-following task along its path at every step; a task applied at
        given times along a minimum-jerk approach to its target, reached at its first time),
        fitted by the splines (least squares) and clipped to the limits.

        Args:
            P: Per-step parameters (:meth:`step_parameters`).
            track: The compiled error function to use (a session's); default the problem's.
        """
        track = self._track_native if track is None else track
        nf, ts = self.n_free, self.time_steps
        lower = self.model.lower[self.free_indices]
        upper = self.model.upper[self.free_indices]
        span = upper - lower
        G, rows = self._guess_targets(P)
        q = self.q_initial[self.free_indices].copy()
        Q = np.empty((ts, nf))
        Q[0] = q
        for j in range(1, ts):
            chosen = rows[j]
            if chosen.size:
                for _ in range(2):
                    e, J = (np.array(v) for v in track(q, G[j], self.q_initial))
                    e, J = e.ravel()[chosen], J[chosen]
                    Jw = J * span                       # scale columns by the joint ranges
                    step = -Jw.T @ np.linalg.solve(Jw @ Jw.T + 1e-4 * np.eye(len(e)), e)
                    q = np.clip(q + span * step, lower, upper)
            Q[j] = q
        rhs = Q - np.outer(self._N[0] @ self._fixed_rows, self.q_initial[self.free_indices])
        X, *_ = np.linalg.lstsq(self._N[0] @ self._S, rhs, rcond=None)
        x = np.ravel(X, order="F")
        return np.clip(x, self._lbx, self._ubx)

    def _guess_targets(self, P: np.ndarray) -> tuple[np.ndarray, list[np.ndarray]]:
        """Per-step parameters for the initial guess and the error rows tracked at each step."""
        G = np.array(P)
        rows: list[list[int]] = [[] for _ in range(self.time_steps)]
        offset = 0
        for key, size, _, mask in self._errors:
            steps = np.flatnonzero(mask)
            if key in self._followers:
                tracked = np.arange(1, self.time_steps)
            else:
                tracked = np.arange(1, int(steps[-1]) + 1)
                entry = self._params.find(key, "target")
                if entry is not None and key in self._starts:
                    start, goal = self._starts[key], P[0, entry.rows]
                    reach_at = max(float(self.times[steps[0]]), 1e-9)
                    share = minimum_jerk_profile(np.clip(self.times / reach_at, 0.0, 1.0))
                    G[:, entry.rows] = start + np.outer(share, goal - start)
            for j in tracked:
                rows[int(j)].extend(range(offset, offset + size))
            offset += size
        return G, [np.array(r, dtype=int) for r in rows]

    # ------------------------------------------------------------------ solving
    def solve(self, targets: Mapping[str, Any] | None = None, *,
              options: MotionOptions | None = None, initial_guess: Any = None,
              allow_failure: bool = False, orientations: Mapping[str, Any] | None = None,
              values: Mapping[str, Mapping[str, Any]] | None = None,
              look_at: Any = None) -> MotionResult:
        """Predict the motion to these targets (with the calling thread's default session).

        Args:
            targets: ``{key: (x, y, z)}`` [m]; defaults from the problem.
            options: :class:`MotionOptions`.
            initial_guess: Design variables (``n_variables``,), a previous
                :class:`MotionResult` or a :class:`~vitruvian.motion.MotionLibrary` (the
                motion of its nearest targets); default an IK track of the paths.
            allow_failure: Return a non-converged result instead of raising.
            orientations: ``{key: direction}`` for orientation tasks.
            values: ``{task key: {parameter name: value}}`` for other task parameters.
            look_at: The point the vision measure looks at [m].

        Raises:
            NotConverged: the motion could not be found; the message lists the time steps
                whose path (or other) constraints are not met, ``.result`` holds the motion.

        The same call gives the same motion, whatever was solved before and in whichever
        thread (each thread solves with its own session).
        """
        return self.default_session().solve(
            targets, options=options, initial_guess=initial_guess, allow_failure=allow_failure,
            orientations=orientations, values=values, look_at=look_at)

    def evaluate(self, x: np.ndarray, p: np.ndarray) -> tuple[float, np.ndarray, np.ndarray]:
        """Scaled objective, constraint vector and the unscaled weighted terms at ``x``
        (with the calling thread's default session)."""
        return self.default_session().evaluate(x, p)

    def derivatives(self, x: np.ndarray, p: np.ndarray, lam: np.ndarray) -> tuple:
        """f, ∇f, g, ∂g/∂x and the structured Hessian of the Lagrangian at ``x`` (with the
        calling thread's default session)."""
        return self.default_session().derivatives(x, p, lam)

    def torques(self, q: np.ndarray, dq: np.ndarray, ddq: np.ndarray) -> np.ndarray:
        """Joint torques (ts, n_dof) [N·m] of a motion with this problem's loads and support."""
        return self.default_session().torques(q, dq, ddq)

    def ipopt_reference(self, targets: Mapping[str, Any] | None = None, *,
                        tolerance: float = 1e-8, x0: np.ndarray | None = None,
                        max_iterations: int = 3000) -> dict[str, Any]:
        """The same NLP (per-step functions, bounds, scaling, initial guess) solved by IPOPT
        with exact derivatives: the reference optimum that the SQP is checked and benchmarked
        against (slow: seconds for the 43-step reach).

        Returns:
            ``{"objective", "iterations", "wall_time" [s], "success", "x"}``; the objective
            is unscaled, as :attr:`MotionResult.objective`; ``x`` the design variables.
        """
        import time

        session = self.session()
        P, _ = self.step_parameters(targets)
        guess = session.initial_guess(P)      # the objective scale is the IK track's
        P = self.with_contacts(P, self.step_postures(guess))
        f0, _, _ = session.evaluate(guess, self.pack(P, 1.0))
        x0 = guess if x0 is None else np.clip(np.asarray(x0, dtype=float), self._lbx, self._ubx)
        nf, rows, ts = self.n_free, self.n_rows, self.time_steps
        x = casadi.SX.sym("x", self.n_variables)
        X = casadi.reshape(x, rows, nf)
        q0 = self.q_initial[self.free_indices]
        Z = [casadi.mtimes(casadi.DM(NS), X) + casadi.DM(np.outer(N0, q0))
             for NS, N0 in zip(self._NS, self._N0, strict=True)]
        f = casadi.SX(0)
        g: list[Any] = []
        m = self._n_rows_step
        for j in range(ts):
            zj = casadi.vertcat(Z[0][j, :].T, Z[1][j, :].T, Z[2][j, :].T)
            terms, gj = self._step_value(zj, P[j], self.q_initial)
            f += casadi.dot(casadi.DM(self._step_weights[:, j]), terms) / f0
            keep = [int(r - j * m) for r in self._rows_kept if j * m <= r < (j + 1) * m]
            if keep:
                g.append(gj[keep])
        solver = casadi.nlpsol("vt_motion_reference", "ipopt",
                               {"x": x, "f": f, "g": casadi.vertcat(*g) if g else casadi.SX(0, 1)},
                               {"ipopt.print_level": 0, "print_time": 0,
                                "ipopt.tol": float(tolerance),
                                "ipopt.max_iter": int(max_iterations)})
        started = time.perf_counter()
        out = solver(x0=x0, lbx=self._lbx, ubx=self._ubx, lbg=self._lbg, ubg=self._ubg)
        stats = solver.stats()
        return {"objective": float(out["f"]) * f0, "iterations": int(stats["iter_count"]),
                "wall_time": time.perf_counter() - started, "success": bool(stats["success"]),
                "x": np.array(out["x"], dtype=float).ravel()}

    def failure_text(self, result: MotionResult) -> str:
        """A one-line explanation naming the time steps that cannot be met."""
        parts = []
        for key, steps in result.infeasible_steps.items():
            shown = ", ".join(str(s) for s in steps[:12]) + (" ..." if len(steps) > 12 else "")
            if key.startswith(("path:", "target:")):
                kind, name = key.split(":", 1)
                worst = float(np.max(np.asarray(result.path_errors[name])[steps])) \
                    if name in result.path_errors else 0.0
                what = "path" if kind == "path" else "target"
                parts.append(f"the {what} of {name!r} cannot be met at time steps {shown} of "
                             f"{self.time_steps} (worst {worst * 1000:.1f} mm off)")
            else:
                parts.append(f"{key} constraints violated at time steps {shown}")
        detail = "; ".join(parts) if parts else result.message
        return f"motion {result.status.value} ({result.message}): {detail}"

    def collision_warnings(self, postures: np.ndarray) -> list[str]:
        """One line per body segment inside an obstacle (deeper than 1 mm) at some step of
        the motion (every body sphere is checked, free or not)."""
        from vitruvian.posture.spheres import collisions

        if not self.obstacles:
            return []
        spheres = self.spheres or body_spheres(self.model)
        worst: dict[tuple[str, int], tuple[float, list[int]]] = {}
        for j, q in enumerate(np.atleast_2d(postures)):
            for c in collisions(self.model, q, spheres, self.obstacles):
                depth, steps = worst.get((c.segment, c.obstacle), (0.0, []))
                worst[(c.segment, c.obstacle)] = (max(depth, c.depth), steps + [j])
        return [f"{segment} is {depth * 1000:.0f} mm inside obstacle {m} at steps "
                f"{steps[0]}–{steps[-1]}" for (segment, m), (depth, steps) in worst.items()]


def _dot(a: Any, b: Any) -> Any:
    if isinstance(a, np.ndarray) and isinstance(b, np.ndarray):
        return np.sum(a * b, axis=-1)
    return casadi.dot(a, b)


def _cross(a: Any, b: Any) -> Any:
    if isinstance(a, np.ndarray) and isinstance(b, np.ndarray):
        return np.cross(a, b)
    return casadi.cross(a, b)


def frame_measures(model: Model, q: np.ndarray, *, dofs: Any = None, q_initial: Any = None,
                   look_at: Any = None) -> dict[str, np.ndarray]:
    """The reported posture measures (:data:`vitruvian.measures.REPORTED_MEASURES`) at every
    frame, ``{name: (ts,)}`` (batched numpy)."""
    q = np.asarray(q, dtype=float)
    q_initial = model.neutral if q_initial is None else np.asarray(q_initial, dtype=float)
    values = measures.reported_measures(model, q, dofs=dofs,
                                        q_initial=np.broadcast_to(q_initial, q.shape),
                                        look_at=look_at)
    return {name: np.asarray(v) for name, v in values.items()}


__all__ = ["DEFAULT_TORQUE_LIMIT", "FOOT_POINTS", "MotionProblem", "frame_measures"]
