"""Validation studies: predicted postures against captured people.

:mod:`vitruvian.validation.reaching` runs the seated-reaching protocol of issue 16 (captured
arm at the target against the arm predicted for the same fingertip target, for several
posture models); :mod:`vitruvian.validation.joint_angles` captures the arm's joint angles by
marker IK on the subject's scaled model, for a per-DOF comparison;
:mod:`vitruvian.validation.report` draws and writes it.
"""

from vitruvian.validation.joint_angles import (
    ArmIK,
    CapturedAngles,
    capture_joint_angles,
    scale_subject,
    to_model_frame,
)
from vitruvian.validation.reaching import (
    METRICS,
    SEATED_JOINTS,
    ArmPoints,
    CapturedReach,
    PostureModel,
    ReachingStudy,
    Subject,
    TrialErrors,
    calibrate_shoulder_centres,
    capture_reach,
    capture_reaches,
    compare_arms,
    included_angle,
    lab_to_body,
    posture_model,
    predict_reach,
    reach_problem,
    run_reaching_study,
    seated_state,
    summarise,
    swivel_angle,
    task_of,
)

__all__ = ["METRICS", "SEATED_JOINTS", "ArmIK", "ArmPoints", "CapturedAngles", "CapturedReach",
           "PostureModel", "ReachingStudy", "Subject", "TrialErrors",
           "calibrate_shoulder_centres", "capture_joint_angles", "capture_reach",
           "capture_reaches", "compare_arms", "included_angle", "lab_to_body", "posture_model",
           "predict_reach", "reach_problem", "run_reaching_study", "scale_subject",
           "seated_state", "summarise", "swivel_angle", "task_of", "to_model_frame"]
