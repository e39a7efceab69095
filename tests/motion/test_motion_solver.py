"""The motion SQP against an independent solver (IPOPT on the same NLP), and the compiled
code's reuse."""

from __future__ import annotations

import casadi
import numpy as np
import pytest

from vitruvian._codegen import compiler, mapped_native_function
from vitruvian.kinematics import Kinematics
from vitruvian.motion import MotionProblem
from vitruvian.posture import Discomfort, JointDisplacement, Reach

TARGET = (0.45, -0.25, 1.20)


@pytest.mark.parametrize("objective", [Discomfort(), JointDisplacement()],
                         ids=["discomfort", "joint_displacement"])
def test_sqp_objective_matches_ipopt(full_body, objective):
    """Our SQP stops within 1 % of IPOPT's optimum of the same NLP (or below it: the
    measures are not convex and either solver may find the better local minimum)."""
    problem = MotionProblem(full_body, [Reach("right_index_tip")], [objective],
                            free=["spine", "right_arm"], time_steps=15)
    targets = {"right_index_tip": TARGET}
    ours = problem.solve(targets=targets)
    ipopt = problem.ipopt_reference(targets)
    assert ipopt["success"]
    reference = ipopt["objective"]
    assert ours.status.ok
    assert ours.objective <= reference * 1.01 + 1e-9, (ours.objective, reference)


@pytest.mark.skipif(compiler() is None, reason="needs a C compiler")
def test_a_new_start_posture_reuses_the_compiled_code(full_body):
    """The start posture is a parameter of the compiled per-step code, not a constant."""
    start = full_body.neutral.copy()
    start[full_body.dof_index("right_elbow_flexion")] = 0.6
    problems = [MotionProblem(full_body, [Reach("right_index_tip")], [Discomfort()],
                              free=["spine", "right_arm"], time_steps=9, initial=q)
                for q in (full_body.neutral, start)]
    libraries = {p._step_native.library for p in problems}
    assert len(libraries) == 1 and None not in libraries
    for problem, q in zip(problems, (full_body.neutral, start), strict=True):
        result = problem.solve(targets={"right_index_tip": TARGET})
        np.testing.assert_allclose(result.q[0], q, atol=1e-12)
        tip = Kinematics(full_body, result.q).position("right_index_tip")
        assert np.linalg.norm(tip[-1] - np.array(TARGET)) < 1e-3


def test_mapped_native_function_equals_the_point_function():
    x = casadi.SX.sym("x", 3)
    a = casadi.SX.sym("a", 2)
    point = casadi.Function("vt_test_point", [x, a],
                            [casadi.vertcat(casadi.sin(x[0]) * a[0], x[1] * x[2] + a[1]),
                             casadi.jacobian(casadi.sumsqr(x) * a[0], x)])
    mapped = mapped_native_function(point, 5, optimisation="-O1")
    rng = np.random.default_rng(3)
    X, A = rng.normal(size=(3, 5)), rng.normal(size=(2, 5))
    out0, out1 = (np.array(o) for o in mapped(X, A))
    for k in range(5):
        r0, r1 = point(X[:, k], A[:, k])
        np.testing.assert_allclose(out0[:, k], np.ravel(r0.full()), rtol=1e-14)
        np.testing.assert_allclose(out1[:, 3 * k:3 * k + 3], r1.full(), rtol=1e-14)


# ---------------------------------------------------------------------------- sessions
def _arm_reach(arm3):
    from vitruvian.motion import At

    problem = MotionProblem(arm3, [At(Reach("tip"), time=1.0)], [JointDisplacement()],
                            free=["arm"], initial=np.zeros(3), time_steps=11, control_points=7)
    goal = Kinematics(arm3, np.array([0.8, 0.5, -0.9])).position("tip")
    return problem, {"tip": goal}


def test_the_same_solve_gives_the_same_motion_whatever_came_before(arm3):
    problem, targets = _arm_reach(arm3)
    session = problem.session()
    first = session.solve(targets=targets)
    other = {"tip": Kinematics(arm3, np.array([-0.4, 0.9, -0.3])).position("tip")}
    session.solve(targets=other)
    again = session.solve(targets=targets)
    np.testing.assert_array_equal(first.q, again.q)
    assert first.iterations == again.iterations
    # the problem's own solve (the thread's default session) agrees with a fresh session
    np.testing.assert_array_equal(problem.solve(targets=targets).q, first.q)
    assert session.last is not None
    session.reset()
    assert session.last is None


def test_a_warm_start_starts_from_the_sessions_last_motion(arm3):
    problem, targets = _arm_reach(arm3)
    session = problem.session()
    cold = session.solve(targets=targets)
    warm = session.solve(targets=targets, warm_start=True)
    assert warm.status.ok and warm.iterations < cold.iterations
    assert warm.objective == pytest.approx(cold.objective, rel=1e-3)


def test_one_session_in_two_threads_is_a_clear_error(arm3):
    import threading

    from vitruvian.errors import ProblemError

    problem, targets = _arm_reach(arm3)
    session = problem.session()
    inside, release = threading.Event(), threading.Event()
    solve = session._solve

    def slow_solve(*args):
        inside.set()
        release.wait(30)
        return solve(*args)

    session._solve = slow_solve
    results = []
    worker = threading.Thread(target=lambda: results.append(session.solve(targets=targets)))
    worker.start()
    assert inside.wait(30)
    try:
        with pytest.raises(ProblemError, match="one thread at a time"):
            session.solve(targets=targets)
    finally:
        release.set()
        worker.join(60)
    assert results and results[0].status.ok
    # default sessions are per thread: another thread gets its own
    seen = []
    thread = threading.Thread(target=lambda: seen.append(problem.default_session()))
    thread.start()
    thread.join()
    assert seen[0] is not problem.default_session()
