"""Benchmark: moment arms of every line at one posture (vitruvian, compiled CasADi) against
OpenSim 4.6 on Arm26 (OpenSim timed in a subprocess in the same run), and static optimisation
of 1,000 frames of the upper-extremity model.

Run: make bench   (or .venv/bin/python benchmarks/bench_muscles.py)
"""

from __future__ import annotations

import json
import subprocess
import sys
import tempfile
import warnings
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from _machine import machine_report, markdown_table, median_time

import vitruvian as vt
from vitruvian.muscles import (
    MuscleGeometry,
    StaticOptimization,
    read_osim,
    static_torques,
    upper_extremity,
)

ROOT = Path(__file__).resolve().parents[1]
ARM26 = ROOT / "tests" / "muscles" / "data" / "arm26.osim"
WORKER = ROOT / "tests" / "muscles" / "opensim_worker.py"


def main() -> None:
    rows = []
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        arm26 = read_osim(ARM26)
    geometry = MuscleGeometry(arm26, compile=True)
    q = arm26.skeleton.q_from({"r_elbow_flex": 1.0, "r_shoulder_elev": 0.3})
    med, p90 = median_time(lambda: geometry.moment_arms(q), 2000)
    rows.append(["Arm26 moment arms, 6 muscles × 2 DOFs (vitruvian, compiled)",
                 f"{med * 1e6:.1f} µs", f"{p90 * 1e6:.1f} µs"])
    opensim = None
    try:
        out = subprocess.run([sys.executable, str(WORKER), "time", str(ARM26), "2000"], check=False,
                             capture_output=True, text=True, timeout=600,
                             cwd=tempfile.gettempdir())
        opensim = json.loads([ln for ln in out.stdout.splitlines() if ln.startswith("{")][-1])
        rows.append([f"Arm26 moment arms (OpenSim {opensim['version']}, subprocess)",
                     f"{opensim['median'] * 1e6:.1f} µs", f"{opensim['p90'] * 1e6:.1f} µs"])
    except (OSError, IndexError, json.JSONDecodeError, subprocess.TimeoutExpired):
        rows.append(["Arm26 moment arms (OpenSim)", "not available", ""])

    model = vt.Model.from_anthropometry()
    msk = upper_extremity(model)
    dofs = model.group("right_arm")
    ue = MuscleGeometry(msk, coordinates=dofs, compile=True)
    med_ue, p90_ue = median_time(lambda: ue.moment_arms(model.neutral), 500)
    rows.append([f"upper extremity moment arms, {len(msk.muscles)} lines × 9 DOFs",
                 f"{med_ue * 1e6:.1f} µs", f"{p90_ue * 1e6:.1f} µs"])
    s = np.linspace(0, 1, 1000)
    Q = np.tile(model.neutral, (1000, 1))
    Q[:, model.dof_index("right_shoulder_flexion")] = 0.2 + 0.6 * s
    Q[:, model.dof_index("right_elbow_flexion")] = 1.2 + 0.6 * s
    tau = static_torques(model, Q, load_mass=5.0)[:, ue.coordinate_index]
    C = ue.moment_arms(Q) * msk.max_forces()
    so = StaticOptimization(msk.muscle_names, ue.coordinate_names)
    med_so, p90_so = median_time(lambda: so.solve(C, tau, allow_failure=True), 5)
    rows.append(["static optimisation, 1,000 frames × 38 lines × 9 DOFs", f"{med_so:.3f} s",
                 f"{p90_so:.3f} s"])
    print(markdown_table(["case", "median", "p90"], rows))
    if opensim:
        print(f"\nspeed-up on Arm26 moment arms: {opensim['median'] / med:.0f}× "
              f"(target ≥ 10×); static optimisation target ≤ 0.5 s")
    print()
    print(machine_report())


if __name__ == "__main__":
    main()
