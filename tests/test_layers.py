"""The package's layers, read from the source with ``ast`` (nothing is imported or executed).

Nodes. A *package* is a subpackage of ``vitruvian`` (``vitruvian.io`` with all its modules) or
a top-level module (``vitruvian.geometry``, ``vitruvian.demo``, ``vitruvian._backend``); the
root ``vitruvian/__init__.py`` is the facade node ``vitruvian``. Only importable modules count
(a ``.py`` file whose folders all have an ``__init__.py``; example scripts shipped as package
data are not modules).

Rules.

1. **No private names across packages.** A module may not import, from another package, a
   name or a module whose name starts with ``_`` (``from vitruvian.posture.tasks import
   _vector3``, ``from vitruvian.io._trial import ...``). Within one package anything goes. The
   package-private *top-level* modules (``vitruvian._backend``, ``_codegen``, ``_qp``,
   ``_sqp``, …) exist to be shared and may be imported by every package, but not their
   underscore names.
2. **No import cycles between packages.** There is an edge A → B when any module of A imports
   anything of B, wherever the import statement stands: at module level, under ``if
   TYPE_CHECKING:``, or inside a function. A deferred import still means that A needs B; it
   only hides the cycle from the interpreter, so it counts (the strict rule). ``import
   vitruvian`` (``as vt``) inside the package is an edge to the facade, which imports its own
   list of packages. The weaker rule, that the *module-level* imports alone form no cycle
   (what the interpreter would trip over), is checked separately so that a regression there
   is named on its own.
3. **geometry is the bottom.** ``vitruvian.geometry`` imports nothing of vitruvian but
   ``vitruvian.errors``.

The checker is tested on a small synthetic package first, so that it can fail.
"""

from __future__ import annotations

import ast
import collections
import textwrap
from dataclasses import dataclass
from pathlib import Path

import pytest

SRC = Path(__file__).resolve().parents[1] / "src" / "vitruvian"


@dataclass(frozen=True)
class Import:
    """One imported vitruvian module (or name) at ``where`` (``path:line``)."""

    importer: str               # dotted module name of the importing module
    target: str                 # dotted module name imported (or the module a name is from)
    name: str | None            # the imported name for ``from x import name``
    deferred: bool              # inside a function body
    where: str


def _modules(root: Path) -> dict[str, Path]:
    """Importable modules below ``root`` (a package folder), by dotted name."""
    out: dict[str, Path] = {}
    for path in sorted(root.rglob("*.py")):
        folders = path.relative_to(root).parents
        if not all((root / folder / "__init__.py").exists() for folder in folders):
            continue
        parts = [root.name, *path.relative_to(root).with_suffix("").parts]
        if parts[-1] == "__init__":
            parts = parts[:-1]
        out[".".join(parts)] = path
    return out


def _resolve(module: str, path: Path, node: ast.ImportFrom) -> str:
    """The absolute module name of a (possibly relative) ``from`` import."""
    if node.level == 0:
        return node.module or ""
    base = module.split(".") if path.name == "__init__.py" else module.split(".")[:-1]
    base = base[:len(base) - (node.level - 1)]
    return ".".join([*base, node.module] if node.module else base)


def _imports(root: Path) -> list[Import]:
    """Every import of the package ``root.name`` found in its modules."""
    top = root.name
    found: list[Import] = []
    for module, path in _modules(root).items():
        tree = ast.parse(path.read_text(encoding="utf-8"), filename=str(path))
        rel = path.relative_to(root.parent)

        def visit(node: ast.AST, deferred: bool, module: str = module, path: Path = path,
                  rel: Path = rel) -> None:
            for child in ast.iter_child_nodes(node):
                inner = deferred or isinstance(child, ast.FunctionDef | ast.AsyncFunctionDef |
                                               ast.Lambda)
                where = f"{rel}:{getattr(child, 'lineno', 0)}"
                if isinstance(child, ast.Import):
                    for alias in child.names:
                        if alias.name == top or alias.name.startswith(top + "."):
                            found.append(Import(module, alias.name, None, inner, where))
                elif isinstance(child, ast.ImportFrom):
                    target = _resolve(module, path, child)
                    if target == top or target.startswith(top + "."):
                        for alias in child.names:
                            found.append(Import(module, target, alias.name, inner, where))
                visit(child, inner)

        visit(tree, False)
    return found


def _parts(imp: Import) -> list[str]:
    """What an import names, below the top package: ``from vitruvian.posture.tasks import
    _vector3`` → ``["posture", "tasks", "_vector3"]``."""
    path = imp.target if imp.name is None else f"{imp.target}.{imp.name}"
    return path.split(".")[1:]


def _node(module: str) -> str:
    """The node of an importing module: ``vitruvian.io.gltf`` → ``io``; the facade →
    ``vitruvian``."""
    parts = module.split(".")
    return parts[1] if len(parts) > 1 else parts[0]


def _target(imp: Import, top: str, modules: dict[str, Path]) -> str:
    """The node an import points at (``from vitruvian import io`` → ``io``; a name from the
    facade, ``from vitruvian import Model`` → the facade)."""
    parts = _parts(imp)
    return parts[0] if parts and f"{top}.{parts[0]}" in modules else top


def private_imports(root: Path) -> list[str]:
    """Rule 1: imports of another package's underscore names or modules."""
    top, modules = root.name, _modules(root)
    out = []
    for imp in _imports(root):
        target = _target(imp, top, modules)
        if target == _node(imp.importer):
            continue
        parts = _parts(imp)
        if target != top and target.startswith("_"):
            parts = parts[1:]              # a shared top-level module: itself, not its _names
        if any(part.startswith("_") and part != "__init__" for part in parts):
            shown = f"from {imp.target} import {imp.name}" if imp.name else f"import {imp.target}"
            out.append(f"{imp.where}: {shown}")
    return out


def package_graph(root: Path, *, deferred: bool = True) -> dict[tuple[str, str], list[str]]:
    """Rule 2: package edges (A, B) with where each import stands; ``deferred=False`` keeps
    module-level imports only."""
    top, modules = root.name, _modules(root)
    edges: dict[tuple[str, str], list[str]] = collections.defaultdict(list)
    for imp in _imports(root):
        if imp.deferred and not deferred:
            continue
        source, target = _node(imp.importer), _target(imp, top, modules)
        if source != target and imp.where not in edges[(source, target)]:
            edges[(source, target)].append(imp.where)
    return dict(edges)


def cycles(edges: dict[tuple[str, str], list[str]]) -> list[list[str]]:
    """The strongly connected components with more than one package (Tarjan 1972)."""
    graph: dict[str, set[str]] = collections.defaultdict(set)
    for a, b in edges:
        graph[a].add(b)
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    on_stack: set[str] = set()
    out: list[list[str]] = []

    def connect(v: str) -> None:
        index[v] = low[v] = len(index)
        stack.append(v)
        on_stack.add(v)
        for w in sorted(graph[v]):
            if w not in index:
                connect(w)
                low[v] = min(low[v], low[w])
            elif w in on_stack:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            component = []
            while True:
                w = stack.pop()
                on_stack.discard(w)
                component.append(w)
                if w == v:
                    break
            if len(component) > 1:
                out.append(sorted(component))

    for v in sorted(graph):
        if v not in index:
            connect(v)
    return sorted(out)


def _describe(edges: dict[tuple[str, str], list[str]]) -> str:
    lines = []
    for component in cycles(edges):
        lines.append("cycle " + " ⇄ ".join(component) + ":")
        for (a, b), where in sorted(edges.items()):
            if a in component and b in component:
                more = f" (+{len(where) - 2} more)" if len(where) > 2 else ""
                lines.append(f"  {a} → {b}: {', '.join(where[:2])}{more}")
    return "\n".join(lines)


# ------------------------------------------------------------------ the checker can fail

@pytest.fixture()
def toy(tmp_path: Path) -> Path:
    """A package ``toy`` with a deferred cycle a ⇄ b, a private import and a clean c."""
    files = {
        "__init__.py": "from toy import a\n",
        "_shared.py": "def _hidden():\n    pass\n",
        "errors.py": "",
        "a/__init__.py": "from toy.b.mod import public\nfrom toy import _shared\n",
        "a/inner.py": "from . import _local\nfrom ..c import _secret\n",
        "a/_local.py": "",
        "b/__init__.py": "",
        "b/mod.py": "def public():\n    from toy.a import inner\n\n\npublic = 1\n",
        "c/__init__.py": "import toy.errors\n_secret = 1\n",
        "data/examples/script.py": "from toy.a import _local\n",
    }
    root = tmp_path / "toy"
    for name, text in files.items():
        (root / name).parent.mkdir(parents=True, exist_ok=True)
        (root / name).write_text(textwrap.dedent(text))
    (root / "data" / "__init__.py").write_text("")
    return root


def test_checker_finds_the_planted_violations(toy: Path) -> None:
    assert private_imports(toy) == ["toy/a/inner.py:2: from toy.c import _secret"]
    edges = package_graph(toy)
    assert cycles(edges) == [["a", "b"]]
    assert edges[("b", "a")] == ["toy/b/mod.py:2"]
    assert cycles(package_graph(toy, deferred=False)) == []
    assert ("c", "errors") in edges and ("a", "_shared") in edges
    assert not any(a == "data" for a, _ in edges)          # not a module: no __init__.py


# ------------------------------------------------------------------ the rules on vitruvian

def test_no_private_names_across_packages() -> None:
    found = private_imports(SRC)
    assert not found, "private names imported across packages:\n" + "\n".join(found)


def test_module_level_imports_have_no_package_cycle() -> None:
    edges = package_graph(SRC, deferred=False)
    assert not cycles(edges), _describe(edges)


#: Deferred imports that still close a cycle, each with its reason. The test fails on any other
#: cycle, and on an entry here that no longer exists (then delete it).
KNOWN_DEFERRED: dict[tuple[str, str], str] = {
    # (none: a posture task file's ``seat:`` block is built by posture.seat, below
    # environment.seating, which solves and reports on seated postures)
}


def test_no_package_cycle_even_through_deferred_imports() -> None:
    edges = package_graph(SRC)
    for (a, b), module in KNOWN_DEFERRED.items():
        assert any(w.startswith(module + ":") for w in edges.get((a, b), [])), \
            f"the known deferred edge {a} → {b} from {module} is gone: remove it from the list"
        edges[(a, b)] = [w for w in edges[(a, b)] if not w.startswith(module + ":")]
        if not edges[(a, b)]:
            del edges[(a, b)]
    assert not cycles(edges), _describe(edges)


def test_geometry_imports_only_errors() -> None:
    targets = {b for (a, b) in package_graph(SRC) if a == "geometry"}
    assert targets <= {"errors"}, f"vitruvian.geometry imports {sorted(targets)}"


def test_render_sits_below_its_users() -> None:
    """The rasteriser draws for skin, posture, muscles and io, so it imports none of them."""
    targets = {b for (a, b) in package_graph(SRC) if a == "render"}
    assert targets <= {"errors", "geometry"}, f"vitruvian.render imports {sorted(targets)}"
