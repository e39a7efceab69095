"""Motions started from a MotionLibrary, checked against IPOPT's optimum of the same NLP
(an independent solver with exact derivatives) on two different motions."""

from __future__ import annotations

import numpy as np
import pytest

from vitruvian.errors import InputError, ProblemError
from vitruvian.kinematics import Kinematics
from vitruvian.motion import MotionLibrary, MotionProblem
from vitruvian.posture import Discomfort, JointDisplacement, Reach

CENTRE = np.array([0.45, -0.25, 1.20])


def _check_against_ipopt(problem, library, targets, key):
    result = problem.solve(targets=targets, initial_guess=library)
    assert result.status.ok
    # the constraints are met: the path within its tolerance at every step, q within limits
    assert float(np.max(result.path_errors[key])) <= problem.path_tolerance * (1 + 1e-3)
    model = problem.model
    assert np.all(result.q >= model.lower - 1e-9) and np.all(result.q <= model.upper + 1e-9)
    tip = Kinematics(model, result.q[-1]).position(key)
    assert np.linalg.norm(tip - np.asarray(targets[key])) <= problem.path_tolerance
    ipopt = problem.ipopt_reference(targets)
    assert ipopt["success"]
    # within 1 % of IPOPT's optimum, or below it (either may find the better local minimum)
    assert result.objective <= ipopt["objective"] * 1.01 + 1e-12, (result.objective,
                                                                   ipopt["objective"])
    return result


def test_a_library_start_reaches_ipopts_optimum_on_the_discomfort_reach(full_body):
    problem = MotionProblem(full_body, [Reach("right_index_tip")], [Discomfort()],
                            free=["spine", "right_arm"], time_steps=15)
    library = MotionLibrary.grid(problem, "right_index_tip", centre=CENTRE, half_width=0.05,
                                 points=2)
    assert len(library) == 8 and library.build_time > 0
    targets = {"right_index_tip": tuple(CENTRE + np.array([0.02, -0.03, 0.01]))}
    _check_against_ipopt(problem, library, targets, "right_index_tip")


def test_a_library_start_reaches_ipopts_optimum_on_a_left_arm_reach(full_body):
    """Another motion: the left arm alone, joint displacement, another region and start."""
    start = full_body.neutral.copy()
    start[full_body.dof_index("left_elbow_flexion")] = 0.5
    problem = MotionProblem(full_body, [Reach("left_index_tip")], [JointDisplacement()],
                            free=["left_arm"], initial=start, time_steps=13,
                            control_points=7)
    centre = np.array([0.40, 0.30, 1.10])
    library = MotionLibrary.build(problem, [{"left_index_tip": tuple(centre + d)} for d in
                                            (np.zeros(3), np.array([0.04, 0.0, 0.0]),
                                             np.array([0.0, 0.04, 0.04]))])
    targets = {"left_index_tip": tuple(centre + np.array([0.02, 0.01, 0.02]))}
    result = _check_against_ipopt(problem, library, targets, "left_index_tip")
    np.testing.assert_allclose(result.q[0], start, atol=1e-12)


def test_a_library_solve_does_not_depend_on_what_was_solved_before(full_body):
    problem = MotionProblem(full_body, [Reach("right_index_tip")], [Discomfort()],
                            free=["spine", "right_arm"], time_steps=9)
    library = MotionLibrary.build(problem, [{"right_index_tip": tuple(CENTRE)}], refine=0)
    targets = {"right_index_tip": tuple(CENTRE + 0.02)}
    first = problem.solve(targets=targets, initial_guess=library)
    problem.solve(targets={"right_index_tip": tuple(CENTRE - 0.03)})
    again = problem.solve(targets=targets, initial_guess=library)
    np.testing.assert_array_equal(first.q, again.q)
    # the start is the entry's motion: solving at the entry's own target stays at it, in
    # fewer iterations than from the IK track
    own = problem.solve(targets={"right_index_tip": tuple(CENTRE)}, initial_guess=library)
    cold = problem.solve(targets={"right_index_tip": tuple(CENTRE)})
    assert own.objective == pytest.approx(library.entries[0].objective, rel=1e-3)
    assert own.iterations < cold.iterations


def test_a_saved_library_loads_to_the_same_starts(full_body, tmp_path):
    problem = MotionProblem(full_body, [Reach("right_index_tip")], [Discomfort()],
                            free=["spine", "right_arm"], time_steps=9)
    library = MotionLibrary.build(problem, [{"right_index_tip": tuple(CENTRE)},
                                            {"right_index_tip": tuple(CENTRE + 0.04)}],
                                  refine=0)
    path = library.save(tmp_path / "reach.json")
    loaded = MotionLibrary.load(problem, path)
    assert len(loaded) == 2
    for a, b in zip(library.entries, loaded.entries, strict=True):
        np.testing.assert_array_equal(a.x, b.x)
        np.testing.assert_array_equal(a.parameters, b.parameters)
        assert a.objective == b.objective
    targets = {"right_index_tip": tuple(CENTRE + 0.03)}
    np.testing.assert_array_equal(problem.solve(targets=targets, initial_guess=library).q,
                                  problem.solve(targets=targets, initial_guess=loaded).q)
    other = MotionProblem(full_body, [Reach("right_index_tip")], [Discomfort()],
                          free=["right_arm"], time_steps=9)
    with pytest.raises(ProblemError, match="built for another motion problem"):
        MotionLibrary.load(other, path)
    (tmp_path / "bad.json").write_text('{"format": "something else"}')
    with pytest.raises(InputError, match="is not a motion library"):
        MotionLibrary.load(problem, tmp_path / "bad.json")


def test_a_library_of_another_problem_is_refused(full_body):
    problem = MotionProblem(full_body, [Reach("right_index_tip")], [Discomfort()],
                            free=["spine", "right_arm"], time_steps=9)
    library = MotionLibrary.build(problem, [{"right_index_tip": tuple(CENTRE)}], refine=0)
    other = MotionProblem(full_body, [Reach("right_index_tip")], [Discomfort()],
                          free=["right_arm"], time_steps=9)
    with pytest.raises(ProblemError, match="built for another motion problem"):
        other.solve(targets={"right_index_tip": tuple(CENTRE)}, initial_guess=library)
    with pytest.raises(ProblemError, match="non-empty list of targets"):
        MotionLibrary.build(problem, [])
    with pytest.raises(ProblemError, match="refine must be"):
        MotionLibrary.build(problem, [{"right_index_tip": tuple(CENTRE)}], refine=-1)
    with pytest.raises(ProblemError, match="points must be"):
        MotionLibrary.grid(problem, "right_index_tip", centre=CENTRE, half_width=0.1, points=0)
