"""Viewer latency: a hot-point update arriving at the server → the new posture sent out.

Times the whole server path of ``vitruvian serve`` (``IKSession.update`` → warm-started solve →
avatar bone poses, markers and layers queued to the websocket) for a seeded random walk of
the hot point, as a drag produces it. Two cases: the seed's 21-DOF chain (the cockpit task)
and the whole body with both hands on hot points and self-collision on.

Run: ``python benchmarks/bench_viewer.py`` (part of ``make bench``).
"""

from __future__ import annotations

import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from _machine import machine_report, markdown_table  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
STEPS = 200

WHOLE_BODY = {
    "name": "whole body, both hands",
    "human": {"sex": "male", "percentile": 50},
    "targets": [{"point": "right_index_tip", "position": [0.45, -0.25, 1.20]},
                {"point": "left_index_tip", "position": [0.45, 0.25, 1.20]}],
    "self_collision": True,
    "measures": {"discomfort": 1.0},
}


def drag_walk(start: np.ndarray, rng: np.random.Generator, steps: int) -> list[np.ndarray]:
    """A smooth random walk (≈ 4 mm per event, like a 60 Hz mouse drag)."""
    points, p, v = [], np.array(start, float), np.zeros(3)
    for _ in range(steps):
        v = 0.8 * v + 0.2 * rng.normal(0.0, 0.004, 3)
        p = p + v
        points.append(p.copy())
    return points


def run(task, keys: list[str], label: str, rng: np.random.Generator) -> list[str]:
    from vitruvian.viewer import ViewerApp

    app = ViewerApp(task, port=0, verbose=False)
    try:
        t0 = time.perf_counter()
        app.session.wait_compiled(1200)
        compile_time = time.perf_counter() - t0
        app.wait_idle()
        walks = {k: drag_walk(np.asarray(app.session.targets[k]), rng, STEPS) for k in keys}
        latencies, solves, statuses = [], [], []
        for i in range(STEPS):
            for k in keys:          # both hands move: one update event for each
                app.session.update({k: walks[k][i]})
                app.session.wait_idle()
                frame = app.session.last
                latencies.append(frame.latency)
                solves.append(frame.solve_time)
                statuses.append(frame.ok)
        lat = np.array(latencies) * 1000
        sol = np.array(solves) * 1000
        n_free = len(app.task.problem.free_indices)
        return [label, str(n_free), f"{np.median(lat):.1f}", f"{np.percentile(lat, 90):.1f}",
                f"{np.median(sol):.1f}", f"{100 * np.mean(statuses):.0f} %",
                f"{compile_time:.0f}"]
    finally:
        app.close()


def main() -> None:
    rng = np.random.default_rng(5)
    rows = [run(ROOT / "examples/tasks/seated_dashboard_reach.yaml", ["right_index_tip"],
                "cockpit reach, 21-DOF chain", rng),
            run(WHOLE_BODY, ["right_index_tip", "left_index_tip"],
                "whole body, both hands, self-collision", rng)]
    print(f"Viewer latency, hot-point update → posture sent ({STEPS} drag events per hot "
          f"point), {time.strftime('%Y-%m-%d')}\n")
    print(markdown_table(["case", "free DOFs", "median [ms]", "p90 [ms]",
                          "solve median [ms]", "converged", "first compile [s]"], rows))
    print()
    print(machine_report(("viser",)))


if __name__ == "__main__":
    main()
