"""Static optimisation (Abdel-Malek et al. 2006, Eq. 25): their worked example, an independent QP
solver, and reports of infeasible torques."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
import quadprog

from vitruvian.errors import NotConverged, ProblemError
from vitruvian.muscles import StaticOptimization, solve_static
from vitruvian.status import Status

EXAMPLE = Path(__file__).resolve().parents[2] / "examples" / "muscles" / "seed_elbow_problem.json"


def test_seed_ten_muscle_example_reproduces_published_activations():
    problem = json.loads(EXAMPLE.read_text())
    result = solve_static(problem["coefficients"], problem["torques"], problem["muscles"])
    assert result.status is Status.CONVERGED
    for muscle, published in problem["published_activations"].items():
        assert result.activation(muscle)[0] == pytest.approx(published, abs=0.005), muscle
    assert result.objective[0] == pytest.approx(0.4787, abs=1e-3)   # our re-solution of the example


def _quadprog(C, tau):
    n = C.shape[1]
    G = 2.0 * np.eye(n)
    A = np.vstack([C, np.eye(n), -np.eye(n)]).T
    b = np.concatenate([tau, np.zeros(n), -np.ones(n)])
    return quadprog.solve_qp(G, np.zeros(n), A, b, meq=C.shape[0])[0]


def test_equals_an_independent_qp_solver_over_random_feasible_problems(rng):
    for _ in range(40):
        nd, nm = rng.integers(1, 6), rng.integers(6, 30)
        C = rng.normal(0, 20, size=(nd, nm))
        a_true = rng.uniform(0, 0.6, size=nm)
        tau = C @ a_true                                   # feasible by construction
        result = StaticOptimization([f"m{i}" for i in range(nm)],
                                    [f"d{j}" for j in range(nd)]).solve(C, tau)
        np.testing.assert_allclose(result.activations[0], _quadprog(C, tau), atol=1e-6)
        np.testing.assert_allclose(C @ result.activations[0], tau, atol=1e-6)


def test_warm_started_motion_matches_frame_by_frame_cold_solves(rng):
    nm, nd, nf = 20, 4, 50
    base = rng.normal(0, 20, size=(nd, nm))
    C = np.stack([base * (1 + 0.01 * k) for k in range(nf)])
    tau = np.stack([C[k] @ rng.uniform(0, 0.5, nm) for k in range(nf)])
    so = StaticOptimization([f"m{i}" for i in range(nm)], [f"d{j}" for j in range(nd)])
    motion = so.solve(C, tau)
    for k in (0, 17, 49):
        np.testing.assert_allclose(motion.activations[k], so.solve(C[k], tau[k]).activations[0],
                                   atol=1e-7)


def test_infeasible_torques_name_the_dofs_and_frames():
    C = np.array([[10.0, 5.0, -8.0], [1.0, -1.0, 0.5]])
    tau = np.array([[5.0, 0.2], [40.0, 0.2], [5.0, 0.1], [5.0, -9.0]])   # frames 1, 3 too big
    so = StaticOptimization(["a", "b", "c"], ["elbow", "forearm"])
    with pytest.raises(NotConverged, match="frames 1, 3") as caught:
        so.solve(C, tau)
    result = caught.value.result
    assert result.status is Status.INFEASIBLE
    assert {(s.frame, s.dof) for s in result.shortfalls} >= {(1, "elbow"), (3, "forearm")}
    assert {s.frame for s in result.shortfalls} == {1, 3}
    assert "frame 1: elbow" in result.report()
    # With reserves the same problem is solved and the report names what needed them.
    reserved = StaticOptimization(["a", "b", "c"], ["elbow", "forearm"], reserves=1.0).solve(C, tau)
    assert reserved.status is Status.RESERVES
    np.testing.assert_allclose(reserved.muscle_torques + reserved.reserve_torques, tau, atol=1e-6)
    assert {s.frame for s in reserved.shortfalls} >= {1, 3}


def test_bad_shapes_are_reported_with_the_expected_shape():
    so = StaticOptimization(["a", "b"], ["elbow"])
    with pytest.raises(ProblemError, match=r"expected \(n_frames, 1, 2\)"):
        so.solve(np.ones((2, 2)), np.ones(1))
    with pytest.raises(ProblemError, match="one per muscle"):
        solve_static({"elbow": [1.0]}, {"elbow": 1.0}, ["a", "b"])


def _sto(path):
    lines = Path(path).read_text().splitlines()
    i = lines.index("endheader")
    header = lines[i + 1].split()
    data = np.array([[float(v) for v in ln.split()] for ln in lines[i + 2:] if ln.strip()])
    return header, data


def test_reproduces_opensims_arm26_tutorial_static_optimisation():
    """OpenSim's stored Arm26 tutorial result (static optimisation without muscle physiology,
    Σ a², from its IK motion and ID torques): vitruvian's moment arms of the same .osim and its
    QP give every activation of all 121 frames within 0.01 (measured: max 0.0048)."""
    import warnings

    from vitruvian.muscles import MuscleGeometry, read_osim

    data = Path(__file__).with_name("data")
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        msk = read_osim(data / "arm26.osim")
    _, ik = _sto(data / "arm26_ik.mot")
    _, torques = _sto(data / "arm26_id.sto")
    header, stored = _sto(data / "arm26_so_nonphysiological_activation.sto")
    q = np.radians(ik[:, 1:3])                          # the .mot is in degrees
    C = MuscleGeometry(msk).moment_arms(q) * msk.max_forces()
    result = StaticOptimization(msk.muscle_names, msk.coordinate_names).solve(C, torques[:, 1:3])
    reference = stored[:, [header.index(m) for m in msk.muscle_names]]
    assert np.max(np.abs(result.activations - reference)) < 0.01
