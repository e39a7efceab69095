r"""The task protocol at the time steps of a motion.

A :class:`~vitruvian.motion.MotionProblem` applies the tasks of :mod:`vitruvian.tasks` (the same
objects a :class:`~vitruvian.posture.PostureProblem` takes) at every time step, the way one cost
list serves inverse kinematics and trajectories. What a task sees at a step is a
:class:`MotionContext`: the posture context of :class:`vitruvian.tasks.Context` plus the joint
rates, the step's time and, on demand, the joint torques and the ground reaction of the motion.

When a task applies:

- by default at every step after the start (the start posture is given, so a constraint on the
  posture alone cannot change there; a term that reads the rates or torques applies at the
  start too);
- :class:`At` applies a task at chosen instants only: ``At(Reach("right_index_tip"), time=1.0)``
  puts the tip on its target at the end and leaves it free before; a second ``At`` with its own
  key and an earlier time makes a via point.

The tasks the problem's keywords add (feet kept where they stand, joint-torque limits, balance)
are written here with the same protocol.
"""

from __future__ import annotations

import copy
import math
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import casadi
import numpy as np

from vitruvian import _backend as B
from vitruvian.errors import ProblemError
from vitruvian.model import Model
from vitruvian.tasks.base import Context, Parameter, Task, Term

__all__ = ["At", "Balance", "FeetInPlace", "MotionContext", "TorqueLimits"]


class MotionContext(Context):
    """What a task or a motion measure may read at one time step of a motion.

    Everything of :class:`vitruvian.tasks.Context` (``q``, ``kinematics``, ``free``, spheres,
    ``step``, ``n_steps``), and:

    Attributes:
        dq, ddq: Joint velocities and accelerations, CasADi columns (n_dof, 1) [rad/s, rad/s²]
            (zero entries for the DOFs that do not move), or numbers (..., n_dof).
        times: The time of every step (n_steps,) [s].
        duration: The motion's duration T [s].
        q_start: The start posture (n_dof,) (a parameter of the compiled code).
        torque_scale: Per-DOF torque normaliser (n_dof,) [N·m]: the problem's torque limits,
            100 N·m where none is given.
    """

    def __init__(self, model: Model, q: Any, *, dq: Any, ddq: Any,
                 free: Sequence[int] | np.ndarray, times: np.ndarray,
                 dynamics: Callable[[Any, Any, Any, Any], tuple[Any, Any, Any]],
                 torque_scale: np.ndarray, q_start: Any = None, kinematics: Any = None,
                 spheres: Sequence[Any] = (), pairs: Sequence[tuple[int, int]] = (),
                 step: int | None = None) -> None:
        super().__init__(model, q, free=free, kinematics=kinematics, spheres=spheres,
                         pairs=pairs, step=step, n_steps=len(times))
        self.dq, self.ddq = dq, ddq
        self.times = np.asarray(times, dtype=float)
        self.duration = float(self.times[-1]) if len(self.times) else 0.0
        self.q_start = q_start
        self.torque_scale = np.asarray(torque_scale, dtype=float)
        self._dynamics_fn = dynamics
        # shared by the per-step copies (at_step): one dynamics expression per posture
        self._shared: dict[str, Any] = {}

    def at_step(self, step: int) -> MotionContext:
        """The same symbolic step seen as step ``step`` (for :meth:`Task.active`)."""
        other = copy.copy(self)
        other.step = int(step)
        return other

    @property
    def time(self) -> float | None:
        """The step's time [s] (None when the context is not at a step)."""
        return None if self.step is None else float(self.times[self.step])

    @property
    def uses_dynamics(self) -> bool:
        """Whether some task or measure read the torques or the ground reaction."""
        return "dynamics" in self._shared

    def _wrench(self) -> tuple[Any, Any, Any]:
        if "dynamics" not in self._shared:
            self._shared["dynamics"] = self._dynamics_fn(self.q, self.dq, self.ddq,
                                                         self.kinematics)
        return self._shared["dynamics"]

    @property
    def torques(self) -> Any:
        """Joint torques [N·m] (forces [N] for prismatic DOFs) by inverse dynamics with the
        problem's loads, the feet carrying the ground reaction when the legs move."""
        return self._wrench()[0]

    @property
    def ground_force(self) -> Any:
        """The force the floor supplies to the body [N] (3,)."""
        return self._wrench()[1]

    @property
    def ground_moment(self) -> Any:
        """Its moment about the world origin [N·m] (3,)."""
        return self._wrench()[2]

    def joint_torques(self, dofs: Sequence[int] | np.ndarray | None = None, *,
                      normalised: bool = False) -> Any:
        """The torques of ``dofs`` (default the free DOFs), optionally divided by
        :attr:`torque_scale`: a CasADi column, or numbers (..., len(dofs))."""
        index = [int(i) for i in (self.free if dofs is None else dofs)]
        tau = self.torques
        scale = self.torque_scale[index] if normalised else np.ones(len(index))
        if B.is_symbolic(tau):
            return casadi.vertcat(*[tau[i] / float(s) for i, s in zip(index, scale,
                                                                       strict=True)])
        return np.asarray(tau)[..., index] / scale

    @classmethod
    def at_rest(cls, model: Model, q: Any, *, free: Any = None, loads: Sequence[Any] = (),
                gravity: float | None = None) -> MotionContext:
        """A context of a posture held still (q̇ = q̈ = 0): what a motion measure gives for
        a single posture (static torques)."""
        from vitruvian.dynamics.rnea import GRAVITY, rnea

        g = GRAVITY if gravity is None else float(gravity)
        if B.is_symbolic(q):
            zero: Any = casadi.SX.zeros(model.n_dof, 1)
        else:
            zero = np.zeros(np.shape(q))

        def dynamics(q_: Any, dq: Any, ddq: Any, kin: Any) -> tuple[Any, Any, Any]:
            out = rnea(model, q_, dq, ddq, loads=loads, gravity=g)
            return out.tau, out.root_force, out.root_moment

        return cls(model, q, dq=zero, ddq=zero,
                   free=np.arange(model.n_dof) if free is None else free,
                   times=np.zeros(1), dynamics=dynamics,
                   torque_scale=np.full(model.n_dof, DEFAULT_TORQUE_LIMIT))


#: [N·m] torque normaliser of the DOFs without a strength limit (DEFAULT, docs/assumptions.md).
DEFAULT_TORQUE_LIMIT = 100.0


def _motion_context(context: Context, what: str) -> MotionContext:
    if not isinstance(context, MotionContext):
        raise ProblemError(f"{what} applies to motion problems (it reads the joint rates or "
                           f"the time); use it in a vitruvian.motion.MotionProblem.")
    return context


def _as_tuple(value: Any) -> tuple[Any, ...]:
    if value is None:
        return ()
    if isinstance(value, (str, bytes)):
        raise ProblemError(f"expected a number or a list of numbers; got {value!r}.")
    if np.ndim(value) == 0:
        return (value,)
    return tuple(np.ravel(value).tolist())


@dataclass(frozen=True)
class At(Task):
    """Apply a task only at some instants of a motion (a target at the end, a via point).

    Give either ``time`` (seconds from the start; each must be one of the problem's step
    times, ``problem.times``) or ``steps`` (indices; negative counts from the end). The task's
    parameters (its target, ...) stay the same at those instants.

    Args:
        task: Any task (:class:`~vitruvian.tasks.Reach`, :class:`~vitruvian.tasks.Orientation`,
            :class:`~vitruvian.tasks.LookAt`, your own).
        time: One time or several [s].
        steps: One step index or several.
        key: The key in ``solve(...)``; default the task's own.

    >>> import vitruvian as vt
    >>> end = At(vt.tasks.Reach("right_index_tip"), time=1.0)    # reach at t = T only
    >>> end.task_key
    'right_index_tip'
    """

    task: Task
    time: float | Sequence[float] | None = None
    steps: int | Sequence[int] | None = None
    key: str | None = None

    def __post_init__(self) -> None:
        if not isinstance(self.task, Task):
            raise ProblemError(f"At(task=...) needs a vitruvian.tasks.Task; got {self.task!r}.")
        times, steps = _as_tuple(self.time), _as_tuple(self.steps)
        if bool(times) == bool(steps):
            raise ProblemError(f"At({self.task.task_key!r}): give either time=... [s] or "
                               f"steps=... (one of them, not both).")
        for t in times:
            if isinstance(t, bool) or not isinstance(t, (int, float)) or not math.isfinite(t) \
                    or t < 0:
                raise ProblemError(f"At({self.task.task_key!r}): time {t!r} must be a "
                                   f"non-negative number of seconds.")
        for s in steps:
            if isinstance(s, bool) or not isinstance(s, (int, np.integer)):
                raise ProblemError(f"At({self.task.task_key!r}): step {s!r} must be a whole "
                                   f"number (an index of problem.times).")
        object.__setattr__(self, "time", tuple(float(t) for t in times) or None)
        object.__setattr__(self, "steps", tuple(int(s) for s in steps) or None)
        if self.key is None:
            object.__setattr__(self, "key", self.task.task_key)

    def step_indices(self, context: Context) -> tuple[int, ...]:
        """The step indices at which the task applies.

        Raises:
            ProblemError: a time is not one of the step times, or a step is out of range.
        """
        motion = _motion_context(context, f"At({self.task_key!r})")
        n = len(motion.times)
        out = []
        steps: tuple[int, ...] = _as_tuple(self.steps)
        times: tuple[float, ...] = _as_tuple(self.time)
        for s in steps:
            if not -n <= s < n:
                raise ProblemError(f"At({self.task_key!r}): step {s} is outside the "
                                   f"{n} time steps (0..{n - 1}).")
            out.append(s % n)
        for t in times:
            j = int(np.argmin(np.abs(motion.times - t)))
            if abs(motion.times[j] - t) > 1e-9 * max(1.0, motion.duration):
                below = motion.times[motion.times <= t]
                above = motion.times[motion.times >= t]
                near = ", ".join(f"{v:g}" for v in (below[-1:].tolist() + above[:1].tolist()))
                raise ProblemError(f"At({self.task_key!r}): time {t:g} s is not a time step "
                                   f"of the motion; the nearest are {near} s (problem.times; "
                                   f"or give steps=...).")
            out.append(j)
        return tuple(sorted(set(out)))

    def check(self, model: Model) -> None:
        self.task.check(model)

    def parameters(self, context: Context) -> tuple[Parameter, ...]:
        return tuple(self.task.parameters(context))

    def terms(self, context: Context, params: Mapping[str, Any]) -> Sequence[Term]:
        return self.task.terms(context, params)

    def target_error(self, context: Context, params: Mapping[str, Any]) -> Any:
        return self.task.target_error(context, params)

    def active(self, context: Context) -> bool:
        return context.step in self.step_indices(context) and self.task.active(context)


# ---------------------------------------------------------------------------- keyword tasks
@dataclass(frozen=True)
class FeetInPlace(Task):
    """Keep the feet where they stand: each point within ``tolerance`` [m] of its start
    position (a box of half-width tolerance/√3 per axis, so the distance is within it)."""

    start: tuple[tuple[str, tuple[float, float, float]], ...] = ()
    tolerance: float = 5e-3
    key: str | None = "feet"

    def terms(self, context: Context, params: Mapping[str, Any]) -> tuple[Term, ...]:
        scale = math.sqrt(3.0) / self.tolerance
        rows = [(context.kinematics.position(name) - casadi.DM(point)) * scale
                for name, point in self.start]
        return (Term.inequality(casadi.vertcat(*rows), lower=-1.0, upper=1.0),) if rows else ()


@dataclass(frozen=True)
class TorqueLimits(Task):
    """``|τ_i| ≤ τ_i^max`` at every step for the free DOFs that have a limit [N·m]."""

    limits: tuple[tuple[str, float], ...] = ()
    key: str | None = "torque"

    def check(self, model: Model) -> None:
        for name, _ in self.limits:
            model.dof_index(name)

    def terms(self, context: Context, params: Mapping[str, Any]) -> tuple[Term, ...]:
        motion = _motion_context(context, "TorqueLimits")
        limits = dict(self.limits)
        names = context.model.dof_names
        chosen = [(int(i), limits[names[int(i)]]) for i in context.free
                  if names[int(i)] in limits]
        if not chosen:
            return ()
        tau = motion.torques
        return (Term.inequality(casadi.vertcat(*[tau[i] / lim for i, lim in chosen]),
                                lower=-1.0, upper=1.0),)


@dataclass(frozen=True)
class Balance(Task):
    """The zero-moment point inside the support polygon (half-planes ``A·zmp ≤ b``, already
    shrunk by the margin) and the floor pushing up, ``f_z > 0``: with ``zmp = (−n_y, n_x)/f_z``
    the rows ``A·(−n_y, n_x) − b f_z ≤ 0`` and ``f_z ≥ 0.05 W``, scaled by the weight W [N]."""

    halfplanes: tuple[tuple[float, float, float], ...] = ()
    weight: float = 1.0
    key: str | None = "balance"

    def terms(self, context: Context, params: Mapping[str, Any]) -> tuple[Term, ...]:
        motion = _motion_context(context, "Balance")
        f, n = motion.ground_force, motion.ground_moment
        rows = [(a0 * -n[1] + a1 * n[0] - b * f[2]) / self.weight
                for a0, a1, b in self.halfplanes]
        return (Term.inequality(casadi.vertcat(*rows), lower=-math.inf, upper=0.0,
                                label="zmp"),
                Term.inequality(f[2] / self.weight, lower=0.05, upper=math.inf,
                                label="vertical_force"))
