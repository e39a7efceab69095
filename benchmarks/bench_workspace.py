"""Workspace benchmark: reach envelope of the 21-DOF chain, zones on a 20×20×20 grid with 1
and 2 local Dask workers.  Targets: envelope ≤ 5 s, zones ≤ 10 s (2-core machine)."""

from __future__ import annotations

import shutil
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))

import vitruvian as vt  # noqa: E402
from vitruvian import workspace as ws  # noqa: E402
from _machine import machine_report, markdown_table  # noqa: E402


def main() -> None:
    model = vt.Model.from_anthropometry(sex="male", percentile=50)
    chain = ws.chain_from_spec(model, "spine,right_arm")
    rows = []
    t = time.perf_counter()
    env = ws.reach_envelope(chain)
    t_env = time.perf_counter() - t
    rows.append(["reach envelope, 21-DOF chain (sampled)", f"{t_env:.2f} s", "≤ 5 s",
                 f"{env.volume:.2f} m³"])
    t = time.perf_counter()
    ws.ray_boundary(chain, directions=100)
    rows.append(["Jacobian-rank boundary, 100 rays", f"{time.perf_counter() - t:.2f} s", "–",
                 ""])
    rec = ws.recipe(model)
    ws.cached_envelope(rec.chain())
    times = {}
    for workers in (1, 2):
        out = Path(tempfile.mkdtemp())
        t = time.perf_counter()
        zv = ws.zones(rec, out, shape=20, scheduler="local", workers=workers)
        times[workers] = time.perf_counter() - t
        shutil.rmtree(out)
        rows.append([f"zones 20×20×20, {workers} worker(s)", f"{times[workers]:.1f} s",
                     "≤ 10 s", f"{int(zv.reachable.sum())} solved points"])
    rows.append(["speed-up 1 → 2 workers", f"{times[1] / times[2]:.2f}×", "", ""])
    print(machine_report())
    print(markdown_table(["case", "time", "target", "note"], rows))


if __name__ == "__main__":
    main()
