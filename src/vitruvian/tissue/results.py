"""Results of stress solves: a converged state with its stresses, and a Newmark history."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from vitruvian.status import Status
from vitruvian.tissue.stress import StressField

Array = NDArray[np.float64]


@dataclass(frozen=True)
class StressResult:
    """A converged deformation and its stresses.

    Attributes:
        displacement: Control-point displacements, shape (n_control_points, 3) [m].
        field: Stresses at the Gauss points (see :class:`StressField`).
        load_factor: Fraction of the prescribed motion and activation reached (1 = all).
        activation: Activation used at that load [-].
        n_dofs: Total displacement DOFs (3 per control point).
        n_free_dofs: DOFs solved for (not prescribed).
        newton_iterations: Total Newton iterations over all steps.
        steps: Accepted load or time steps.
        wall_time: [s].
        residual: Final free residual norm [N].
        status: How the solve ended (:class:`vitruvian.Status`): ``CONVERGED`` for a result
            returned; ``FAILED`` for the last converged state that a
            :class:`~vitruvian.errors.NotConverged` carries (``load_factor`` < 1 says how far
            it got).
    """

    displacement: Array
    field: StressField
    load_factor: float
    activation: float
    n_dofs: int
    n_free_dofs: int
    newton_iterations: int
    steps: int
    wall_time: float
    residual: float
    status: Status = Status.CONVERGED

    @property
    def max_von_mises(self) -> float:
        """Largest von Mises stress at the Gauss points [Pa]."""
        return float(self.field.von_mises.max())


@dataclass(frozen=True)
class DynamicResult:
    """A Newmark time history.

    Attributes:
        times: Output times, shape (n_steps + 1,) [s].
        displacements: Control-point displacements at each time, (n_steps + 1, n_cp, 3) [m].
        kinetic_energy: ½ vᵀ M v, shape (n_steps + 1,) [J].
        strain_energy: ∫ W dV, shape (n_steps + 1,) [J].
        final: The last state with its stresses.
    """

    times: Array
    displacements: Array
    kinetic_energy: Array
    strain_energy: Array
    final: StressResult

    @property
    def total_energy(self) -> Array:
        """Kinetic plus strain energy [J]."""
        return self.kinetic_energy + self.strain_energy


__all__ = ["DynamicResult", "StressResult"]
