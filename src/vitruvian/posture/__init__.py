"""Posture prediction (Abdel-Malek et al. 2006, §3): minimise human performance measures
subject to reach, orientation, joint-limit and collision constraints; advanced IK re-solves
warm-started.

>>> import vitruvian as vt
>>> model = vt.Model.from_anthropometry()
>>> problem = vt.posture.PostureProblem(model, tasks=[vt.posture.Reach("right_index_tip")],
...                                     objectives=[vt.posture.Discomfort(weight=1.0)],
...                                     free=["spine", "right_arm"])
>>> result = problem.solve(targets={"right_index_tip": (0.45, -0.25, 1.20)})
>>> result.status
<Status.CONVERGED: 'converged'>
"""

from vitruvian.posture.objectives import (
    DeltaPotentialEnergy,
    Discomfort,
    Effort,
    HumanLike,
    JointDisplacement,
    Vision,
)
from vitruvian.posture.problem import PostureProblem, measure_values
from vitruvian.posture.result import PostureResult, SolverOptions, Status
from vitruvian.posture.session import PostureSession
from vitruvian.posture.tasks import (
    BoxObstacle,
    CapsuleObstacle,
    Orientation,
    PlaneObstacle,
    Reach,
    SphereObstacle,
)

__all__ = [
    "BoxObstacle",
    "CapsuleObstacle",
    "DeltaPotentialEnergy",
    "Discomfort",
    "Effort",
    "HumanLike",
    "JointDisplacement",
    "Orientation",
    "PlaneObstacle",
    "PostureProblem",
    "PostureResult",
    "PostureSession",
    "Reach",
    "SolverOptions",
    "SphereObstacle",
    "Status",
    "Vision",
    "measure_values",
]
