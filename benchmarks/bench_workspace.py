"""Workspace benchmark: the reach envelope of the 21-DOF chain (and its agreement with the
Jacobian-rank boundary), zone differentiation on a 20×20×20 grid in process, with 1 and 2
local Dask worker processes and on a cluster of separate processes (``dask scheduler`` + 1 or 2
``dask worker`` subprocesses on 127.0.0.1, reached through its address).  Targets (issues 7,
19): envelope ≤ 5 s, zones ≤ 10 s with 2 workers (2-core machine), identical files everywhere.

Paths compared in the same run, alternating so that all see the same load: the default
(``solver="auto"``: the Python SQP, IPOPT where it fails, the SQP back-off), the same with
``sqp_backoff=0`` (the SQP tried at every point) and ``solver="compiled"`` (the SQP compiled
to C first), whose zone values are compared with the default's.  CPU time is this process's
plus that of its finished children (the Dask workers and scheduler).  A fixed reference
workload (cold posture solves from the neutral posture) is timed after every run, so runs on
a loaded machine can be compared by their ratio to it.

Run: make bench   (or .venv/bin/python benchmarks/bench_workspace.py [--repeats N]
                   [--zone-repeats N] [--zones-only] [--shape N] [--no-old] [--quick])
"""

from __future__ import annotations

import argparse
import io
import os
import shutil
import sys
import tempfile
import time
from pathlib import Path
from typing import Any

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))

from _machine import machine_report, markdown_table

import vitruvian as vt
from vitruvian import workspace as ws
from vitruvian.workspace.envelope import boundary_gaps
from vitruvian.workspace.grid import box_grid
from vitruvian.workspace.zones import SweepSolver


def _timed(fn, repeats: int):
    """(median [s], all times [s], last result)."""
    times, out = [], None
    for _ in range(repeats):
        t = time.perf_counter()
        out = fn()
        times.append(time.perf_counter() - t)
    return float(np.median(times)), times, out


def _spread(times) -> str:
    return "" if len(times) < 2 else f" (min {min(times):.1f}, max {max(times):.1f})"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=3, help="envelope repeats (median)")
    parser.add_argument("--zone-repeats", type=int, default=1, help="repeats per zone run")
    parser.add_argument("--zones-only", action="store_true",
                        help="skip the envelope and Jacobian-boundary rows")
    parser.add_argument("--shape", type=int, default=20,
                        help="zone grid nodes per axis (the target is for 20)")
    parser.add_argument("--no-old", action="store_true",
                        help="skip the in-process run with sqp_backoff=0")
    parser.add_argument("--quick", action="store_true",
                        help="clusters with 2 workers only (no 1-worker runs)")
    parser.add_argument("--profile", action="store_true",
                        help="only the profile: which solver each point went to, and its time")
    args = parser.parse_args()
    model = vt.Model.from_anthropometry(sex="male", percentile=50)
    chain = ws.chain_from_spec(model, "spine,right_arm")
    rows: list[list[object]] = []
    if args.profile:
        solvers: tuple[SweepSolver, ...] = ("auto", "compiled")
        for solver in solvers:
            _profile_rows(model, rows, args.shape, solver)
        print(machine_report(("dask", "distributed")))
        print()
        print(markdown_table(["solve", "points", "time per point", "iterations"], rows))
        return
    if not args.zones_only:
        _envelope_rows(chain, rows, args.repeats)
    _zone_rows(model, rows, args.zone_repeats, args.shape, old=not args.no_old,
               quick=args.quick)
    load = os.getloadavg()
    rows.append(["load average after the run (1/5/15 min)",
                 " / ".join(f"{v:.1f}" for v in load), "", "other jobs share the 2 cores"])
    print(machine_report(("dask", "distributed")))
    print()
    print(markdown_table(["case", "time (median)", "target", "note"], rows))


def _envelope_rows(chain, rows: list, repeats: int) -> None:
    t_env, times, env = _timed(lambda: ws.reach_envelope(chain), repeats)
    rows.append(["reach envelope, 21-DOF chain (50 k samples + 120 growth rounds)",
                 f"{t_env:.2f} s{_spread(times)}", "≤ 5 s", f"volume {env.volume:.2f} m³"])
    t_ray, _, rb = _timed(lambda: ws.ray_boundary(chain, directions=40), 1)
    gaps = np.abs(boundary_gaps(env, rb)) * 100
    rows.append(["Jacobian-rank boundary, 40 rays (4 starts + 4 neighbour starts each)",
                 f"{t_ray:.1f} s", "–",
                 f"σ_min/σ_max of H_q* ≤ {rb.deficiency.max():.1e}"])
    rows.append(["agreement sampled vs Jacobian boundary along the 40 rays", "–", "≤ 2 cm",
                 (f"median {np.median(gaps):.1f} cm, 95 % {np.percentile(gaps, 95):.1f} cm, "
                  f"max {gaps.max():.1f} cm")])


def _reference(model, n: int = 20) -> float:
    """The fixed reference workload [s]: ``n`` cold IPOPT posture solves (discomfort, the
    21-DOF chain) from the neutral posture to seeded reachable targets."""
    from vitruvian.posture import Discomfort, PostureProblem, Reach
    from vitruvian.posture.result import SolverOptions

    problem = PostureProblem(model, [Reach("right_index_tip")], [Discomfort()],
                             free=["spine", "right_arm"])
    rng = np.random.default_rng(19)
    targets = np.array([0.35, -0.30, 1.15]) + rng.uniform(-0.12, 0.12, (n, 3))
    options = SolverOptions(solver="ipopt")
    problem.solve(targets={"right_index_tip": targets[0]}, options=options)     # warm-up
    started = time.perf_counter()
    for target in targets:
        problem.solve(targets={"right_index_tip": target}, initial=model.neutral,
                      options=options, allow_failure=True)
    return time.perf_counter() - started


def _sweep_setup(model, shape: int) -> tuple[Any, Any, Any, int, bool]:
    """The zone recipe (discomfort-driven: objectives (Discomfort(),)), its envelope, the
    zones module, the grid points inside the envelope and whether the sweep compiles IPOPT.
    The solvers are compiled (or loaded from the disk cache) here, outside the timings, as a
    second run would find them."""
    import importlib

    rec = ws.recipe(model)
    zenv = ws.cached_envelope(rec.chain())
    zones_module = importlib.import_module("vitruvian.workspace.zones")
    grid = box_grid(*zenv.bounds, shape=shape)
    n_points = int(zenv.contains(grid.points()).sum())
    compiled = n_points >= zones_module.COMPILE_IPOPT_POINTS
    zones_module._warm_codegen(rec, compiled=compiled, solver="compiled")
    return rec, zenv, zones_module, n_points, compiled


def _profile_rows(model, rows: list, shape: int, solver: SweepSolver) -> None:
    """One in-process sweep with every solve recorded: per kind of solve (asked for: the SQP
    or straight to IPOPT after SQP failures, cold or warm; done by; outcome) the points, the
    time per point and the iterations per point."""
    import collections

    rec, zenv, zones_module, n_points, compiled = _sweep_setup(model, shape)
    problem = zones_module._problem(rec, compiled=compiled)
    kinds: dict[tuple, list[float]] = collections.defaultdict(lambda: [0, 0.0, 0])
    original = problem.solve

    def recording(*args: Any, **kwargs: Any) -> Any:
        started = time.perf_counter()
        result = original(*args, **kwargs)
        asked = "straight to IPOPT" if kwargs["options"].solver == "ipopt" else \
            ("cold, SQP first" if kwargs.get("initial") is not None else "SQP first")
        kind = kinds[asked, result.solver, result.status.value]
        kind[0] += 1
        kind[1] += time.perf_counter() - started
        kind[2] += result.iterations
        return result

    problem.solve = recording
    try:
        started, cpu = time.perf_counter(), time.process_time()
        ws.zones(rec, None, shape=shape, scheduler="sync", envelope=zenv, solver=solver)
        wall, cpu = time.perf_counter() - started, time.process_time() - cpu
    finally:
        del problem.solve
    rows.append([f"**zones {shape}³, solver={solver}, in process: {wall:.1f} s wall, "
                 f"{cpu:.1f} s CPU**", n_points, "", ""])
    for (asked, by, outcome), (n, seconds, iterations) in sorted(
            kinds.items(), key=lambda item: -item[1][1]):
        rows.append([f"{asked}; {by}; {outcome}", int(n), f"{1e3 * seconds / n:.1f} ms",
                     f"{iterations / n:.1f}"])


def _cpu() -> float:
    """CPU seconds of this process and of its finished children (Dask workers, nannies and
    the scheduler of a cluster once it is closed) [s]."""
    import resource

    children = resource.getrusage(resource.RUSAGE_CHILDREN)
    return time.process_time() + children.ru_utime + children.ru_stime


def _zone_rows(model, rows: list, repeats: int, shape: int, *, old: bool = True,
               quick: bool = False) -> None:

    rec, zenv, zones_module, n_points, _ = _sweep_setup(model, shape)
    _reference(model)                 # warm-up: the reference workload is compiled

    def run(kind: str, workers: int | None, backoff: int | None = None,
            solver: str = "auto"):
        out = Path(tempfile.mkdtemp())
        extra: dict[str, Any] = {} if backoff is None else {"sqp_backoff": backoff}
        extra["solver"] = solver
        try:
            if kind == "separate":
                # the time includes starting the scheduler and worker processes
                with ws.spawn_cluster(workers or 1) as address:
                    ws.zones(rec, out, shape=shape, scheduler=address, envelope=zenv, **extra)
            else:
                ws.zones(rec, out, shape=shape, scheduler=kind, workers=workers,
                         envelope=zenv, **extra)
            return {p.name: p.read_bytes() for p in (out / "zones.npz", out / "zones.csv")}
        finally:
            shutil.rmtree(out)

    worker_counts = (2,) if quick else (1, 2)
    cases: list[tuple] = [("sync", None, "auto"),
                          *[("local", n, "auto") for n in worker_counts],
                          *[("separate", n, "auto") for n in worker_counts],
                          ("sync", None, "compiled"), ("local", 2, "compiled"),
                          ("separate", 2, "compiled")]
    # Each zone run is followed by the reference workload: its ratio to the zone run next to
    # it follows the machine's load (which swings ~2× within minutes with 8 helpers).
    times: dict[Any, list[float]] = {c: [] for c in [*cases, "old"]}
    cpu: dict[Any, list[float]] = {c: [] for c in [*cases, "old"]}
    ratio: dict[Any, list[float]] = {c: [] for c in [*cases, "old"]}
    results: dict[Any, dict] = {}
    references: list[float] = []

    def timed(case: Any, *args: Any, **kwargs: Any) -> dict:
        t, c = time.perf_counter(), _cpu()
        files = run(*args, **kwargs)
        times[case].append(time.perf_counter() - t)
        cpu[case].append(_cpu() - c)
        references.append(_reference(model))
        ratio[case].append(times[case][-1] / references[-1])
        return files

    for _ in range(repeats):
        for case in cases:
            if old and case == cases[0]:
                results["old"] = timed("old", "sync", None, backoff=0)
            results[case] = timed(case, case[0], case[1], solver=case[2])
    reference = float(np.median(references))
    med = {c: float(np.median(ts)) for c, ts in times.items() if ts}
    mcpu = {c: float(np.median(ts)) for c, ts in cpu.items() if ts}
    what = {"sync": "in process, no Dask",
            "local": "local Dask cluster (LocalCluster), {} worker process{}",
            "separate": "separate processes: dask scheduler + {} dask worker process{}, via "
                        "tcp://127.0.0.1"}
    label = f"zones {shape}×{shape}×{shape}"
    rows.append(["reference: 20 cold IPOPT posture solves, after each zone run (median)",
                 f"{reference:.2f} s (min {min(references):.2f}, max {max(references):.2f})",
                 "–", "the machine's speed during this run"])

    def note(case: Any) -> str:
        return (f"CPU {mcpu[case]:.1f} s (this process + workers); "
                f"{1e3 * med[case] / n_points:.1f} ms/point; "
                f"{float(np.median(ratio[case])):.2f}× the reference next to it")

    if old:
        rows.append([f"{label}, in process, SQP at every point (sqp_backoff=0)",
                     f"{med['old']:.1f} s{_spread(times['old'])}", "", note("old")])
    for case in cases:
        kind, workers, solver = case
        n = workers or 1
        text = what[kind].format(n, "es" if n > 1 else "")
        rows.append([f"{label}, solver={solver}, {text}",
                     f"{med[case]:.1f} s{_spread(times[case])}",
                     "≤ 10 s" if workers == 2 and shape == 20 else "", note(case)])
    for solver in ("auto", "compiled"):
        with np.load(io.BytesIO(results["sync", None, solver]["zones.npz"])) as data:
            status = data["status"]
        rows.append([f"{label}: points, solver={solver}", "", "",
                     f"{int((status == 1).sum())} solved, {int((status == 2).sum())} "
                     f"infeasible, {int((status == 3).sum())} failed of {n_points} in the "
                     f"envelope ({int((status == 0).sum())} outside it, not solved)"])
    base, fast = ("sync", None, "auto"), ("sync", None, "compiled")
    if old:
        rows.append(["speed-up, in process: sqp_backoff=2 over 0",
                     f"{med['old'] / med[base]:.2f}× (wall), "
                     f"{mcpu['old'] / mcpu[base]:.2f}× (CPU)", "", "same run, alternating"])
        rows.append(["files of sqp_backoff=0 equal the default's (byte for byte)", "", "",
                     "yes" if results["old"] == results[base] else
                     _compare(results["old"], results[base])])
    rows.append(["speed-up, in process: solver=compiled over auto",
                 f"{med[base] / med[fast]:.2f}× (wall), {mcpu[base] / mcpu[fast]:.2f}× (CPU)",
                 "", "same run, alternating"])
    rows.append(["zone values, solver=compiled against auto", "", "",
                 _compare(results[fast], results[base])])
    for kind, name in (("local", "local cluster"), ("separate", "separate-process cluster")):
        if not quick:
            rows.append([f"speed-up 1 → 2 workers, {name}",
                         f"{med[kind, 1, 'auto'] / med[kind, 2, 'auto']:.2f}×", "", ""])
        rows.append([f"{name}, 2 workers, over in process",
                     f"{med[base] / med[kind, 2, 'auto']:.2f}×", "", ""])
    for solver in ("auto", "compiled"):
        same = all(results[k] == results["sync", None, solver] for k in cases
                   if k[2] == solver)
        rows.append([f"files identical, solver={solver}: in process, local and separate "
                     f"clusters", "", "", "yes" if same else "NO"])


def _compare(files, base) -> str:
    """How the zone values of ``files`` differ from ``base``'s: statuses, and discomfort at
    the points both reach (largest and median relative difference, how many points differ
    by more than 1e-6 relative, lower and higher)."""
    with np.load(io.BytesIO(files["zones.npz"])) as a, \
            np.load(io.BytesIO(base["zones.npz"])) as b:
        changed = int((a["status"] != b["status"]).sum())
        gained = int(((a["status"] == 1) & (b["status"] != 1)).sum())
        x, y = a["value_discomfort"], b["value_discomfort"]
        both = np.isfinite(x) & np.isfinite(y)
        rel = np.abs(x[both] - y[both]) / np.maximum(np.abs(y[both]), 1e-12)
        off = rel > 1e-6
        return (f"{changed} statuses differ ({gained} reached only here); discomfort at "
                f"{int(both.sum())} common points: {int(off.sum())} differ by > 1e-6 relative "
                f"({int((x[both] < y[both])[off].sum())} lower, "
                f"{int((x[both] > y[both])[off].sum())} higher), largest {rel.max():.1e}, "
                f"sum {x[both].sum() / y[both].sum() - 1:+.2%}")


if __name__ == "__main__":
    main()
