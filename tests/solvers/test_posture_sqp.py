"""The compiled SQP on a PostureProblem's own NLP, checked with the problem's functions and
against IPOPT on the same targets; the start library for cold solves."""

from __future__ import annotations

import casadi
import numpy as np
import pytest

import vitruvian as vt
from vitruvian import kinematics
from vitruvian import posture as P
from vitruvian.errors import ProblemError
from vitruvian.solvers import CompiledSQP, available
from vitruvian.solvers.library import StartLibrary

pytestmark = pytest.mark.skipif(not available(), reason="needs a C compiler and CasADi's DAQP")
TIP = "right_index_tip"


@pytest.fixture(scope="module")
def arm(tmp_path_factory):
    """The right arm alone (9 DOFs), minimising discomfort: small enough to compile fast."""
    with pytest.MonkeyPatch.context() as patch:
        patch.setenv("XDG_CACHE_HOME", str(tmp_path_factory.mktemp("codegen_posture")))
        model = vt.Model.from_anthropometry()
        problem = P.PostureProblem(model, [P.Reach(TIP)], [P.Discomfort()], free=["right_arm"])
        solver = CompiledSQP(problem._nlp, problem._lbx, problem._ubx, problem._lbg,
                             problem._ubg, name="vt_test_arm")
        yield problem, solver


def _ipopt(problem):
    return casadi.nlpsol("oracle", "ipopt", problem._nlp, {
        "print_time": False, "ipopt.print_level": 0, "ipopt.sb": "yes", "ipopt.tol": 1e-12})


def _kkt(problem, x, p, lam_g, lam_x):
    nlp = problem._nlp
    grad = casadi.Function("grad", [nlp["x"], nlp["p"]],
                           [casadi.gradient(nlp["f"], nlp["x"]),
                            casadi.jacobian(nlp["g"], nlp["x"])])
    gf, J = (np.array(v) for v in grad(x, p))
    return float(np.max(np.abs(gf.ravel() + J.T @ lam_g + lam_x)))


def _drag(count):
    a = np.linspace(0, np.pi, count)
    return [np.array([0.35, -0.35, 1.15]) + 0.08 * np.array([np.cos(t), np.sin(t), 0.3])
            for t in a]


def test_warm_drag_meets_the_targets_and_matches_ipopt(arm):
    problem, solver = arm
    ipopt = _ipopt(problem)
    bounds = {"lbx": problem._lbx, "ubx": problem._ubx, "lbg": problem._lbg,
              "ubg": problem._ubg}
    targets = _drag(12)
    p = problem.parameters({TIP: targets[0]})
    out = ipopt(x0=problem.q_initial[problem.free_indices], p=p, **bounds)
    x, x_ipopt = out["x"].full().ravel(), out["x"].full().ravel()
    lam_g = lam_x = None
    for target in targets:
        p = problem.parameters({TIP: target})
        result = solver(x, p, lam_g, lam_x)
        assert result.converged, result.message
        assert result.iterations <= 8
        x, lam_g, lam_x = result.x, result.lam_g, result.lam_x
        # the problem's own functions: target met, limits kept, KKT conditions
        assert problem._target_errors(x, p)[TIP] < 1e-9
        assert problem._violation(x, p) < 1e-9
        assert np.all(x >= problem._lbx) and np.all(x <= problem._ubx)
        assert _kkt(problem, x, p, lam_g, lam_x) < 1e-6
        f_ours = float(problem._terms_fn(x, p)[0].full().sum())
        # IPOPT along the same drag, warm from its own last solution: the same optimum
        out = ipopt(x0=x_ipopt, p=p, **bounds)
        x_ipopt = out["x"].full().ravel()
        f_ipopt = float(problem._terms_fn(x_ipopt, p)[0].full().sum())
        assert f_ours <= f_ipopt * (1 + 1e-6)
        np.testing.assert_allclose(x, x_ipopt, atol=1e-5)


def test_cold_solves_from_the_nearest_library_posture(arm, rng):
    problem, solver = arm
    samples = rng.uniform(problem._lbx, problem._ubx, size=(60, problem.n_free))
    p0 = problem.parameters({TIP: np.zeros(3)})
    model = problem.model
    keys = np.array([kinematics.position(model, problem.full_q(x, p0), TIP) for x in samples])
    params = np.array([problem.parameters({TIP: k}) for k in keys])

    def solve(x0, p):
        out = solver(x0, p)
        return (out.x, out.lam_g, out.lam_x) if out.converged else None

    library, counts = StartLibrary.build(samples, keys, params, solve)
    assert counts["solved"] + counts["dropped"] == 60 and len(library) == counts["solved"]
    assert counts["solved"] >= 30          # from random postures: the far-start case
    # every kept entry is a solution of its own target
    for key, x in zip(library.keys[:10], library.x[:10], strict=True):
        assert problem._target_errors(x, problem.parameters({TIP: key}))[TIP] < 1e-8
    # new reachable targets: the nearest library posture as the start
    converged = 0
    for q in rng.uniform(problem._lbx, problem._ubx, size=(10, problem.n_free)):
        target = kinematics.position(model, problem.full_q(q, p0), TIP)
        p = problem.parameters({TIP: target})
        for i in library.nearest(target, 3):
            out = solver(library.x[i], p, library.lam_g[i], library.lam_x[i])
            if out.converged:
                converged += 1
                assert problem._target_errors(out.x, p)[TIP] < 1e-8
                break
    assert converged >= 8


def test_library_nearest_save_and_load(tmp_path, rng):
    keys = rng.uniform(-1, 1, size=(50, 3))
    library = StartLibrary(keys=keys, x=rng.normal(size=(50, 4)), lam_g=np.zeros((50, 2)),
                           lam_x=np.zeros((50, 4)))
    query = np.array([0.1, 0.2, -0.3])
    order = np.argsort(np.linalg.norm(keys - query, axis=1))
    np.testing.assert_array_equal(library.nearest(query, 5), order[:5])
    assert library.nearest(query)[0] == order[0]
    loaded = StartLibrary.load(library.save(tmp_path / "starts.npz"))
    np.testing.assert_array_equal(loaded.x, library.x)
    with pytest.raises(ProblemError, match="one row per entry"):
        StartLibrary(keys=keys, x=np.zeros((49, 4)), lam_g=np.zeros((50, 2)),
                     lam_x=np.zeros((50, 4)))
