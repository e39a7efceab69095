"""Workspace benchmark: the reach envelope of the 21-DOF chain (and its agreement with the
Jacobian-rank boundary), zone differentiation on a 20×20×20 grid in process and with 1 and 2
local Dask worker processes.  Targets (issue 7): envelope ≤ 5 s, zones ≤ 10 s (2-core machine).

Run: make bench   (or .venv/bin/python benchmarks/bench_workspace.py [--repeats N]
                   [--zone-repeats N])
"""

from __future__ import annotations

import argparse
import os
import shutil
import sys
import tempfile
import time
from pathlib import Path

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
    args = parser.parse_args()
    model = vt.Model.from_anthropometry(sex="male", percentile=50)
    chain = ws.chain_from_spec(model, "spine,right_arm")
    rows = []
    t_env, times, env = _timed(lambda: ws.reach_envelope(chain), args.repeats)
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
    rec = ws.recipe(model)
    zenv = ws.cached_envelope(rec.chain())
    times, results = {}, {}
    for scheduler, workers in (("sync", None), ("local", 1), ("local", 2)):
        def run(scheduler=scheduler, workers=workers):
            out = Path(tempfile.mkdtemp())
            try:
                ws.zones(rec, out, shape=20, scheduler=scheduler, workers=workers,
                         envelope=zenv)
                return {p.name: p.read_bytes() for p in (out / "zones.npz",
                                                         out / "zones.csv")}
            finally:
                shutil.rmtree(out)

        med, ts, files = _timed(run, args.zone_repeats)
        times[scheduler, workers] = med
        results[scheduler, workers] = files
        what = "in process, no Dask" if scheduler == "sync" else \
            f"local Dask cluster, {workers} worker process{'es' if workers > 1 else ''}"
        rows.append([f"zones 20×20×20, {what}", f"{med:.1f} s{_spread(ts)}", "≤ 10 s", ""])
    import io

    with np.load(io.BytesIO(results["sync", None]["zones.npz"])) as data:
        status = data["status"]
    rows[-3][3] = (f"{int((status == 1).sum())} solved, {int((status == 2).sum())} "
                   f"infeasible of {int((status > 0).sum())} points in the envelope")
    same = all(results[k] == results["sync", None] for k in results)
    rows.append(["speed-up 1 → 2 workers",
                 f"{times['local', 1] / times['local', 2]:.2f}×", "",
                 "files identical for in process, 1 and 2 workers: " + ("yes" if same else "NO")])
    load = os.getloadavg()
    rows.append(["load average after the run (1/5/15 min)",
                 " / ".join(f"{v:.1f}" for v in load), "", "other jobs share the 2 cores"])
    print(machine_report(("dask",)))
    print()
    print(markdown_table(["case", "time (median)", "target", "note"], rows))


if __name__ == "__main__":
    main()
