"""Compile CasADi functions to C where a compiler exists; fall back to the CasADi VM cleanly.

Generated sources and shared objects are cached under the user's cache directory
(``$XDG_CACHE_HOME/vitruvian/codegen`` or ``~/.cache/vitruvian/codegen``), keyed by a hash of
the generated C code, so a function is compiled once per machine.
"""

from __future__ import annotations

import contextlib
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
    if not enabled:
        return function
    library = _compile_library(function, optimisation)
    if library is None:
        return function
    return casadi.external(function.name(), str(library))


class NativeFunction:
    """Call a C-compiled CasADi function directly through ctypes, without CasADi's Python
    layer (which costs tens of µs per call): dense numpy inputs in, dense numpy outputs out.

    Build with :func:`native_function`; falls back to the CasADi function when no compiler is
    available (``native`` is then False, the results are the same).
    """

    def __init__(self, function: casadi.Function, library: Path | None) -> None:
        import ctypes

        import numpy as np

        self.function = function
        self.name = function.name()
        self.n_in, self.n_out = function.n_in(), function.n_out()
        self._in_shapes = [function.size_in(i) for i in range(self.n_in)]
        self._out_shapes = [function.size_out(i) for i in range(self.n_out)]
        self.native = library is not None
        self.library = library
        if not self.native:
            return
        lib = ctypes.CDLL(str(library))
        self._lib = lib
        c_int, c_ll, c_double_p = ctypes.c_int, ctypes.c_longlong, ctypes.POINTER(ctypes.c_double)
        work = getattr(lib, f"{self.name}_work")
        sizes = [c_ll() for _ in range(4)]
        work.argtypes = [ctypes.POINTER(c_ll)] * 4
        work(*[ctypes.byref(s) for s in sizes])
        sz_arg, sz_res, sz_iw, sz_w = (max(int(s.value), 1) for s in sizes)
        self._inputs = [np.zeros(int(np.prod(s)), dtype=np.float64) for s in self._in_shapes]
        self._outputs = [np.zeros(int(np.prod(s)), dtype=np.float64) for s in self._out_shapes]
        self._arg = (c_double_p * max(sz_arg, self.n_in))()
        self._res = (c_double_p * max(sz_res, self.n_out))()
        for k, buf in enumerate(self._inputs):
            self._arg[k] = buf.ctypes.data_as(c_double_p)
        for k, buf in enumerate(self._outputs):
            self._res[k] = buf.ctypes.data_as(c_double_p)
        self._iw = (c_ll * sz_iw)()
        self._w = (ctypes.c_double * sz_w)()
        self._call = getattr(lib, self.name)
        self._call.argtypes = [ctypes.c_void_p, ctypes.c_void_p, ctypes.c_void_p,
                               ctypes.c_void_p, c_int]
        self._call.restype = c_int
        self._ptrs = (ctypes.addressof(self._arg), ctypes.addressof(self._res),
                      ctypes.addressof(self._iw), ctypes.addressof(self._w))
        for suffix in ("incref", "checkout"):
            fn = getattr(lib, f"{self.name}_{suffix}", None)
            if fn is not None and suffix == "incref":
                fn()

    def __call__(self, *inputs):
        """Evaluate; returns a list of arrays shaped like the outputs (column-major filled).
        The arrays are reused by the next call: copy them to keep them."""
        import numpy as np

        if not self.native:
            out = self.function(*inputs)
            out = out if isinstance(out, (list, tuple)) else [out]
            return [np.asarray(o.full()) for o in out]
        for buf, value in zip(self._inputs, inputs, strict=True):
            buf[:] = np.ravel(value, order="F")
        status = self._call(*self._ptrs, 0)
        if status:
            raise RuntimeError(f"{self.name} returned {status}")
        return [buf.reshape(shape, order="F") for buf, shape in zip(self._outputs,
                                                                     self._out_shapes,
                                                                     strict=True)]


def compile_nlp(nlp: dict, *, name: str = "vt_nlp", optimisation: str = "-O1",
                enabled: bool = True) -> Path | None:
    """A shared object holding an NLP's functions and the derivatives IPOPT asks for
    (objective gradient, constraint Jacobian, Hessian of the Lagrangian), compiled from
    CasADi's generated C and cached like :func:`compile_function`.  Load it with
    ``casadi.nlpsol(name, "ipopt", str(path), options)``: the iterates are the same as with
    the CasADi VM (the same operations in the same order), each evaluation is several times
    faster.  None when compiling is off, impossible or fails (then use the expressions).

    Compiling a full-body Hessian takes tens of seconds, so this pays off only for problems
    solved thousands of times (zone sweeps); the cache makes it once per machine.

    Args:
        nlp: ``{"x", "p", "f", "g"}`` CasADi SX expressions.
        name: Base name of the generated library.
        optimisation: Compiler optimisation flag.
        enabled: False returns None.
    """
    if not enabled or compiler() is None:
        return None
    # the functions nlpsol loads from a library: the oracle "nlp" (x, p) -> (f, g) and the
    # derivatives it generates from it
    solver = casadi.nlpsol(name, "ipopt", nlp, {"print_time": False, "ipopt.print_level": 0,
                                                "ipopt.sb": "yes"})
    generator = casadi.CodeGenerator(f"{name}.c", {"with_header": False})
    generator.add(casadi.Function("nlp", [nlp["x"], nlp["p"]], [nlp["f"], nlp["g"]],
                                  ["x", "p"], ["f", "g"]))
    for dependency in solver.get_function():
        generator.add(solver.get_function(dependency))
    with tempfile.TemporaryDirectory() as tmp:
        generator.generate(tmp + os.sep)
        source = Path(tmp, f"{name}.c").read_text(encoding="utf-8")
    cc = compiler()
    assert cc is not None
    digest = hashlib.sha256((source + optimisation + cc).encode()).hexdigest()[:16]
    for directory in _writable_cache():
        library = directory / f"{name}_{digest}.so"
        if library.exists() and _usable(library, "nlp_hess_l"):
            return library
        built = _build(directory, library, name, digest, source, cc, optimisation,
                       symbol="nlp_hess_l")
        if built is not None:
            return built
    return None


def _densified(function: casadi.Function) -> casadi.Function:
    """``function`` with dense outputs (the C code then fills plain column-major arrays)."""
    names_in = [function.name_in(i) for i in range(function.n_in())]
    sym_in = [casadi.SX.sym(n, function.sparsity_in(i)) for i, n in enumerate(names_in)]
    called = function(*sym_in)
    outputs = called if isinstance(called, (list, tuple)) else [called]
    return casadi.Function(function.name(), sym_in, [casadi.densify(o) for o in outputs],
                           names_in, [function.name_out(i) for i in range(function.n_out())])


def native_function(function: casadi.Function, *, optimisation: str = "-O2",
                    enabled: bool = True) -> NativeFunction:
    """A :class:`NativeFunction` for ``function`` (outputs are densified first)."""
    dense = _densified(function)
    library = _compile_library(dense, optimisation) if enabled else None
    return NativeFunction(dense, library)


def mapped_native_function(function: casadi.Function, n: int, *, optimisation: str = "-O2",
                           enabled: bool = True) -> NativeFunction:
    """A :class:`NativeFunction` evaluating ``function`` at ``n`` points in one call.

    Inputs and outputs are the single-point ones side by side (``n`` copies horizontally);
    the generated C code loops over the points and calls the point function once per point,
    so the library is barely larger than the point function's.
    """
    dense = _densified(function)
    mapped = dense.map(f"{function.name()}_x{n}", "serial", n, [], [])
    library = _compile_library(mapped, optimisation) if enabled else None
    return NativeFunction(mapped, library)


def _usable(library: Path, name: str, *, work: bool = True) -> bool:
    """True if ``library`` loads and exports the generated function ``name`` (and, for
    CasADi functions, ``name_work``): a truncated, corrupted or foreign file in the cache
    does not."""
    import ctypes

    try:
        lib = ctypes.CDLL(str(library))
    except OSError:
        return False
    symbols = (name, f"{name}_work") if work else (name,)
    return all(hasattr(lib, symbol) for symbol in symbols)


def _writable_cache() -> list[Path]:
    """Cache folders to try in order: the user's cache, then a private temporary folder (a
    read-only home or cache folder still compiles, only without sharing between sessions)."""
    private = Path(tempfile.gettempdir()) / f"vitruvian-codegen-{os.getuid()}" \
        if hasattr(os, "getuid") else Path(tempfile.gettempdir()) / "vitruvian-codegen"
    return [cache_dir(), private]


def _compile_library(function: casadi.Function, optimisation: str) -> Path | None:
    """The shared object of ``function`` from the cache, compiling it if needed; None (the
    caller falls back to the CasADi VM) when nothing can be compiled or written."""
    cc = compiler()
    if cc is None:
        return None
    with tempfile.TemporaryDirectory() as tmp:
        name = function.name()
        generator = casadi.CodeGenerator(f"{name}.c", {"with_header": False})
        generator.add(function)
        generator.generate(tmp + os.sep)
        source = Path(tmp, f"{name}.c").read_text(encoding="utf-8")
    digest = hashlib.sha256((source + optimisation + cc).encode()).hexdigest()[:16]
    for directory in _writable_cache():
        library = directory / f"{name}_{digest}.so"
        if library.exists() and _usable(library, name):
            return library
        built = _build(directory, library, name, digest, source, cc, optimisation)
        if built is not None:
            return built
    return None


def compile_source(name: str, source: str, *, symbol: str, optimisation: str = "-O2",
                   include_dirs: tuple[str, ...] = (), link: tuple[str, ...] = ()
                   ) -> Path | None:
    """A shared object compiled from the C ``source`` (e.g. CasADi's generated code with a
    hand-written driver appended), cached like :func:`compile_function`.

    The cache key is a hash of the source, the flags, the compiler and the files linked in
    (their path, size and modification time), so a changed source or library never reuses a
    stale object. Safe across threads and processes: each compiles under a private name and
    the atomic rename of whichever finishes first wins (the objects are identical).

    Args:
        name: Base name of the library file.
        source: The complete C source.
        symbol: An exported function that must be present (checks a cached file is usable).
        optimisation: Compiler optimisation flag.
        include_dirs: Folders for ``-I``.
        link: Extra files or flags passed to the compiler after the source (static libraries).

    Returns:
        The library path, or None when no compiler exists or compiling fails.
    """
    cc = compiler()
    if cc is None:
        return None
    stamps = []
    for item in link:
        path = Path(item)
        if path.is_file():
            info = path.stat()
            stamps.append(f"{path}:{info.st_size}:{info.st_mtime_ns}")
        else:
            stamps.append(item)
    key = "\n".join([source, optimisation, cc, *include_dirs, *stamps])
    digest = hashlib.sha256(key.encode()).hexdigest()[:16]
    flags = tuple(f"-I{d}" for d in include_dirs)
    for directory in _writable_cache():
        library = directory / f"{name}_{digest}.so"
        if library.exists() and _usable(library, symbol, work=False):
            return library
        built = _build(directory, library, name, digest, source, cc, optimisation,
                       symbol=symbol, flags=flags, link=link, work=False)
        if built is not None:
            return built
    return None


def _run_compiler(command: list[str], *, timeout: float) -> None:
    """Run the compiler in its own process group; on timeout the whole group is killed (the
    driver's cc1/ld children too, which ``subprocess.run`` would leave running)."""
    import signal

    process = subprocess.Popen(command, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                               start_new_session=hasattr(os, "killpg"))
    try:
        _, stderr = process.communicate(timeout=timeout)
    except subprocess.TimeoutExpired:
        if hasattr(os, "killpg"):
            with contextlib.suppress(OSError):
                os.killpg(process.pid, signal.SIGKILL)
        else:  # pragma: no cover - Windows
            process.kill()
        process.communicate()
        raise
    if process.returncode:
        raise subprocess.CalledProcessError(process.returncode, command, stderr=stderr)


def _build(directory: Path, library: Path, name: str, digest: str, source: str, cc: str,
           optimisation: str, *, symbol: str | None = None, flags: tuple[str, ...] = (),
           link: tuple[str, ...] = (), work: bool = True) -> Path | None:
    """Compile ``source`` into ``library`` (atomically replacing a bad file there); None if
    the folder cannot be written or the compiler fails."""
    # Private file names per process and thread: two threads (or processes) may compile the
    # same function at once; each writes and compiles its own copy and the atomic rename of
    # whichever finishes first wins (the results are identical).
    import threading

    unique = f"{os.getpid()}.{threading.get_ident()}"
    c_file = directory / f"{name}_{digest}.{unique}.c"
    partial = library.with_suffix(f".{unique}.tmp")
    try:
        directory.mkdir(parents=True, exist_ok=True)
        c_file.write_text(source, encoding="utf-8")
        _run_compiler([cc, "-shared", "-fPIC", optimisation, *flags, str(c_file), *link,
                       "-o", str(partial), "-lm"], timeout=900)
        if not _usable(partial, symbol or name, work=work):
            raise OSError(f"the compiled {partial} does not load")
        os.replace(partial, library)
        os.replace(c_file, directory / f"{name}_{digest}.c")   # keep the source beside it
    except (subprocess.CalledProcessError, subprocess.TimeoutExpired, OSError):
        for leftover in (partial, c_file):
            with contextlib.suppress(OSError):
                leftover.unlink(missing_ok=True)
        return None
    return library
