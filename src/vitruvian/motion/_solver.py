"""IPOPT on a compiled NLP: generate the NLP's derivative functions as C once, cache the
shared object (keyed by the code's hash, like :mod:`vitruvian._codegen`), load it back."""

from __future__ import annotations

import hashlib
import os
import subprocess
import tempfile
import threading
from pathlib import Path
from typing import Any

import casadi

from vitruvian._codegen import cache_dir, compiler

_LOCK = threading.Lock()


def ipopt_solver(name: str, nlp: dict, options: dict, *, compile: bool = True,
                 optimisation: str = "-O1") -> tuple[Any, bool]:
    """An IPOPT ``nlpsol`` for ``nlp``; compiled to C when possible. Returns (solver,
    compiled)."""
    solver = casadi.nlpsol(name, "ipopt", nlp, options)
    cc = compiler()
    if not compile or cc is None:
        return solver, False
    with _LOCK, tempfile.TemporaryDirectory() as tmp:
        here = os.getcwd()
        try:
            os.chdir(tmp)
            filename = solver.generate_dependencies(f"{name}.c")
            source = Path(tmp, filename).read_text(encoding="utf-8")
        finally:
            os.chdir(here)
    digest = hashlib.sha256((source + optimisation + cc).encode()).hexdigest()[:16]
    directory = cache_dir()
    library = directory / f"{name}_{digest}.so"
    if not library.exists():
        directory.mkdir(parents=True, exist_ok=True)
        c_file = directory / f"{name}_{digest}.c"
        c_file.write_text(source, encoding="utf-8")
        partial = library.with_suffix(f".{os.getpid()}.tmp")
        try:
            subprocess.run([cc, "-shared", "-fPIC", optimisation, str(c_file), "-o",
                            str(partial), "-lm"], check=True, capture_output=True, timeout=1800)
        except (subprocess.CalledProcessError, subprocess.TimeoutExpired, OSError):
            partial.unlink(missing_ok=True)
            return solver, False
        os.replace(partial, library)
    return casadi.nlpsol(name, "ipopt", str(library), options), True
