"""Benchmark: whole-body forward kinematics, vitruvian (numpy, CasADi VM, compiled C) beside
Pinocchio on the exported URDF, one posture and a batch of 10,000.

Run: make bench   (or .venv/bin/python benchmarks/bench_kinematics.py)
"""

from __future__ import annotations

import sys
import tempfile
from pathlib import Path

import casadi
import numpy as np
import pinocchio as pin

sys.path.insert(0, str(Path(__file__).resolve().parent))
from _machine import machine_report, markdown_table, median_time

import vitruvian as vt
from vitruvian._codegen import compile_function


def main() -> None:
    model = vt.Model.from_anthropometry()
    rng = np.random.default_rng(0)
    batch = rng.uniform(model.lower, model.upper, size=(10_000, model.n_dof))
    batch[:, :3] = rng.uniform(-0.3, 0.3, size=(10_000, 3))
    q = batch[0]
    names = list(model.landmark_names)

    with tempfile.TemporaryDirectory() as tmp:
        urdf = vt.io.write_urdf(model, Path(tmp) / "v.urdf")
        pmodel = pin.buildModelFromUrdf(str(urdf))
    pdata = pmodel.createData()
    index = np.array([pmodel.idx_qs[pmodel.getJointId(d.name)] for d in model.dofs])
    q_pin_batch = np.zeros((len(batch), pmodel.nq))
    q_pin_batch[:, index] = batch

    q_sym = casadi.SX.sym("q", model.n_dof)
    kin = vt.kinematics.Kinematics(model, q_sym)
    fk = casadi.Function("vitruvian_landmarks", [q_sym],
                         [casadi.horzcat(*[kin.position(n) for n in names])])
    fk_c = compile_function(fk)
    fk_map = fk.map(len(batch), "serial")
    fk_c_map = fk_c.map(len(batch), "serial") if fk_c is not fk else None

    def pin_one(qp=q_pin_batch[0]):
        pin.forwardKinematics(pmodel, pdata, qp)
        pin.updateFramePlacements(pmodel, pdata)

    def pin_batch():
        for qp in q_pin_batch:
            pin.forwardKinematics(pmodel, pdata, qp)
            pin.updateFramePlacements(pmodel, pdata)

    rows = []
    single = {
        "vitruvian numpy": lambda: vt.kinematics.landmark_positions(model, q),
        "vitruvian CasADi VM": lambda: fk(q),
        "vitruvian CasADi compiled C": lambda: fk_c(q),
        "Pinocchio (C++, all frames)": pin_one,
    }
    batch_fns = {
        "vitruvian numpy": lambda: vt.kinematics.landmark_positions(model, batch),
        "vitruvian CasADi VM": lambda: fk_map(batch.T),
        "vitruvian CasADi compiled C": (lambda: fk_c_map(batch.T)) if fk_c_map else None,
        "Pinocchio (C++, all frames)": pin_batch,
    }
    for fn in single.values():
        fn()
    results = {}
    for name, fn in single.items():
        med, p90 = median_time(fn, 2000)
        results[name] = [med * 1e6, p90 * 1e6]
    for name, fn in batch_fns.items():
        if fn is None:
            results[name] += [float("nan")]
            continue
        med, _ = median_time(fn, 7)
        results[name] += [med / len(batch) * 1e6]
    ref_single = results["Pinocchio (C++, all frames)"][0]
    ref_batch = results["Pinocchio (C++, all frames)"][2]
    for name, (med, p90, per) in results.items():
        rows.append([name, f"{med:.1f}", f"{p90:.1f}", f"{med / ref_single:.2f}", f"{per:.2f}",
                     f"{per / ref_batch:.2f}"])
    print(f"## Whole-body forward kinematics ({model.n_dof} DOFs, {len(names)} landmarks)\n")
    print(markdown_table(["implementation", "1 posture median [µs]", "p90 [µs]",
                          "× Pinocchio", "batch 10k [µs/posture]", "× Pinocchio"], rows))
    print("\nPinocchio runs forwardKinematics + updateFramePlacements (all 300+ frames) from a "
          "Python loop; vitruvian computes every landmark. Compiled C: "
          f"{'yes' if fk_c is not fk else 'no compiler found'}.\n")
    print(machine_report(("pinocchio",)))


if __name__ == "__main__":
    main()
