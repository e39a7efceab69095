"""The marker IK solver on a synthetic spatial chain: postures recovered from noisy markers,
exact derivatives against finite differences, joint limits, gaps, and scipy's bounded
least-squares solver (``least_squares``, method 'trf') on the same objective as the oracle."""

from __future__ import annotations

import casadi
import numpy as np
import pytest
from scipy.optimize import least_squares

from vitruvian.errors import ProblemError
from vitruvian.mocap.solver import MarkerIK
from vitruvian.status import Status

# A 6-coordinate chain: a free-floating base rotated about z, then y, with a translation in x,
# and three hinges (x, z, y) along links of 0.3, 0.25 and 0.2 m; two or three markers per link.
LINKS = (0.30, 0.25, 0.20)
OFFSETS = ((np.array([0.05, 0.02, 0.0]), np.array([0.0, -0.04, 0.03])),
           (np.array([0.10, 0.03, 0.0]), np.array([0.20, 0.0, -0.03]),
            np.array([0.15, -0.03, 0.02])),
           (np.array([0.12, 0.0, 0.03]), np.array([0.22, 0.02, 0.0])),
           (np.array([0.10, 0.03, 0.0]), np.array([0.18, -0.02, -0.02]),
            np.array([0.20, 0.0, 0.03])))
LOWER = np.array([-np.pi, -1.0, -0.5, -0.3, -1.5, -0.8])
UPPER = np.array([np.pi, 1.0, 0.5, 1.8, 1.5, 0.8])


def _rot(axis: str, angle):
    c, s = casadi.cos(angle), casadi.sin(angle)
    if axis == "x":
        return casadi.vertcat(casadi.horzcat(1, 0, 0), casadi.horzcat(0, c, -s),
                              casadi.horzcat(0, s, c))
    if axis == "y":
        return casadi.vertcat(casadi.horzcat(c, 0, s), casadi.horzcat(0, 1, 0),
                              casadi.horzcat(-s, 0, c))
    return casadi.vertcat(casadi.horzcat(c, -s, 0), casadi.horzcat(s, c, 0),
                          casadi.horzcat(0, 0, 1))


def chain_markers(q):
    """Marker positions (flattened x, y, z per marker) of the chain at q (numeric or SX)."""
    R = casadi.mtimes(_rot("z", q[0]), _rot("y", q[1]))
    p = casadi.vertcat(q[2], 0, 0.9)
    points = [p + casadi.mtimes(R, casadi.DM(o)) for o in OFFSETS[0]]
    for k, (axis, length) in enumerate(zip("xzy", LINKS, strict=True)):
        R = casadi.mtimes(R, _rot(axis, q[3 + k]))
        points += [p + casadi.mtimes(R, casadi.DM(o)) for o in OFFSETS[k + 1]]
        p = p + casadi.mtimes(R, casadi.DM([length, 0, 0]))
    return casadi.vertcat(*points)


N_MARKERS = sum(len(o) for o in OFFSETS)


@pytest.fixture(scope="module")
def chain() -> MarkerIK:
    q = casadi.SX.sym("q", 6)
    return MarkerIK(q, chain_markers(q), LOWER, UPPER, name="test_chain_ik")


def positions(q: np.ndarray) -> np.ndarray:
    return np.asarray(casadi.DM(chain_markers(casadi.DM(q))).full()).reshape(-1, 3)


def scipy_oracle(measured, weights, q0, lower=LOWER, upper=UPPER, cv=None, cw=None):
    """The same weighted least squares through scipy's trust-region reflective solver."""
    seen = np.all(np.isfinite(measured), axis=1)
    sw = np.sqrt(weights[seen])

    def residual(q):
        r = ((positions(q)[seen] - measured[seen]) * sw[:, None]).ravel()
        if cw is not None:
            r = np.concatenate([r, np.sqrt(cw) * (q - cv)])
        return r

    lo, up = np.where(np.isfinite(lower), lower, -np.inf), np.where(np.isfinite(upper), upper,
                                                                   np.inf)
    return least_squares(residual, np.clip(q0, lo + 1e-12, up - 1e-12), bounds=(lo, up),
                         method="trf", xtol=1e-15, ftol=1e-15, gtol=1e-15, max_nfev=2000).x


def test_postures_come_back_within_the_noise_effect(chain, rng):
    sigma = 1e-3                                               # 1 mm marker noise
    weights = rng.uniform(0.5, 2.0, N_MARKERS)
    for _ in range(5):
        q_true = rng.uniform(LOWER * 0.6, UPPER * 0.6)
        measured = positions(q_true) + rng.normal(0.0, sigma, (N_MARKERS, 3))
        solution = chain.solve_frame(measured, weights, q_true + rng.normal(0, 0.1, 6))
        assert solution.converged
        # The estimate's covariance for white noise: (JᵀWJ)⁻¹ JᵀW²J (JᵀWJ)⁻¹ σ².
        _, J = chain.evaluate(q_true)
        w3 = np.repeat(weights, 3)
        A = np.linalg.inv(J.T @ (w3[:, None] * J))
        cov = A @ (J.T @ ((w3 ** 2)[:, None] * J)) @ A * sigma ** 2
        z = (solution.q - q_true) / np.sqrt(np.diag(cov))
        assert np.max(np.abs(z)) < 4.5, z
        assert solution.rms < 3 * sigma
        # Without noise: exactly back.
        exact = chain.solve_frame(positions(q_true), weights, q_true + 0.05)
        np.testing.assert_allclose(exact.q, q_true, atol=1e-9)
        assert exact.rms < 1e-9


def test_gradient_matches_central_differences(chain, rng):
    measured = positions(rng.uniform(LOWER * 0.5, UPPER * 0.5)) + rng.normal(0, 0.02,
                                                                              (N_MARKERS, 3))
    measured[3] = np.nan
    weights = rng.uniform(0.1, 3.0, N_MARKERS)
    cv, cw = rng.normal(0, 0.3, 6), rng.uniform(0, 2, 6)
    q, h = rng.uniform(LOWER * 0.5, UPPER * 0.5), 1e-6
    g = chain.gradient(q, measured, weights, coordinate_values=cv, coordinate_weights=cw)
    fd = np.array([(chain.objective(q + h * e, measured, weights, coordinate_values=cv,
                                    coordinate_weights=cw)
                    - chain.objective(q - h * e, measured, weights, coordinate_values=cv,
                                      coordinate_weights=cw)) / (2 * h) for e in np.eye(6)])
    np.testing.assert_allclose(g, fd, rtol=1e-6, atol=1e-9)
    # and the objective is the sum it claims to be
    seen = np.all(np.isfinite(measured), axis=1)
    direct = (np.sum(weights[seen] * np.sum((positions(q)[seen] - measured[seen]) ** 2, 1))
              + np.sum(cw * (q - cv) ** 2))
    assert chain.objective(q, measured, weights, coordinate_values=cv,
                           coordinate_weights=cw) == pytest.approx(direct, rel=1e-12)


def test_frames_agree_with_scipy_least_squares(chain, rng):
    weights = rng.uniform(0.5, 5.0, N_MARKERS)
    for _ in range(4):
        q_true = rng.uniform(LOWER * 0.7, UPPER * 0.7)
        measured = positions(q_true) + rng.normal(0.0, 0.015, (N_MARKERS, 3))   # soft tissue
        cv, cw = np.zeros(6), np.array([0, 0, 0, 0, 0, 0.05])
        q0 = q_true + rng.normal(0, 0.05, 6)
        ours = chain.solve_frame(measured, weights, q0, coordinate_values=cv,
                                 coordinate_weights=cw, tolerance=1e-10)
        reference = scipy_oracle(measured, weights, q0, cv=cv, cw=cw)
        assert ours.converged
        np.testing.assert_allclose(ours.q, reference, atol=1e-7)


def test_joint_limits_hold_and_match_the_bounded_oracle(chain, rng):
    q_true = np.array([0.3, 0.2, 0.1, 1.6, 0.2, 0.1])
    q_true[3] = UPPER[3] + 0.4                  # the subject goes 0.4 rad past the model's limit
    measured = positions(q_true)
    weights = np.ones(N_MARKERS)
    ours = chain.solve_frame(measured, weights, np.zeros(6), tolerance=1e-10)
    assert ours.converged
    assert np.all(ours.q >= LOWER) and np.all(ours.q <= UPPER)
    assert ours.q[3] == UPPER[3]
    reference = scipy_oracle(measured, weights, np.zeros(6))
    np.testing.assert_allclose(ours.q, reference, atol=1e-7)
    assert ours.objective == pytest.approx(chain.objective(reference, measured, weights),
                                           rel=1e-8)


def test_missing_markers_are_dropped_from_the_frame(chain, rng):
    q_true = rng.uniform(LOWER * 0.5, UPPER * 0.5)
    measured = positions(q_true) + rng.normal(0, 0.01, (N_MARKERS, 3))
    weights = rng.uniform(0.5, 2.0, N_MARKERS)
    gappy = measured.copy()
    gappy[[1, 6]] = np.nan
    gappy[4, 2] = np.nan                          # one NaN coordinate drops the whole marker
    dropped = weights.copy()
    dropped[[1, 4, 6]] = 0.0
    with_gaps = chain.solve_frame(gappy, weights, q_true, tolerance=1e-10)
    zero_weight = chain.solve_frame(np.nan_to_num(gappy), dropped, q_true, tolerance=1e-10)
    np.testing.assert_allclose(with_gaps.q, zero_weight.q, atol=1e-10)
    assert np.isnan(with_gaps.marker_errors[[1, 4, 6]]).all()
    assert np.isfinite(np.delete(with_gaps.marker_errors, [1, 4, 6])).all()
    np.testing.assert_allclose(with_gaps.q, scipy_oracle(gappy, weights, q_true), atol=1e-7)


def test_trial_is_warm_started_and_survives_an_empty_frame(chain, rng):
    n_frames = 40
    t = np.linspace(0, 1, n_frames)
    Q = (np.outer(np.sin(2 * np.pi * t), [0.8, 0.3, 0.2, 0.6, 0.7, 0.4])
         + np.array([0.1, 0.0, 0.0, 0.7, 0.0, 0.0]))
    measured = np.stack([positions(q) for q in Q]) + rng.normal(0, 5e-4, (n_frames, N_MARKERS,
                                                                         3))
    measured[17] = np.nan                              # a frame with no marker at all
    measured[5:9, 2] = np.nan                          # a gap
    calls = []
    weights = np.ones(N_MARKERS)
    trial = chain.solve_trial(measured, weights, np.zeros(6),
                              progress=lambda i, n: calls.append((i, n)))
    assert calls[-1] == (n_frames - 1, n_frames) and len(calls) == n_frames
    assert trial.status[17] is Status.NO_MARKERS and np.isnan(trial.rms[17])
    ok = np.delete(np.arange(n_frames), 17)
    assert trial.converged[ok].all()
    assert np.max(np.abs(trial.q[ok] - Q[ok])) < 0.02
    assert np.median(trial.iterations[ok][1:]) <= 4                 # warm starts pay
    for i in (0, 6, 30):                                            # each frame is an optimum
        frame = chain.solve_frame(measured[i], weights, Q[i], tolerance=1e-10)
        np.testing.assert_allclose(trial.q[i], frame.q, atol=1e-7)
    # Simbody's normalised marker goal only rescales a frame's objective: same angles.
    normalised = chain.solve_trial(measured[:10], weights, np.zeros(6), normalise_weights=True)
    np.testing.assert_allclose(normalised.q, trial.q[:10], atol=1e-7)


def test_gauss_newton_virtual_machine_and_compiled_agree(rng):
    q = casadi.SX.sym("q", 6)
    markers = chain_markers(q)
    gauss = MarkerIK(q, markers, LOWER, UPPER, hessian="gauss_newton", name="test_chain_gn")
    vm = MarkerIK(q, markers, LOWER, UPPER, compile=False, name="test_chain_vm")
    q_true = rng.uniform(LOWER * 0.5, UPPER * 0.5)
    measured = positions(q_true) + rng.normal(0, 0.01, (N_MARKERS, 3))
    a = gauss.solve_frame(measured, np.ones(N_MARKERS), np.zeros(6), tolerance=1e-10)
    b = vm.solve_frame(measured, np.ones(N_MARKERS), np.zeros(6), tolerance=1e-10)
    assert not vm.compiled
    np.testing.assert_allclose(a.q, b.q, atol=1e-8)


def test_coordinate_targets_act_on_expressions():
    q = casadi.SX.sym("q", 2)
    markers = casadi.vertcat(q[0], q[1], 0.0)
    # a task on q0 + q1 (e.g. a coupled angle) pulls the sum to 1 against the marker at (0, 0)
    ik = MarkerIK(q, markers, [-5, -5], [5, 5], coordinate_targets=q[0] + q[1],
                  name="test_task_expr")
    sol = ik.solve_frame(np.zeros((1, 3)), np.ones(1), np.zeros(2), coordinate_values=[1.0],
                         coordinate_weights=[2.0])
    # minimise x² + y² + 2(x + y − 1)²: x = y = 2/5
    np.testing.assert_allclose(sol.q, [0.4, 0.4], atol=1e-10)


def test_bad_sizes_are_reported(chain):
    q = casadi.SX.sym("q", 2)
    with pytest.raises(ProblemError, match="3 per marker"):
        MarkerIK(q, casadi.vertcat(q[0], q[1]), [-1, -1], [1, 1])
    with pytest.raises(ProblemError, match="lower bound"):
        MarkerIK(q, casadi.vertcat(q[0], q[1], 0), [1, -1], [0, 1])
    with pytest.raises(ProblemError, match=r"expected \(10, 3\)"):
        chain.solve_frame(np.zeros((8, 3)), np.ones(8), np.zeros(6))
    with pytest.raises(ProblemError, match="non-negative"):
        chain.solve_frame(np.zeros((N_MARKERS, 3)), -np.ones(N_MARKERS), np.zeros(6))


def test_enforced_constraints_match_a_constrained_scipy_solve(rng):
    """Two constraints the noisy markers violate: the last marker's height and the x of a
    marker on the third link are pinned 1 cm and 5 mm from the true ones; against scipy's
    SLSQP on the same problem."""
    from scipy.optimize import minimize

    q = casadi.SX.sym("q", 6)
    markers = chain_markers(q)
    q_true = rng.uniform(LOWER * 0.5, UPPER * 0.5)
    truth = positions(q_true)
    gaps = casadi.vertcat(markers[-1] - (truth[-1, 2] + 0.01),
                          markers[15] - (truth[5, 0] - 0.005))
    hard = MarkerIK(q, markers, LOWER, UPPER, constraints=gaps, name="test_chain_hard")
    soft = MarkerIK(q, markers, LOWER, UPPER, constraints=gaps, constraint_weight=1e3,
                    name="test_chain_soft")
    gap = casadi.Function("gap", [q], [gaps])
    measured = truth + rng.normal(0, 0.01, (N_MARKERS, 3))
    weights = rng.uniform(0.5, 2.0, N_MARKERS)
    ours = hard.solve_frame(measured, weights, q_true, tolerance=1e-10)
    assert ours.converged
    np.testing.assert_allclose(hard.constraint_values(ours.q), 0.0, atol=1e-10)

    def objective(x):
        return float(np.sum(weights * np.sum((positions(x) - measured) ** 2, axis=1)))

    # exact derivatives for SLSQP straight from CasADi (not through MarkerIK)
    residual = casadi.reshape(markers, 3, N_MARKERS).T - casadi.DM(measured)
    f_sym = casadi.sum1(casadi.DM(weights) * casadi.sum2(residual ** 2))
    grad = casadi.Function("grad", [q], [casadi.gradient(f_sym, q)])
    gap_jac = casadi.Function("gap_jac", [q], [casadi.jacobian(gaps, q)])
    reference = minimize(objective, q_true, method="SLSQP",
                         jac=lambda x: np.asarray(grad(x).full()).ravel(),
                         bounds=list(zip(LOWER, UPPER, strict=True)),
                         constraints={"type": "eq",
                                      "fun": lambda x: np.asarray(gap(x).full()).ravel(),
                                      "jac": lambda x: np.asarray(gap_jac(x).full())},
                         options={"ftol": 1e-14, "maxiter": 500})
    assert reference.success
    np.testing.assert_allclose(ours.q, reference.x, atol=1e-5)
    assert ours.objective <= objective(reference.x) + 1e-10
    # a finite weight w adds w‖c‖²: between the free and the enforced optimum
    free = MarkerIK(q, markers, LOWER, UPPER, name="test_chain_ik").solve_frame(
        measured, weights, q_true, tolerance=1e-10)
    weighted = soft.solve_frame(measured, weights, q_true, tolerance=1e-10)
    c_free = np.abs(hard.constraint_values(free.q)).max()
    c_soft = np.abs(hard.constraint_values(weighted.q)).max()
    assert 0 < c_soft < c_free
    np.testing.assert_allclose(
        weighted.objective, objective(weighted.q) + 1e3 * np.sum(
            hard.constraint_values(weighted.q) ** 2), rtol=1e-10)


def test_the_better_of_two_starting_points_is_used(chain, rng):
    q_true = np.array([0.4, -0.3, 0.1, 1.2, -0.9, 0.5])
    measured = positions(q_true)
    far = np.array([-2.5, 0.9, -0.4, -0.2, 1.4, -0.7])
    near = q_true + 0.02
    a = chain.solve_frame(measured, np.ones(N_MARKERS), far, fallback=near)
    b = chain.solve_frame(measured, np.ones(N_MARKERS), near, fallback=far)
    np.testing.assert_allclose(a.q, q_true, atol=1e-8)
    np.testing.assert_allclose(b.q, q_true, atol=1e-8)
    assert a.iterations == b.iterations
