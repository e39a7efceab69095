"""Workspace: reach envelopes, the reach library and zone differentiation (seed §6–7).

>>> import vitruvian as vt
>>> from vitruvian import workspace as ws
>>> model = vt.Model.from_anthropometry(sex="female", percentile=5)
>>> env = ws.reach_envelope(ws.chain_from_spec(model, "spine,right_arm"))    # ~5 s
>>> env.contains([(0.4, -0.3, 1.2)])
array([ True])
"""

from vitruvian.workspace.chain import POSTURES, Chain, PlanarArm, chain_from_spec, parse_chain
from vitruvian.workspace.envelope import (ReachEnvelope, SingularBoundary, augmented_jacobian,
                                          envelope_from_points, limit_patches, rank_deficiency,
                                          ray_boundary, reach_envelope, sample_joints,
                                          sample_reach)
from vitruvian.workspace.grid import Grid, box_grid
from vitruvian.workspace.library import (cached_envelope, envelope_mesh, is_reachable,
                                         library_envelope, reach_library)
from vitruvian.workspace.population import Accommodation, accommodation, read_bodies
from vitruvian.workspace.zones import (MEASURES, ZoneRecipe, ZoneVolume, gray_levels,
                                       load_zones, recipe, recipe_from_task, zones)

__all__ = [
    "POSTURES", "Chain", "PlanarArm", "chain_from_spec", "parse_chain",
    "ReachEnvelope", "SingularBoundary", "augmented_jacobian", "envelope_from_points",
    "limit_patches", "rank_deficiency", "ray_boundary", "reach_envelope", "sample_joints",
    "sample_reach", "Grid", "box_grid", "cached_envelope", "envelope_mesh", "is_reachable",
    "library_envelope", "reach_library", "Accommodation", "accommodation", "read_bodies",
    "MEASURES", "ZoneRecipe", "ZoneVolume", "gray_levels", "load_zones", "recipe",
    "recipe_from_task", "zones",
]
