"""The task and measure protocol in a motion problem: tasks and measures written in this file
alone (no edit to the problem builder) work at every time step or at chosen times, checked
against closed-form kinematics of the textbook elbow arm and a closed-form optimal motion."""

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
from vitruvian.errors import ProblemError
from vitruvian.motion import At, MotionMeasure, MotionProblem, TorqueEffort
from vitruvian.posture import JointDisplacement, Orientation, Reach
from vitruvian.tasks import Context, Parameter, Task, Term


def _tip(q: np.ndarray) -> np.ndarray:
    """Closed-form tip of the elbow arm (Spong et al.: d1, α1 = 90°, then a2, a3), (..., 3)."""
    d1, a2, a3 = ARM3_LINKS
    q1, q2, q3 = q[..., 0], q[..., 1], q[..., 2]
    reach = a2 * np.cos(q2) + a3 * np.cos(q2 + q3)
    return np.stack([np.cos(q1) * reach, np.sin(q1) * reach,
                     d1 + a2 * np.sin(q2) + a3 * np.sin(q2 + q3)], axis=-1)


def _hand_x(q: np.ndarray) -> np.ndarray:
    """Closed-form x axis of the hand frame (along a3), (..., 3)."""
    q1, q23 = q[..., 0], q[..., 1] + q[..., 2]
    return np.stack([np.cos(q1) * np.cos(q23), np.sin(q1) * np.cos(q23), np.sin(q23)], axis=-1)


GOAL_Q = np.array([0.8, 0.5, -0.9])


def _arm_problem(arm3: vt.Model, tasks: list[Task],
                 objectives: tuple[Any, ...] = (JointDisplacement(),),
                 **kwargs: Any) -> MotionProblem:
    options: dict[str, Any] = {"free": ["arm"], "initial": np.zeros(3), "time_steps": 11,
                               "control_points": 7}
    options.update(kwargs)
    return MotionProblem(arm3, tasks, objectives, **options)


# ---------------------------------------------------------------------------- user tasks
@dataclass(frozen=True)
class TipAbove(Task):
    """Keep the arm's tip above a height (a parameter, [m])."""

    key: str | None = "tip_above"

    def parameters(self, context: Context) -> tuple[Parameter, ...]:
        return (Parameter("height", 1, default=(0.0,), unit="m"),)

    def terms(self, context: Context, params: Mapping[str, Any]) -> tuple[Term, ...]:
        z = context.kinematics.position("tip")[2]
        return (Term.inequality(z - params["height"], lower=0.0),)


@dataclass(frozen=True)
class TipNear(Task):
    """A cost: the squared distance of the tip from a point (weight 2)."""

    point: tuple[float, float, float] = (0.3, 0.3, 0.6)
    key: str | None = "tip_near"

    def terms(self, context: Context, params: Mapping[str, Any]) -> tuple[Term, ...]:
        e = context.kinematics.position("tip") - casadi.DM(self.point)
        return (Term.cost(casadi.sumsqr(e), weight=2.0),)


@dataclass(frozen=True)
class Acceleration(MotionMeasure):
    """∫ Σ q̈_i² dt over the free DOFs, written as a residual."""

    name: ClassVar[str] = "acceleration"

    def residual(self, context: Any) -> Any:
        return casadi.vertcat(*[context.ddq[int(i)] for i in context.free])


@dataclass(frozen=True)
class TipHeight(vt.measures.Measure):
    """A posture measure: the squared height of the tip [m²]."""

    name: ClassVar[str] = "tip_height"

    def value(self, model: Any, q: Any, *, dofs: Any, q_initial: Any, look_at: Any) -> Any:
        return vt.kinematics.position(model, q, "tip")[2] ** 2


def test_closed_form_kinematics_match_the_library(arm3, rng):
    q = rng.uniform(-1.0, 1.0, (5, 3))
    np.testing.assert_allclose(_tip(q), vt.kinematics.position(arm3, q, "tip"), atol=1e-12)


def test_reach_at_the_last_time_only_equals_the_end_path_mode(arm3):
    """``At(Reach, time=T)`` is the same NLP as the keyword ``path="end"``: same motion."""
    goal = _tip(GOAL_Q)
    timed = _arm_problem(arm3, [At(Reach("tip"), time=1.0)])
    keyword = _arm_problem(arm3, [Reach("tip")], path="end")
    a = timed.solve(targets={"tip": goal})
    b = keyword.solve(targets={"tip": goal})
    assert a.status.ok and b.status.ok
    assert np.linalg.norm(_tip(a.q[-1]) - goal) <= timed.path_tolerance
    assert a.objective == pytest.approx(b.objective, rel=1e-6)
    np.testing.assert_allclose(a.q, b.q, atol=1e-6)
    # free before the end: the tip leaves the straight line to the goal
    straight = _tip(a.q[0]) + np.outer(np.linspace(0, 1, len(a.q)), goal - _tip(a.q[0]))
    assert np.max(np.linalg.norm(_tip(a.q) - straight, axis=1)) > 1e-2


def test_a_via_point_at_a_time_and_the_goal_at_the_end(arm3):
    via, goal = _tip(np.array([0.3, 0.9, -0.2])), _tip(GOAL_Q)
    problem = _arm_problem(arm3, [At(Reach("tip", key="via"), time=0.5),
                                  At(Reach("tip", key="goal"), time=1.0)])
    result = problem.solve(targets={"via": via, "goal": goal})
    assert result.status.ok
    half = int(np.flatnonzero(np.isclose(result.times, 0.5))[0])
    assert np.linalg.norm(_tip(result.q[half]) - via) <= problem.path_tolerance
    assert np.linalg.norm(_tip(result.q[-1]) - goal) <= problem.path_tolerance
    # the splines pass the via point between steps as well: 0.5 s evaluated directly
    q_half, _, _ = result.evaluate([0.5])
    assert np.linalg.norm(_tip(q_half[0]) - via) <= problem.path_tolerance


def test_an_orientation_at_the_end_of_a_motion(arm3):
    direction = _hand_x(GOAL_Q)
    problem = _arm_problem(arm3, [At(Orientation("hand", axis=(1, 0, 0),
                                                 direction=tuple(direction)), steps=-1)])
    result = problem.solve()
    assert result.status.ok
    angle = math.acos(min(1.0, float(_hand_x(result.q[-1]) @ direction)))
    assert angle < 1e-3


def test_a_user_inequality_holds_at_every_step_and_binds(arm3):
    goal = _tip(GOAL_Q)
    free = _arm_problem(arm3, [At(Reach("tip"), time=1.0)]).solve(targets={"tip": goal})
    heights = _tip(free.q)[:, 2]
    ends = min(heights[0], heights[-1])
    assert heights.min() < ends - 0.01              # the free motion dips below its ends
    limit = heights.min() + 0.7 * (ends - heights.min())
    problem = _arm_problem(arm3, [At(Reach("tip"), time=1.0), TipAbove()])
    result = problem.solve(targets={"tip": goal}, values={"tip_above": {"height": limit}})
    assert result.status.ok
    tip = _tip(result.q)
    assert np.all(tip[:, 2] >= limit - 1e-6)
    assert tip[:, 2].min() < limit + 1e-4           # it binds
    assert np.linalg.norm(tip[-1] - goal) <= problem.path_tolerance
    with pytest.raises(ProblemError, match="height for 'tip_above'"):
        problem.solve(targets={"tip": goal}, values={"tip_above": {"height": (1.0, 2.0)}})


def test_a_user_cost_is_averaged_over_the_steps(arm3):
    goal = _tip(GOAL_Q)
    task = TipNear()
    problem = _arm_problem(arm3, [At(Reach("tip"), time=1.0), task])
    result = problem.solve(targets={"tip": goal})
    assert result.status.ok
    # averaged over the steps where the task applies (all), as a posture measure
    d2 = np.sum((_tip(result.q) - np.array(task.point)) ** 2, axis=1)
    expected = 2.0 * np.mean(d2)
    assert result.costs["tip_near"] == pytest.approx(expected, rel=1e-9)


def test_a_user_posture_measure_is_averaged_over_the_steps(arm3):
    goal = _tip(GOAL_Q)
    problem = _arm_problem(arm3, [At(Reach("tip"), time=1.0)],
                           objectives=(JointDisplacement(), TipHeight(weight=3.0)))
    result = problem.solve(targets={"tip": goal})
    assert result.status.ok
    expected = 3.0 * np.mean(_tip(result.q)[:, 2] ** 2)
    assert result.costs["tip_height"] == pytest.approx(expected, rel=1e-9)


@dataclass(frozen=True)
class Speed(MotionMeasure):
    """∫ Σ q̇_i² dt over the free DOFs, written as an integrand (exact curvature)."""

    name: ClassVar[str] = "speed"

    def integrand(self, context: Any) -> Any:
        return casadi.sumsqr(casadi.vertcat(*[context.dq[int(i)] for i in context.free]))


def test_a_measure_of_the_rates_gets_exact_derivatives(arm3, rng):
    """Gradient and Hessian of the assembled objective against central differences: the
    integrand is quadratic in the design variables, so its Hessian is exact and constant."""
    problem = _arm_problem(arm3, [At(Reach("tip"), time=1.0)], objectives=(Speed(),))
    session = problem.session()
    P, _ = problem.step_parameters({"tip": _tip(GOAL_Q)})
    p = problem.pack(P, 1.0)
    x = rng.uniform(-0.5, 0.5, problem.n_variables)
    f, grad, _, _, H = session.derivatives(x, p, np.zeros(problem._lbg.size))
    assert f == pytest.approx(session.evaluate(x, p)[0], rel=1e-12)
    h = 1e-6
    basis = np.eye(x.size)
    fd = np.array([(session.evaluate(x + h * e, p)[0] - session.evaluate(x - h * e, p)[0])
                   / (2 * h) for e in basis])
    np.testing.assert_allclose(grad, fd, rtol=1e-6, atol=1e-8)
    fd_h = np.column_stack([(session.derivatives(x + h * e, p, np.zeros(problem._lbg.size))[1]
                             - session.derivatives(x - h * e, p,
                                                   np.zeros(problem._lbg.size))[1]) / (2 * h)
                            for e in basis])
    np.testing.assert_allclose(H, fd_h, rtol=1e-5, atol=1e-6)
    result = problem.solve(targets={"tip": _tip(GOAL_Q)})
    assert result.status.ok
    _, dq, _ = result.evaluate(np.linspace(0.0, 1.0, 2001))
    integral = np.trapezoid(np.sum(dq**2, axis=1), dx=1.0 / 2000)
    assert result.costs["speed"] == pytest.approx(integral, rel=2e-2)   # trapezoid, 11 steps


def _pendulum() -> vt.Model:
    from tests.dynamics.test_rnea import _pendulum as pendulum

    return pendulum(2.0, 0.7)


def test_a_user_motion_measure_finds_the_minimum_acceleration_cubic():
    """Closed form: the minimum of ∫θ̈² dt from rest to rest over T is the cubic
    θ = Θ(3s² − 2s³), with the value 12 Θ² / T³ (Euler–Lagrange: θ⁗ = 0)."""
    model = _pendulum()
    T, Theta = 1.3, 1.0
    tip = vt.kinematics.position(model, np.array([Theta]), "tip")
    problem = MotionProblem(model, [At(Reach("tip"), steps=-1)], [Acceleration()],
                            free=["arm"], initial=np.zeros(1), duration=T, time_steps=81,
                            path_tolerance=1e-5)
    result = problem.solve(targets={"tip": tip})
    s = result.times / T
    np.testing.assert_allclose(result.q[:, 0], Theta * (3 * s**2 - 2 * s**3), atol=2e-3)
    assert result.costs["acceleration"] == pytest.approx(12 * Theta**2 / T**3, rel=5e-3)


def test_torque_effort_is_a_measure_and_static_in_a_posture():
    """τ = m g l sin θ for the pendulum held still (closed form)."""
    model = _pendulum()
    effort = TorqueEffort()
    assert isinstance(effort, vt.measures.Measure)
    theta = np.linspace(-1.0, 1.0, 5)[:, None]
    value = effort.value(model, theta, dofs=None, q_initial=None, look_at=None)
    np.testing.assert_allclose(value, (2.0 * 9.81 * 0.7 * np.sin(theta[:, 0])) ** 2,
                               rtol=1e-12, atol=1e-20)


def test_a_time_between_steps_is_refused_with_the_nearest_steps(arm3):
    with pytest.raises(ProblemError, match=r"not a time step .*nearest are 0.3, 0.4 s"):
        _arm_problem(arm3, [At(Reach("tip"), time=0.33)])
    with pytest.raises(ProblemError, match="either time"):
        At(Reach("tip"))
    with pytest.raises(ProblemError, match="motion problems"):
        vt.posture.PostureProblem(arm3, [At(Reach("tip"), time=1.0)], [JointDisplacement()],
                                  free=["arm"])


@pytest.mark.slow
def test_the_extending_docs_motion_example_runs_and_meets_its_targets(
        capsys: pytest.CaptureFixture[str]) -> None:
    """docs/extending.md: the shelf task and the head measure of the posture example, with a
    motion measure written there, in a motion (two full-body NLPs: slow)."""
    import re
    from pathlib import Path

    doc = Path(__file__).resolve().parents[2] / "docs" / "extending.md"
    blocks = re.findall(r"```python\n(.*?)```", doc.read_text(encoding="utf-8"), re.S)
    motion_blocks = [b for b in blocks if "MotionProblem(" in b]
    assert len(motion_blocks) == 1
    namespace: dict[str, Any] = {"__name__": "extending_motion_example"}
    exec(compile(blocks[0], str(doc), "exec", dont_inherit=True), namespace)  # noqa: S102
    exec(compile(motion_blocks[0], str(doc), "exec", dont_inherit=True), namespace)  # noqa: S102
    motion, moved = namespace["motion"], namespace["moved"]
    model = namespace["model"]
    assert moved.status.ok
    tip = vt.kinematics.position(model, moved.q, "left_index_tip")
    half = int(np.flatnonzero(np.isclose(moved.times, 0.5))[0])
    assert np.linalg.norm(tip[half] - (0.35, 0.30, 1.00)) <= motion.path_tolerance
    assert np.linalg.norm(tip[-1] - (0.45, 0.25, 1.10)) <= motion.path_tolerance
    assert {"discomfort", "head_level", "acceleration"} <= set(moved.costs)
    assert "right index tip at" in capsys.readouterr().out
