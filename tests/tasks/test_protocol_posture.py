"""The task and measure protocol in a posture problem: tasks and measures written in this file
alone (no edit to the problem builder), checked against closed-form kinematics of the
textbook elbow arm (Spong et al.) and against the built-in tasks they re-implement."""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any, ClassVar

import casadi
import numpy as np
import pytest
from tests.conftest import ARM3_LINKS

import vitruvian as vt
from vitruvian.errors import ProblemError, UnknownNameError
from vitruvian.measures import Measure
from vitruvian.posture import JointDisplacement, PostureProblem, Reach
from vitruvian.tasks import Context, Parameter, Task, Term


def _tip(q: np.ndarray) -> np.ndarray:
    """Closed-form tip of the elbow arm: d1 and α1 = 90°, then a2, a3."""
    d1, a2, a3 = ARM3_LINKS
    reach = a2 * math.cos(q[1]) + a3 * math.cos(q[1] + q[2])
    return np.array([math.cos(q[0]) * reach, math.sin(q[0]) * reach,
                     d1 + a2 * math.sin(q[1]) + a3 * math.sin(q[1] + q[2])])


INITIAL = np.array([0.3, 0.4, -0.6])


# ---------------------------------------------------------------------------- user tasks
@dataclass(frozen=True)
class TipOnTarget(Task):
    """Reach re-implemented by a user: the tip on a target given as a task parameter."""

    key: str | None = "mine"

    def parameters(self, context: Context) -> tuple[Parameter, ...]:
        return (Parameter("goal", 3, unit="m", describe="goal point",
                          example="(x, y, z)",
                          convert=lambda v, where: vt.geometry.as_vector3(v, where)),)

    def terms(self, context: Context, params: Mapping[str, Any]) -> tuple[Term, ...]:
        return (Term.equality(context.kinematics.position("tip") - params["goal"]),)


@dataclass(frozen=True)
class TipAbove(Task):
    """Keep the tip at or above a height [m] (an inequality with a default parameter)."""

    key: str | None = "above"

    def parameters(self, context: Context) -> tuple[Parameter, ...]:
        return (Parameter("height", 1, default=(0.0,), unit="m"),)

    def terms(self, context: Context, params: Mapping[str, Any]) -> tuple[Term, ...]:
        return (Term.inequality(context.kinematics.position("tip")[2] - params["height"]),)


@dataclass(frozen=True)
class PullTip(Task):
    """A cost task: weight · ‖tip − point‖² (a soft reach), point fixed in the task."""

    point: tuple[float, float, float] = (0.3, 0.2, 0.6)
    weight: float = 1.0
    key: str | None = "pull"

    def terms(self, context: Context, params: Mapping[str, Any]) -> tuple[Term, ...]:
        residual = context.kinematics.position("tip") - casadi.DM(self.point)
        return (Term.cost(casadi.sumsqr(residual), weight=self.weight),)


@dataclass(frozen=True)
class WaistDisplacement(Measure):
    """A user measure: the squared waist angle [rad²]."""

    name: ClassVar[str] = "waist_displacement"

    def value(self, model: vt.Model, q: Any, *, dofs: Any, q_initial: Any,
              look_at: Any) -> Any:
        return q[0] ** 2


DISPLACEMENT = (JointDisplacement(),)


def _problem(arm3: vt.Model, tasks: list[Task], objectives: Any = DISPLACEMENT,
             **kwargs: Any) -> PostureProblem:
    return PostureProblem(arm3, tasks, objectives, initial=INITIAL, **kwargs)


GOAL = _tip(np.array([0.8, 0.5, -0.9]))


def test_a_user_reach_task_gives_the_built_in_reach_posture(arm3):
    mine = _problem(arm3, [TipOnTarget()]).solve(values={"mine": {"goal": GOAL}})
    builtin = _problem(arm3, [Reach("tip")]).solve(targets={"tip": GOAL})
    np.testing.assert_allclose(_tip(mine.q), GOAL, atol=1e-8)      # closed-form FK
    np.testing.assert_allclose(mine.q, builtin.q, atol=1e-6)
    assert mine.objective == pytest.approx(builtin.objective, rel=1e-6)


def test_a_user_inequality_is_active_only_when_it_binds(arm3):
    # Minimising joint displacement alone gives q = 0 (neutral): tip at z = d1.
    d1 = ARM3_LINKS[0]
    free = _problem(arm3, [TipAbove()]).solve(values={"above": {"height": d1 - 0.1}})
    np.testing.assert_allclose(free.q, 0.0, atol=1e-6)
    bound = _problem(arm3, [TipAbove()]).solve(values={"above": {"height": d1 + 0.2}})
    assert _tip(bound.q)[2] == pytest.approx(d1 + 0.2, abs=1e-7)
    assert bound.max_violation < 1e-7


def test_a_cost_task_pulls_like_a_penalty_whose_error_falls_as_one_over_the_weight(arm3):
    point = np.array(PullTip().point)
    errors = []
    for weight in (1e2, 1e3):
        result = _problem(arm3, [PullTip(weight=weight)]).solve()
        errors.append(np.linalg.norm(_tip(result.q) - point))
        assert result.costs["pull"] == pytest.approx(weight * errors[-1] ** 2, rel=1e-6)
    # quadratic penalty: the remaining error is O(1/weight)
    assert errors[0] / errors[1] == pytest.approx(10.0, rel=0.1)


def test_a_user_measure_is_minimised_and_reported(arm3):
    result = _problem(arm3, [Reach("tip")], objectives=(WaistDisplacement(weight=2.0),)) \
        .solve(targets={"tip": GOAL})
    np.testing.assert_allclose(_tip(result.q), GOAL, atol=1e-8)
    # the waist angle that points the arm's plane at the goal is atan2(y, x): its square
    assert result.q[0] == pytest.approx(math.atan2(GOAL[1], GOAL[0]), abs=1e-6)
    assert result.costs["waist_displacement"] == pytest.approx(2.0 * result.q[0] ** 2,
                                                               rel=1e-9)


def test_task_parameter_errors_name_the_field(arm3):
    problem = _problem(arm3, [TipOnTarget()])
    with pytest.raises(ProblemError, match=r"no goal point given for \['mine'\]; pass "
                                           r"solve\(values="):
        problem.solve()
    with pytest.raises(ProblemError, match=r"goal for 'mine' has shape \(2,\)"):
        problem.solve(values={"mine": {"goal": (0.1, 0.2)}})
    with pytest.raises(UnknownNameError, match="mine"):
        problem.solve(values={"mien": {"goal": GOAL}})
    with pytest.raises(ProblemError, match="two tasks share a key"):
        _problem(arm3, [TipAbove(), TipAbove()])
    with pytest.raises(ProblemError, match="expected a vitruvian.tasks.Task"):
        _problem(arm3, ["tip"])


def test_terms_refuse_numbers_and_bad_bounds():
    with pytest.raises(ProblemError, match="CasADi expression"):
        Term.equality(np.zeros(3))
    with pytest.raises(ProblemError, match="lower 1.0 is above upper 0.0"):
        Term.inequality(casadi.SX.sym("a"), lower=1.0, upper=0.0)
    with pytest.raises(ProblemError, match="weight"):
        Term.cost(casadi.SX.sym("a"), weight=-1.0)


def test_the_five_reported_measures_come_from_one_registry(full_body):
    q = full_body.neutral + 0.05
    values = vt.posture.measure_values(full_body, q, q_initial=full_body.neutral)
    assert tuple(values) == vt.measures.REPORTED_MEASURES
    assert values["discomfort"] == pytest.approx(float(vt.measures.discomfort(full_body, q)))
    assert values["effort"] == pytest.approx(values["joint_displacement"])  # initial = neutral
    assert vt.posture.Discomfort is vt.measures.MEASURES["discomfort"]
    assert issubclass(vt.posture.HumanLike, Measure)


def test_a_registered_user_measure_is_known_by_name():
    from vitruvian.posture.objectives import objective_from_name

    try:
        vt.measures.register_measure(WaistDisplacement)
        assert objective_from_name("waist_displacement", 3.0) == WaistDisplacement(weight=3.0)
    finally:
        vt.measures.MEASURES.pop("waist_displacement", None)
    with pytest.raises(ProblemError, match="Did you mean 'discomfort'"):
        objective_from_name("discomfrot", 1.0)
