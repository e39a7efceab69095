"""The public API of vitruvian.workspace (issue 14): what docs/workspace.md lists is what the
package exports, and the building blocks stay importable from their modules."""

import importlib
import re
from pathlib import Path

import vitruvian.workspace as ws

DOCS = Path(__file__).resolve().parents[2] / "docs" / "workspace.md"

BUILDING_BLOCKS = {
    "envelope": ("sample_joints", "sample_reach", "grow_boundary", "envelope_from_points",
                 "augmented_jacobian", "rank_deficiency", "limit_patches", "boundary_gaps"),
    "chain": ("PlanarArm", "parse_chain", "POSTURES"),
    "grid": ("box_grid",),
    "zones": ("gray_levels", "solve_points"),
    "execution": ("run_tasks",),
}


def _documented() -> set[str]:
    """The names in the API table of docs/workspace.md (its section "The public API")."""
    text = DOCS.read_text()
    section = text.split("## The public API", 1)[1].split("\n## ", 1)[0]
    table = [line for line in section.splitlines() if line.startswith("| ")][1:]
    return {name for line in table for name in re.findall(r"`([A-Za-z_]+)`",
                                                          line.split("|")[2])}


def test_exports_are_the_documented_names():
    assert sorted(ws.__all__) == sorted(_documented())
    assert len(ws.__all__) == len(set(ws.__all__))
    for name in ws.__all__:
        assert getattr(ws, name) is not None


def test_building_blocks_come_from_their_modules_only():
    for module, names in BUILDING_BLOCKS.items():
        loaded = importlib.import_module(f"vitruvian.workspace.{module}")
        for name in names:
            assert hasattr(loaded, name), (module, name)
            assert name not in ws.__all__
            assert name not in vars(ws), f"vitruvian.workspace still holds {name}"
