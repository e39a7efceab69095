"""A library of solved motions: the starts of new motion predictions nearby.

A motion NLP has many local optima (discomfort is not convex, and the 0.5 mm path tube is
curved in joint space), and an SQP started from the IK track of the paths converges linearly
towards whichever it meets first. Motions to nearby targets have nearby optima, so a motion
solved once for a grid of targets, with each entry then re-solved from its neighbours'
motions and the best kept (a basin found at one entry spreads to the others), is a start
that is already in a good basin and a few SQP iterations from its optimum: the
nearest-neighbour warm start of Hauser (2017, *Learning the problem-optimum map: analysis
and application to global optimization in robotics*, IEEE Trans Robot 33:141–152),
here over the task parameters (the targets) of one :class:`~vitruvian.motion.MotionProblem`.

>>> import vitruvian as vt
>>> from vitruvian.motion import MotionLibrary, MotionProblem
>>> model = vt.Model.from_anthropometry()
>>> problem = MotionProblem(model, [vt.posture.Reach("right_index_tip")], time_steps=9)
>>> library = MotionLibrary.grid(problem, "right_index_tip", centre=(0.45, -0.25, 1.2),
...                              half_width=0.05, points=2)
>>> len(library)
8
>>> result = problem.solve(targets={"right_index_tip": (0.46, -0.24, 1.21)},
...                        initial_guess=library)
>>> result.status.ok
True
"""

from __future__ import annotations

import itertools
import json
import time
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from vitruvian.errors import InputError, ProblemError
from vitruvian.geometry import as_vector3
from vitruvian.io.atomic import read_text_file, write_text_atomic
from vitruvian.motion.result import MotionOptions

__all__ = ["LibraryEntry", "MotionLibrary"]

#: The ``format`` field of a saved library file.
FORMAT = "vitruvian-motion-library"


@dataclass(frozen=True)
class LibraryEntry:
    """One solved motion of a :class:`MotionLibrary`.

    Attributes:
        targets: The targets it was solved for, ``{key: (3,) [m]}``.
        parameters: The problem's task-parameter vector for those targets (the nearest
            entry is found in this space; targets in metres).
        x: The design variables of the motion (``problem.n_variables``,).
        objective: Its weighted objective (unscaled).
    """

    targets: Mapping[str, np.ndarray]
    parameters: np.ndarray
    x: np.ndarray
    objective: float


class MotionLibrary:
    """Solved motions of one :class:`~vitruvian.motion.MotionProblem`, used as starts:
    ``problem.solve(targets=..., initial_guess=library)`` starts from the entry whose targets
    are nearest. The library is fixed once built, so a solve from it does not depend on what
    was solved before.

    Build it with :meth:`build` (any list of targets) or :meth:`grid` (a cube of targets
    around a point); :meth:`save` and :meth:`load` keep it between processes.

    Attributes:
        entries: The solved motions.
        build_time: Wall time of the build [s].
    """

    def __init__(self, problem: Any, entries: Sequence[LibraryEntry],
                 build_time: float = 0.0) -> None:
        if not entries:
            raise ProblemError("a MotionLibrary needs at least one solved motion; every "
                               "motion of the build failed (are the targets reachable?).")
        self._signature = _signature(problem)
        self.entries = tuple(entries)
        self.build_time = float(build_time)
        self._parameters = np.stack([e.parameters for e in self.entries])

    def __len__(self) -> int:
        return len(self.entries)

    @classmethod
    def build(cls, problem: Any, targets: Sequence[Mapping[str, Any]], *,
              refine: int = 1, neighbours: int = 6,
              options: MotionOptions | None = None) -> MotionLibrary:
        """Solve ``problem`` for each entry of ``targets`` (from the IK track of its paths),
        then ``refine`` times re-solve every entry from the motions of its ``neighbours``
        nearest entries and keep the lowest objective that meets every constraint.

        Args:
            problem: The motion problem the library serves.
            targets: ``[{key: (x, y, z)}, ...]`` [m].
            refine: Rounds of re-solving from the neighbours (0: cold solves only).
            neighbours: How many nearest entries each entry is re-solved from.
            options: Solver options of the build's solves.

        Raises:
            ProblemError: no target list, or no motion of the build converged.
        """
        if isinstance(refine, bool) or not isinstance(refine, int) or refine < 0:
            raise ProblemError(f"refine must be a whole number ≥ 0; got {refine!r}.")
        if isinstance(neighbours, bool) or not isinstance(neighbours, int) or neighbours < 1:
            raise ProblemError(f"neighbours must be a whole number ≥ 1; got {neighbours!r}.")
        if not targets:
            raise ProblemError("MotionLibrary.build needs a non-empty list of targets, e.g. "
                               "[{'right_index_tip': (0.45, -0.25, 1.2)}].")
        started = time.perf_counter()
        session = problem.session()
        solved: list[tuple[dict[str, np.ndarray], np.ndarray, Any]] = []
        for entry in targets:
            if not isinstance(entry, Mapping):
                raise ProblemError(f"each library entry must be a mapping {{key: (x, y, z)}} "
                                   f"[m]; got {entry!r}.")
            given = {str(k): np.array(as_vector3(v, f"library target for {k!r}"))
                     for k, v in entry.items()}
            result = session.solve(targets=given, options=options, allow_failure=True)
            if result.status.ok:
                solved.append((given, problem.library_parameters(given), result))
        if not solved:
            raise ProblemError("a MotionLibrary needs at least one solved motion; every "
                               "motion of the build failed (are the targets reachable?).")
        params = np.stack([s[1] for s in solved])
        for _ in range(refine):
            for k, (given, _, best) in enumerate(solved):
                distance = np.linalg.norm(params - params[k], axis=1)
                nearest = [m for m in np.argsort(distance, kind="stable") if m != k]
                for m in nearest[:neighbours]:
                    trial = session.solve(targets=given, options=options,
                                          initial_guess=solved[int(m)][2], allow_failure=True)
                    if trial.status.ok and trial.objective < best.objective * (1.0 - 1e-6):
                        best = trial
                solved[k] = (given, solved[k][1], best)
        entries = [LibraryEntry(targets=given, parameters=p,
                                x=session.design_variables(result), objective=result.objective)
                   for given, p, result in solved]
        return cls(problem, entries, time.perf_counter() - started)

    @classmethod
    def grid(cls, problem: Any, key: str, *, centre: Any, half_width: float,
             points: int = 3, refine: int = 1, neighbours: int = 6,
             options: MotionOptions | None = None) -> MotionLibrary:
        """A library over a cube of targets for the task ``key``: ``points`` per axis from
        ``centre − half_width`` to ``centre + half_width`` [m] (DEFAULT 3 × 3 × 3); see
        :meth:`build` for the other arguments."""
        if isinstance(points, bool) or not isinstance(points, int) or points < 1:
            raise ProblemError(f"points must be a whole number ≥ 1; got {points!r}.")
        if isinstance(half_width, bool) or not isinstance(half_width, (int, float)) \
                or not half_width >= 0:
            raise ProblemError(f"half_width must be a number ≥ 0 [m]; got {half_width!r}.")
        c = np.array(as_vector3(centre, "centre"))
        axis = np.linspace(-1.0, 1.0, points) if points > 1 else np.zeros(1)
        targets = [{key: tuple(c + half_width * np.array(offset))}
                   for offset in itertools.product(axis, repeat=3)]
        return cls.build(problem, targets, refine=refine, neighbours=neighbours,
                         options=options)

    def save(self, path: str | Path) -> Path:
        """Write the library to a JSON file (atomically), so that another process serving the
        same problem loads it instead of building it again (:meth:`load`)."""
        data = {"format": FORMAT, "version": 1, "build_time": self.build_time,
                "signature": _jsonable(self._signature),
                "entries": [{"targets": {k: [float(v) for v in t]
                                         for k, t in e.targets.items()},
                             "parameters": [float(v) for v in e.parameters],
                             "x": [float(v) for v in e.x], "objective": float(e.objective)}
                            for e in self.entries]}
        return write_text_atomic(path, json.dumps(data, indent=1) + "\n")

    @classmethod
    def load(cls, problem: Any, path: str | Path) -> MotionLibrary:
        """A library written by :meth:`save`, for ``problem``.

        Raises:
            InputError: the file is missing, not JSON or not a motion library.
            ProblemError: it was built for another problem layout.
        """
        text = read_text_file(path, what="motion library")
        try:
            data = json.loads(text)
        except json.JSONDecodeError as err:
            raise InputError(f"motion library {str(path)!r} is not JSON ({err.msg}, line "
                             f"{err.lineno}).") from err
        if not isinstance(data, dict) or data.get("format") != FORMAT:
            raise InputError(f"{str(path)!r} is not a motion library (expected \"format\": "
                             f"{FORMAT!r}); write one with MotionLibrary.save.")
        missing = [key for key in ("signature", "entries") if key not in data]
        if missing:
            raise InputError(f"motion library {str(path)!r} has no {' or '.join(missing)!r} "
                             f"field; write one with MotionLibrary.save.")
        difference = _difference(data["signature"], _jsonable(_signature(problem)),
                                 problem.model.dof_names)
        if difference:
            raise ProblemError(f"the motion library {str(path)!r} was built for another "
                               f"motion problem: {difference}; build one for this problem.")
        try:
            entries = [LibraryEntry(targets={k: np.array(v, dtype=float)
                                             for k, v in e["targets"].items()},
                                    parameters=np.array(e["parameters"], dtype=float),
                                    x=np.array(e["x"], dtype=float),
                                    objective=float(e["objective"]))
                       for e in data["entries"]]
        except (KeyError, TypeError, ValueError, AttributeError) as err:
            raise InputError(f"motion library {str(path)!r}: an entry is malformed ({err!r}); "
                             f"each needs targets, parameters, x and objective.") from err
        return cls(problem, entries, float(data.get("build_time", 0.0)))

    def nearest(self, parameters: np.ndarray) -> LibraryEntry:
        """The entry whose task parameters are nearest to ``parameters``."""
        distance = np.linalg.norm(self._parameters - np.asarray(parameters, dtype=float),
                                  axis=1)
        return self.entries[int(np.argmin(distance))]

    def check(self, problem: Any) -> None:
        """Raise :class:`ProblemError` unless the library was built for a problem of this
        layout (same model size, free DOFs, control points, time steps and parameters)."""
        difference = _difference(_jsonable(self._signature), _jsonable(_signature(problem)),
                                 problem.model.dof_names)
        if difference:
            raise ProblemError(f"this MotionLibrary was built for another motion problem: "
                               f"{difference}; build one for this problem with "
                               f"MotionLibrary.build(problem, targets).")


def _jsonable(value: Any) -> Any:
    """Tuples as lists, recursively (how JSON gives them back)."""
    if isinstance(value, (tuple, list)):
        return [_jsonable(v) for v in value]
    return value


def _signature(problem: Any) -> tuple[Any, ...]:
    return (problem.model.n_dof, tuple(int(i) for i in problem.free_indices),
            problem.n_rows, problem.time_steps, int(problem._n_given),
            tuple(problem._term_names), tuple(float(v) for v in problem.q_initial))


#: What each entry of a signature is, for messages.
_SIGNATURE_FIELDS = ("model DOF count", "free DOFs", "control-point rows", "time steps",
                     "task parameter count", "objective terms", "initial posture")


def _difference(saved: Any, mine: Any, dof_names: Any = ()) -> str:
    """The first field in which a (JSON-shaped) signature differs from ``mine``, in words
    ("time steps: library 9, problem 11"); "" when they are equal. Free DOFs are named by
    ``dof_names`` (the problem model's)."""
    if saved == mine:
        return ""
    if not isinstance(saved, list) or len(saved) != len(_SIGNATURE_FIELDS):
        return "its signature is not one this version writes"
    for name, theirs, ours in zip(_SIGNATURE_FIELDS, saved, mine, strict=True):
        if theirs == ours:
            continue
        if isinstance(theirs, list) and isinstance(ours, list):
            if len(theirs) != len(ours):
                return f"{name}: library {len(theirs)}, problem {len(ours)}"
            first = next(k for k, (a, b) in enumerate(zip(theirs, ours, strict=True)) if a != b)
            a, b = theirs[first], ours[first]
            if name == "free DOFs":
                a, b = (dof_names[i] if isinstance(i, int) and 0 <= i < len(dof_names) else i
                        for i in (a, b))
            return f"{name}: item {first + 1} is {a!r} in the library, {b!r} in the problem"
        return f"{name}: library {theirs!r}, problem {ours!r}"
    return "its signature differs"
