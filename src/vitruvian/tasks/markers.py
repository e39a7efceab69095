"""Marker tracking as a task: weighted least squares between model markers and measured ones.

The cost is the one of marker-based inverse kinematics (Lu & O'Connor 1999, J Biomech
32:129–134, global optimisation; the objective of OpenSim's InverseKinematicsTool, Delp et al.
2007, IEEE Trans Biomed Eng 54:1940–1950): ``Σ_i w_i ‖p_i(q) − m_i‖²`` with ``p_i`` the model
marker (a point fixed on a segment) and ``m_i`` the measured position. Measured positions and
weights are NLP parameters, so one problem tracks every frame of a trial; a marker missing in
a frame gets weight 0. As a protocol task it combines with every other task and measure of a
posture or motion problem (a reach, joint limits, obstacles, the human-like measure as a
prior). Trial marker IK (:class:`vitruvian.mocap.ik.VitruvianMarkerIK`, the ``vitruvian mocap
ik`` command) is built on this task too: it takes the model markers of a
:class:`MarkerTracking` (:meth:`MarkerTracking.model_markers`) and its per-marker weights and
hands them to a solver specialised for this one cost (:class:`vitruvian.mocap.solver.MarkerIK`:
projected Levenberg–Marquardt, one compiled call per iteration, warm-started frame to frame).
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import casadi
import numpy as np

from vitruvian.errors import ProblemError, UnknownNameError
from vitruvian.geometry import as_vector3
from vitruvian.model import Model
from vitruvian.tasks.base import Context, Parameter, Task, Term

__all__ = ["Marker", "MarkerTracking"]


@dataclass(frozen=True)
class Marker:
    """A model marker: a point fixed on a segment.

    Args:
        name: The marker's label in the capture (``"RLEP"``).
        segment: The segment it sits on (a model segment name).
        offset: Its position in the segment frame [m].
        weight: Its weight in the tracking cost (OpenSim's marker task weight) [1]; the
            default of the ``"weights"`` parameter.
    """

    name: str
    segment: str
    offset: Sequence[float] | np.ndarray = (0.0, 0.0, 0.0)
    weight: float = 1.0

    def __post_init__(self) -> None:
        object.__setattr__(self, "offset",
                           as_vector3(self.offset, f"offset of marker {self.name!r}"))
        weight = float(self.weight)
        if not (math.isfinite(weight) and weight >= 0):
            raise ProblemError(f"weight of marker {self.name!r} is {self.weight!r}; expected a "
                               f"finite number >= 0.")
        object.__setattr__(self, "weight", weight)


@dataclass(frozen=True)
class MarkerTracking(Task):
    """Bring the model markers onto measured positions, in the weighted least-squares sense.

    Parameters (``solve(values={key: {...}})``): ``"positions"``, the measured positions
    ``(m, 3)`` [m] in marker order, and ``"weights"``, ``(m,)`` non-negative (default each
    marker's ``weight``). A marker not seen in a frame gets weight 0; :meth:`frame_values`
    turns a frame with NaN rows into both.

    Args:
        markers: The model markers.
        key: The task's name in ``solve(values=...)``.
        weight: Weight of the whole cost against the problem's measures [1/m²].
    """

    markers: tuple[Marker, ...]
    key: str | None = "markers"
    weight: float = 1.0

    def __post_init__(self) -> None:
        object.__setattr__(self, "markers", tuple(self.markers))
        if not self.markers:
            raise ProblemError("marker tracking needs at least one marker.")
        names = [m.name for m in self.markers]
        if len(set(names)) != len(names):
            raise ProblemError(f"marker names must be unique; got {names}.")
        if not (np.isfinite(self.weight) and self.weight > 0):
            raise ProblemError(f"marker tracking weight {self.weight!r}: expected a positive "
                               f"number.")

    def check(self, model: Model) -> None:
        for marker in self.markers:
            if marker.segment not in model.segment_names:
                raise UnknownNameError("segment", marker.segment, model.segment_names,
                                       where=f"marker {marker.name!r}")

    def _positions(self, value: Any, where: str) -> np.ndarray:
        array = np.asarray(value, dtype=float)
        m = len(self.markers)
        if array.shape != (m, 3):
            raise ProblemError(f"{where}: expected measured positions of shape ({m}, 3) [m], "
                               f"one row per marker ({', '.join(x.name for x in self.markers)}"
                               f"); got shape {array.shape}.")
        if not np.all(np.isfinite(array)):
            raise ProblemError(f"{where}: positions must be finite; give a marker that is not "
                               f"seen weight 0 (MarkerTracking.frame_values does this for NaN "
                               f"rows).")
        if np.max(np.abs(array)) > 100.0:
            raise ProblemError(f"{where}: positions beyond ±100 m; were millimetres given "
                               f"instead of metres?")
        return array.ravel()

    def _weights(self, value: Any, where: str) -> np.ndarray:
        array = np.asarray(value, dtype=float).ravel()
        if array.shape != (len(self.markers),) or not np.all(np.isfinite(array)) \
                or np.any(array < 0):
            raise ProblemError(f"{where}: expected {len(self.markers)} non-negative finite "
                               f"weights, one per marker; got {value!r}.")
        return array

    def parameters(self, context: Context) -> tuple[Parameter, ...]:
        m = len(self.markers)
        return (Parameter("positions", 3 * m, unit="m", convert=self._positions,
                          describe="measured marker positions", example=f"a ({m}, 3) array"),
                Parameter("weights", m, default=self.marker_weights, convert=self._weights,
                          describe="marker weights"))

    @property
    def marker_weights(self) -> tuple[float, ...]:
        """Each marker's own weight, in marker order (the ``"weights"`` default)."""
        return tuple(m.weight for m in self.markers)

    def model_markers(self, kin: Any) -> Any:
        """The model markers' world positions, a CasADi column (x₀, y₀, z₀, x₁, …) [m]."""
        return casadi.vertcat(*[kin.position(m.segment, m.offset) for m in self.markers])

    def terms(self, context: Context, params: Mapping[str, Any]) -> Sequence[Term]:
        residual = self.model_markers(context.kinematics) - params["positions"]
        weights = casadi.repmat(params["weights"].T, 3, 1)        # (3, m) → x, y, z each
        return (Term.cost(casadi.vec(weights) * residual ** 2, weight=self.weight,
                          label="markers"),)

    @staticmethod
    def frame_values(positions: Any, weights: Any = None) -> dict[str, np.ndarray]:
        """``{"positions", "weights"}`` for one frame ``(m, 3)`` [m]: a marker with NaN
        coordinates gets weight 0 (and a placeholder position); pass the result to
        ``solve(values={key: ...})``."""
        array = np.asarray(positions, dtype=float)
        seen = np.all(np.isfinite(array), axis=1)
        w = np.ones(len(array)) if weights is None else np.asarray(weights, dtype=float)
        return {"positions": np.where(seen[:, None], array, 0.0),
                "weights": np.where(seen, w, 0.0)}
