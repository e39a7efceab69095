"""The one SQP loop (vitruvian._sqp) shared by posture and motion: a closed form, and its
quadprog fallback (used when DAQP is missing) against the DAQP path on real problems."""

from __future__ import annotations

import casadi
import numpy as np
import pytest

from vitruvian._qp import WarmStartedQP
from vitruvian.motion import MotionProblem
from vitruvian.posture import JointDisplacement, PostureProblem, Reach, SolverOptions
from vitruvian.posture.sqp import DenseSQP

A = np.array([0.9, -0.3, 0.4])


def _sphere_projection() -> tuple[DenseSQP, np.ndarray]:
    """min |x − a|² subject to |x|² = 1 and x₃ ≤ 0.2: the solution is the point of the
    unit circle at height 0.2 closest to a, (r·a_xy/|a_xy|, 0.2) with r = √(1 − 0.2²)."""
    x = casadi.SX.sym("x", 3)
    p = casadi.SX.sym("p", 3)
    nlp = {"x": x, "p": p, "f": casadi.sumsqr(x - p),
           "g": casadi.vertcat(casadi.sumsqr(x), x[2])}
    solver = DenseSQP(nlp, np.array([1.0, -np.inf]), np.array([1.0, 0.2]), compile=False,
                      name="vt_test_sqp")
    r = np.sqrt(1 - 0.2 ** 2)
    expected = np.concatenate([r * A[:2] / np.linalg.norm(A[:2]), [0.2]])
    return solver, expected


@pytest.mark.parametrize("use_quadprog", [False, True], ids=["daqp", "quadprog"])
def test_closed_form_projection(use_quadprog: bool) -> None:
    solver, expected = _sphere_projection()
    outcome = solver.solve(np.array([0.5, 0.5, -0.5]), A, -2 * np.ones(3), 2 * np.ones(3),
                           max_iterations=40, use_quadprog=use_quadprog)
    assert outcome.converged, outcome.message
    np.testing.assert_allclose(outcome.x, expected, atol=1e-7)
    # Multipliers (L = f − λᵀg): ∇f = λ₁ ∇|x|² + λ₂ e₃ at the solution.
    grad_f = 2 * (outcome.x - A)
    lam = outcome.lam_g
    np.testing.assert_allclose(grad_f, lam[0] * 2 * outcome.x + lam[1] * np.eye(3)[2],
                               atol=1e-6)
    assert lam[1] <= 1e-9        # an active upper bound: non-positive in this sign


def _without_daqp(monkeypatch: pytest.MonkeyPatch) -> list[int]:
    """Make the solvers believe DAQP is missing; count the quadprog calls."""
    import vitruvian._sqp as shared

    monkeypatch.setattr(WarmStartedQP, "available", False)
    calls = [0]
    original = shared.quadprog.solve_qp

    def counted(*args, **kwargs):
        calls[0] += 1
        return original(*args, **kwargs)

    monkeypatch.setattr(shared.quadprog, "solve_qp", counted)
    return calls


def test_posture_fallback_equals_daqp(full_body, monkeypatch: pytest.MonkeyPatch) -> None:
    """Advanced IK (warm SQP solves along a short drag) gives the same postures with the
    quadprog fallback as with DAQP."""
    targets = [(0.45, -0.25, 1.20), (0.47, -0.22, 1.22), (0.50, -0.20, 1.25)]

    def drag() -> list[np.ndarray]:
        problem = PostureProblem(full_body, [Reach("right_index_tip")],
                                 free=["spine", "right_arm"])
        out = [problem.solve(targets={"right_index_tip": targets[0]}).q]
        for target in targets[1:]:
            result = problem.solve(targets={"right_index_tip": target},
                                   options=SolverOptions(solver="sqp"))
            assert result.status.ok and result.solver == "sqp", result.message
            out.append(result.q)
        return out

    with_daqp = drag()
    calls = _without_daqp(monkeypatch)
    with_quadprog = drag()
    assert calls[0] > 0
    for a, b in zip(with_daqp, with_quadprog, strict=True):
        np.testing.assert_allclose(a, b, atol=1e-6)


def test_motion_fallback_equals_daqp(full_body, monkeypatch: pytest.MonkeyPatch) -> None:
    """A kinematic motion reaches the same optimum with the quadprog fallback."""
    def solve() -> float:
        problem = MotionProblem(full_body, [Reach("right_index_tip")], [JointDisplacement()],
                                free=["right_arm"], time_steps=9)
        result = problem.solve(targets={"right_index_tip": (0.45, -0.25, 1.20)})
        assert result.status.ok, result.message
        return float(result.objective)

    with_daqp = solve()
    calls = _without_daqp(monkeypatch)
    with_quadprog = solve()
    assert calls[0] > 0
    assert with_quadprog == pytest.approx(with_daqp, rel=2e-3)


def test_compiled_solver_option_gives_the_python_sqp_postures(full_body) -> None:
    """``SolverOptions(solver="compiled")`` runs the warm solves in the generated-C SQP
    (vitruvian.solvers) and lands on the same postures as the Python SQP."""
    from vitruvian import solvers
    from vitruvian.posture import Discomfort

    if not solvers.available():
        pytest.skip("needs a C compiler and CasADi's DAQP")
    targets = [(0.35, -0.35, 1.15), (0.37, -0.33, 1.16), (0.39, -0.30, 1.17)]

    def drag(solver: str) -> list:
        problem = PostureProblem(full_body, [Reach("right_index_tip")], [Discomfort()],
                                 free=["right_arm"])
        out = [problem.solve(targets={"right_index_tip": targets[0]})]
        for target in targets[1:]:
            out.append(problem.solve(targets={"right_index_tip": target},
                                     options=SolverOptions(solver=solver)))
        return out

    python, compiled = drag("auto"), drag("compiled")
    for a, b in zip(python[1:], compiled[1:], strict=True):
        assert a.solver == "sqp" and b.solver == "compiled SQP", (a.solver, b.solver)
        assert b.status.ok and b.target_errors["right_index_tip"] < 1e-7
        np.testing.assert_allclose(a.q, b.q, atol=1e-5)
