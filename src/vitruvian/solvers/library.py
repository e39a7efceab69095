"""Solved starts for cold solves: nearest neighbour over a feature of the parameters.

A local SQP converges from a start near the solution; from a far one (the neutral posture for
a target across the workspace) it may not. A :class:`StartLibrary` holds solutions of the same
NLP for sampled parameters, each under a short key (for posture prediction, the reach targets
[m]); a cold solve starts from the solutions whose keys are nearest to its own, keeps the best
that converges, and falls back to a robust solver (IPOPT) only when none does.

For a posture problem, one call builds (or loads from the cache) the library and a solver
option uses it::

    library = StartLibrary.for_problem(problem, samples=1000, seed=0)
    options = vt.posture.SolverOptions(solver="compiled", start_library=library)
    result = problem.solve(targets={"right_index_tip": (0.5, -0.3, 1.1)}, options=options)
    result.solver, result.message          # ('compiled SQP', 'start library: ...')

Building one (:meth:`StartLibrary.for_problem`): random postures within the free DOFs' limits
give reachable targets by forward kinematics; the problem is solved at each with the sample as
the start (the SQP, IPOPT where it fails) and by IPOPT from the problem's initial posture, the
lower optimum is kept, and a refinement pass re-solves each entry from its neighbours'
solutions (keeping a lower optimum). The library
records the problem's *layout* (model size, free DOFs, constraint rows, parameter blocks,
target keys); a solve checks it against its own problem and refuses a library made for
another. Libraries are cached under :func:`cache_folder` by a hash of the problem's
description and the build settings, so the build is paid once per machine.
"""

from __future__ import annotations

import hashlib
import io
import json
import os
import zipfile
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from functools import cached_property
from pathlib import Path
from typing import Any

import numpy as np

from vitruvian.errors import InputError, ProblemError
from vitruvian.io.atomic import write_bytes_atomic

#: A solver: (x0, p) -> (x, lam_g, lam_x) or None if it failed.
Solve = Callable[[np.ndarray, np.ndarray], "tuple[np.ndarray, np.ndarray, np.ndarray] | None"]
#: A progress callback: (samples done, samples in all).
Progress = Callable[[int, int], None]

#: Environment variable naming the folder of cached libraries (default: the user cache).
CACHE_ENV = "VITRUVIAN_START_LIBRARY_DIR"
#: Version of the build procedure: part of the cache key (a change rebuilds).
BUILD_VERSION = 3
#: The layout fields a library must share with the problem it starts (the digest is not
#: among them: a library from a problem with other weights still gives valid starts).
LAYOUT_FIELDS = {"n_dof": "model DOF counts", "free": "free DOFs",
                 "constraints": "constraint row counts", "parameters": "parameter blocks",
                 "targets": "target keys"}
_ARRAYS = ("keys", "x", "lam_g", "lam_x")


def cache_folder() -> Path:
    """The folder of cached start libraries: ``$VITRUVIAN_START_LIBRARY_DIR``, else
    ``$XDG_CACHE_HOME/vitruvian/starts`` (``~/.cache/vitruvian/starts``). Never inside the
    package."""
    given = os.environ.get(CACHE_ENV)
    if given:
        return Path(given)
    base = os.environ.get("XDG_CACHE_HOME") or os.path.join(os.path.expanduser("~"), ".cache")
    return Path(base) / "vitruvian" / "starts"


@dataclass(frozen=True, eq=False)
class StartLibrary:
    """Solutions ``x``, ``lam_g``, ``lam_x`` of one NLP under keys (one row each).

    Attributes:
        keys: (N, k) features of the parameters (for posture problems: the reach targets
            [m], concatenated in task order).
        x: (N, n) solutions (free-DOF values [rad or m]).
        lam_g: (N, m) constraint multipliers (CasADi sign, L = f + λᵀg).
        lam_x: (N, n) bound multipliers.
        layout: What the library was built for (see :data:`LAYOUT_FIELDS`; ``digest`` hashes
            the problem's description); None for a library made by hand with :meth:`build`.
        neighbours: How many converged starts a cold solve keeps the best of (it tries the
            nearest entries first, at most 3 × this many).
    """

    keys: np.ndarray
    x: np.ndarray
    lam_g: np.ndarray
    lam_x: np.ndarray
    layout: Mapping[str, Any] | None = field(default=None, compare=False)
    neighbours: int = 3

    def __post_init__(self) -> None:
        for name in _ARRAYS:
            array = np.array(getattr(self, name), dtype=float)
            array.setflags(write=False)
            object.__setattr__(self, name, array)
        rows = {name: getattr(self, name).shape[0] if getattr(self, name).ndim == 2 else -1
                for name in _ARRAYS}
        if len(set(rows.values())) != 1 or -1 in rows.values():
            raise ProblemError(f"a start library needs 2-D arrays with one row per entry; got "
                               f"rows {rows}.")
        if rows["keys"] == 0:
            raise ProblemError("a start library needs at least one entry; none converged.")
        if self.x.shape != self.lam_x.shape:
            raise ProblemError(f"start library: lam_x has shape {self.lam_x.shape}; expected "
                               f"that of x, {self.x.shape}.")
        if not isinstance(self.neighbours, (int, np.integer)) or self.neighbours < 1:
            raise ProblemError(f"start library: neighbours is {self.neighbours!r}; expected a "
                               "whole number ≥ 1 (the nearest entries a cold solve tries).")
        object.__setattr__(self, "neighbours", int(self.neighbours))

    def __len__(self) -> int:
        return int(self.keys.shape[0])

    def with_neighbours(self, neighbours: int) -> StartLibrary:
        """A copy whose cold solves try ``neighbours`` nearest entries."""
        return StartLibrary(self.keys, self.x, self.lam_g, self.lam_x, self.layout, neighbours)

    @cached_property
    def _tree(self) -> Any:
        from scipy.spatial import cKDTree

        return cKDTree(self.keys)

    def nearest(self, key: np.ndarray, count: int = 1) -> np.ndarray:
        """Indices of the ``count`` entries nearest to ``key`` (Euclidean), nearest first."""
        count = min(int(count), len(self))
        _, index = self._tree.query(np.asarray(key, dtype=float), k=count)
        return np.atleast_1d(np.asarray(index, dtype=int))

    # ------------------------------------------------------------------ matching
    def check(self, layout: Mapping[str, Any]) -> None:
        """Check that this library fits a problem of this layout.

        Args:
            layout: The problem's layout (for a posture problem:
                ``problem.session().start_layout()``).

        Raises:
            ProblemError: naming the first field that differs, library against problem.
        """
        shapes = {"keys": layout["key_size"], "x": len(layout["free"]),
                  "lam_g": layout["constraints"]}
        for name, size in shapes.items():
            have = getattr(self, name).shape[1]
            if have != size:
                what = {"keys": "key size (reach target coordinates)", "x": "free DOF count",
                        "lam_g": "constraint row count"}[name]
                raise ProblemError(f"start library does not match this problem: {what} "
                                   f"differs (library {have}, problem {size}); build one for "
                                   f"it with StartLibrary.for_problem(problem).")
        if self.layout is None:
            return
        for name, what in LAYOUT_FIELDS.items():
            mine, theirs = self.layout.get(name), layout.get(name)
            if _plain(mine) != _plain(theirs):
                raise ProblemError(f"start library does not match this problem: {what} differ "
                                   f"(library {_short(mine)}, problem {_short(theirs)}); build "
                                   f"one for it with StartLibrary.for_problem(problem).")

    # ------------------------------------------------------------------ files
    def to_bytes(self) -> bytes:
        """The library as ``.npz`` bytes; the same library always gives the same bytes (no
        time stamps), so a seeded build is reproducible to the bit."""
        arrays: dict[str, np.ndarray] = {name: getattr(self, name) for name in _ARRAYS}
        arrays["neighbours"] = np.array(self.neighbours, dtype=np.int64)
        arrays["layout"] = np.array(json.dumps(_plain(self.layout), sort_keys=True))
        buffer = io.BytesIO()
        with zipfile.ZipFile(buffer, "w", compression=zipfile.ZIP_STORED) as archive:
            for name, array in arrays.items():
                data = io.BytesIO()
                np.lib.format.write_array(data, np.asarray(array, order="C"),
                                          allow_pickle=False)
                archive.writestr(zipfile.ZipInfo(f"{name}.npy", (1980, 1, 1, 0, 0, 0)),
                                 data.getvalue())
        return buffer.getvalue()

    def save(self, path: str | Path) -> Path:
        """Write the library as ``.npz`` (atomically: the file appears whole or not at all)."""
        return write_bytes_atomic(path, self.to_bytes())

    @classmethod
    def load(cls, path: str | Path) -> StartLibrary:
        """Read a library written by :meth:`save`.

        Raises:
            InputError: the file is not a start library.
        """
        if Path(path).is_file() and not zipfile.is_zipfile(path):
            raise InputError(f"{path}: not a start library (not an .npz archive); write one "
                             f"with StartLibrary.save.")
        try:
            with np.load(Path(path), allow_pickle=False) as data:
                missing = [name for name in _ARRAYS if name not in data.files]
                if missing:
                    raise InputError(f"{path}: not a start library (no {missing[0]!r} array);"
                                     f" write one with StartLibrary.save.")
                layout = json.loads(str(data["layout"].reshape(-1)[0])) \
                    if "layout" in data.files else None
                neighbours = int(data["neighbours"].reshape(-1)[0]) \
                    if "neighbours" in data.files else 3
                return cls(keys=data["keys"], x=data["x"], lam_g=data["lam_g"],
                           lam_x=data["lam_x"], layout=layout, neighbours=neighbours)
        except (OSError, ValueError, zipfile.BadZipFile) as err:
            if isinstance(err, InputError):
                raise
            raise InputError(f"{path}: cannot read a start library ({err}).") from err

    # ------------------------------------------------------------------ building
    @classmethod
    def build(cls, samples: np.ndarray, keys: np.ndarray, parameters: np.ndarray,
              solve: Solve, fallback: Solve | None = None, *,
              progress: Progress | None = None) -> tuple[StartLibrary, dict]:
        """Solve at every sample and keep the converged solutions (any NLP).

        Args:
            samples: (N, n) starts, one per entry (feasible points, e.g. random postures).
            keys: (N, k) the key of each entry.
            parameters: (N, n_p) the NLP parameters of each entry.
            solve: The main solver (e.g. a :class:`CompiledSQP` wrapped to this signature).
            fallback: Tried where ``solve`` fails (e.g. IPOPT); None to drop those entries.
            progress: Called as ``progress(done, total)`` after each sample.

        Returns:
            The library and counts ``{"solved", "fallback", "dropped"}``.
        """
        kept: list[tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]] = []
        counts = {"solved": 0, "fallback": 0, "dropped": 0}
        total = len(samples)
        for done, (x0, key, p) in enumerate(zip(samples, keys, parameters, strict=True), 1):
            result = solve(x0, p)
            if result is None and fallback is not None:
                result = fallback(x0, p)
                counts["fallback" if result is not None else "dropped"] += 1
            elif result is None:
                counts["dropped"] += 1
            else:
                counts["solved"] += 1
            if result is not None:
                kept.append((np.asarray(key, float), *result))
            if progress is not None:
                progress(done, total)
        if not kept:
            raise ProblemError("no sample of the start library converged; check the NLP.")
        keys_, x, lam_g, lam_x = (np.array([row[i] for row in kept]) for i in range(4))
        return cls(keys=keys_, x=x, lam_g=lam_g, lam_x=lam_x), counts

    @classmethod
    def for_problem(cls, problem: Any, *, samples: int = 1000, seed: int = 0,
                    progress: Progress | None = None, options: Any = None,
                    neighbours: int = 3, refine: int = 1, from_initial: bool = True,
                    cache: bool = True, workers: int = 1) -> StartLibrary:
        """The start library of a posture problem: built once, then loaded from the cache.

        Samples ``samples`` postures uniformly within the free DOFs' limits (seeded), takes
        the reach targets they reach as keys, solves the problem there from the sample
        itself (``options``, default the compiled SQP with IPOPT as fallback) and keeps the
        converged solutions; with ``from_initial`` each sample is also solved by IPOPT from
        the problem's initial posture (what a cold solve without a library does) and the
        lower optimum kept, so that the library's entries are no worse than that reference at
        their own targets; then ``refine`` passes re-solve each entry from its nearest
        entries' solutions and keep a lower optimum (a random posture often ends in a poor
        local optimum; its neighbours' better ones spread this way). Every target of the
        problem must belong to a :class:`~vitruvian.tasks.Reach` task.

        Args:
            problem: A :class:`~vitruvian.posture.PostureProblem`.
            samples: Random postures to solve (the library holds the converged ones; 1000
                cover the 21-DOF spine and arm chain, see docs/posture.md).
            seed: Seed of the samples: the same seed gives the same library, bit for bit.
            progress: Called as ``progress(done, samples)`` while building (not when loaded).
            options: :class:`~vitruvian.posture.SolverOptions` of the solves at the samples;
                default ``SolverOptions(solver="compiled")``.
            neighbours: How many converged starts a cold solve keeps the best of (see the
                class).
            refine: Refinement passes over the library (0: none).
            from_initial: Also solve each sample from the initial posture (IPOPT); about
                doubles the build time.
            cache: Load from / save to :func:`cache_folder` (keyed by a hash of the
                problem's description, ``samples``, ``seed`` and ``options``).
            workers: Processes that solve the samples (1: this process only). The library is
                the same, bit for bit, for any number (every sample is a cold solve), so it
                is not part of the cache key. 2 on 2 cores: 1000 samples of the 21-DOF
                discomfort reach in 35.7 s instead of 58.8 s.

        Returns:
            The library (its ``layout`` records the problem it fits).

        Raises:
            ProblemError: ``samples`` < 1, a target that is not a reach target, or no sample
                converged.
        """
        if not isinstance(samples, (int, np.integer)) or samples < 1:
            raise ProblemError(f"samples is {samples!r}; expected a whole number ≥ 1 of "
                               "random postures, e.g. 2000.")
        session = problem.session()
        layout = session.start_layout(digest=True)
        build_key = json.dumps({"problem": layout["digest"], "samples": int(samples),
                                "seed": int(seed), "options": _options_key(options),
                                "refine": int(refine), "from_initial": bool(from_initial),
                                "version": BUILD_VERSION}, sort_keys=True)
        name = hashlib.sha256(build_key.encode()).hexdigest()[:20]
        path = cache_folder() / f"starts_{name}.npz"
        if cache and path.is_file():
            try:
                library = cls.load(path)
                library.check(layout)
                return library.with_neighbours(neighbours)
            except (InputError, ProblemError):
                pass                           # a damaged or stale file: rebuild it
        keys, x, lam_g, lam_x = session.solve_samples(samples=int(samples), seed=int(seed),
                                                      options=options, progress=progress,
                                                      refine=int(refine),
                                                      from_initial=bool(from_initial),
                                                      workers=workers)
        library = cls(keys=keys, x=x, lam_g=lam_g, lam_x=lam_x, layout=layout,
                      neighbours=neighbours)
        if cache:
            library.save(path)
        return library


def _options_key(options: Any) -> str:
    if options is None:
        return "default"
    fields = ("solver", "max_iterations", "tolerance", "constraint_tolerance", "compile",
              "closest")
    extra = sorted((str(k), repr(v)) for k, v in getattr(options, "extra", {}).items())
    return repr([getattr(options, f, None) for f in fields] + [extra])


def _plain(value: Any) -> Any:
    """JSON-like value (tuples as lists, numpy scalars as numbers) for comparing layouts."""
    return json.loads(json.dumps(value, default=lambda v: v.tolist() if hasattr(v, "tolist")
                                 else str(v)))


def _short(value: Any) -> str:
    if isinstance(value, list) and len(value) > 4:
        return f"{len(value)} items [{', '.join(map(str, value[:3]))}, …]"
    return str(value)


__all__ = ["CACHE_ENV", "StartLibrary", "cache_folder"]
