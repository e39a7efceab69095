"""Posture pictures: the skinned renderer when available, else the matplotlib stick figure."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from vitruvian.model import Model


def posture_picture(model: Model, q: np.ndarray, path: str | Path, *, targets: Any = None,
                    obstacles: Any = (), view: str = "iso", title: str = "") -> Path:
    """Write a PNG of the posture with its targets and obstacles."""
    from vitruvian.posture.picture import draw_posture

    return draw_posture(model, q, path, targets=targets, obstacles=obstacles, view=view,
                        title=title)
