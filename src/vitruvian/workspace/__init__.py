"""Workspace: reach envelopes, the reach library and zone differentiation
(Abdel-Malek et al. 2006, §6–7).

>>> import vitruvian as vt
>>> from vitruvian import workspace as ws
>>> model = vt.Model.from_anthropometry(sex="female", percentile=5)
>>> env = ws.reach_envelope(ws.chain_from_spec(model, "spine,right_arm"))    # ~3 s
>>> env.contains([(0.4, -0.3, 1.2)])
array([ True])

The package exports what an analysis needs: chains, envelopes (sampled, cached, Jacobian-rank
rays), the library, zone sweeps and population accommodation with their result types, and a
cluster for running sweeps.  The building blocks stay in their modules: joint sampling and
boundary growth (:mod:`~vitruvian.workspace.envelope`: ``sample_joints``, ``sample_reach``,
``grow_boundary``, ``envelope_from_points``, ``augmented_jacobian``, ``rank_deficiency``,
``limit_patches``, ``boundary_gaps``), the test chains (:mod:`~vitruvian.workspace.chain`:
``PlanarArm``, ``parse_chain``, ``POSTURES``), grids (:mod:`~vitruvian.workspace.grid`:
``box_grid``), grey levels and the sweep's solve loop (:mod:`~vitruvian.workspace.zones`:
``gray_levels``, ``solve_points``) and the job runner (:mod:`~vitruvian.workspace.execution`:
``run_tasks``).
"""

from vitruvian.workspace.chain import Chain, chain_from_spec
from vitruvian.workspace.envelope import (
    ReachEnvelope,
    SingularBoundary,
    ray_boundary,
    reach_envelope,
)
from vitruvian.workspace.execution import spawn_cluster
from vitruvian.workspace.grid import Grid
from vitruvian.workspace.library import (
    cached_envelope,
    envelope_mesh,
    is_reachable,
    library_envelope,
    reach_library,
)
from vitruvian.workspace.population import Accommodation, accommodation, read_bodies
from vitruvian.workspace.zones import (
    MEASURES,
    ZoneRecipe,
    ZoneVolume,
    load_zones,
    recipe,
    recipe_from_task,
    zones,
)

__all__ = [
    "MEASURES",
    "Accommodation",
    "Chain",
    "Grid",
    "ReachEnvelope",
    "SingularBoundary",
    "ZoneRecipe",
    "ZoneVolume",
    "accommodation",
    "cached_envelope",
    "chain_from_spec",
    "envelope_mesh",
    "is_reachable",
    "library_envelope",
    "load_zones",
    "ray_boundary",
    "reach_envelope",
    "reach_library",
    "read_bodies",
    "recipe",
    "recipe_from_task",
    "spawn_cluster",
    "zones",
]
