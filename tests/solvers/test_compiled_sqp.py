"""The compiled SQP against closed forms, a published test problem and IPOPT.

Every solver here is compiled once per test session into a private cache folder (small
problems: a few seconds of compiling in all).
"""

from __future__ import annotations

import json
import math
import os
import subprocess
import sys
import textwrap
from pathlib import Path

import casadi
import numpy as np
import pytest

from vitruvian import kinematics
from vitruvian.errors import ProblemError
from vitruvian.solvers import CompiledSQP, SQPOptions, available

pytestmark = pytest.mark.skipif(not available(), reason="needs a C compiler and CasADi's DAQP")


@pytest.fixture(scope="session", autouse=True)
def private_cache(tmp_path_factory):
    """Compile into a fresh folder: the tests build what they check."""
    folder = tmp_path_factory.mktemp("codegen_cache")
    with pytest.MonkeyPatch.context() as patch:
        patch.setenv("XDG_CACHE_HOME", str(folder))
        yield folder


def _ipopt(nlp, x0, p, lbx, ubx, lbg, ubg):
    solver = casadi.nlpsol("oracle", "ipopt", nlp, {
        "print_time": False, "ipopt.print_level": 0, "ipopt.sb": "yes", "ipopt.tol": 1e-12})
    out = solver(x0=x0, p=p, lbx=lbx, ubx=ubx, lbg=lbg, ubg=ubg)
    assert solver.stats()["success"]
    return out["x"].full().ravel(), float(out["f"])


@pytest.fixture(scope="session")
def projection():
    """min |x − c|² subject to a·x = b (c, a, b parameters), −2 ≤ x ≤ 2."""
    x, p = casadi.SX.sym("x", 4), casadi.SX.sym("p", 9)
    c, a, b = p[0:4], p[4:8], p[8]
    nlp = {"x": x, "p": p, "f": casadi.sumsqr(x - c), "g": casadi.dot(a, x) - b}
    return nlp, CompiledSQP(nlp, -2.0, 2.0, [0.0], [0.0], name="vt_test_projection")


def test_projection_onto_a_hyperplane_is_the_closed_form(projection, rng):
    _, solver = projection
    for _ in range(5):
        c, a, b = rng.uniform(-0.5, 0.5, 4), rng.uniform(0.5, 1.5, 4), rng.uniform(-0.5, 0.5)
        out = solver(rng.uniform(-1, 1, 4), np.concatenate([c, a, [b]]))
        expected = c - a * (a @ c - b) / (a @ a)
        assert out.converged, out.message
        np.testing.assert_allclose(out.x, expected, atol=1e-10)
        # CasADi's sign: 2(x − c) + a λ = 0
        np.testing.assert_allclose(out.lam_g, [2 * (a @ c - b) / (a @ a)], atol=1e-9)
        np.testing.assert_allclose(out.lam_x, 0.0, atol=1e-12)
        assert out.f == pytest.approx(float(np.sum((expected - c) ** 2)), abs=1e-12)
        assert out.iterations <= 3          # a QP: one step, then the convergence test


def test_active_bounds_give_the_clipped_point_and_their_multipliers(projection):
    _, solver = projection
    c = np.array([3.0, -3.0, 0.5, 0.0])
    a = np.array([0.0, 0.0, 0.0, 1.0])          # x4 = 0, the others only bounded
    out = solver(np.zeros(4), np.concatenate([c, a, [0.0]]))
    assert out.converged
    np.testing.assert_allclose(out.x, [2.0, -2.0, 0.5, 0.0], atol=1e-12)
    # ∇f + λ_x = 0: positive at an active upper bound, negative at a lower one
    np.testing.assert_allclose(out.lam_x, [2.0, -2.0, 0.0, 0.0], atol=1e-9)


def test_inconsistent_constraints_are_reported_not_converged(projection):
    _, solver = projection
    # a·x = 10 cannot be met inside −2 ≤ x ≤ 2 with a = (1, 1, 1, 1): at most 8
    out = solver(np.zeros(4), np.concatenate([np.zeros(4), np.ones(4), [10.0]]))
    assert not out.converged
    assert out.message in ("QP subproblem infeasible", "line search failed")
    solver.reset()


@pytest.fixture(scope="session")
def hs071():
    """Hock & Schittkowski (1981), problem 71."""
    x = casadi.SX.sym("x", 4)
    nlp = {"x": x, "p": casadi.SX.sym("p", 0),
           "f": x[0] * x[3] * (x[0] + x[1] + x[2]) + x[2],
           "g": casadi.vertcat(x[0] * x[1] * x[2] * x[3], casadi.sumsqr(x))}
    bounds = ([1.0] * 4, [5.0] * 4, [25.0, 40.0], [np.inf, 40.0])
    return nlp, bounds, CompiledSQP(nlp, *bounds, name="vt_test_hs071")


def test_hock_schittkowski_71_reaches_the_published_optimum(hs071):
    nlp, bounds, solver = hs071
    out = solver(np.array([1.0, 5.0, 5.0, 1.0]))
    assert out.converged, out.message
    # published: x* = (1, 4.7429994, 3.8211503, 1.3794082), f* = 17.0140173
    np.testing.assert_allclose(out.x, [1.0, 4.7429994, 3.8211503, 1.3794082], atol=1e-6)
    assert out.f == pytest.approx(17.0140173, abs=1e-6)
    x_ipopt, f_ipopt = _ipopt(nlp, [1.0, 5.0, 5.0, 1.0], [], *bounds)
    np.testing.assert_allclose(out.x, x_ipopt, atol=1e-7)
    # IPOPT's interior point meets the constraints to ~1e-8 only, which buys it ~1e-8 of f
    assert out.f == pytest.approx(f_ipopt, rel=1e-7)
    assert out.violation <= 1e-9
    # KKT at the solution, from the problem's own derivatives (not the solver's report)
    x = nlp["x"]
    grad = casadi.Function("grad", [x], [casadi.gradient(nlp["f"], x),
                                         casadi.jacobian(nlp["g"], x)])
    gf, J = (np.array(v) for v in grad(out.x))
    residual = gf.ravel() + J.T @ out.lam_g + out.lam_x
    assert np.max(np.abs(residual)) < 1e-7
    assert out.lam_g[0] < 0 and out.lam_x[0] < 0      # both lower sides active


def test_planar_arm_reach_is_the_closed_form_inverse_kinematics(planar_arm, rng):
    """Two equations, two unknowns and the elbow kept positive: the SQP must land on the
    analytic inverse kinematics (whatever the objective)."""
    L1, L2 = 0.4, 0.3
    q, target = casadi.SX.sym("q", 2), casadi.SX.sym("target", 2)
    tip = kinematics.position(planar_arm, q, "tip")
    nlp = {"x": q, "p": target, "f": casadi.sumsqr(q - casadi.DM([0.3, 1.0])),
           "g": tip[:2] - target}
    solver = CompiledSQP(nlp, [-math.pi, 1e-3], [math.pi, math.pi], 0.0, 0.0,
                         name="vt_test_planar")
    x = np.array([0.3, 1.0])
    for _ in range(5):
        r = rng.uniform(0.2, 0.65)
        angle = rng.uniform(-1.0, 1.0)
        point = r * np.array([math.cos(angle), math.sin(angle)])
        q2 = math.acos((r * r - L1 * L1 - L2 * L2) / (2 * L1 * L2))
        q1 = math.atan2(point[1], point[0]) - math.atan2(L2 * math.sin(q2),
                                                         L1 + L2 * math.cos(q2))
        out = solver(x, point)
        assert out.converged, out.message
        np.testing.assert_allclose(out.x, [q1, q2], atol=1e-9)
        x = out.x


def test_bad_bounds_name_the_element():
    x = casadi.SX.sym("x", 2)
    nlp = {"x": x, "p": casadi.SX.sym("p", 0), "f": casadi.sumsqr(x), "g": x[0]}
    with pytest.raises(ProblemError, match=r"x\[1\]: lower 2.0 is not below upper 1.0"):
        CompiledSQP(nlp, [0.0, 2.0], [1.0, 1.0], 0.0, 0.0, name="vt_test_bad")
    with pytest.raises(ProblemError, match="bounds of g have 2 elements; expected 1"):
        CompiledSQP(nlp, 0.0, 1.0, [0.0, 0.0], [0.0, 0.0], name="vt_test_bad")
    with pytest.raises(ProblemError, match="max_iterations"):
        SQPOptions(max_iterations=0)


def test_two_processes_compiling_at_once_share_one_library(tmp_path):
    """The cache under concurrent processes: both get a working library, no leftovers."""
    script = textwrap.dedent("""
        import json, sys
        import casadi, numpy as np
        from vitruvian.solvers import CompiledSQP
        x, p = casadi.SX.sym("x", 3), casadi.SX.sym("p", 1)
        nlp = {"x": x, "p": p, "f": casadi.sumsqr(x) + casadi.sin(x[0]),
               "g": casadi.sum1(x) - p}
        solver = CompiledSQP(nlp, -5.0, 5.0, 0.0, 0.0, name="vt_test_processes")
        out = solver(np.zeros(3), [1.0])
        print(json.dumps({"library": str(solver.library), "x": out.x.tolist(),
                          "converged": out.converged}))
    """)
    env = {**os.environ, "XDG_CACHE_HOME": str(tmp_path)}
    runs = [subprocess.Popen([sys.executable, "-c", script], env=env, stdout=subprocess.PIPE,
                             stderr=subprocess.PIPE, text=True) for _ in range(2)]
    results = []
    for run in runs:
        stdout, stderr = run.communicate(timeout=300)
        assert run.returncode == 0, stderr
        results.append(json.loads(stdout.strip().splitlines()[-1]))
    assert results[0]["library"] == results[1]["library"]
    assert all(r["converged"] for r in results)
    np.testing.assert_allclose(results[0]["x"], results[1]["x"], atol=0)
    folder = Path(results[0]["library"]).parent
    assert not list(folder.glob("*.tmp")) and len(list(folder.glob("*.so"))) == 1


def test_a_saddle_point_is_not_reported_as_converged():
    """f = x² − y² on [−1, 1]²: from (0.5, 0) the gradient in y vanishes all the way, so an SQP
    that only checks its step stops at the saddle (0, 0) with f = 0 (its Hessian is shifted to
    be convex). The second-order test refuses it; from (0.5, 0.1) the SQP finds the minimum on
    the bound, y = 1, f = −1 (closed form; y held by its bound multiplier 2)."""
    x = casadi.SX.sym("x", 2)
    nlp = {"x": x, "f": x[0] ** 2 - x[1] ** 2}
    solver = CompiledSQP(nlp, -1.0, 1.0, [], [], name="vt_test_saddle")
    saddle = solver([0.5, 0.0])
    assert not saddle.converged
    assert "not a minimum" in saddle.message
    np.testing.assert_allclose(saddle.x, [0.0, 0.0], atol=1e-9)
    solver.reset()
    found = solver([0.5, 0.1])
    assert found.converged, found.message
    np.testing.assert_allclose(found.x, [0.0, 1.0], atol=1e-9)
    assert found.f == pytest.approx(-1.0, abs=1e-12)
    assert found.lam_x[1] == pytest.approx(2.0, abs=1e-9)   # ∇f + λ_x = 0: the upper bound


def test_a_joint_on_the_flat_maximum_of_its_penalty_is_not_a_minimum():
    """A joint held on the flat maximum of a steep penalty: f = −1e8·x₀² + (x₁ − 0.5)², x₀ ∈
    [0, 1], x₁ ∈ [−1, 1], started at x₀ = 0. The gradient in x₀ is 0 and its curvature −2e8,
    so x = (0, 0.5) is stationary but a maximum along x₀; the minimum is x₀ = 1 (f = −1e8).
    The SQP stops at (0, 0.5) and says it is not a minimum (IPOPT then takes over in a
    posture solve)."""
    x = casadi.SX.sym("x", 2)
    nlp = {"x": x, "f": -1e8 * x[0] ** 2 + (x[1] - 0.5) ** 2}
    solver = CompiledSQP(nlp, [0.0, -1.0], [1.0, 1.0], [], [], name="vt_test_flat_max")
    out = solver([0.0, 0.0])
    assert not out.converged
    assert "not a minimum" in out.message
    np.testing.assert_allclose(out.x, [0.0, 0.5], atol=1e-8)
