"""The optional viewer dependency (viser), imported in one place."""

from __future__ import annotations

from vitruvian.errors import MissingDependency

try:
    import viser
    import viser.transforms as viser_transforms
except ImportError as err:  # pragma: no cover - exercised only without the extra
    raise MissingDependency("the viewer", "viewer", err) from err

__all__ = ["viser", "viser_transforms"]
