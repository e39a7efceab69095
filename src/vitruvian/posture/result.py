"""Solver options, outcome status and the typed posture result."""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any, Literal

import numpy as np

from vitruvian.model import State
from vitruvian.status import Status

if TYPE_CHECKING:
    from vitruvian.solvers.library import StartLibrary

IPOPT_STATUS = {
    "Solve_Succeeded": Status.CONVERGED,
    "Solved_To_Acceptable_Level": Status.ACCEPTABLE,
    "Infeasible_Problem_Detected": Status.INFEASIBLE,
    "Restoration_Failed": Status.INFEASIBLE,
    "Maximum_Iterations_Exceeded": Status.MAX_ITERATIONS,
}


@dataclass(frozen=True)
class SolverOptions:
    """Solver settings.

    Attributes:
        solver: "auto" (warm starts: the SQP when it converges, else IPOPT; cold: IPOPT),
            "compiled" (as auto, with the SQP whose whole iteration runs in generated C,
            :class:`vitruvian.solvers.CompiledSQP`; the Python SQP where no C compiler is
            found), "sqp" (the SQP only) or "ipopt".
        max_iterations: Iteration limit of the main solve.
        tolerance: Optimality tolerance (IPOPT ``tol``).
        constraint_tolerance: Largest accepted constraint violation [m for reach].
        compile: Compile the derivative functions to C when a compiler exists.
        print_level: IPOPT print level (0 silent).
        starts: Global search: also solve from ``starts − 1`` random postures within the limits
            and keep the best optimum (the measures are not convex).
        seed: Seed of those random starts.
        extra: Passed unchanged to IPOPT as ``ipopt.<key>``.
        closest: When the main solve fails, solve for the closest posture (to tell a target
            out of reach, INFEASIBLE, from a failed solve, and to restart from it). False
            reports a main solve that IPOPT finds infeasible as INFEASIBLE at once (the
            result then holds IPOPT's last iterate, not the closest posture); other failures
            still get the closest-posture solve. For sweeps that record only the status.
        start_library: Solved postures for cold solves
            (:class:`vitruvian.solvers.StartLibrary`, e.g.
            ``StartLibrary.for_problem(problem)``): a solve without a warm start and without
            ``initial`` runs the SQP (compiled with ``solver="compiled"``) from the library's
            nearest postures until ``neighbours`` (3) converged and keeps the one with the
            lowest objective; IPOPT from the initial posture only when none (or fewer than
            ``neighbours``, then the lower optimum kept) converges. The result's
            ``message`` says which happened. Not used with ``solver="ipopt"``.
    """

    solver: Literal["auto", "compiled", "sqp", "ipopt"] = "auto"
    max_iterations: int = 300
    tolerance: float = 1e-9
    constraint_tolerance: float = 1e-7
    compile: bool = True
    print_level: int = 0
    starts: int = 1
    seed: int = 0
    extra: Mapping[str, Any] = field(default_factory=dict)
    closest: bool = True
    start_library: StartLibrary | None = None

    def __post_init__(self) -> None:
        from vitruvian.errors import ProblemError
        from vitruvian.solvers.library import StartLibrary

        if self.start_library is not None and not isinstance(self.start_library, StartLibrary):
            raise ProblemError(f"start_library is a {type(self.start_library).__name__}; "
                               f"expected a vitruvian.solvers.StartLibrary (e.g. "
                               f"StartLibrary.for_problem(problem)) or None.")

        if self.solver not in ("auto", "compiled", "sqp", "ipopt"):
            raise ProblemError(f"solver {self.solver!r} is not known; expected auto, "
                               f"compiled, sqp or ipopt.")
        if not isinstance(self.starts, int) or self.starts < 1:
            raise ProblemError(f"starts must be a whole number ≥ 1; got {self.starts!r}.")
        if self.max_iterations < 1 or self.tolerance <= 0 or self.constraint_tolerance <= 0:
            raise ProblemError("max_iterations, tolerance and constraint_tolerance must be "
                               "positive.")


@dataclass(frozen=True)
class PostureResult:
    """The outcome of one posture solve.

    Attributes:
        state: The posture (all DOFs).
        status: See :class:`Status`; ``INFEASIBLE`` carries the closest posture.
        joints: ``{dof: value}`` [rad or m].
        objective: The weighted sum of the optimised measures (unscaled).
        costs: Weighted value of each optimised measure.
        measures: Every measure's (unweighted) value at the posture.
        landmarks: World position of every landmark [m].
        target_errors: Remaining distance of each reach target [m].
        max_violation: Largest constraint residual (reach [m], orientation, clearance [m]).
        iterations: Solver iterations (the closest-posture solve included).
        wall_time: [s].
        solver: Which solver produced the answer ("sqp", "compiled SQP" or "ipopt").
        message: The solver's own words.
        extra_dofs: DOFs outside the free set that were moved to clear a non-free body part
            out of an obstacle (whole-body clearance), e.g. ``("pelvis_tz",)``.
        contacts: Hands or forearms resting on a surface they started on or in (each a
            mapping: segment, region, obstacle index, depth_mm, resting).
        collisions: Body parts left inside an obstacle deeper than 1 mm (same mappings);
            empty when every body sphere is clear.
        warnings: One line per collision, for the CLI and the result file.
    """

    state: State
    status: Status
    joints: Mapping[str, float]
    objective: float
    costs: Mapping[str, float]
    measures: Mapping[str, float]
    landmarks: Mapping[str, np.ndarray]
    target_errors: Mapping[str, float]
    max_violation: float
    iterations: int
    wall_time: float
    solver: str
    message: str
    extra_dofs: tuple[str, ...] = ()
    contacts: tuple[Mapping[str, Any], ...] = ()
    collisions: tuple[Mapping[str, Any], ...] = ()
    warnings: tuple[str, ...] = ()

    @property
    def q(self) -> np.ndarray:
        return self.state.q

    def to_dict(self) -> dict[str, Any]:
        """The result-file object: a posture file plus the outcome fields."""
        return {
            "joints": dict(self.joints),
            "status": self.status.value,
            "objective": self.objective,
            "costs": dict(self.costs),
            "measures": dict(self.measures),
            "max_violation": self.max_violation,
            "target_errors": dict(self.target_errors),
            "iterations": self.iterations,
            "wall_time": self.wall_time,
            "solver": self.solver,
            "message": self.message,
            "extra_dofs": list(self.extra_dofs),
            "contacts": [dict(c) for c in self.contacts],
            "collisions": [dict(c) for c in self.collisions],
            "warnings": list(self.warnings),
            "landmarks": {k: [float(c) for c in v] for k, v in self.landmarks.items()},
        }
