"""Workspace benchmark: reach envelope of the 21-DOF chain, zones on a 20×20×20 grid with 1
and 2 local Dask workers.  Targets: envelope ≤ 5 s, zones ≤ 10 s (2-core machine)."""

from __future__ import annotations

import os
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
    for scheduler, workers in (("sync", None), ("threads", 1), ("threads", 2), ("local", 1),
                               ("local", 2)):
        out = Path(tempfile.mkdtemp())
        t = time.perf_counter()
        zv = ws.zones(rec, out, shape=20, scheduler=scheduler, workers=workers)
        times[scheduler, workers] = time.perf_counter() - t
        shutil.rmtree(out)
        what = "in process, no Dask" if scheduler == "sync" else \
            f"Dask {'processes' if scheduler == 'local' else 'threads'}, {workers} worker(s)"
        rows.append([f"zones 20×20×20, {what}", f"{times[scheduler, workers]:.1f} s",
                     "≤ 10 s", f"{int(zv.reachable.sum())} solved points"])
    for scheduler in ("threads", "local"):
        rows.append([f"speed-up 1 → 2 workers ({scheduler})",
                     f"{times[scheduler, 1] / times[scheduler, 2]:.2f}×", "", ""])
    load = os.getloadavg()
    rows.append(["load average during the run (1/5/15 min)",
                 " / ".join(f"{v:.1f}" for v in load), "", "other jobs on the 2 cores"])
    print(machine_report())
    print(markdown_table(["case", "time", "target", "note"], rows))


if __name__ == "__main__":
    main()
