"""Workspace benchmark: the reach envelope of the 21-DOF chain (and its agreement with the
Jacobian-rank boundary), zone differentiation on a 20×20×20 grid in process, with 1 and 2
local Dask worker processes and on a cluster of separate processes (``dask scheduler`` + 1 or 2
``dask worker`` subprocesses on 127.0.0.1, reached through its address).  Targets (issues 7,
19): envelope ≤ 5 s, zones ≤ 10 s with 2 workers (2-core machine), identical files everywhere.

Old against new in the same run: the path before issue 19 (``sqp_backoff=0``: the SQP tried
at every point) runs in process next to the new one, the two alternating so that both see
the same load; a fixed reference workload (cold posture solves from the neutral posture)
is timed before and after, so runs on a loaded machine can be compared by their ratio to it.

Run: make bench   (or .venv/bin/python benchmarks/bench_workspace.py [--repeats N]
                   [--zone-repeats N] [--zones-only] [--shape N] [--no-old])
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
                        help="skip the in-process run of the path before issue 19")
    args = parser.parse_args()
    model = vt.Model.from_anthropometry(sex="male", percentile=50)
    chain = ws.chain_from_spec(model, "spine,right_arm")
    rows: list[list[object]] = []
    if not args.zones_only:
        _envelope_rows(chain, rows, args.repeats)
    _zone_rows(model, rows, args.zone_repeats, args.shape, old=not args.no_old)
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


def _zone_rows(model, rows: list, repeats: int, shape: int, *, old: bool = True) -> None:
    import importlib

    rec = ws.recipe(model)        # discomfort-driven: objectives (Discomfort(),)
    zenv = ws.cached_envelope(rec.chain())
    # compile (or load from the disk cache) outside the timings, as a second run would
    zones_module = importlib.import_module("vitruvian.workspace.zones")
    grid = ws.box_grid(*zenv.bounds, shape=shape)
    n_points = int(zenv.contains(grid.points()).sum())
    zones_module._problem(rec, compiled=n_points >= zones_module.COMPILE_IPOPT_POINTS)
    _reference(model)                 # warm-up: the reference workload is compiled

    def run(kind: str, workers: int | None, backoff: int | None = None):
        out = Path(tempfile.mkdtemp())
        extra: dict[str, Any] = {} if backoff is None else {"sqp_backoff": backoff}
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

    cases = [("sync", None), ("local", 1), ("local", 2), ("separate", 1), ("separate", 2)]
    # Each zone run is followed by the reference workload: its ratio to the zone run next to
    # it follows the machine's load (which swings ~2× within minutes with 8 helpers).
    times: dict[Any, list[float]] = {c: [] for c in [*cases, "old"]}
    cpu: dict[Any, list[float]] = {("sync", None): [], "old": []}
    ratio: dict[Any, list[float]] = {c: [] for c in [*cases, "old"]}
    results: dict[Any, dict] = {}
    references: list[float] = []

    def timed(case: Any, *args: Any, **kwargs: Any) -> dict:
        t, c = time.perf_counter(), time.process_time()
        files = run(*args, **kwargs)
        times[case].append(time.perf_counter() - t)
        if case in cpu:
            cpu[case].append(time.process_time() - c)
        references.append(_reference(model))
        ratio[case].append(times[case][-1] / references[-1])
        return files

    for _ in range(repeats):
        for case in cases:
            if old and case == ("sync", None):
                results["old"] = timed("old", "sync", None, backoff=0)
            results[case] = timed(case, *case)
    reference = float(np.median(references))
    med = {c: float(np.median(ts)) for c, ts in times.items() if ts}
    what = {"sync": "in process, no Dask",
            "local": "local Dask cluster (LocalCluster), {} worker process{}",
            "separate": "separate processes: dask scheduler + {} dask worker process{}, via "
                        "tcp://127.0.0.1"}
    label = f"zones {shape}×{shape}×{shape}"
    rows.append(["reference: 20 cold IPOPT posture solves, after each zone run (median)",
                 f"{reference:.2f} s (min {min(references):.2f}, max {max(references):.2f})",
                 "–", "the machine's speed during this run"])

    def note(case: Any) -> str:
        text = (f"{1e3 * med[case] / n_points:.1f} ms/point; "
                f"{float(np.median(ratio[case])):.2f}× the reference next to it")
        if case in cpu and cpu[case]:
            text += f"; CPU {float(np.median(cpu[case])):.1f} s in this process"
        return text

    if old:
        rows.append([f"{label}, in process, path before issue 19 (SQP at every point)",
                     f"{med['old']:.1f} s{_spread(times['old'])}", "", note("old")])
    for kind, workers in cases:
        n = workers or 1
        text = what[kind].format(n, "es" if n > 1 else "")
        rows.append([f"{label}, {text}",
                     f"{med[kind, workers]:.1f} s{_spread(times[kind, workers])}",
                     "≤ 10 s" if workers == 2 and shape == 20 else "", note((kind, workers))])
    with np.load(io.BytesIO(results["sync", None]["zones.npz"])) as data:
        status = data["status"]
    rows.append([f"{label}: points", "", "",
                 f"{int((status == 1).sum())} solved, {int((status == 2).sum())} infeasible, "
                 f"{int((status == 3).sum())} failed of {n_points} in the envelope "
                 f"({int((status == 0).sum())} outside it, not solved)"])
    if old:
        new_cpu, old_cpu = (float(np.median(cpu[c])) for c in (("sync", None), "old"))
        rows.append(["speed-up, in process: new / path before issue 19",
                     f"{med['old'] / med['sync', None]:.2f}× (wall), "
                     f"{old_cpu / new_cpu:.2f}× (CPU), "
                     f"{np.median(ratio['old']) / np.median(ratio['sync', None]):.2f}× "
                     f"(over the reference)", "", "same run, alternating"])
        rows.append(["files of the old path equal the new (byte for byte)", "", "",
                     "yes" if results["old"] == results["sync", None] else
                     _compare(results["old"], results)])
    for kind, name in (("local", "local cluster"), ("separate", "separate-process cluster")):
        rows.append([f"speed-up 1 → 2 workers, {name}",
                     f"{med[kind, 1] / med[kind, 2]:.2f}×", "", ""])
        rows.append([f"{name}, 2 workers, over in process",
                     f"{med['sync', None] / med[kind, 2]:.2f}×", "", ""])
    same = all(results[k] == results["sync", None] for k in cases)
    rows.append(["files identical: in process, local 1 and 2, separate 1 and 2 workers", "",
                 "", "yes" if same else "NO"])


def _compare(old_files, results) -> str:
    """How the old path's zone values differ from the new (status, largest relative)."""
    with np.load(io.BytesIO(old_files["zones.npz"])) as a, \
            np.load(io.BytesIO(results["sync", None]["zones.npz"])) as b:
        changed = int((a["status"] != b["status"]).sum())
        worst = 0.0
        for m in ws.MEASURES:
            x, y = a[f"value_{m}"], b[f"value_{m}"]
            both = np.isfinite(x) & np.isfinite(y)
            if both.any():
                worst = max(worst, float(np.max(np.abs(x[both] - y[both])
                                                / np.maximum(np.abs(x[both]), 1e-12))))
        return f"no: {changed} statuses differ, measures up to {worst:.1e} relative"


if __name__ == "__main__":
    main()
