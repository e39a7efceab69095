"""Study benchmark: a family of ≥ 50 manikins through 3 seated tasks, on 1 and 2 local Dask
workers; the result files of both runs must be identical, and the shares are printed.

The study is examples/studies/car_study.yaml when the car exists, else
examples/studies/dashboard_study.yaml (the same questions on primitives).

Run: make bench   (or .venv/bin/python benchmarks/bench_study.py [--study FILE]
                   [--workers 2,1] [--manikins N] [--keep DIR])
"""

from __future__ import annotations

import argparse
import os
import shutil
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))

from _machine import machine_report, markdown_table

from vitruvian.study import load_study, run_study, shares_table

ROOT = Path(__file__).resolve().parents[1]


def _default_study() -> Path:
    car = ROOT / "examples" / "studies" / "car_study.yaml"
    return car if car.exists() else ROOT / "examples" / "studies" / "dashboard_study.yaml"


def _files(folder: Path) -> dict[str, bytes]:
    return {str(p.relative_to(folder)): p.read_bytes() for p in sorted(folder.rglob("*"))
            if p.is_file()}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--study", type=Path, default=None, help="study file")
    parser.add_argument("--workers", default="2,1",
                        help="worker counts, run in this order (default 2,1: the full study "
                             "first)")
    parser.add_argument("--manikins", type=int, default=None,
                        help="run only the first N manikins of the family (a quick check)")
    parser.add_argument("--keep", type=Path, default=None,
                        help="keep the outputs below this folder (default: a temporary one)")
    args = parser.parse_args()
    path = args.study or _default_study()
    study = load_study(path)
    if args.manikins is not None:
        from dataclasses import replace

        from vitruvian.study.family import Family

        family = list(study.family)
        # an even spread over the family (it lists percentiles, then boundary, then sampled)
        picks = sorted({round(k * (len(family) - 1) / max(args.manikins - 1, 1))
                        for k in range(args.manikins)})
        study = replace(study, family=Family(tuple(family[i] for i in picks)))
    counts = [int(w) for w in args.workers.split(",")]
    base = args.keep or Path(tempfile.mkdtemp(prefix="bench_study_"))
    outputs, runs, walls = {}, {}, {}
    for workers in counts:
        out = base / f"workers_{workers}"
        started = time.perf_counter()
        runs[workers] = run_study(study, out, overwrite=True, scheduler="local",
                                  workers=workers, progress=False)
        walls[workers] = time.perf_counter() - started
        outputs[workers] = _files(out)
        print(f"{workers} worker(s): {walls[workers]:.1f} s", flush=True)
    jobs = len(study.family) * len(study.tasks)
    slowest = walls[min(counts)]
    rows = [[w, len(study.family), len(study.tasks), jobs, f"{walls[w]:.1f}",
             f"{walls[w] / jobs:.2f}", f"{slowest / walls[w]:.2f}×"] for w in counts]
    identical = all(outputs[w] == outputs[counts[0]] for w in counts)
    load = os.getloadavg()
    print(f"study: {path.relative_to(ROOT) if path.is_relative_to(ROOT) else path}")
    print(machine_report(("dask", "distributed", "pydantic")))
    print(f"- load average after the runs (1/5/15 min): "
          f"{' / '.join(f'{v:.1f}' for v in load)} (other jobs share the cores)")
    print()
    print(markdown_table(["workers", "manikins", "tasks", "jobs", "wall time (s)",
                          "s per job", "speed-up vs fewest workers"], rows))
    print()
    print(f"result files identical across worker counts: {identical}")
    print()
    print(shares_table(runs[counts[-1]].summary))
    if args.keep is None:
        shutil.rmtree(base, ignore_errors=True)
    if not identical:
        sys.exit(1)


if __name__ == "__main__":
    main()
