"""The compiled SQP on problems with many inequality rows: screened QP rows, DOFs separated in
closed form, the evaluation split into several C functions, against IPOPT.

The posture case (spine and both arms, two reaches, 148 self-collision pairs, several in
contact at the optimum) is the whole-body problem of the benchmark made small: its generated
C is split into functions and compiled at -O1 once per machine (well under a minute) into the
user's cache, then loaded.
"""

from __future__ import annotations

import casadi
import numpy as np
import pytest

import vitruvian as vt
from vitruvian import posture as P
from vitruvian.solvers import CompiledSQP, SQPOptions, available

pytestmark = pytest.mark.skipif(not available(), reason="needs a C compiler and CasADi's DAQP")

RIGHT, LEFT = "right_index_tip", "left_index_tip"


def _ipopt(nlp, x0, p, lbx, ubx, lbg, ubg):
    solver = casadi.nlpsol("oracle", "ipopt", nlp, {
        "print_time": False, "ipopt.print_level": 0, "ipopt.sb": "yes", "ipopt.tol": 1e-12,
        "ipopt.bound_relax_factor": 0.0})     # IPOPT's default relaxes bounds by 1e-8
    out = solver(x0=x0, p=p, lbx=lbx, ubx=ubx, lbg=lbg, ubg=ubg)
    assert solver.stats()["success"]
    return {k: out[k].full().ravel() for k in ("x", "f", "g", "lam_g", "lam_x")}


@pytest.fixture(scope="module")
def separable():
    """min Σ w_i (x_i − c_i)² over x ∈ [−1, 1]³⁰ with one nonlinear equality on x₀..x₂ and
    30 sparse inequalities x_i + x_{i+1} ≥ −0.3 (c the parameters): a diagonal Hessian but
    for three DOFs, so most DOFs separate; rows far from the start that the step crosses."""
    n = 30
    x, c = casadi.SX.sym("x", n), casadi.SX.sym("c", n)
    w = np.linspace(1.0, 3.0, n)
    rows = [x[i] + x[(i + 1) % n] for i in range(n)]
    nlp = {"x": x, "p": c, "f": casadi.sum1(w * (x - c) ** 2),
           "g": casadi.vertcat(casadi.sumsqr(x[0:3]) - 0.5, *rows)}
    lbg = np.r_[0.0, np.full(n, -0.3)]
    ubg = np.r_[0.0, np.full(n, np.inf)]
    solver = CompiledSQP(nlp, -1.0, 1.0, lbg, ubg, name="vt_test_separable")
    return nlp, solver, lbg, ubg


def test_separable_problem_matches_ipopt_with_screened_rows(separable, rng):
    nlp, solver, lbg, ubg = separable
    assert solver.hessian == "equality"      # 30 inequality rows: their curvature left out
    n = 30
    for _ in range(5):
        c = rng.uniform(-1.6, 1.6, n)        # some beyond the bounds, some rows crossed
        c[5:9] = -0.9                         # rows 5..8 active at the optimum
        x0 = np.full(n, 0.2)                  # every inequality row far from its bound
        reference = _ipopt(nlp, x0, c, -1.0, 1.0, lbg, ubg)
        out = solver(x0, c)
        assert out.converged, out.message
        np.testing.assert_allclose(out.x, reference["x"], atol=1e-7)
        np.testing.assert_allclose(out.f, reference["f"][0], rtol=1e-9, atol=1e-12)
        np.testing.assert_allclose(out.lam_g, reference["lam_g"], atol=1e-5)
        np.testing.assert_allclose(out.lam_x, reference["lam_x"], atol=1e-5)
        assert np.any(np.abs(reference["lam_g"][1:]) > 1e-3)      # rows in contact
        assert np.any(np.abs(reference["lam_x"]) > 1e-3)          # bounds in contact


def test_screening_changes_the_work_not_the_answer(separable, rng):
    nlp, screened, lbg, ubg = separable
    # same library (the radius is a run-time setting), every row in every QP
    full = CompiledSQP(nlp, -1.0, 1.0, lbg, ubg, SQPOptions(screen_radius=0.0),
                       name="vt_test_separable")
    assert full.library == screened.library
    c = rng.uniform(-1.6, 1.6, 30)
    a, b = screened(np.zeros(30), c), full(np.zeros(30), c)
    assert a.converged and b.converged
    np.testing.assert_allclose(a.x, b.x, atol=1e-9)
    np.testing.assert_allclose(a.lam_g, b.lam_g, atol=1e-7)


def test_negative_screen_radius_is_refused():
    with pytest.raises(vt.errors.ProblemError, match="screen_radius"):
        SQPOptions(screen_radius=-1.0)


@pytest.fixture(scope="module")
def arms_and_trunk():
    model = vt.Model.from_anthropometry()
    problem = P.PostureProblem(model, [P.Reach(RIGHT), P.Reach(LEFT)], [P.Discomfort()],
                               free=["spine", "right_arm", "left_arm"], self_collision=True)
    solver = CompiledSQP(problem._nlp, problem._lbx, problem._ubx, problem._lbg, problem._ubg)
    return problem, solver


def test_arms_and_trunk_in_self_contact_reach_ipopts_optimum(arms_and_trunk):
    """Hands close together in front of the chest: forearm and hand spheres in contact."""
    problem, solver = arms_and_trunk
    assert solver.split and solver.hessian == "equality"
    args = (problem._lbx, problem._ubx, problem._lbg, problem._ubg)
    before = problem.parameters({RIGHT: (0.27, 0.08, 1.12), LEFT: (0.27, -0.08, 1.12)})
    after = problem.parameters({RIGHT: (0.25, 0.10, 1.10), LEFT: (0.25, -0.10, 1.10)})
    start = _ipopt(problem._nlp, problem.q_initial[problem.free_indices], before, *args)
    reference = _ipopt(problem._nlp, start["x"], after, *args)
    in_contact = np.flatnonzero(np.abs(reference["lam_g"][6:]) > 1e-3)
    assert in_contact.size >= 2                                   # the case is the hard one
    out = solver(start["x"], after, start["lam_g"], start["lam_x"])
    assert out.converged, out.message
    assert out.violation <= 1e-9
    np.testing.assert_allclose(out.f, reference["f"][0], rtol=1e-7)
    np.testing.assert_allclose(out.x, reference["x"], atol=1e-5)
    active = np.flatnonzero(np.abs(out.lam_g[6:]) > 1e-3)
    np.testing.assert_array_equal(active, in_contact)
    errors = problem._target_errors(out.x, after)
    assert max(errors.values()) < 1e-8
