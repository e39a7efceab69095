"""The subpackages' public API: each exports what a user needs, and only that.

A package's ``__init__`` names what a user calls (entry points, result and option types); the
building blocks stay importable from their modules (``from vitruvian.tissue.nurbs import
NurbsSolid``). These checks keep the lists honest: every exported name exists, nothing public is
re-exported without being listed, and every ``vt.<package>.<name>`` or
``vitruvian.<package>.<name>`` the docs and the README mention resolves.
"""

from __future__ import annotations

import importlib
import re
import types
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]

# package -> most names its __init__ may export (issue 14: a small public API)
LIMITS = {"dynamics": 15, "ergonomics": 19, "io": 15, "measures": 15, "muscles": 15,
          "physiology": 15, "render": 15, "study": 15, "tissue": 15, "validation": 15}


@pytest.mark.parametrize("name", sorted(LIMITS))
def test_package_exports_only_its_listed_names(name: str) -> None:
    package = importlib.import_module(f"vitruvian.{name}")
    exported = list(package.__all__)
    assert len(exported) == len(set(exported)), f"vitruvian.{name}.__all__ repeats a name"
    missing = [n for n in exported if not hasattr(package, n)]
    assert not missing, f"vitruvian.{name}.__all__ lists undefined names {missing}"
    public = {n for n, value in vars(package).items()
              if not n.startswith("_") and not isinstance(value, types.ModuleType)
              and n != "annotations"}
    unlisted = sorted(public - set(exported))
    assert not unlisted, (f"vitruvian.{name} re-exports {unlisted} without listing them in "
                          f"__all__: list them or import them from their module")
    assert len(exported) <= LIMITS[name], (
        f"vitruvian.{name} exports {len(exported)} names (limit {LIMITS[name]}): keep internals "
        f"in their modules")


def _mentions() -> list[tuple[str, str]]:
    packages = "|".join(LIMITS)
    pattern = re.compile(rf"\b(?:vt|vitruvian)\.({packages})((?:\.\w+)+)")
    found = set()
    for page in [*sorted((ROOT / "docs").glob("*.md")), ROOT / "README.md"]:
        for match in pattern.finditer(page.read_text(encoding="utf-8")):
            found.add((page.name, f"vitruvian.{match.group(1)}{match.group(2)}"))
    return sorted(found)


def _resolves(dotted: str) -> bool:
    parts = dotted.split(".")
    for i in range(len(parts), 1, -1):
        try:
            obj: object = importlib.import_module(".".join(parts[:i]))
        except ImportError:
            continue
        for part in parts[i:]:
            if not hasattr(obj, part):
                return False
            obj = getattr(obj, part)
        return True
    return False


def test_every_name_the_docs_mention_resolves() -> None:
    mentions = _mentions()
    assert len(mentions) > 10          # the scan finds the docs' references
    broken = [f"{page}: {dotted}" for page, dotted in mentions if not _resolves(dotted)]
    assert not broken, "docs name API that does not exist: " + "; ".join(broken)


def test_the_checks_catch_a_broken_reference() -> None:
    assert _resolves("vitruvian.tissue.nurbs.NurbsSolid")
    assert not _resolves("vitruvian.tissue.NurbsSolid")       # lives in its module only
    assert not _resolves("vitruvian.io.no_such_reader")
