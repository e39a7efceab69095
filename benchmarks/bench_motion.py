"""Motion-prediction benchmark: kinematic 21-DOF reach (43 steps, discomfort), the dynamic
version of the same reach, and the whole-body 10 kg box lift with the ZMP constraint.

Times are per solve after the NLP is built (and its derivatives compiled, once per machine);
targets vary, seeded. The cold kinematic reach is solved three ways in the same run: from the
nearest motion of a MotionLibrary (built once, its time reported), from the IK track of the
path (the previous default) and by IPOPT on the same NLP; ratios to IPOPT's objective per target.
Run: python benchmarks/bench_motion.py [--quick] [--kinematic (that section only)]
"""

from __future__ import annotations

import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from _machine import machine_report, markdown_table

import vitruvian as vt
from vitruvian.dynamics import PointMass
from vitruvian.motion import MotionLibrary, MotionProblem, TorqueEffort
from vitruvian.motion.taskfile import load_motion_task
from vitruvian.posture import Discomfort, Reach

ROOT = Path(__file__).resolve().parents[1]


def _time(problem, targets_list, repeats=1):
    times, statuses, iterations = [], [], []
    for targets in targets_list:
        for _ in range(repeats):
            started = time.perf_counter()
            result = problem.solve(targets=targets, allow_failure=True)
            times.append(time.perf_counter() - started)
            statuses.append(result.status.value)
            iterations.append(result.iterations)
    return np.array(times), statuses, iterations


def _solve_all(problem, targets_list, initial_guess=None):
    """Wall time, CPU time, iterations, objective, max violation and status of each solve."""
    out = []
    for targets in targets_list:
        wall, cpu = time.perf_counter(), time.process_time()
        result = problem.solve(targets=targets, initial_guess=initial_guess, allow_failure=True)
        out.append((time.perf_counter() - wall, time.process_time() - cpu, result.iterations,
                    result.objective, result.max_violation, result.status.ok))
    return out


def _row(name, runs, ratios, target):
    wall = np.array([r[0] for r in runs])
    cpu = np.array([r[1] for r in runs])
    ok = sum(1 for r in runs if r[5])
    return [name, f"{np.median(wall) * 1e3:.0f} ms", f"{np.percentile(wall, 90) * 1e3:.0f} ms",
            f"{np.median(cpu) * 1e3:.0f} ms", f"{np.median([r[2] for r in runs]):.0f}",
            f"{np.median(ratios):.4f} (max {np.max(ratios):.4f})",
            f"{ok}/{len(runs)} (worst {max(r[4] for r in runs):.3f})", target]


def kinematic_section(model, targets, base, quick):
    """The cold 21-DOF reach: the library start, the IK-track start (the old path) and IPOPT
    on the same NLP, in the same run; one row per path and one line per target."""
    started = time.perf_counter()
    kinematic = MotionProblem(model, [Reach("right_index_tip")], [Discomfort()],
                              free=["spine", "right_arm"], time_steps=43)
    build = time.perf_counter() - started
    kinematic.solve(targets=targets[0], allow_failure=True)      # warm the caches
    library = MotionLibrary.grid(kinematic, "right_index_tip", centre=base, half_width=0.08,
                                 points=2 if quick else 3)
    new = _solve_all(kinematic, targets, library)
    old = _solve_all(kinematic, targets)
    peer = [kinematic.ipopt_reference(tg) for tg in targets]
    reference = np.array([pr["objective"] for pr in peer])
    ratio_new = np.array([r[3] for r in new]) / reference
    ratio_old = np.array([r[3] for r in old]) / reference
    header = ["kinematic reach, 21 DOF, 43 steps, discomfort, cold", "median", "p90",
              "CPU median", "iterations", "objective / IPOPT's (median)", "constraints met",
              "target"]
    rows = [_row(f"library start ({len(library)} motions, built in {library.build_time:.1f} s)",
                 new, ratio_new, "≤ 20 ms, ≤ 1.01"),
            _row("IK-track start (the previous default)", old, ratio_old, "-")]
    wall = np.array([pr["wall_time"] for pr in peer])
    rows.append(["peer: IPOPT on the same NLP (exact derivatives, tol 1e-8)",
                 f"{np.median(wall) * 1e3:.0f} ms", f"{np.percentile(wall, 90) * 1e3:.0f} ms",
                 "-", f"{np.median([pr['iterations'] for pr in peer]):.0f}", "1",
                 f"{sum(pr['success'] for pr in peer)}/{len(peer)} (success)", "-"])
    table = markdown_table(header, rows)
    lines = ["| target | library: objective / IPOPT | iterations | ms | IK track: objective / "
             "IPOPT | iterations | ms | IPOPT iterations |", "|---|---|---|---|---|---|---|---|"]
    for k, (tg, a, b, pr) in enumerate(zip(targets, new, old, peer, strict=True)):
        point = ", ".join(f"{v:.3f}" for v in tg["right_index_tip"])
        lines.append(f"| {k} ({point}) | {ratio_new[k]:.4f} | {a[2]} | {a[0] * 1e3:.0f} | "
                     f"{ratio_old[k]:.4f} | {b[2]} | {b[0] * 1e3:.0f} | {pr['iterations']} |")
    centre = ", ".join(f"{v:.2f}" for v in base)
    print(f"MotionProblem build+compile {build:.1f} s; library: {len(library)} targets on a "
          f"cube ±0.08 m around ({centre}) m, built once in {library.build_time:.1f} s")
    print(table)
    print()
    speed_wall = np.median([r[0] for r in old]) / np.median([r[0] for r in new])
    speed_cpu = np.median([r[1] for r in old]) / np.median([r[1] for r in new])
    speed_ipopt = np.median(wall) / np.median([r[0] for r in new])
    print(f"In this run the library start is {speed_wall:.1f}× faster than the IK-track start "
          f"(wall; CPU {speed_cpu:.1f}×) and {speed_ipopt:.0f}× faster than IPOPT (wall).")
    print()
    print("\n".join(lines))
    print()
    return kinematic


def main() -> None:
    quick = "--quick" in sys.argv
    rng = np.random.default_rng(2006)
    model = vt.Model.from_anthropometry()
    base = np.array([0.45, -0.25, 1.20])
    targets = [{"right_index_tip": tuple(base + rng.uniform(-0.08, 0.08, 3))}
               for _ in range(3 if quick else 10)]
    kinematic = kinematic_section(model, targets, base, quick)
    if "--kinematic" in sys.argv:
        print(machine_report(("daqp", "quadprog")))
        return
    rows: list[list[object]] = []
    # Re-prediction while a target is dragged (1 cm moves), warm-started from the last motion.
    previous = kinematic.solve(targets=targets[0], allow_failure=True)
    drag = [base + 0.01 * k * np.array([0.3, 0.6, 0.74]) for k in range(1, 6 if quick else 21)]
    times, statuses, its = [], [], []
    for point in drag:
        started = time.perf_counter()
        previous = kinematic.solve(targets={"right_index_tip": tuple(point)},
                                   initial_guess=previous, allow_failure=True)
        times.append(time.perf_counter() - started)
        statuses.append(previous.status.value)
        its.append(previous.iterations)
    t = np.array(times)
    rows.append(["kinematic reach re-predicted as the target is dragged (1 cm steps, warm start)",
                 f"{np.median(t) * 1e3:.0f} ms", f"{np.percentile(t, 90) * 1e3:.0f} ms",
                 f"{np.median(its):.0f}",
                 f"{statuses.count('converged') + statuses.count('acceptable')}/{len(statuses)}",
                 "-", "-"])
    started = time.perf_counter()
    dynamic = MotionProblem(model, [Reach("right_index_tip")], [TorqueEffort(normalised=True)],
                            free=["spine", "right_arm"], time_steps=43,
                            loads=[PointMass("right_palm", 2.0)])
    build = time.perf_counter() - started
    t, st, it = _time(dynamic, targets[:3])
    rows.append(["dynamic reach, 21 DOF, 43 steps, ∫τ² (2 kg)", f"{np.median(t):.2f} s",
                 f"{np.percentile(t, 90):.2f} s", f"{np.median(it):.0f}",
                 f"{st.count('converged') + st.count('acceptable')}/{len(st)}",
                 f"{build:.1f} s", "≤ 1 s"])
    started = time.perf_counter()
    lift = load_motion_task(ROOT / "examples" / "motion" / "box_lift.yaml").problem
    build = time.perf_counter() - started
    t, st, it = _time(lift, [None])
    rows.append([f"whole-body 10 kg box lift, ZMP, {lift.time_steps} steps, "
                 f"{lift.n_free} DOF", f"{np.median(t):.1f} s", f"{np.percentile(t, 90):.1f} s",
                 f"{np.median(it):.0f}", f"{st.count('converged') + st.count('acceptable')}/"
                 f"{len(st)}", f"{build:.1f} s", "≤ 10 s"])
    print(markdown_table(["case", "median", "p90", "iterations", "constraints met", "build+compile",
                          "target"], rows))
    print()
    print(machine_report(("daqp", "quadprog")))


if __name__ == "__main__":
    main()
