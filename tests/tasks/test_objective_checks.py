"""Posture and motion problems check their objectives with one rule (tasks.assembly):
at least one, each a Measure, each once; the message names the problem and what to give."""

from __future__ import annotations

import pytest

from vitruvian.errors import ProblemError
from vitruvian.motion import MotionProblem
from vitruvian.posture import Discomfort, JointDisplacement, PostureProblem, Reach


@pytest.mark.parametrize("build, kind", [
    (lambda m, objectives: PostureProblem(m, [Reach("right_index_tip")], objectives,
                                          free=["right_arm"]), "posture"),
    (lambda m, objectives: MotionProblem(m, [Reach("right_index_tip")], objectives,
                                         free=["right_arm"], time_steps=5), "motion"),
])
def test_objectives_are_checked_alike(full_body, build, kind):
    with pytest.raises(ProblemError, match=f"a {kind} problem needs at least one objective"):
        build(full_body, [])
    with pytest.raises(ProblemError, match="is not a vitruvian.measures.Measure"):
        build(full_body, ["discomfort"])
    with pytest.raises(ProblemError, match="each measure may appear once among the objectives"):
        build(full_body, [Discomfort(), Discomfort(weight=2.0)])
    build(full_body, [Discomfort(), JointDisplacement(weight=0.1)])      # fine
