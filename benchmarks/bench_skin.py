"""Benchmark of the skin (issue 4): generation with weights, re-posing (LBS, DQS), rendering.

Budgets: skin generation with weights ≤ 10 s; re-posing the full mesh by LBS ≤ 5 ms; one
1280×720 render ≤ 2 s. Run: python benchmarks/bench_skin.py
"""

from __future__ import annotations

import os
import statistics
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from _machine import machine_report, markdown_table

import vitruvian as vt
from vitruvian.skin import build_skin, render_posture

ROOT = Path(__file__).resolve().parents[1]


CPU: list[float] = []


def timed(fn, repeat: int) -> list[float]:
    """Wall times [s]; the process CPU times go to ``CPU`` (the machine may be shared)."""
    out = []
    CPU.clear()
    for _ in range(repeat):
        start, cpu = time.perf_counter(), time.process_time()
        fn()
        out.append(time.perf_counter() - start)
        CPU.append(time.process_time() - cpu)
    return out


def row(name: str, times: list[float], unit: str, scale: float, budget: str) -> list[object]:
    med = statistics.median(times) * scale
    p90 = float(np.percentile(times, 90)) * scale
    cpu = statistics.median(CPU) * scale
    return [name, f"{med:.3g} {unit}", f"{p90:.3g} {unit}", f"{cpu:.3g} {unit}", budget,
            len(times)]


def main() -> None:
    rows = []
    for sex, pct in (("female", 5), ("male", 50), ("male", 95)):
        model = vt.Model.from_anthropometry(sex=sex, percentile=pct)
        times = timed(lambda m=model: build_skin(m), 3)
        rows.append(row(f"skin generation + weights ({sex} P{pct})", times, "s", 1, "≤ 10 s"))
    model = vt.Model.from_anthropometry()
    skin = build_skin(model)
    rng = np.random.default_rng(20061)
    Q = skin.q_bind + rng.uniform(-0.5, 0.5, size=(50, model.n_dof)) * 0.5
    Q[:, :3] = 0
    poses = [skin.segment_poses(model, q) for q in Q]
    inv = skin.bind_inverse
    from vitruvian.skin import deform

    k = iter(range(10**9))
    rows.append(row(f"re-pose LBS ({skin.n_vertices} vertices, transforms given)",
                    timed(lambda: deform.lbs(skin.vertices, skin.joints, skin.weights,
                                             poses[next(k) % 50] @ inv), 50), "ms", 1e3, "≤ 5 ms"))
    rows.append(row("re-pose DQS (transforms given)",
                    timed(lambda: deform.dqs(skin.vertices, skin.joints, skin.weights,
                                             poses[next(k) % 50] @ inv), 50), "ms", 1e3, "–"))
    rows.append(row("re-pose LBS incl. forward kinematics",
                    timed(lambda: skin.pose(model, Q[next(k) % 50]), 50), "ms", 1e3, "–"))
    state = vt.io.read_posture(model, ROOT / "examples" / "postures" / "cockpit.json")
    for style in ("solid", "wireframe", "textured"):
        rows.append(row(f"render 1280×720 iso, {style} (DQS + crease relax)",
                        timed(lambda s=style: render_posture(model, state, skin=skin, style=s),
                              5), "s", 1, "≤ 2 s"))
    rows.append(row("render 1280×720 iso, solid, no relax",
                    timed(lambda: render_posture(model, state, skin=skin, relax=False), 5), "s",
                    1, "≤ 2 s"))
    print(markdown_table(["case", "median (wall)", "p90 (wall)", "median (CPU)", "budget",
                          "runs"], rows))
    print()
    print(f"mesh: {skin.n_vertices} vertices, {skin.n_faces} triangles")
    print(f"- load average during the run: {os.getloadavg()[0]:.1f} (cores: {os.cpu_count()})")
    print(machine_report(("skimage", "fast_simplification", "trimesh")))


if __name__ == "__main__":
    main()
