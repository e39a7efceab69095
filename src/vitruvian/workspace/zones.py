"""Zone differentiation (Abdel-Malek et al. 2006, §7; docs/workspace.md) and population
accommodation.

A box around the reach envelope is sampled on a grid; at every grid point inside the envelope
the posture is predicted (advanced IK, warm-started along serpentine scan lines) and
discomfort, effort and joint displacement are recorded.  Each measure is normalised by its
global maximum (``normalise="max"``, as Abdel-Malek et al. 2006) or its range (``"range"``)
and mapped to an 8-bit grey level ``round(255·(1 − v))`` (white = least, black = most);
unreachable voxels are marked apart (alpha 0 in the PNGs, ``reachable = 0`` in the volumes,
empty in the CSV).

Work is split into chunks of z-slices; each chunk is solved independently (cold start from the
problem's initial posture, then warm starts), so results do not depend on how many Dask
workers run them.  Points outside the envelope are never solved (status 0); after the
warm-started SQP fails, the next points go straight to IPOPT for a while (the SQP back-off of
:func:`solve_points`).  ``solver="compiled"`` tries the SQP compiled to C first (faster; it
converges at more points, sometimes to another local optimum than the default path's IPOPT
fallback, so it is not the default).  Each finished chunk is written to ``<out>/chunks/`` at
once: an interrupted run continues with ``resume=True``.
"""

from __future__ import annotations

import hashlib
import json
import pickle
import shutil
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Literal, cast

import numpy as np

from vitruvian.errors import InputError
from vitruvian.io.atomic import atomic_path, write_text_atomic
from vitruvian.workspace.chain import body_spec, chain_from_spec, model_from_body
from vitruvian.workspace.grid import Grid, box_grid

MEASURES = ("discomfort", "effort", "joint_displacement")
#: Point status codes in the outputs.
OUTSIDE, REACHED, INFEASIBLE, FAILED = 0, 1, 2, 3


@dataclass(frozen=True)
class ZoneRecipe:
    """Everything a worker needs to rebuild the posture problem (picklable).

    Attributes:
        body: :func:`~vitruvian.workspace.chain.body_spec` of the model (its
            anthropometry, or the whole model file for an edited model).
        point: The landmark swept over the grid.
        free: Free DOF groups.
        initial: Initial posture (n_dof,) [rad or m] (also the base posture).
        objectives: Weighted objectives (posture-prediction measures).
        other_tasks: Further tasks kept with their default targets.
        targets: Default targets of the other tasks [m].
        obstacles: Obstacles.
        self_collision: Self-collision avoidance.
        posture: Base posture name (for the envelope label).
        fixed: DOFs held at a value ``((name, value), …)`` [rad or m] (the task's ``fixed``).
        tolerance: Solver optimality and constraint tolerance (constraint in m): 1 µm is
            ample for grading a grid and makes the IPOPT fallbacks ~20 % faster.
    """

    body: tuple
    point: str
    free: tuple[str, ...]
    initial: tuple[float, ...]
    objectives: tuple = ()
    other_tasks: tuple = ()
    targets: tuple[tuple[str, tuple[float, float, float]], ...] = ()
    obstacles: tuple = ()
    self_collision: bool = False
    posture: str = "standing"
    fixed: tuple[tuple[str, float], ...] = ()
    tolerance: float = 1e-6

    def token(self) -> str:
        return hashlib.sha1(pickle.dumps(self)).hexdigest()[:16]

    @property
    def model(self):
        return model_from_body(self.body)

    def chain(self):
        model = self.model
        base = np.array(self.initial)
        for name, value in self.fixed:
            base[model.dof_index(name)] = value
        return chain_from_spec(model, list(self.free), point=self.point, base=base,
                               posture=self.posture)

    def build(self):
        from vitruvian.posture import Discomfort, PostureProblem, Reach

        tasks = [Reach(self.point), *self.other_tasks]
        return PostureProblem(self.model, tasks=tasks,
                              objectives=self.objectives or (Discomfort(),),
                              free=list(self.free), initial=np.asarray(self.initial),
                              obstacles=self.obstacles, self_collision=self.self_collision,
                              targets=dict(self.targets) or None,
                              fixed=dict(self.fixed) or None)


def recipe(model, chain: str | Sequence[str] = "spine,right_arm", *, posture: str = "standing",
           objectives: Sequence = (), point: str | None = None) -> ZoneRecipe:
    """A :class:`ZoneRecipe` for a model and chain (discomfort-driven by default)."""
    c = chain_from_spec(model, chain, posture=posture, point=point)
    return ZoneRecipe(body_spec(model), c.point, c.groups,
                      tuple(float(v) for v in c.base), tuple(objectives), posture=posture)


def recipe_from_task(task, model=None) -> ZoneRecipe:
    """A :class:`ZoneRecipe` from a loaded task file: its first reach task is swept, the other
    tasks keep their targets.

    Args:
        task: A loaded task (:func:`vitruvian.posture.taskfile.load_task`).
        model: A model replacing the task's ``human`` (e.g. ``--model FILE``); it must have
            the task model's DOFs. The initial posture is re-read for it (the task's
            ``initial`` posture file, else the model's neutral posture).

    Raises:
        InputError: no reach target, a swept point with an offset, or a model whose DOFs
            differ from the task's.
    """
    problem = task.problem
    if not problem.reaches:
        raise InputError(f"task {task.path}: zones need a reach target (targets: - point: ...).")
    first = problem.reaches[0]
    others = tuple(t for t in problem.tasks if t is not first)
    free = tuple(task.spec.free or ("spine", "right_arm"))
    targets = tuple((k, tuple(v)) for k, v in problem.default_targets.items()
                    if k != first.key)
    if first.offset is not None:
        raise InputError(f"task {task.path}: the swept reach point {first.point!r} must be a "
                         f"landmark (no offset).")
    q_initial = problem.q_initial
    if model is None:
        model = task.model
    elif model is not task.model:
        if tuple(model.dof_names) != tuple(task.model.dof_names):
            raise InputError(f"model: its {model.n_dof} DOFs differ from the task's "
                             f"{task.model.n_dof} ({task.path}); give a model file written by "
                             f"'vitruvian model --json -o FILE'.")
        from vitruvian.posture.problem import initial_posture
        from vitruvian.posture.taskfile import resolve_path

        base = task.path.parent if task.path is not None else None
        q_initial = initial_posture(model, resolve_path(task.spec.initial, base))
    return ZoneRecipe(body_spec(model), first.point, free,
                      tuple(float(v) for v in q_initial), tuple(problem.objectives),
                      others, targets, tuple(problem.obstacles), problem.self_collision,
                      posture="task",
                      fixed=tuple(sorted((k, float(v)) for k, v in task.spec.fixed.items())))


# --------------------------------------------------------------------------- worker side
_PROBLEMS: dict[tuple, Any] = {}
_COMPILED: set[tuple] = set()
#: Sweeps of at least this many points evaluate IPOPT's functions from compiled C
#: (:meth:`~vitruvian.posture.PostureProblem.compile_ipopt`: the same iterates, ~1.5× faster
#: IPOPT solves; compiling takes tens of seconds once per machine and recipe).
COMPILE_IPOPT_POINTS = 2000
#: See :func:`solve_points`: at most this many points in a row skip the SQP after it failed.
#: Measured on the 20³ grid of the benchmark (issue 19): 2 cut the in-process CPU time of 6
#: of its 20 chunks by 1.21× (paths alternating chunk by chunk; 8: less, more SQP successes
#: skipped), no gain measured on a 12³ grid; all 8000 statuses unchanged; discomfort
#: within 4e-7 relative at 2791 of the 2803 reached points, while one scan line of 12 points
#: follows another branch of local minima (9 lower, 3 higher discomfort) — a warm-started
#: sweep of a non-convex problem depends on its path; 0 restores the path before.
SQP_BACKOFF = 2
#: The warm-start solvers of a sweep (``zones(..., solver=...)``): ``auto`` (the Python SQP,
#: IPOPT when it fails) or ``compiled`` (the SQP compiled to C,
#: :class:`vitruvian.solvers.CompiledSQP`, IPOPT when it fails).
SweepSolver = Literal["auto", "compiled"]
SWEEP_SOLVERS: tuple[SweepSolver, ...] = ("auto", "compiled")


def _problem(rec: ZoneRecipe, *, compiled: bool = False):
    # one problem per thread: compiled functions reuse their work buffers (not thread-safe)
    import threading

    key = (rec.token(), threading.get_ident())
    if key not in _PROBLEMS:
        # No warm-up solves: a posture session's answer depends on the call alone, never on
        # how many solves came before (issue 14), so the first chunk needs none.
        _PROBLEMS[key] = rec.build()
    if compiled and key not in _COMPILED:
        _PROBLEMS[key].compile_ipopt(closest=False)     # sweeps skip the closest posture
        _COMPILED.add(key)
    return _PROBLEMS[key]


def solve_points(rec: ZoneRecipe, points: np.ndarray, *, compiled: bool = False,
                 sqp_backoff: int | None = None,
                 solver: SweepSolver = "auto") -> dict[str, np.ndarray]:
    """Predict the posture at each point in the given order (warm starts from the previous
    converged point; the first from the initial posture).  Returns status codes and the
    measures.

    A point IPOPT finds infeasible is INFEASIBLE at once (only the status is recorded, so
    the closest-posture solve is skipped there); other failures are classified by the
    closest posture as before (INFEASIBLE if it misses the target, else FAILED).

    SQP back-off: where the warm-started SQP fails, the posture problem restarts IPOPT from
    the previous solution without multipliers.  Failures come in runs along a scan line
    (85 % of the points after a failure fail too, measured on the 20³ grid), so after ``k``
    failures in a row the next ``min(2**(k - 1), sqp_backoff)`` points go to that IPOPT
    solve directly — the same solve from the same start, without the wasted SQP
    iterations.  ``sqp_backoff=0`` tries the SQP everywhere (the path before issue 19).

    Args:
        rec: The recipe.
        points: Targets (n, 3) [m].
        compiled: Evaluate IPOPT's functions from compiled C (same results, faster; worth
            its one-off compile only for large sweeps).
        sqp_backoff: Most points to send straight to IPOPT after a run of SQP failures
            (default :data:`SQP_BACKOFF`; 0 never skips the SQP).
        solver: The warm-start SQP: ``auto`` (Python) or ``compiled`` (generated C; it
            converges at more points, where the answer may be another local optimum than
            IPOPT's, see docs/workspace.md; it needs a C compiler, without one the Python
            SQP runs and the values are those of ``auto``).

    Raises:
        InputError: a negative ``sqp_backoff`` or an unknown ``solver``.
    """
    backoff = SQP_BACKOFF if sqp_backoff is None else _check_backoff(sqp_backoff)
    solver = _check_solver(solver)
    problem = _problem(rec, compiled=compiled)
    problem.reset()          # a chunk's results depend on its points only
    key = problem.reaches[0].key
    from vitruvian.posture.result import SolverOptions

    options = SolverOptions(solver=solver, tolerance=rec.tolerance,
                            constraint_tolerance=rec.tolerance, closest=False)
    direct = SolverOptions(solver="ipopt", tolerance=rec.tolerance,
                           constraint_tolerance=rec.tolerance, closest=False)
    n = len(points)
    status = np.zeros(n, np.int8)
    values = {m: np.full(n, np.nan) for m in MEASURES}
    last = None                          # the last converged result
    failures = skip = 0
    for k, p in enumerate(points):
        if last is None:
            result = problem.solve(targets={key: p}, allow_failure=True, options=options,
                                   initial=problem.q_initial)
        elif skip:
            skip -= 1
            result = problem.solve(targets={key: p}, allow_failure=True, options=direct,
                                   initial=_previous(problem, last))
        else:
            result = problem.solve(targets={key: p}, allow_failure=True, options=options)
            if result.solver != "ipopt":         # either SQP converged
                failures = 0
            elif backoff:
                failures += 1
                skip = min(2 ** (failures - 1), backoff)
        if result.status.ok:
            last = result
            status[k] = REACHED
            for m in MEASURES:
                values[m][k] = result.measures[m]
        else:
            status[k] = INFEASIBLE if result.status.value == "infeasible" else FAILED
    return {"status": status, **values}


def _previous(problem: Any, last: Any) -> np.ndarray:
    """The posture the problem's next warm start would begin at: its session's last
    solution exactly (else the last converged result's posture)."""
    session = getattr(problem, "default_session", None)
    previous = session().previous if session is not None else None
    return np.asarray(last.state.q if previous is None else previous)


def _check_solver(value: Any) -> SweepSolver:
    if value not in SWEEP_SOLVERS:
        raise InputError(f"solver {value!r} is not known for a sweep; expected "
                         f"{' or '.join(SWEEP_SOLVERS)}.")
    return cast(SweepSolver, value)


def _check_backoff(value: Any) -> int:
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or value < 0:
        raise InputError(f"sqp_backoff must be a whole number of points ≥ 0 (0: always try "
                         f"the SQP); got {value!r}.")
    return int(value)


def _chunk_job(rec: ZoneRecipe, points: np.ndarray, order: np.ndarray,
               compiled: bool = False, sqp_backoff: int = SQP_BACKOFF,
               solver: SweepSolver = "auto") -> dict:
    out = solve_points(rec, points[order], compiled=compiled, sqp_backoff=sqp_backoff,
                       solver=solver) \
        if len(order) else \
        {"status": np.zeros(0, np.int8), **{m: np.zeros(0) for m in MEASURES}}
    return {"order": order, **out}


def chunk_orders(grid: Grid, inside: np.ndarray, *, side: str = "right",
                 slices_per_chunk: int = 1) -> list[np.ndarray]:
    """Per chunk (a run of z-slices), the flat grid indices of the points inside the envelope
    in serpentine scan order; lateral scans run mirrored for left chains so that left and
    right sweeps are mirror images."""
    nx, ny, nz = grid.shape
    chunks = []
    for k0 in range(0, nz, slices_per_chunk):
        order = []
        row = 0
        for k in range(k0, min(nz, k0 + slices_per_chunk)):
            xs = range(nx) if (k - k0) % 2 == 0 else range(nx - 1, -1, -1)
            for i in xs:
                js = list(range(ny)) if side == "right" else list(range(ny - 1, -1, -1))
                if row % 2:
                    js = js[::-1]
                row += 1
                for j in js:
                    flat = (i * ny + j) * nz + k
                    if inside[flat]:
                        order.append(flat)
        chunks.append(np.array(order, dtype=np.int64))
    return chunks


# --------------------------------------------------------------------------- results
@dataclass(frozen=True)
class ZoneVolume:
    """Zone-differentiation results on a grid.

    Attributes:
        grid: The grid (x, y, z nodes) [m].
        status: Point status (0 outside the envelope, 1 reached, 2 infeasible, 3 failed).
        values: ``{measure: array}`` raw measure values (NaN where not reached).
        gray: ``{measure: uint8 array}`` grey levels (0 where not reached).
        normalise: ``max`` or ``range``.
    """

    grid: Grid
    status: np.ndarray = field(repr=False)
    values: dict[str, np.ndarray] = field(repr=False)
    gray: dict[str, np.ndarray] = field(repr=False)
    normalise: str = "max"

    @property
    def reachable(self) -> np.ndarray:
        return self.status == REACHED


def gray_levels(values: np.ndarray, reachable: np.ndarray, normalise: str = "max") -> np.ndarray:
    """8-bit grey levels ``round(255·(1 − v))``, v = f/f_max (``max``) or
    (f − f_min)/(f_max − f_min) (``range``) over reachable voxels; 0 elsewhere."""
    if normalise not in ("max", "range"):
        raise InputError(f"normalise {normalise!r} is not known; expected max or range.")
    out = np.zeros(values.shape, np.uint8)
    if not reachable.any():
        return out
    f = values[reachable]
    hi, lo = float(f.max()), float(f.min())
    if normalise == "max":
        v = f / hi if hi > 0 else np.zeros_like(f)
    else:
        v = (f - lo) / (hi - lo) if hi > lo else np.zeros_like(f)
    out[reachable] = np.rint(255.0 * (1.0 - v)).astype(np.uint8)
    return out


def _assemble(grid: Grid, chunks: list[dict], normalise: str) -> ZoneVolume:
    status = np.zeros(grid.size, np.int8)
    values = {m: np.full(grid.size, np.nan) for m in MEASURES}
    for c in chunks:
        status[c["order"]] = c["status"]
        for m in MEASURES:
            values[m][c["order"]] = c[m]
    status = status.reshape(grid.shape)
    values = {m: v.reshape(grid.shape) for m, v in values.items()}
    reach = status == REACHED
    gray = {m: gray_levels(values[m], reach, normalise) for m in MEASURES}
    return ZoneVolume(grid, status, values, gray, normalise)


def write_zones(out: str | Path, zv: ZoneVolume) -> Path:
    """Write the PNG stacks, NRRD and VTI volumes, CSV and ``zones.npz`` under ``out``."""
    from vitruvian.io.volume import write_nrrd, write_slice_stacks, write_vti

    out = Path(out)
    g = zv.grid
    reach = zv.reachable
    for m in MEASURES:
        write_slice_stacks(out / m, zv.gray[m], reach)
        write_nrrd(out / f"{m}.nrrd", zv.gray[m], spacing=g.spacing, origin=g.origin)
    arrays = {"reachable": reach.astype(np.uint8), "status": zv.status.astype(np.uint8)}
    for m in MEASURES:
        arrays[m] = zv.values[m].astype(np.float32)
        arrays[f"{m}_gray"] = zv.gray[m]
    write_vti(out / "zones.vti", arrays, spacing=g.spacing, origin=g.origin)
    pts = g.points()
    lines = ["x_m,y_m,z_m,status," + ",".join(MEASURES) + "," +
             ",".join(f"{m}_gray" for m in MEASURES)]
    flat_status = zv.status.ravel()
    flat = {m: zv.values[m].ravel() for m in MEASURES}
    flat_gray = {m: zv.gray[m].ravel() for m in MEASURES}
    for n, p in enumerate(pts):
        ok = flat_status[n] == REACHED
        vals = [repr(float(flat[m][n])) if ok else "" for m in MEASURES]
        grays = [str(int(flat_gray[m][n])) if ok else "" for m in MEASURES]
        lines.append(f"{p[0]:.6f},{p[1]:.6f},{p[2]:.6f},{int(flat_status[n])},"
                     + ",".join(vals) + "," + ",".join(grays))
    write_text_atomic(out / "zones.csv", "\n".join(lines) + "\n")
    with atomic_path(out / "zones.npz") as temporary:
        payload: dict[str, Any] = {"origin": np.asarray(g.origin), "spacing": g.spacing,
                                   "shape": np.asarray(g.shape), "status": zv.status,
                                   "normalise": zv.normalise}
        payload.update({f"value_{m}": zv.values[m] for m in MEASURES})
        payload.update({f"gray_{m}": zv.gray[m] for m in MEASURES})
        np.savez(temporary, **payload)           # the same key order as before
    return out


def load_zones(directory: str | Path) -> ZoneVolume:
    """Read a zones directory (for the viewer): grid, status, raw values, grey levels."""
    path = Path(directory) / "zones.npz"
    if not path.exists():
        raise InputError(f"{str(directory)!r} holds no zones.npz; run 'vitruvian zones' first.")
    with np.load(path) as d:
        grid = Grid(tuple(d["origin"]), float(d["spacing"]), tuple(d["shape"]))
        return ZoneVolume(grid, d["status"], {m: d[f"value_{m}"] for m in MEASURES},
                          {m: d[f"gray_{m}"] for m in MEASURES}, str(d["normalise"]))


# --------------------------------------------------------------------------- driver
def check_previous_run(out: str | Path | None, *, resume: bool, overwrite: bool) -> None:
    """Before any work: refuse to start afresh over finished chunks (below ``out``) unless
    ``overwrite``; they are never deleted silently."""
    if out is None or resume or overwrite or not Path(out).is_dir():
        return
    finished = list(Path(out).glob("chunks/chunk_*.npz")) + \
        list(Path(out).glob("bodies/*/chunks/chunk_*.npz"))
    if finished:
        raise InputError(f"{str(out)!r} holds {len(finished)} finished chunks of an earlier "
                         "run; continue it with --resume (resume=True) or discard them with "
                         "--overwrite (overwrite=True).")


def _run_chunks(out: Path, rec: ZoneRecipe, grid: Grid, orders: list[np.ndarray],
                manifest: dict, *, resume: bool, scheduler, workers, progress, label,
                client=None, overwrite: bool = False,
                sqp_backoff: int = SQP_BACKOFF, solver: SweepSolver = "auto") -> list[dict]:
    chunk_dir = out / "chunks"
    man_path = out / "manifest.json"
    text = json.dumps(manifest, sort_keys=True, indent=1)
    if man_path.exists() and resume:
        if man_path.read_text() != text:
            raise InputError(f"cannot resume in {str(out)!r}: it holds a run with other "
                             f"settings (task, body, grid or chunking); drop --resume or use "
                             f"another directory.")
    else:
        finished = sorted(chunk_dir.glob("chunk_*.npz")) if chunk_dir.exists() else []
        if finished and not overwrite:
            raise InputError(f"{str(out)!r} holds {len(finished)} finished chunks of an earlier "
                             "run; continue it with --resume (resume=True) or discard them "
                             "with --overwrite (overwrite=True).")
        if chunk_dir.exists():
            shutil.rmtree(chunk_dir)
    chunk_dir.mkdir(parents=True, exist_ok=True)
    write_text_atomic(man_path, text)
    done = {int(p.stem.split("_")[1]) for p in chunk_dir.glob("chunk_*.npz")}
    pts = grid.points()

    def write(i: int, result: dict) -> None:
        tmp = chunk_dir / f"tmp_{i:05d}.npz"
        np.savez(tmp, **result)
        tmp.replace(chunk_dir / f"chunk_{i:05d}.npz")

    compiled = sum(len(o) for o in orders) >= COMPILE_IPOPT_POINTS
    run_jobs = [(rec, pts[o] if len(o) else np.zeros((0, 3)), np.arange(len(o)), compiled,
                 sqp_backoff, solver) for o in orders]
    from vitruvian.workspace.execution import run_tasks

    if scheduler not in (None, "sync") or client is not None:
        _warm_codegen(rec, compiled=compiled, solver=solver)
    run_tasks(_chunk_job, run_jobs, scheduler=scheduler, workers=workers, progress=progress,
              on_result=write, label=label, skip=done, client=client,
              sizes=[len(o) for o in orders])
    chunks = []
    for i, o in enumerate(orders):
        with np.load(chunk_dir / f"chunk_{i:05d}.npz") as d:
            c = {k: d[k] for k in d.files}
        c["order"] = o[c["order"]]
        chunks.append(c)
    return chunks


def _warm_codegen(rec: ZoneRecipe, *, compiled: bool = False,
                  solver: SweepSolver = "auto") -> None:
    """Compile the problem's functions once here (disk cache) before workers need them
    (for ``solver="compiled"`` also the compiled SQP, built at its first warm solve)."""
    _problem(rec, compiled=compiled)
    if solver == "compiled":       # one solve (of the initial posture's point) builds it
        chain = rec.chain()
        solve_points(rec, chain.fk(np.asarray(chain.base)[chain.indices][None]),
                     compiled=compiled, solver=solver)


def zone_grid(envelope, *, resolution: float | None = None, shape: Any = None,
              box: Any = None) -> Grid:
    """The zone grid: ``box`` ((lower, upper) [m]) or the envelope's bounding box."""
    if resolution is None and shape is None:
        raise InputError("give a resolution [m] (e.g. 0.05) or a grid shape.")
    if resolution is not None and not (float(resolution) > 0):
        raise InputError(f"resolution must be a positive length in metres, e.g. 0.05; got "
                         f"{resolution!r}.")
    lo, hi = (np.asarray(box[0], float), np.asarray(box[1], float)) if box is not None \
        else envelope.bounds
    return box_grid(lo, hi, resolution=resolution, shape=shape)


def zones(rec: ZoneRecipe, out: str | Path | None = None, *, resolution: float | None = None,
          shape: Any = None, box: Any = None, envelope=None, normalise: str = "max",
          scheduler: str | None = "local", workers: int | None = None, resume: bool = False,
          progress: bool = False, slices_per_chunk: int = 1, client=None,
          overwrite: bool = False, sqp_backoff: int = SQP_BACKOFF,
          solver: SweepSolver = "auto") -> ZoneVolume:
    """Zone differentiation for a recipe (:func:`recipe`, :func:`recipe_from_task`).

    Args:
        rec: The posture problem to sweep.
        out: Output directory (chunks, PNG stacks, NRRD, VTI, CSV); None keeps results in
            memory only (needs ``scheduler="sync"`` or a client).
        resolution: Grid spacing [m], or ``shape`` nodes per axis.
        box: ``(lower, upper)`` [m]; default the reach envelope's bounding box.
        envelope: A precomputed envelope of the recipe's chain (default: computed, cached).
        normalise: ``max`` (Abdel-Malek et al. 2006) or ``range``.
        scheduler: ``local`` (default), ``threads``, ``sync`` or a Dask address.
        workers: Local workers.
        resume: Continue an interrupted run in ``out``.
        progress: Show a progress bar.
        overwrite: Discard the finished chunks of an earlier run in ``out`` (without it, and
            without ``resume``, such chunks are an error: they are never deleted silently).
        slices_per_chunk: z-slices per chunk (the unit of work and of resuming).
        sqp_backoff: Points sent straight to IPOPT after SQP failures (see
            :func:`solve_points`; 0 tries the SQP at every point, the path before issue 19).
        solver: Warm-start SQP, ``auto`` (Python) or ``compiled`` (C, faster; see
            :func:`solve_points` and docs/workspace.md for how its zone values differ);
            recorded in the manifest.

    Raises:
        InputError: resolution ≤ 0, an empty box, an unknown normalisation, a negative
            ``sqp_backoff``, an unknown ``solver``.
    """
    if normalise not in ("max", "range"):
        raise InputError(f"normalise {normalise!r} is not known; expected max or range.")
    sqp_backoff = _check_backoff(sqp_backoff)
    solver = _check_solver(solver)
    check_previous_run(out, resume=resume, overwrite=overwrite)
    if envelope is None:
        from vitruvian.workspace.library import cached_envelope

        envelope = cached_envelope(rec.chain())
    grid = zone_grid(envelope, resolution=resolution, shape=shape, box=box)
    inside = envelope.contains(grid.points())
    if rec.obstacles:     # a point inside an obstacle is not reachable (environment clipping)
        from vitruvian.environment.clipping import free_space

        inside &= free_space(grid.points(), rec.obstacles)
    side = "left" if "left_arm" in rec.free else "right"
    orders = chunk_orders(grid, inside, side=side, slices_per_chunk=slices_per_chunk)
    manifest = {"kind": "zones", "recipe": rec.token(), "grid": grid.to_dict(),
                "envelope": envelope.token, "chunks": len(orders),
                "slices_per_chunk": slices_per_chunk, "sqp_backoff": sqp_backoff}
    if solver != "auto":                 # manifests of the default path stay as they were
        manifest["solver"] = solver
    if out is None:
        import tempfile

        with tempfile.TemporaryDirectory() as tmp:
            chunks = _run_chunks(Path(tmp), rec, grid, orders, manifest, resume=False,
                                 scheduler=scheduler, workers=workers, progress=progress,
                                 label="zones", client=client, sqp_backoff=sqp_backoff,
                                 solver=solver)
            return _assemble(grid, chunks, normalise)
    out = Path(out)
    chunks = _run_chunks(out, rec, grid, orders, manifest, resume=resume, scheduler=scheduler,
                         workers=workers, progress=progress, label="zones", client=client,
                         overwrite=overwrite, sqp_backoff=sqp_backoff, solver=solver)
    zv = _assemble(grid, chunks, normalise)
    write_zones(out, zv)
    return zv
