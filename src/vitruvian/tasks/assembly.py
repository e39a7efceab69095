"""Building an NLP from tasks: the pieces every problem builder shares.

``PostureProblem`` uses these for its one posture; ``MotionProblem`` (H-MOTION: use the same
functions at every time step, one :class:`~vitruvian.tasks.base.Context` per step) and the
marker IK are meant to as well, so that DOF selection, task checks, parameter validation and
collision constraints are written once:

- :func:`select_dofs` — free/fixed DOFs from group names and ``{dof: value}``.
- :func:`check_tasks` — every task against the model, keys distinct.
- :func:`posture_symbol` — the full posture column from the free variables and the rest.
- :func:`moving_pairs` — self-collision pairs a free DOF can change.
- :class:`ParameterSet` — the tasks' parameters laid out in one vector: symbols for the NLP,
  validated numbers for a solve, "no value given" errors that say how to give one.
- :class:`Assembly` — the terms of the tasks added into constraint rows with bounds, a
  layout ``(task key, label, rows)`` and a cost.
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

import casadi
import numpy as np

from vitruvian.errors import ProblemError, UnknownNameError
from vitruvian.model import Model
from vitruvian.tasks.base import Context, Parameter, Task, Term

__all__ = ["Assembly", "ParameterSet", "check_objectives", "check_tasks", "moving_pairs",
           "posture_symbol", "select_dofs"]


def select_dofs(model: Model, free: Sequence[str] | None,
                fixed: Mapping[str, float] | None) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The DOFs a problem moves.

    Args:
        model: The model.
        free: DOF groups or single DOF names that may move; None: all.
        fixed: ``{dof: value}`` held fixed [rad or m]; removed from the free set.

    Returns:
        ``(free indices, fixed indices, posture with the fixed values (n_dof,))``; the
        posture holds the model's neutral values elsewhere.

    Raises:
        UnknownNameError: a group or DOF name is unknown.
        LimitError: a fixed value is outside the DOF's limits.
        ProblemError: no DOF is left free.
    """
    fixed = dict(fixed or {})
    fixed_state = model.state_from_joints(fixed, where="fixed")   # validates names/limits
    free_idx = model.group_indices(free) if free is not None else np.arange(model.n_dof)
    fixed_idx = np.array([model.dof_index(n) for n in fixed], dtype=int)
    free_indices = np.setdiff1d(free_idx, fixed_idx)
    if len(free_indices) == 0:
        raise ProblemError("no DOF is free: give 'free' groups that are not all fixed.")
    return free_indices, fixed_idx, np.array(fixed_state.q)


def check_objectives(objectives: Sequence[Any], *, problem: str, example: str) -> None:
    """The objectives of a posture or motion problem: at least one, each a
    :class:`vitruvian.measures.Measure`, each measure once.

    Args:
        problem: ``"posture"`` or ``"motion"`` (named in the message).
        example: What to suggest, e.g. ``"Discomfort(weight=1.0)"``.

    Raises:
        ProblemError: none given, something that is not a measure, or a measure twice.
    """
    from vitruvian.measures.core import Measure

    if not objectives:
        raise ProblemError(f"a {problem} problem needs at least one objective, e.g. "
                           f"{example}.")
    for objective in objectives:
        if not isinstance(objective, Measure):
            raise ProblemError(f"objective {objective!r} is not a vitruvian.measures.Measure "
                               f"(e.g. {example}).")
    names = [o.name for o in objectives]
    if len(set(names)) != len(names):
        raise ProblemError(f"each measure may appear once among the objectives; got {names}.")


def check_tasks(model: Model, tasks: Iterable[Task]) -> None:
    """Check every task against the model and that their keys are distinct.

    Raises:
        ProblemError: an object is not a :class:`Task`, or two tasks share a key.
        UnknownNameError: a task names a landmark or segment the model lacks.
    """
    keys = []
    for task in tasks:
        if not isinstance(task, Task):
            raise ProblemError(f"unknown task {task!r}; expected a vitruvian.tasks.Task "
                               f"(Reach, Orientation, LookAt or your own subclass).")
        task.check(model)
        keys.append(task.task_key)
    if len(set(keys)) != len(keys):
        raise ProblemError(f"two tasks share a key: {keys}; give each a distinct 'key'.")


def posture_symbol(model: Model, x: Any, free: np.ndarray, rest: Any,
                   rest_indices: np.ndarray) -> Any:
    """The whole posture as a CasADi column: ``x`` at the free DOFs, ``rest`` elsewhere."""
    q = casadi.SX.zeros(model.n_dof, 1) if isinstance(x, casadi.SX) else \
        casadi.MX.zeros(model.n_dof, 1)
    for k, i in enumerate(free):
        q[int(i)] = x[k]
    for k, i in enumerate(rest_indices):
        q[int(i)] = rest[k]
    return q


def moving_pairs(model: Model, spheres: Sequence[Any], pairs: Iterable[tuple[int, int]],
                 free: Iterable[int]) -> list[tuple[int, int]]:
    """The sphere pairs whose relative position depends on a free DOF."""
    free_set = {int(i) for i in free}
    keep = []
    for i, j in pairs:
        a = set(model.ancestors(model.segment(spheres[i].segment).parent_dof))
        b = set(model.ancestors(model.segment(spheres[j].segment).parent_dof))
        if (a ^ b) & free_set:
            keep.append((i, j))
    return keep


#: The ``solve()`` keyword that sets a parameter of this name (others: ``values=``).
KEYWORDS = {"target": "targets", "direction": "orientations"}


@dataclass(frozen=True)
class _Entry:
    task: Task
    parameter: Parameter
    start: int

    @property
    def key(self) -> str:
        return self.task.task_key

    @property
    def rows(self) -> slice:
        return slice(self.start, self.start + self.parameter.size)


class ParameterSet:
    """The parameters of some tasks, laid out one after the other in a vector.

    Args:
        declared: ``(task, its parameters)`` in the order to lay them out.
        name: Prefix of the CasADi symbol.
    """

    def __init__(self, declared: Iterable[tuple[Task, Sequence[Parameter]]], *,
                 name: str = "task_parameters") -> None:
        self.entries: list[_Entry] = []
        start = 0
        for task, parameters in declared:
            for parameter in parameters:
                self.entries.append(_Entry(task, parameter, start))
                start += parameter.size
        self.size = start
        self.symbol = casadi.SX.sym(name, start)

    def symbols(self, task: Task) -> dict[str, Any]:
        """``{name: symbol}`` of one task's parameters (slices of :attr:`symbol`)."""
        return {e.parameter.name: self.symbol[e.rows] for e in self.entries if e.task is task}

    def find(self, key: str, name: str) -> _Entry | None:
        return next((e for e in self.entries if e.key == key and e.parameter.name == name),
                    None)

    def keys(self, name: str) -> list[str]:
        """Keys of the tasks with a parameter of this name."""
        return [e.key for e in self.entries if e.parameter.name == name]

    def values(self, given: Mapping[tuple[str, str], Any], *,
               defaults: Mapping[tuple[str, str], np.ndarray] | None = None,
               refreshed: Mapping[tuple[str, str], np.ndarray] | None = None) -> np.ndarray:
        """The parameter vector from user values, validated.

        Args:
            given: ``{(task key, parameter name): user value}``.
            defaults: Values (NLP numbers) used when none is given, before the parameters'
                own defaults (a problem's default targets).
            refreshed: Values of the ``refresh`` parameters (NLP numbers); zeros if absent.

        Raises:
            UnknownNameError: a key names no task with that parameter.
            ProblemError: a value is invalid, or a required value is missing.
        """
        out = np.zeros(self.size)
        for (key, name), _ in given.items():
            if self.find(key, name) is None:
                kind = "target" if name == "target" else \
                    ("orientation" if name == "direction" else f"task with a {name!r}")
                raise UnknownNameError(kind, key, self.keys(name))
        missing: dict[str, list[str]] = {}
        for e in self.entries:
            ident = (e.key, e.parameter.name)
            if e.parameter.refresh is not None:
                value = (refreshed or {}).get(ident)
                out[e.rows] = 0.0 if value is None else np.asarray(value, dtype=float)
                continue
            if ident in given:
                out[e.rows] = e.parameter.value(given[ident], _where(e))
            elif defaults is not None and ident in defaults:
                out[e.rows] = defaults[ident]
            elif e.parameter.default is not None:
                out[e.rows] = e.parameter.default
            else:
                missing.setdefault(e.parameter.name, []).append(e.key)
        if missing:
            name, keys = next(iter(missing.items()))
            entry = self.find(keys[0], name)
            assert entry is not None
            describe = entry.parameter.describe or f"value of {name!r}"
            keyword = KEYWORDS.get(name)
            example = entry.parameter.example or "..."
            how = f"solve({keyword}={{{keys[0]!r}: {example}}})" if keyword else \
                f"solve(values={{{keys[0]!r}: {{{name!r}: {example}}}}})"
            raise ProblemError(f"no {describe} given for {keys}; pass {how}.")
        return out

    def refreshed(self, q: np.ndarray) -> dict[tuple[str, str], np.ndarray]:
        """The ``refresh`` parameters' values at posture ``q`` (n_dof,)."""
        return {(e.key, e.parameter.name): np.asarray(e.parameter.refresh(q), dtype=float)
                for e in self.entries if e.parameter.refresh is not None}


def _where(entry: _Entry) -> str:
    name = entry.parameter.name
    if name == "target":
        return f"target for {entry.key!r}"
    return f"{name} for {entry.key!r}"


@dataclass
class Assembly:
    """Terms added into constraint rows ``lbg ≤ g ≤ ubg`` and a cost ``Σ weight · expr``.

    Attributes:
        g: The constraint blocks (CasADi columns), in order.
        lbg, ubg: Bounds per row.
        layout: ``(task key, term label, kind, rows)`` per block.
        costs: ``(task key, term label, weighted scalar expression)`` per cost term.
        errors: ``(task key, target-error expression)`` for tasks with a target error.
    """

    g: list[Any] = field(default_factory=list)
    lbg: list[float] = field(default_factory=list)
    ubg: list[float] = field(default_factory=list)
    layout: list[tuple[str, str, str, slice]] = field(default_factory=list)
    costs: list[tuple[str, str, Any]] = field(default_factory=list)
    errors: list[tuple[str, Any]] = field(default_factory=list)

    @property
    def rows(self) -> int:
        return len(self.lbg)

    def add_term(self, key: str, term: Term) -> None:
        if term.kind == "cost":
            self.costs.append((key, term.label, term.weight * casadi.sum1(term.expr)))
            return
        start = self.rows
        self.g.append(term.expr)
        self.lbg.extend([float(term.lower)] * term.size)
        self.ubg.extend([float(term.upper)] * term.size)
        self.layout.append((key, term.label, term.kind, slice(start, start + term.size)))

    def add_task(self, task: Task, context: Context, params: Mapping[str, Any]) -> None:
        """Add a task's terms (and its target error) at this context, if it is active."""
        if not task.active(context):
            return
        for term in task.terms(context, params):
            self.add_term(task.task_key, term)
        error = task.target_error(context, params)
        if error is not None:
            self.errors.append((task.task_key, casadi.vec(error)))

    def constraints(self, keep: Any = None) -> tuple[Any, np.ndarray, np.ndarray]:
        """``(g, lbg, ubg)`` of all blocks, or of the blocks where ``keep(layout entry)``."""
        chosen = [i for i, entry in enumerate(self.layout) if keep is None or keep(entry)]
        if not chosen:
            return casadi.SX(0, 1), np.zeros(0), np.zeros(0)
        lbg, ubg = np.array(self.lbg), np.array(self.ubg)
        return (casadi.vertcat(*[self.g[i] for i in chosen]),
                np.concatenate([lbg[self.layout[i][3]] for i in chosen]),
                np.concatenate([ubg[self.layout[i][3]] for i in chosen]))

    def cost(self) -> Any:
        """The sum of the cost terms (0 if none)."""
        return sum((c for _, _, c in self.costs), casadi.SX(0))
