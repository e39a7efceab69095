"""Validation studies: predicted postures against captured people.

:mod:`vitruvian.validation.reaching` runs the seated-reaching protocol of issue 16 (captured
arm at the target against the arm predicted for the same fingertip target, for several
posture models); :mod:`vitruvian.validation.joint_angles` captures the arm's joint angles by
marker IK on the subject's scaled model, for a per-DOF comparison;
:mod:`vitruvian.validation.report` draws and writes it.

The package exports the study's steps and their records; the geometry (included and swivel
angles, lab axes) and the per-trial steps stay in :mod:`~vitruvian.validation.reaching` and
:mod:`~vitruvian.validation.joint_angles`.
"""

from vitruvian.validation.joint_angles import CapturedAngles, capture_joint_angles, scale_subject
from vitruvian.validation.reaching import (
    METRICS,
    SEATED_JOINTS,
    CapturedReach,
    PostureModel,
    ReachingStudy,
    Subject,
    TrialErrors,
    capture_reaches,
    posture_model,
    run_reaching_study,
)

__all__ = [
    "METRICS",
    "SEATED_JOINTS",
    "CapturedAngles",
    "CapturedReach",
    "PostureModel",
    "ReachingStudy",
    "Subject",
    "TrialErrors",
    "capture_joint_angles",
    "capture_reaches",
    "posture_model",
    "run_reaching_study",
    "scale_subject",
]
