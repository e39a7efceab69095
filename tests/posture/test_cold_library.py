"""Cold posture solves through a start library in a PostureProblem session: the library's
nearest solved postures start the SQP, IPOPT from the initial posture only when none
converges; checked against IPOPT from neutral on the same targets (the oracle), against the
targets themselves and the joint limits, and for libraries made for another problem."""

from __future__ import annotations

import numpy as np
import pytest

from vitruvian import kinematics, tasks
from vitruvian import posture as P
from vitruvian.errors import ProblemError
from vitruvian.solvers.library import CACHE_ENV, StartLibrary

TIP = "right_index_tip"
FREE = ["right_arm"]
SAMPLES = 120
#: the names a cold library solve may report (compiled SQP, or the Python SQP without a C
#: compiler)
SQP_NAMES = ("compiled SQP", "sqp")


@pytest.fixture(scope="module")
def arm(full_body, tmp_path_factory):
    """The right arm (9 DOFs) minimising discomfort, and its start library (built once into a
    temporary cache folder)."""
    folder = tmp_path_factory.mktemp("starts")
    with pytest.MonkeyPatch.context() as patch:
        patch.setenv(CACHE_ENV, str(folder))
        problem = P.PostureProblem(full_body, [P.Reach(TIP)], [P.Discomfort()], free=FREE)
        calls: list[tuple[int, int]] = []
        library = StartLibrary.for_problem(problem, samples=SAMPLES, seed=3,
                                           progress=lambda done, total: calls.append(
                                               (done, total)))
        yield problem, library, calls, folder


def _targets(model, count, seed):
    """Reachable fingertip targets: random arm postures within the limits, by FK."""
    rng = np.random.default_rng(seed)
    idx = model.group_indices(FREE)
    qs = np.tile(model.neutral, (count, 1))
    qs[:, idx] = rng.uniform(model.lower[idx], model.upper[idx], size=(count, len(idx)))
    return [kinematics.position(model, q, TIP) for q in qs]


def test_the_build_reports_progress_and_keeps_solutions_of_their_own_targets(arm):
    problem, library, calls, _ = arm
    assert calls[-1][0] == calls[-1][1] and len(calls) >= SAMPLES
    assert [done for done, _ in calls] == sorted(done for done, _ in calls)
    assert 0.8 * SAMPLES <= len(library) <= SAMPLES
    assert library.layout is not None and library.layout["free"] == \
        [problem.model.dofs[i].name for i in problem.free_indices]
    for key, x in zip(library.keys[::15], library.x[::15], strict=True):
        p = problem.parameters({TIP: key})
        assert problem._target_errors(x, p)[TIP] < 1e-7
        assert np.all(x >= problem._lbx) and np.all(x <= problem._ubx)
        # each entry is no worse than IPOPT from neutral at its own target (from_initial)
        oracle = problem.solve(targets={TIP: key}, initial=problem.model.neutral,
                               options=P.SolverOptions(solver="ipopt"))
        assert float(problem._terms_fn(x, p)[0].full().sum()) <= \
            oracle.objective * (1 + 1e-6) + 1e-12


def test_cold_session_solve_starts_from_the_library_and_meets_the_target(arm):
    problem, library, _, _ = arm
    options = P.SolverOptions(solver="compiled", start_library=library)
    session = problem.session()
    target = _targets(problem.model, 1, seed=11)[0]
    result = session.solve(targets={TIP: target}, options=options)
    assert result.solver in SQP_NAMES
    assert result.message.startswith("start library: ")
    assert result.target_errors[TIP] < 1e-7
    model = problem.model
    assert np.all(result.q >= model.lower) and np.all(result.q <= model.upper)
    np.testing.assert_array_equal(result.q[problem.rest_indices],
                                  model.neutral[problem.rest_indices])
    # the next solve is warm: the library is not used
    nearby = session.solve(targets={TIP: target + 0.01}, options=options)
    assert "start library" not in nearby.message
    # after reset it is cold again, and the same call gives the same posture, bit for bit
    session.reset()
    again = session.solve(targets={TIP: target}, options=options)
    assert again.message.startswith("start library: ")
    np.testing.assert_array_equal(again.q, result.q)


def test_cold_objective_is_no_worse_than_ipopt_from_neutral(arm):
    problem, library, _, _ = arm
    options = P.SolverOptions(solver="compiled", start_library=library)
    ipopt = P.SolverOptions(solver="ipopt")
    session = problem.session()
    from_library = 0
    for target in _targets(problem.model, 8, seed=5):
        session.reset()
        ours = session.solve(targets={TIP: target}, options=options)
        oracle = problem.solve(targets={TIP: target}, initial=problem.model.neutral,
                               options=ipopt)
        # targets near the edge of the arm's reach (the spine held) may need the fallback
        from_library += ours.message.startswith("start library: ")
        assert ours.target_errors[TIP] < 1e-7
        assert ours.objective <= oracle.objective * (1 + 1e-6) + 1e-12, (
            target, ours.objective, oracle.objective)
    assert from_library >= 6


def test_the_python_sqp_uses_the_library_with_solver_auto(arm):
    problem, library, _, _ = arm
    target = _targets(problem.model, 1, seed=12)[0]
    result = problem.session().solve(targets={TIP: target},
                                     options=P.SolverOptions(start_library=library))
    assert result.solver == "sqp" and result.message.startswith("start library: ")
    assert result.target_errors[TIP] < 1e-7
    # IPOPT only: the library is not used
    plain = problem.session().solve(targets={TIP: target}, options=P.SolverOptions(
        solver="ipopt", start_library=library))
    assert plain.solver == "ipopt" and "start library" not in plain.message


def test_unreachable_target_falls_back_to_ipopt_and_says_so(arm):
    problem, library, _, _ = arm
    options = P.SolverOptions(solver="compiled", start_library=library)
    far = (2.0, -1.5, 1.2)                     # metres beyond the arm's reach
    result = problem.session().solve(targets={TIP: far}, options=options,
                                     allow_failure=True)
    assert result.solver == "ipopt"
    assert "start library: none of the 9 nearest postures converged" in result.message
    assert "IPOPT from the problem's initial posture" in result.message
    # the same outcome as IPOPT from neutral: the closest posture, reported INFEASIBLE
    oracle = problem.solve(targets={TIP: far}, initial=problem.model.neutral,
                           options=P.SolverOptions(solver="ipopt"), allow_failure=True)
    assert result.status is oracle.status is P.Status.INFEASIBLE
    assert result.target_errors[TIP] == pytest.approx(oracle.target_errors[TIP], abs=1e-6)


def test_a_library_for_another_problem_is_refused(arm, full_body):
    _, library, _, _ = arm
    options = P.SolverOptions(solver="compiled", start_library=library)
    target = {TIP: (0.4, -0.3, 1.1)}
    chain = P.PostureProblem(full_body, [P.Reach(TIP)], [P.Discomfort()],
                             free=["spine", "right_arm"])
    with pytest.raises(ProblemError, match=r"free DOF count differs \(library 9, problem 21"):
        chain.session().solve(targets=target, options=options)
    left = P.PostureProblem(full_body, [P.Reach("left_index_tip")], [P.Discomfort()],
                            free=["left_arm"])
    with pytest.raises(ProblemError, match=r"free DOFs differ .*StartLibrary.for_problem"):
        left.solve(targets={"left_index_tip": (0.4, 0.3, 1.1)}, options=options)
    two = P.PostureProblem(full_body, [P.Reach(TIP), P.Reach("right_thumb_tip")],
                           [P.Discomfort()], free=FREE)
    with pytest.raises(ProblemError, match=r"key size .* differs \(library 3, problem 6\)"):
        two.solve(targets={TIP: (0.4, -0.3, 1.1), "right_thumb_tip": (0.4, -0.3, 1.1)},
                  options=options)


def test_the_cache_returns_the_saved_library_bit_for_bit(arm, monkeypatch):
    problem, library, _, folder = arm
    monkeypatch.setenv(CACHE_ENV, str(folder))
    files = sorted(folder.glob("starts_*.npz"))
    assert len(files) == 1
    assert files[0].read_bytes() == library.to_bytes()
    calls: list[int] = []
    loaded = StartLibrary.for_problem(problem, samples=SAMPLES, seed=3,
                                      progress=lambda done, total: calls.append(done))
    assert calls == []                                  # loaded, not built
    assert loaded.to_bytes() == library.to_bytes()
    for name in ("keys", "x", "lam_g", "lam_x"):
        np.testing.assert_array_equal(getattr(loaded, name), getattr(library, name))
    # another seed is another library (another file)
    other = StartLibrary.for_problem(problem, samples=4, seed=4, refine=0, from_initial=False)
    assert len(sorted(folder.glob("starts_*.npz"))) == 2
    assert other.keys.shape[0] <= 4 and not np.array_equal(other.keys, library.keys[:4])


def test_for_problem_needs_reach_targets(full_body, tmp_path, monkeypatch):
    monkeypatch.setenv(CACHE_ENV, str(tmp_path))
    look = P.PostureProblem(full_body, [tasks.LookAt()], [P.Discomfort()],
                            free=["neck"])
    with pytest.raises(ProblemError, match=r"task 'look_at' \(LookAt\) is not one"):
        StartLibrary.for_problem(look, samples=2)
    with pytest.raises(ProblemError, match="samples is 0"):
        StartLibrary.for_problem(look, samples=0)
    assert list(tmp_path.iterdir()) == []


def test_refinement_keeps_each_entry_on_its_target_at_no_higher_objective(arm):
    problem, _, _, _ = arm
    raw = StartLibrary.for_problem(problem, samples=30, seed=8, refine=0, from_initial=False,
                                   cache=False)
    refined = StartLibrary.for_problem(problem, samples=30, seed=8, refine=1,
                                       from_initial=False, cache=False)
    np.testing.assert_array_equal(raw.keys, refined.keys)       # same samples, same order
    lower = 0
    for key, x_raw, x_new in zip(raw.keys, raw.x, refined.x, strict=True):
        p = problem.parameters({TIP: key})
        f_raw, f_new = (float(problem._terms_fn(x, p)[0].full().sum()) for x in (x_raw, x_new))
        assert f_new <= f_raw * (1 + 1e-9) + 1e-15
        assert problem._target_errors(x_new, p)[TIP] < 1e-7
        assert np.all(x_new >= problem._lbx) and np.all(x_new <= problem._ubx)
        lower += f_new < f_raw * (1 - 1e-6)
    assert lower >= 1          # random postures end in poor optima that neighbours improve


def test_a_thin_library_also_runs_ipopt_and_keeps_the_lower_optimum(arm):
    problem, library, _, _ = arm
    target = _targets(problem.model, 1, seed=11)[0]
    i = int(library.nearest(target)[0])
    one = StartLibrary(keys=library.keys[[i]], x=library.x[[i]], lam_g=library.lam_g[[i]],
                       lam_x=library.lam_x[[i]], layout=library.layout, neighbours=3)
    options = P.SolverOptions(solver="compiled", start_library=one)
    result = problem.session().solve(targets={TIP: target}, options=options)
    assert "fewer than 3 converged, so IPOPT from the problem's initial posture also ran" \
        in result.message
    # the lower of the two: the SQP from that one entry, and IPOPT from neutral
    alone = problem.session().solve(targets={TIP: target}, options=P.SolverOptions(
        solver="compiled", start_library=one.with_neighbours(1)))
    assert alone.message.startswith("start library: ") and "also ran" not in alone.message
    oracle = problem.solve(targets={TIP: target}, initial=problem.model.neutral,
                           options=P.SolverOptions(solver="ipopt"))
    assert result.objective == pytest.approx(min(alone.objective, oracle.objective),
                                             rel=1e-9, abs=1e-15)
    assert result.solver == ("ipopt" if oracle.objective < alone.objective else alone.solver)
    assert result.target_errors[TIP] < 1e-7
