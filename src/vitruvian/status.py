"""How a solve ended: one vocabulary for posture, motion, marker IK, muscles and tissue.

Every solver of the package reports a :class:`Status`; its string values are what result
files store (``"status": "converged"``), so they are part of the file formats.
"""

from __future__ import annotations

import enum

__all__ = ["Status"]


class Status(enum.Enum):
    """The outcome of a solve.

    Members:
        CONVERGED: The solver met its tolerances (IPOPT ``Solve_Succeeded``, SQP, Newton).
        ACCEPTABLE: Met looser tolerances (IPOPT ``Solved_To_Acceptable_Level``).
        RESERVES: Met, but only with reserve actuators somewhere (static optimisation).
        INFEASIBLE: The constraints cannot all be met (e.g. a target out of reach); the
            result holds the closest solution found.
        MAX_ITERATIONS: Stopped at the iteration limit; the last iterate is kept.
        NO_MARKERS: Nothing to solve for (a motion-capture frame without any marker seen); the
            result holds the warm start, untouched.
        FAILED: Anything else; the result's message says why.
    """

    CONVERGED = "converged"
    ACCEPTABLE = "acceptable"
    RESERVES = "reserves"
    INFEASIBLE = "infeasible"
    MAX_ITERATIONS = "max_iterations"
    NO_MARKERS = "no_markers"
    FAILED = "failed"

    @property
    def ok(self) -> bool:
        """Whether the result meets the problem (converged, acceptable, or with reserves)."""
        return self in (Status.CONVERGED, Status.ACCEPTABLE, Status.RESERVES)
