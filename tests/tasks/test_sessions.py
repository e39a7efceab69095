"""Posture solver sessions: the problem is a description, sessions own the warm start, a solve
from the same start gives the same answer whatever came before, threads never share state."""

from __future__ import annotations

import pickle
import threading
from typing import Any

import casadi
import numpy as np
import pytest

import vitruvian as vt
from vitruvian.errors import ProblemError
from vitruvian.posture import Discomfort, PostureProblem, Reach

TIP = "right_index_tip"
TARGETS = [(0.45, -0.25, 1.15), (0.40, -0.30, 1.10), (0.30, -0.10, 1.40)]


@pytest.fixture(scope="module")
def problem(full_body):
    return PostureProblem(full_body, [Reach(TIP)], [Discomfort()], free=["spine", "right_arm"])


def _same(a: Any, b: Any) -> None:
    np.testing.assert_array_equal(a.q, b.q)
    assert a.measures == b.measures and a.costs == b.costs


def test_the_same_solve_from_the_same_start_is_bitwise_the_same_first_or_tenth_time(problem):
    session = problem.session()
    start = problem.q_initial
    first = session.solve(targets={TIP: TARGETS[0]}, initial=start)
    for target in TARGETS[1:] * 2:                       # other, warm-started solves
        session.solve(targets={TIP: target})
    again = session.solve(targets={TIP: TARGETS[0]}, initial=start)
    _same(again, first)
    other = problem.session().solve(targets={TIP: TARGETS[0]}, initial=start)
    _same(other, first)
    assert first.target_errors[TIP] < 1e-8


def test_sessions_do_not_share_warm_starts_and_reset_gives_a_first_solve(problem):
    a, b = problem.session(), problem.session()
    cold = a.solve(targets={TIP: TARGETS[1]})
    assert cold.solver == "ipopt" and a.warm is not None and b.warm is None
    a.solve(targets={TIP: TARGETS[2]})
    warm_b = b.solve(targets={TIP: TARGETS[1]})          # b is cold: same as a's first
    _same(warm_b, cold)
    a.reset()
    assert a.warm is None
    _same(a.solve(targets={TIP: TARGETS[1]}), cold)
    np.testing.assert_allclose(a.previous, cold.q)


def test_one_session_in_two_threads_at_once_is_a_clear_error(full_body):
    entered, release = threading.Event(), threading.Event()

    def factory(nlp, lbx, ubx, lbg, ubg):
        def blocking(x0, p, lam_g0, lam_x0):
            entered.set()
            release.wait(60)
            return x0, None, None, False, 0      # not converged: IPOPT takes over
        return blocking

    problem = PostureProblem(full_body, [Reach(TIP)], [Discomfort()],
                             free=["spine", "right_arm"])
    session = problem.session(warm_solver=factory)
    out: dict[str, Any] = {}
    worker = threading.Thread(target=lambda: out.setdefault("result", session.solve(
        targets={TIP: TARGETS[0]}, initial=problem.q_initial)))
    worker.start()
    assert entered.wait(60)
    with pytest.raises(ProblemError, match="solving in another thread"):
        session.solve(targets={TIP: TARGETS[1]})
    release.set()
    worker.join(120)
    assert out["result"].status.ok and out["result"].target_errors[TIP] < 1e-6
    assert out["result"].solver == "ipopt"


def test_problem_solve_from_two_threads_gives_the_sequential_answers(problem):
    problem.reset()
    expected = [PostureProblem.session(problem).solve(targets={TIP: t}, initial=problem.q_initial)
                for t in TARGETS]
    results: dict[int, list[Any]] = {}

    def work(k: int) -> None:
        results[k] = [problem.solve(targets={TIP: t}, initial=problem.q_initial)
                      for t in TARGETS]

    threads = [threading.Thread(target=work, args=(k,)) for k in range(2)]
    for thread in threads:
        thread.start()
    for thread in threads:
        thread.join(300)
    for k in range(2):
        for got, want in zip(results[k], expected, strict=True):
            _same(got, want)


def test_an_injected_warm_solver_is_used_for_warm_solves(full_body):
    calls = []

    def factory(nlp, lbx, ubx, lbg, ubg):
        solver = casadi.nlpsol("injected", "ipopt", nlp, {
            "ipopt.print_level": 0, "print_time": False, "ipopt.sb": "yes",
            "ipopt.tol": 1e-10})

        def solve(x0, p, lam_g0, lam_x0):
            calls.append(lam_g0 is not None)
            out = solver(x0=x0, p=p, lbx=lbx, ubx=ubx, lbg=lbg, ubg=ubg)
            ok = solver.stats()["success"]
            return (out["x"].full().ravel(), out["lam_g"].full().ravel(),
                    out["lam_x"].full().ravel(), ok, solver.stats()["iter_count"])
        return solve

    problem = PostureProblem(full_body, [Reach(TIP)], [Discomfort()],
                             free=["spine", "right_arm"])
    session = problem.session(warm_solver=factory)
    session.solve(targets={TIP: TARGETS[0]})              # cold: IPOPT, not the strategy
    warm = session.solve(targets={TIP: TARGETS[1]})
    reference = problem.session().solve(targets={TIP: TARGETS[1]})
    assert calls == [True] and warm.solver == "sqp"
    np.testing.assert_allclose(warm.q, reference.q, atol=1e-5)


def test_a_pickled_problem_solves_like_the_original_and_carries_no_warm_start(problem):
    problem.reset()
    first = problem.solve(targets={TIP: TARGETS[0]})
    clone = pickle.loads(pickle.dumps(problem))
    assert clone.default_session().warm is None and problem.default_session().warm is not None
    _same(clone.solve(targets={TIP: TARGETS[0]}), first)


def test_standard_ik_tracks_the_session_previous_posture(full_body):
    ik = PostureProblem.standard_ik(full_body, [Reach(TIP)], free=["spine", "right_arm"])
    session = ik.session()
    first = session.solve(targets={TIP: TARGETS[0]})
    second = session.solve(targets={TIP: (0.47, -0.25, 1.15)})
    # the effort reference is the previous solution: a 2 cm move needs a small step
    assert np.linalg.norm(second.q - first.q) < 0.2
    assert second.measures["effort"] == pytest.approx(float(vt.measures.effort(
        full_body, second.q, first.q, dofs=ik.objective_indices)), abs=1e-12)


def test_every_ipopt_setting_reaches_the_solver(problem):
    """A solve with other IPOPT options (``extra``, the constraint tolerance) gets an IPOPT
    built with them, not the one an earlier solve left in the session's cache."""
    from vitruvian.posture import SolverOptions

    session = problem.session()
    plain = session._ipopt("main", SolverOptions(), False)
    assert session._ipopt("main", SolverOptions(), False) is plain
    limited = session._ipopt("main", SolverOptions(extra={"max_iter": 1}), False)
    assert limited is not plain
    assert session._ipopt("main", SolverOptions(constraint_tolerance=1e-5), False) is not plain
    p = problem.parameters({TIP: TARGETS[0]})
    out = limited(x0=problem.q_initial[problem.free_indices], p=p, lbx=problem._lbx,
                  ubx=problem._ubx, lbg=problem._lbg, ubg=problem._ubg)
    assert limited.stats()["iter_count"] <= 1 and out is not None


def test_problem_reset_clears_only_the_calling_threads_default_session(problem):
    """One reset semantics for posture and motion problems (vitruvian._sessions): a reset in
    one thread never changes what another thread's next solve starts from."""
    problem.reset()
    problem.solve(targets={TIP: TARGETS[0]})
    mine = problem.default_session()
    assert mine.warm is not None
    explicit = problem.session()
    explicit.solve(targets={TIP: TARGETS[1]})
    seen: dict[str, Any] = {}

    def other_thread() -> None:
        problem.solve(targets={TIP: TARGETS[2]})
        seen["theirs"] = problem.default_session()
        problem.reset()
        seen["warm_after_reset"] = seen["theirs"].warm

    worker = threading.Thread(target=other_thread)
    worker.start()
    worker.join()
    assert seen["theirs"] is not mine and seen["warm_after_reset"] is None
    assert mine.warm is not None and explicit.warm is not None   # untouched by their reset
    problem.reset()
    assert mine.warm is None and explicit.warm is not None
