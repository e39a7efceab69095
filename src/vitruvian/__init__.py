"""vitruvian: an open-source, optimisation-based virtual human for ergonomics and biomechanics."""

from __future__ import annotations

__version__ = "0.1.0"

from vitruvian import errors

__all__ = ["errors", "__version__"]

from vitruvian import anthropometry, io, kinematics, measures, model
from vitruvian.model import Model, State

__all__ += ["anthropometry", "io", "kinematics", "measures", "model", "Model", "State"]
