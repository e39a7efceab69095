"""Motion prediction (Abdel-Malek et al. 2006, §4–5): B-spline joint trajectories along a
minimum-jerk end-effector path (kinematic), or minimising joint torques (dynamic), one NLP per
motion.

>>> import vitruvian as vt
>>> from vitruvian.motion import MotionProblem
>>> model = vt.Model.from_anthropometry()
>>> problem = MotionProblem(model, [vt.posture.Reach("right_index_tip")],
...                         free=["spine", "right_arm"], time_steps=11)
>>> result = problem.solve(targets={"right_index_tip": (0.45, -0.25, 1.2)})
>>> result.status.ok, float(result.path_errors["right_index_tip"].max()) < 1e-3
(True, True)
"""

from vitruvian.io.motion_file import MotionData, motion_to_dict, read_motion, write_motion
from vitruvian.motion.bspline import BSplineBasis, clamped_uniform_knots, cox_de_boor
from vitruvian.motion.library import LibraryEntry, MotionLibrary
from vitruvian.motion.objectives import MotionMeasure, TorqueEffort
from vitruvian.motion.path import MinimumJerkPath, minimum_jerk_profile
from vitruvian.motion.problem import MotionProblem, frame_measures
from vitruvian.motion.result import MotionOptions, MotionResult
from vitruvian.motion.session import MotionSession
from vitruvian.motion.steps import At, MotionContext

__all__ = [
           "At",
           "BSplineBasis",
           "LibraryEntry",
           "MinimumJerkPath",
           "MotionContext",
           "MotionData",
           "MotionLibrary",
           "MotionMeasure",
           "MotionOptions",
           "MotionProblem",
           "MotionResult",
           "MotionSession",
           "TorqueEffort",
           "clamped_uniform_knots",
           "cox_de_boor",
           "frame_measures",
           "minimum_jerk_profile",
           "motion_to_dict",
           "read_motion",
           "write_motion",
]
