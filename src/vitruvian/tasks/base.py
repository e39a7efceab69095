r"""The task protocol: what a task is, what it gives a problem builder, and what it may assume.

A **task** is a small frozen object that turns ``(context, parameter symbols)`` into
**terms**. A problem builder (``PostureProblem`` for one posture, ``MotionProblem`` at every
time step, a marker IK per frame) never asks what kind of task it holds; it

1. calls :meth:`Task.check` once with the model (names, shapes: fail before any NLP exists),
2. builds a :class:`Context` (the symbolic posture ``q``, its :class:`~vitruvian.kinematics.
   Kinematics`, which DOFs move, the body spheres, and for a motion the step index),
3. asks :meth:`Task.parameters` for the NLP parameters the task needs (a target position,
   a direction, linearised mesh contacts), creates one CasADi symbol per parameter (one per
   time step if the values change along a motion: that choice is the builder's),
4. calls :meth:`Task.terms` and adds every :class:`Term` it returns: an **equality**
   ``expr = 0`` (``lower == upper``), an **inequality** ``lower ≤ expr ≤ upper`` or a **cost**
   ``weight · Σ expr`` added to the objective.

Parameter values are numbers the caller may change between solves without rebuilding
anything: :meth:`Parameter.value` validates what a user passed (a target position: a finite
3-vector in metres) and raises :class:`~vitruvian.errors.ProblemError` naming the field.
A parameter with ``refresh`` is not given by the user: the solver loop evaluates it at the
current posture and re-solves (the mesh contacts: witness point and normal re-queried at
the solution, see :mod:`vitruvian.tasks.mesh`).

Everything stays symbolic: terms are CasADi expressions of ``context.q`` and the parameter
symbols, so a solver gets exact first and second derivatives from CasADi (IPOPT's exact
Hessian, the compiled SQP's Hessian of the Lagrangian) with nothing to write by hand. A task
must not evaluate numbers from ``q``, keep state, or assume a posture problem (no solve
counter, no warm start, no "the" time step): it may read ``context.step`` and
``context.n_steps`` when it wants to act only at some steps (:meth:`Task.active`).

A task written in a few lines (see docs/extending.md):

>>> import casadi
>>> from dataclasses import dataclass
>>> from vitruvian.tasks import Context, Parameter, Task, Term
>>> @dataclass(frozen=True)
... class KeepHandAbove(Task):
...     '''Keep the right index tip above a height (a parameter, [m]).'''
...     key: str = "hand_height"
...     def parameters(self, context):
...         return (Parameter("height", 1, default=(1.0,), unit="m"),)
...     def terms(self, context, params):
...         z = context.kinematics.position("right_index_tip")[2]
...         return (Term.inequality(z - params["height"], lower=0.0),)

The same shape serves the pink/mink style (an error whose Jacobian and Hessian come from
CasADi) and the pyroki style (costs as residual factories): a cost term is ``weight · Σ expr``
with ``expr`` the squared residual the task chooses.
"""

from __future__ import annotations

import abc
import math
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any, Literal

import casadi
import numpy as np

from vitruvian.errors import ProblemError
from vitruvian.model import Model

Kind = Literal["equality", "inequality", "cost"]

__all__ = ["Context", "Kind", "Parameter", "Task", "Term"]


# ---------------------------------------------------------------------------- parameters
@dataclass(frozen=True)
class Parameter:
    """One NLP parameter a task needs: its size, default and how user values are checked.

    Attributes:
        name: The parameter's name within its task (``"target"``, ``"direction"``). A
            ``solve(targets={key: xyz})`` sets the parameter named ``"target"`` of the task
            whose key is ``key``; ``orientations=`` sets ``"direction"``; any other parameter
            is set by ``solve(values={key: {name: value}})``.
        size: Number of NLP parameter entries.
        default: The value used when the caller gives none (NLP numbers, ``size`` of them);
            None: the caller must give one (the error says how).
        unit: The unit of the user value (``"m"``, ``"-"``, ``"rad"``), for messages.
        convert: ``(user value, field name) -> NLP numbers`` (array-like, ``size`` of
            them); validates and may expand the value (a direction becomes the direction
            and two perpendicular vectors). None: the value must be ``size`` finite numbers.
        refresh: ``(full posture q (n_dof,) [rad or m]) -> NLP numbers``: a value the solver
            loop computes from the current posture (not given by users) and re-queries after
            each solve until the terms that use it hold at their own posture.
        describe: What the value is, for the "no value given" error (``"target position"``).
        example: An example value for that error (``"(x, y, z) in metres"``).
    """

    name: str
    size: int
    default: tuple[float, ...] | None = None
    unit: str = "-"
    convert: Callable[[Any, str], Any] | None = field(default=None, compare=False)
    refresh: Callable[[np.ndarray], np.ndarray] | None = field(default=None, compare=False)
    describe: str = ""
    example: str = ""

    def __post_init__(self) -> None:
        if not isinstance(self.size, int) or self.size < 0:
            raise ProblemError(f"parameter {self.name!r}: size must be a non-negative integer; "
                               f"got {self.size!r}.")
        if self.default is not None:
            default = tuple(float(v) for v in np.ravel(self.default))
            if len(default) != self.size:
                raise ProblemError(f"parameter {self.name!r}: default has {len(default)} "
                                   f"entries; expected {self.size}.")
            object.__setattr__(self, "default", default)

    def value(self, value: Any, where: str) -> np.ndarray:
        """The NLP numbers for a user value, validated.

        Args:
            value: What the user passed.
            where: The field, for messages (``"target for 'right_index_tip'"``).

        Raises:
            ProblemError: the value has the wrong shape or is not finite (names ``where``).
        """
        if self.convert is not None:
            out = np.asarray(self.convert(value, where), dtype=float).ravel()
        else:
            try:
                out = np.asarray(value, dtype=float).ravel()
            except (TypeError, ValueError) as err:
                raise ProblemError(f"{where} must be {self.size} number(s) [{self.unit}]; got "
                                   f"{value!r}.") from err
            if not np.all(np.isfinite(out)):
                raise ProblemError(f"{where} must be finite [{self.unit}]; got {value!r}.")
        if out.shape != (self.size,):
            raise ProblemError(f"{where} gives {out.size} number(s); expected {self.size} "
                               f"[{self.unit}].")
        return out


# ---------------------------------------------------------------------------- terms
@dataclass(frozen=True)
class Term:
    """One piece of a problem: a constraint block or a cost.

    Attributes:
        kind: ``"equality"`` (``expr = 0``; lower = upper = 0 unless a target value is
            given), ``"inequality"`` (``lower ≤ expr ≤ upper``) or ``"cost"``
            (``weight · Σ expr`` is added to the objective).
        expr: A CasADi column (SX or MX) of ``context.q`` and the parameter symbols.
        lower: Lower bound of every entry (constraints).
        upper: Upper bound of every entry (constraints; ``math.inf`` for none).
        weight: Weight of a cost (positive).
        label: The block's name within the task (``"position"``, ``"sign"``); problems
            report constraint rows as ``(task key, label)``.
    """

    kind: Kind
    expr: Any
    lower: float = 0.0
    upper: float = 0.0
    weight: float = 1.0
    label: str = ""

    def __post_init__(self) -> None:
        if self.kind not in ("equality", "inequality", "cost"):
            raise ProblemError(f"term kind {self.kind!r} is not known; expected 'equality', "
                               f"'inequality' or 'cost'.")
        if self.kind == "equality" and self.lower != self.upper:
            raise ProblemError(f"equality term {self.label!r}: lower {self.lower} and upper "
                               f"{self.upper} differ; use an inequality.")
        if self.kind == "inequality" and not self.lower <= self.upper:
            raise ProblemError(f"inequality term {self.label!r}: lower {self.lower} is above "
                               f"upper {self.upper}.")
        if self.kind == "cost" and not (math.isfinite(self.weight) and self.weight > 0):
            raise ProblemError(f"cost term {self.label!r}: weight must be a positive number; "
                               f"got {self.weight!r}.")
        expr = self.expr
        if not isinstance(expr, (casadi.SX, casadi.MX, casadi.DM)):
            raise ProblemError(f"term {self.label!r}: expr must be a CasADi expression (keep "
                               f"tasks symbolic); got {type(expr).__name__}.")
        object.__setattr__(self, "expr", casadi.vec(expr))

    @property
    def size(self) -> int:
        return int(self.expr.numel())

    @classmethod
    def equality(cls, expr: Any, *, value: float = 0.0, label: str = "") -> Term:
        """``expr = value`` (every entry)."""
        return cls("equality", expr, value, value, label=label)

    @classmethod
    def inequality(cls, expr: Any, *, lower: float = 0.0, upper: float = math.inf,
                   label: str = "") -> Term:
        """``lower ≤ expr ≤ upper`` (every entry)."""
        return cls("inequality", expr, lower, upper, label=label)

    @classmethod
    def cost(cls, expr: Any, *, weight: float = 1.0, label: str = "") -> Term:
        """``weight · Σ expr`` added to the objective (write the square of a residual)."""
        return cls("cost", expr, weight=weight, label=label)


# ---------------------------------------------------------------------------- context
class Context:
    """What a task may read when it builds its terms: one (symbolic) posture.

    Built by the problem, once per posture (once per time step in a motion). Sphere centres
    are computed on demand and shared by every task of the posture.

    Attributes:
        model: The human model.
        q: The whole posture, a CasADi column (n_dof, 1) [rad or m]; the free DOFs are
            decision variables, the others parameters or constants.
        kinematics: ``Kinematics(model, q)``, shared by the tasks (frames built once).
        free: Indices of the DOFs that move (decision variables), sorted.
        spheres: The body's collision spheres (:func:`vitruvian.posture.spheres.body_spheres`)
            when the problem has obstacles or self-collision, else empty.
        pairs: Sphere index pairs kept apart (self-collision), those a free DOF can change.
        step: The time-step index in a motion problem; None for a single posture.
        n_steps: The number of time steps in a motion problem; None for a single posture.
    """

    def __init__(self, model: Model, q: Any, *, free: Sequence[int] | np.ndarray,
                 kinematics: Any = None, spheres: Sequence[Any] = (),
                 pairs: Sequence[tuple[int, int]] = (), step: int | None = None,
                 n_steps: int | None = None) -> None:
        from vitruvian.kinematics import Kinematics

        self.model = model
        self.q = q
        self.kinematics = kinematics if kinematics is not None else Kinematics(model, q)
        self.free = np.asarray(free, dtype=int)
        self.spheres = tuple(spheres)
        self.pairs = tuple((int(i), int(j)) for i, j in pairs)
        self.step = step
        self.n_steps = n_steps
        self._centres: dict[int, Any] = {}
        free_set = {int(i) for i in self.free}
        #: Indices of the spheres that a free DOF moves.
        self.moving_spheres = tuple(
            k for k, s in enumerate(self.spheres)
            if set(model.ancestors(model.segment(s.segment).parent_dof)) & free_set)

    def sphere_centre(self, k: int) -> Any:
        """World centre of body sphere ``k`` [m] (symbolic, computed once)."""
        if k not in self._centres:
            s = self.spheres[k]
            self._centres[k] = self.kinematics.position(s.segment, s.offset)
        return self._centres[k]


# ---------------------------------------------------------------------------- tasks
class Task(abc.ABC):
    """Base of every task. Subclasses are frozen dataclasses with a ``key`` field (the name
    used in ``solve(...)``, in results and in error messages) and implement :meth:`terms`;
    :meth:`parameters`, :meth:`check`, :meth:`active` and :meth:`target_error` have
    defaults."""

    key: str | None

    def parameters(self, context: Context) -> tuple[Parameter, ...]:
        """The NLP parameters :meth:`terms` receives (default none). Sizes may depend on the
        context (the mesh contacts have four numbers per moving sphere) but never on
        numbers of the posture."""
        return ()

    @abc.abstractmethod
    def terms(self, context: Context, params: Mapping[str, Any]) -> Sequence[Term]:
        """The task's terms at one posture.

        Args:
            context: The posture and what is known about it.
            params: ``{name: CasADi symbol}`` for each declared parameter.
        """

    def check(self, model: Model) -> None:  # noqa: B027 (optional hook)
        """Check the task against the model (names, sizes) before any NLP is built; raise
        :class:`~vitruvian.errors.UnknownNameError` or :class:`ProblemError`."""

    def active(self, context: Context) -> bool:
        """Whether the task applies at this posture (all by default). A motion reach task
        returns True only at its time; a posture problem has ``context.step`` None."""
        return True

    def target_error(self, context: Context, params: Mapping[str, Any]) -> Any:
        """The residual (CasADi column, [m]) whose norm is the distance to the task's goal,
        reported per task in ``result.target_errors``; such tasks' equality terms are relaxed
        into ``Σ‖error‖²`` when the problem looks for the closest posture to an unreachable
        goal. None (the default): the task has no such distance and stays a hard
        constraint."""
        return None

    @property
    def task_key(self) -> str:
        """The task's key (``key``, which subclasses fill in when not given)."""
        key = getattr(self, "key", None)
        if not key:
            raise ProblemError(f"task {self!r} has no key; give it key='...'.")
        return str(key)
