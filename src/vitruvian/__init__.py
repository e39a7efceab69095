"""vitruvian: an open-source, optimisation-based virtual human for ergonomics and biomechanics.

>>> import vitruvian as vt
>>> model = vt.Model.from_anthropometry(sex="female", percentile=5)
>>> model.n_dof
105
"""

from __future__ import annotations

import importlib
from typing import Any

__version__ = "0.1.0"

from vitruvian import (
    anthropometry,
    errors,
    geometry,
    io,
    kinematics,
    measures,
    model,
    posture,
    render,
    tasks,
)
from vitruvian.model import Model, State
from vitruvian.status import Status

# Subpackages loaded on first use (``vt.muscles``, ``vt.skin`` ...): some of them need optional
# dependencies, and ``import vitruvian`` stays light.
_LAZY = ("dynamics", "environment", "ergonomics", "mocap", "motion", "muscles", "physiology",
         "skin", "solvers", "study", "tissue", "validation", "viewer", "workspace")


def __getattr__(name: str) -> Any:
    if name in _LAZY:
        return importlib.import_module(f"vitruvian.{name}")
    raise AttributeError(f"module 'vitruvian' has no attribute {name!r}")


__all__ = [
    "Model",
    "State",
    "Status",
    "__version__",
    "anthropometry",
    "dynamics",
    "environment",
    "ergonomics",
    "errors",
    "geometry",
    "io",
    "kinematics",
    "measures",
    "mocap",
    "model",
    "motion",
    "muscles",
    "physiology",
    "posture",
    "render",
    "skin",
    "solvers",
    "study",
    "tasks",
    "tissue",
    "validation",
    "viewer",
    "workspace",
]
