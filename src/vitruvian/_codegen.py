"""Compile CasADi functions to C where a compiler exists; fall back to the CasADi VM cleanly.

Generated sources and shared objects are cached under the user's cache directory
(``$XDG_CACHE_HOME/vitruvian/codegen`` or ``~/.cache/vitruvian/codegen``), keyed by a hash of
the generated C code, so a function is compiled once per machine.
"""

from __future__ import annotations

import hashlib
import os
import shutil
import subprocess
import tempfile
from pathlib import Path

import casadi


def cache_dir() -> Path:
    base = os.environ.get("XDG_CACHE_HOME") or os.path.join(os.path.expanduser("~"), ".cache")
    return Path(base) / "vitruvian" / "codegen"


def compiler() -> str | None:
    """The C compiler used (``$CC``, else cc/gcc/clang on PATH), or None."""
    for candidate in (os.environ.get("CC"), "cc", "gcc", "clang"):
        if candidate and shutil.which(candidate):
            return candidate
    return None


def compile_function(function: casadi.Function, *, optimisation: str = "-O2",
                     enabled: bool = True) -> casadi.Function:
    """A C-compiled equivalent of ``function``, or ``function`` itself when compiling is off,
    impossible (no compiler) or fails.

    Args:
        function: A CasADi function (SX graphs generate the fastest code).
        optimisation: Compiler optimisation flag.
        enabled: False returns ``function`` unchanged (the VM path).
    """
    cc = compiler() if enabled else None
    if cc is None:
        return function
    with tempfile.TemporaryDirectory() as tmp:
        name = function.name()
        generator = casadi.CodeGenerator(f"{name}.c", {"with_header": False})
        generator.add(function)
        generator.generate(tmp + os.sep)
        source = Path(tmp, f"{name}.c").read_text(encoding="utf-8")
    digest = hashlib.sha256((source + optimisation + cc).encode()).hexdigest()[:16]
    directory = cache_dir()
    library = directory / f"{name}_{digest}.so"
    if not library.exists():
        directory.mkdir(parents=True, exist_ok=True)
        c_file = directory / f"{name}_{digest}.c"
        c_file.write_text(source, encoding="utf-8")
        partial = library.with_suffix(f".{os.getpid()}.tmp")
        try:
            subprocess.run([cc, "-shared", "-fPIC", optimisation, str(c_file), "-o", str(partial),
                            "-lm"], check=True, capture_output=True, timeout=600)
        except (subprocess.CalledProcessError, subprocess.TimeoutExpired, OSError):
            partial.unlink(missing_ok=True)
            return function
        os.replace(partial, library)
    return casadi.external(name, str(library))
