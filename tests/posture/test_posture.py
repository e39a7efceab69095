"""Posture prediction: accuracy, optimality against scipy, infeasibility, collisions, vision."""

from __future__ import annotations

import casadi
import numpy as np
import pytest
from scipy.optimize import minimize
from tests.conftest import random_postures

from vitruvian import kinematics, measures
from vitruvian import posture as P
from vitruvian._codegen import native_function
from vitruvian.errors import NotConverged

TIP = "right_index_tip"


def _chain_postures(model, rng, count, free):
    """Random postures of the free DOFs within limits (the rest neutral)."""
    qs = np.tile(model.neutral, (count, 1))
    idx = model.group_indices(free)
    qs[:, idx] = rng.uniform(model.lower[idx], model.upper[idx], size=(count, len(idx)))
    return qs


@pytest.mark.slow
def test_300_reachable_targets_of_the_21_dof_chain_are_met(full_body, rng):
    free = ["spine", "right_arm"]
    problem = P.PostureProblem(full_body, [P.Reach(TIP)], free=free)
    fixed = problem.rest_indices
    for q_true in _chain_postures(full_body, rng, 300, free):
        target = kinematics.position(full_body, q_true, TIP)
        result = problem.solve(targets={TIP: target})
        assert result.status.ok
        assert result.target_errors[TIP] < 1e-4
        assert np.all(result.q >= full_body.lower - 1e-9) and np.all(result.q <= full_body.upper
                                                                        + 1e-9)
        np.testing.assert_array_equal(result.q[fixed], full_body.neutral[fixed])


@pytest.mark.slow
def test_300_reachable_targets_for_the_whole_body_are_met(full_body, rng):
    problem = P.PostureProblem(full_body, [P.Reach(TIP)])
    options = P.SolverOptions(solver="ipopt")
    for q_true in random_postures(full_body, rng, 300):
        target = kinematics.position(full_body, q_true, TIP)
        result = problem.solve(targets={TIP: target}, initial=full_body.neutral, options=options)
        assert result.status.ok and result.target_errors[TIP] < 1e-4
        assert np.all(result.q >= full_body.lower - 1e-9) and np.all(result.q <= full_body.upper
                                                                        + 1e-9)


def test_fast_sqp_reaches_the_ipopt_optimum_along_a_drag(full_body):
    problem = P.PostureProblem(full_body, [P.Reach(TIP)], free=["spine", "right_arm"])
    reference = P.PostureProblem(full_body, [P.Reach(TIP)], free=["spine", "right_arm"])
    centre = np.array([0.45, -0.25, 1.15])
    angles = np.linspace(0, 2 * np.pi, 60)
    drag = [centre + 0.12 * np.array([np.cos(a), np.sin(a), 0.4 * np.sin(2 * a)]) for a in angles]
    used = []
    for target in drag:
        fast = problem.solve(targets={TIP: target}, options=P.SolverOptions(solver="auto"))
        slow = reference.solve(targets={TIP: target}, options=P.SolverOptions(solver="ipopt"))
        used.append(fast.solver)
        assert fast.objective == pytest.approx(slow.objective, rel=1e-7, abs=1e-14)
        np.testing.assert_allclose(fast.q, slow.q, atol=1e-5)
        assert fast.target_errors[TIP] < 1e-6
    assert used.count("sqp") >= 0.9 * len(drag)   # warm-started frames take the fast path


def _slsqp_best(model, free_idx, objective, target, starts, rng):
    """Best of multi-start SLSQP on the same problem (scipy as the independent optimiser)."""
    x = casadi.SX.sym("x", len(free_idx))
    q = casadi.SX(model.neutral)
    for k, i in enumerate(free_idx):
        q[int(i)] = x[k]
    f_expr = objective(q)
    tip = kinematics.position(model, q, TIP)
    f = native_function(casadi.Function("slsqp_f", [x], [f_expr, casadi.gradient(f_expr, x)]))
    c = native_function(casadi.Function("slsqp_c", [x], [tip - casadi.DM(target),
                                                          casadi.jacobian(tip, x)]))
    bounds = list(zip(model.lower[free_idx], model.upper[free_idx], strict=True))
    best = np.inf
    for _ in range(starts):
        x0 = rng.uniform(model.lower[free_idx], model.upper[free_idx])
        res = minimize(lambda v: float(f(v)[0][0, 0]), x0, jac=lambda v: f(v)[1].ravel().copy(),
                       method="SLSQP", bounds=bounds,
                       constraints=[{"type": "eq", "fun": lambda v: c(v)[0].ravel().copy(),
                                     "jac": lambda v: c(v)[1].copy()}],
                       options={"maxiter": 500, "ftol": 1e-14})
        if res.success and np.linalg.norm(c(res.x)[0]) < 1e-6:
            best = min(best, res.fun)
    return best


@pytest.mark.slow
@pytest.mark.parametrize("name", ["discomfort", "joint_displacement", "effort",
                                  "delta_potential_energy", "vision"])
def test_objective_is_no_worse_than_multistart_slsqp(full_body, rng, name):
    free = ["spine", "right_arm"]
    idx = full_body.group_indices(free)
    target = np.array([0.40, -0.30, 1.25])
    initial = np.array(full_body.neutral)
    initial[full_body.dof_index("right_shoulder_flexion")] = 0.6
    objective_cls = {"discomfort": P.Discomfort, "joint_displacement": P.JointDisplacement,
                     "effort": P.Effort, "delta_potential_energy": P.DeltaPotentialEnergy,
                     "vision": P.Vision}[name]
    problem = P.PostureProblem(full_body, [P.Reach(TIP)], [objective_cls()], free=free,
                               initial=initial)
    # the measures are not convex: our global search against scipy's, 20 starts each
    ours = problem.solve(targets={TIP: target},
                         options=P.SolverOptions(starts=20, tolerance=1e-12)).objective
    scale = {"discomfort": 1.0, "joint_displacement": 1.0, "effort": 1.0,
             "delta_potential_energy": 1.0, "vision": 1.0}[name]

    def objective(q):
        if name == "discomfort":
            return measures.discomfort(full_body, q, dofs=idx)
        if name == "joint_displacement":
            return measures.joint_displacement(full_body, q, dofs=idx)
        if name == "effort":
            return measures.effort(full_body, q, initial, dofs=idx)
        if name == "delta_potential_energy":
            return measures.delta_potential_energy(full_body, q)
        return measures.vision(full_body, q, target)

    best = _slsqp_best(full_body, idx, lambda q: scale * objective(q), target, 20, rng)
    assert np.isfinite(best)
    # 1e-6 relative; 1e-10 absolute where the optimum itself is at solver-tolerance level
    assert ours <= best * (1 + 1e-6) + 1e-10, (ours, best)


def test_a_target_out_of_reach_is_infeasible_with_the_right_remaining_distance(full_body, rng):
    free = ["spine", "right_arm"]
    idx = full_body.group_indices(free)
    shoulder = kinematics.position(full_body, full_body.neutral, "right_shoulder")
    direction = np.array([0.8, -0.3, 0.52])
    direction /= np.linalg.norm(direction)
    target = shoulder + 5.0 * direction
    problem = P.PostureProblem(full_body, [P.Reach(TIP)], free=free)
    with pytest.raises(NotConverged) as caught:
        problem.solve(targets={TIP: target})
    result = caught.value.result
    assert result.status is P.Status.INFEASIBLE
    # Independent: the largest reach along the direction, by multi-start SLSQP.
    x = casadi.SX.sym("x", len(idx))
    q = casadi.SX(full_body.neutral)
    for k, i in enumerate(idx):
        q[int(i)] = x[k]
    reach = casadi.dot(kinematics.position(full_body, q, TIP) - casadi.DM(shoulder),
                       casadi.DM(direction))
    f = casadi.Function("f", [x], [-reach, casadi.gradient(-reach, x)])
    best = 0.0
    for _ in range(10):
        x0 = rng.uniform(full_body.lower[idx], full_body.upper[idx])
        res = minimize(lambda v: float(f(v)[0]), x0, jac=lambda v: f(v)[1].full().ravel(),
                       method="SLSQP",
                       bounds=list(zip(full_body.lower[idx], full_body.upper[idx], strict=True)))
        best = max(best, -res.fun)
    # The remaining distance is at least the shortfall along the direction, and, the target
    # being far, close to it (a lateral offset of the extreme point adds a little).
    assert 5.0 - best - 1e-4 <= result.target_errors[TIP] <= 5.0 - best + 0.02
    # And it equals the closest approach found by multi-start SLSQP.
    dist = casadi.sumsqr(kinematics.position(full_body, q, TIP) - casadi.DM(target))
    g = casadi.Function("g", [x], [dist, casadi.gradient(dist, x)])
    closest = np.inf
    for _ in range(10):
        x0 = rng.uniform(full_body.lower[idx], full_body.upper[idx])
        res = minimize(lambda v: float(g(v)[0]), x0, jac=lambda v: g(v)[1].full().ravel(),
                       method="SLSQP",
                       bounds=list(zip(full_body.lower[idx], full_body.upper[idx], strict=True)),
                       options={"ftol": 1e-12, "maxiter": 500})
        closest = min(closest, float(np.sqrt(res.fun)))
    assert result.target_errors[TIP] == pytest.approx(closest, abs=1e-3)
    assert result.message.startswith("target out of reach")


def _penetration(model, problem, q):
    spheres = problem.spheres
    centres = [kinematics.position(model, q, s.segment, s.offset) for s in spheres]
    depth = 0.0
    for i, j in problem.pairs:
        gap = np.linalg.norm(centres[i] - centres[j]) - spheres[i].radius - spheres[j].radius
        depth = max(depth, -gap)
    return depth


@pytest.mark.slow
def test_self_collision_keeps_cross_body_reaches_clear(full_body, rng):
    free = ["spine", "right_arm"]
    on = P.PostureProblem(full_body, [P.Reach(TIP)], free=free, self_collision=True)
    neutral = kinematics.landmark_positions(full_body, full_body.neutral)
    head = full_body.segment("head")
    back_of_head = kinematics.position(full_body, full_body.neutral, "head",
                                       head.com + np.array([-0.11, 0, 0]))
    anchors = [neutral["left_hip"] + [0.08, 0.0, 0.0], neutral["left_shoulder"] + [0.07, 0, 0],
               back_of_head]
    worst = 0.0
    for k in range(200):   # a sweep around each anchor in turn (advanced-IK style)
        target = anchors[k * 3 // 200] + rng.normal(scale=0.02, size=3)
        result = on.solve(targets={TIP: target}, allow_failure=True)
        assert result.status in (P.Status.CONVERGED, P.Status.ACCEPTABLE, P.Status.INFEASIBLE)
        worst = max(worst, _penetration(full_body, on, result.q))
    assert worst < 1e-6
    # without the constraint, reaching across to the left hip drives the arm through the body
    off = P.PostureProblem(full_body, [P.Reach(TIP)], free=free)
    result = off.solve(targets={TIP: neutral["left_hip"] + [0.08, 0, 0]})
    assert _penetration(full_body, on, result.q) > 0.01


def test_vision_turns_the_head_toward_an_off_axis_target(full_body):
    target = np.array([1.0, 0.9, 1.3])
    free = ["neck"]
    plain = P.PostureProblem(full_body, [], [P.Discomfort()], free=free, look_at=target)
    seeing = P.PostureProblem(full_body, [], [P.Discomfort(), P.Vision(weight=1.0)], free=free,
                              look_at=target)
    before = measures.line_of_sight_angle(full_body, plain.solve().q, target)
    after = measures.line_of_sight_angle(full_body, seeing.solve().q, target)
    assert after < 0.5 * before


def test_orientation_constraint_points_the_axis(full_body):
    task = P.Orientation("right_hand", axis=(1, 0, 0), direction=(0, 0, 1))
    problem = P.PostureProblem(full_body, [P.Reach("right_palm"), task],
                               free=["spine", "right_arm"])
    result = problem.solve(targets={"right_palm": (0.45, -0.2, 1.0)})
    R = kinematics.orientation(full_body, result.q, "right_hand")
    np.testing.assert_allclose(R[:, 0], [0, 0, 1], atol=1e-6)
    assert result.target_errors["right_palm"] < 1e-6


def test_multiple_end_effectors_and_an_obstacle(full_body):
    box = P.BoxObstacle(center=(0.40, -0.25, 0.85), size=(0.04, 0.40, 0.30))
    problem = P.PostureProblem(full_body, [P.Reach(TIP), P.Reach("left_index_tip")],
                               free=["spine", "right_arm", "left_arm"], obstacles=[box])
    result = problem.solve(targets={TIP: (0.5, -0.2, 1.05), "left_index_tip": (0.4, 0.25, 1.0)})
    assert max(result.target_errors.values()) < 1e-6
    for s in problem.spheres:
        centre = kinematics.position(full_body, result.q, s.segment, s.offset)
        assert box.clearance_numeric(centre, s.radius) > -1e-6


def test_problem_rejects_bad_descriptions(full_body):
    from vitruvian.errors import ProblemError, UnknownNameError

    with pytest.raises(UnknownNameError, match="right_index_tip"):
        P.PostureProblem(full_body, [P.Reach("right_index_tipp")])
    with pytest.raises(ProblemError, match="weight"):
        P.Discomfort(weight=-1)
    problem = P.PostureProblem(full_body, [P.Reach(TIP)], free=["right_arm"])
    with pytest.raises(ProblemError, match=r"shape \(2,\)"):
        problem.solve(targets={TIP: (0.5, 0.2)})
    with pytest.raises(ProblemError, match="no target position"):
        problem.solve()


def test_without_a_c_compiler_the_fast_path_falls_back_to_the_casadi_vm(full_body, monkeypatch):
    import vitruvian._codegen as codegen

    monkeypatch.setattr(codegen, "compiler", lambda: None)
    problem = P.PostureProblem(full_body, [P.Reach(TIP)], free=["spine", "right_arm"])
    first = problem.solve(targets={TIP: (0.45, -0.25, 1.15)})
    second = problem.solve(targets={TIP: (0.46, -0.25, 1.15)})
    sqp = problem.default_session()._warm_strategy(P.SolverOptions())
    assert not sqp.compiled                      # the VM path, same answers
    assert first.status.ok and second.status.ok and second.solver == "sqp"
    assert second.target_errors[TIP] < 1e-8


def test_standard_ik_moves_as_little_as_possible_from_the_previous_posture(full_body):
    ik = P.PostureProblem.standard_ik(full_body, [P.Reach(TIP)], free=["spine", "right_arm"])
    first = ik.solve(targets={TIP: (0.45, -0.25, 1.15)})
    second = ik.solve(targets={TIP: (0.47, -0.25, 1.15)})
    assert second.target_errors[TIP] < 1e-8
    # the minimal joint change for a 2 cm move is small, and smaller than re-predicting
    predict = P.PostureProblem(full_body, [P.Reach(TIP)], free=["spine", "right_arm"])
    predicted = predict.solve(targets={TIP: (0.47, -0.25, 1.15)}, initial=first.q)
    step = np.linalg.norm(second.q - first.q)
    assert step < 0.2
    assert step <= np.linalg.norm(predicted.q - first.q) + 1e-9


def test_reset_makes_a_solve_independent_of_history(full_body):
    problem = P.PostureProblem(full_body, [P.Reach(TIP)], free=["spine", "right_arm"])
    fresh = problem.solve(targets={TIP: (0.40, -0.30, 1.10)})
    problem.solve(targets={TIP: (0.30, -0.10, 1.40)})
    problem.reset()
    again = problem.solve(targets={TIP: (0.40, -0.30, 1.10)})
    np.testing.assert_array_equal(again.q, fresh.q)
