"""Dirichlet conditions from bone motion: a face of the muscle solid follows a rigid motion.

With open knot vectors the control points of a face define that face, so any affine motion of
the face (a bone's rigid motion, a uniform stretch) is imposed exactly by moving them.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from vitruvian.errors import ProblemError
from vitruvian.geometry import matrix_from_rotation_vector
from vitruvian.tissue.nurbs import FACES, Face

Array = NDArray[np.float64]


@dataclass(frozen=True)
class FaceMotion:
    """A Dirichlet condition: a face follows a rigid (or affine) motion, scaled by the load.

    At load factor ``s`` a control point ``P`` of the face moves by
    ``u = s t + (R(s θ) - I)(P - c) + s H (P - c)``: translation ``t``, rotation vector ``θ``
    about ``c`` and displacement gradient ``H``. All zero (the default) clamps the face.

    Attributes:
        face: ``u0, u1, v0, v1, w0`` (muscle origin) or ``w1`` (insertion).
        translation: Final translation t [m].
        rotation: Final rotation vector θ [rad] (bone rotation about ``centre``).
        gradient: Final displacement gradient H (3×3, row-major) [-], e.g. a uniform stretch.
        centre: Centre c of rotation/gradient [m]; None = centroid of the face's control points.
        components: Which displacement components (0 = x, 1 = y, 2 = z) are prescribed; the
            others stay free (a roller).
    """

    face: Face
    translation: tuple[float, float, float] = (0.0, 0.0, 0.0)
    rotation: tuple[float, float, float] = (0.0, 0.0, 0.0)
    gradient: tuple[tuple[float, float, float], ...] | None = None
    centre: tuple[float, float, float] | None = None
    components: tuple[int, ...] = (0, 1, 2)

    def __post_init__(self) -> None:
        if self.face not in FACES:
            raise ProblemError(f"FaceMotion.face: {self.face!r} is not a face; use one of "
                               f"{', '.join(FACES)}.")
        for name in ("translation", "rotation"):
            value = np.asarray(getattr(self, name), dtype=float)
            if value.shape != (3,) or not np.all(np.isfinite(value)):
                raise ProblemError(f"FaceMotion.{name} must be 3 finite numbers; got "
                                   f"{getattr(self, name)!r}.")
        if self.gradient is not None and np.asarray(self.gradient, dtype=float).shape != (3, 3):
            raise ProblemError(f"FaceMotion.gradient must be a 3×3 matrix; got {self.gradient!r}.")
        if not self.components or any(c not in (0, 1, 2) for c in self.components):
            raise ProblemError(
                "FaceMotion.components must be a non-empty subset of (0, 1, 2); got "
                f"{self.components!r}."
            )

    def displacement(self, points: Array, load: float) -> Array:
        """Displacement [m] of the given control points (n, 3) at load factor ``load``."""
        c = np.mean(points, axis=0) if self.centre is None else np.asarray(self.centre, float)
        relative = points - c
        R = matrix_from_rotation_vector(load * np.asarray(self.rotation, dtype=float))
        u = load * np.asarray(self.translation, float) + relative @ (R - np.eye(3)).T
        if self.gradient is not None:
            u = u + load * relative @ np.asarray(self.gradient, dtype=float).T
        return u


__all__ = ["FaceMotion"]
