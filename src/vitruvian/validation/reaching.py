r"""Seated reaching: predicted arm postures against captured people (the issue 16 protocol).

For each captured reach:

1. **Capture.** The anatomical landmarks (greater tubercle GTH, epicondyles LEP/MEP, styloids
   SPR/SPU) are calibrated on their marker clusters in the static trial and rebuilt in the
   reach from the clusters (CAST, Cappozzo, Catani, Della Croce & Leardini 1995, Clin Biomech
   10(4):171–178; :mod:`vitruvian.mocap.landmarks`). Elbow = epicondyle midpoint, wrist =
   styloid midpoint (ISB, Wu et al. 2005, J Biomech 38(5):981–992), shoulder = the marker
   set's glenohumeral centre, calibrated in the static trial on the acromion cluster and
   rebuilt from it (:func:`calibrate_shoulder_centres`). The *start* is the first frame with
   every cluster and the fingertip seen, the *end* (the posture at the target) the last such
   frame.
2. **Body axes.** Lab vectors are turned into the body's (x forward, y left, z up) by a turn
   about the vertical: ``facing`` names the lab direction the subject faces (UE-ADL: +y).
3. **Reference.** Every captured point is expressed relative to the shoulder reference at the
   start: the glenohumeral centre (``shoulder_reference="centre"``, the default) or the
   greater-tubercle marker (``"tubercle"``, the issue's wording). The model's
   ``right_shoulder`` is a joint centre, so the centre is the like-for-like reference: the
   tubercle lies 31 mm lateral of the centre in the static trial, and at the start of a reach
   5.6–5.8 cm from it on ADL001 (the upper-arm cluster slides over the humerus), shifting the
   target and every compared point (docs/validation.md compares both).
4. **Prediction.** The model built from sex, stature and mass sits as in
   ``examples/tasks/seated.json`` (:data:`SEATED_JOINTS`); only the reaching arm's DOF group
   is free (``free: [right_arm]``); the target of its index fingertip is the model's
   shoulder landmark at that posture plus the captured fingertip at the end relative to the
   reference. Predicted points are relative to the model's shoulder at the seated posture.
5. **Metrics** (:class:`TrialErrors`): distances between predicted and captured elbow and
   wrist [m]; the shoulder's displacement from start to end (predicted against captured
   glenohumeral centre) [m]; the included angle between upper arm and forearm
   (:func:`included_angle`) and the elbow swivel angle (:func:`swivel_angle`) [rad].

The swivel angle (the elbow's rotation about the shoulder–wrist line, Kang, He & Helms
Tillery 2005; Kim, Rosen et al. 2012) is defined here with an explicit zero
and sign: zero when the elbow lies straight *below* the shoulder–wrist line (in the vertical
plane through that line); positive when the elbow swings *outward*, away from the body's
midline (for the right arm: a left-handed turn about the shoulder→wrist axis; for the left arm
the mirror image, so both sides read the same).
"""

from __future__ import annotations

import re
import statistics
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any, Literal

import numpy as np

from vitruvian.errors import InputError, ProblemError
from vitruvian.kinematics import Kinematics
from vitruvian.measures import Measure
from vitruvian.mocap.landmarks import (
    LandmarkCalibration,
    calibrate_landmarks,
    joint_centres,
    rebuild_landmarks,
    static_positions,
)
from vitruvian.mocap.markerset import MarkerSet, read_marker_set
from vitruvian.model import Model, State
from vitruvian.posture.objectives import OBJECTIVES, objective_from_name
from vitruvian.posture.problem import PostureProblem
from vitruvian.tasks import Reach

if TYPE_CHECKING:
    from vitruvian.validation.joint_angles import CapturedAngles

#: The seated posture of ``examples/tasks/seated.json`` (hips and knees at 90°, forearms over
#: the thighs) [rad, m]; a test keeps the two equal.
SEATED_JOINTS: Mapping[str, float] = {
    "pelvis_tz": -0.385,
    "right_hip_flexion": 1.5708,
    "left_hip_flexion": 1.5708,
    "right_knee_flexion": 1.5708,
    "left_knee_flexion": 1.5708,
    "right_shoulder_flexion": 0.35,
    "right_elbow_flexion": 1.1,
    "left_shoulder_flexion": 0.35,
    "left_elbow_flexion": 1.1,
}

Facing = Literal["+x", "-x", "+y", "-y"]
Side = Literal["right", "left"]
ShoulderReference = Literal["tubercle", "centre"]
#: The study's metrics: name → unit at the edges ("cm" for distances, "deg" for angles).
METRICS: Mapping[str, str] = {"elbow_error": "cm", "wrist_error": "cm", "shoulder_error": "cm",
                              "included_angle_error": "deg", "swivel_error": "deg"}
_TASK_PATTERNS = (("forward", re.compile(r"FR\d*$", re.IGNORECASE)),
                  ("across", re.compile(r"AR\d*$", re.IGNORECASE)))


# ---------------------------------------------------------------------------- geometry
def included_angle(shoulder: Any, elbow: Any, wrist: Any) -> Any:
    """Included angle [rad] between the upper arm (shoulder → elbow) and the forearm
    (elbow → wrist): 0 for a straight arm, π/2 for a right-angled elbow.

    Args:
        shoulder, elbow, wrist: Points (..., 3) [m].
    """
    upper = np.asarray(elbow, dtype=float) - np.asarray(shoulder, dtype=float)
    fore = np.asarray(wrist, dtype=float) - np.asarray(elbow, dtype=float)
    cross = np.linalg.norm(np.cross(upper, fore), axis=-1)
    return np.arctan2(cross, np.sum(upper * fore, axis=-1))


def swivel_angle(shoulder: Any, elbow: Any, wrist: Any, *, side: Side = "right",
                 up: Sequence[float] = (0.0, 0.0, 1.0)) -> Any:
    r"""Swivel angle [rad] of the elbow about the shoulder–wrist line (module docstring).

    With :math:`a` the unit shoulder→wrist axis, :math:`u` the unit component of the downward
    direction perpendicular to :math:`a`, and :math:`v = \pm u \times a` (``+`` right arm:
    :math:`u \times a` points to the body's right when the arm reaches forward), the angle is
    :math:`\operatorname{atan2}(d \cdot v, d \cdot u)` for :math:`d` the shoulder→elbow
    vector: 0 with the elbow straight below the line, positive outward, in (−π, π].

    Args:
        shoulder, elbow, wrist: Points (..., 3) [m] in body axes (x forward, y left, z up).
        side: The arm's side (sets the outward sign).
        up: The upward direction.

    Raises:
        ProblemError: the shoulder–wrist line is vertical (the zero is undefined).
    """
    s = np.asarray(shoulder, dtype=float)
    d = np.asarray(elbow, dtype=float) - s
    axis = np.asarray(wrist, dtype=float) - s
    axis = axis / np.linalg.norm(axis, axis=-1, keepdims=True)
    down = -np.asarray(up, dtype=float) / np.linalg.norm(up)
    u = down - np.sum(down * axis, axis=-1, keepdims=True) * axis
    norm = np.linalg.norm(u, axis=-1, keepdims=True)
    if np.any(norm < 1e-9):
        raise ProblemError("swivel angle: the shoulder-wrist line is vertical, so the zero "
                           "(elbow straight below the line) is undefined.")
    u = u / norm
    v = np.cross(u, axis) * (1.0 if side == "right" else -1.0)
    return np.arctan2(np.sum(d * v, axis=-1), np.sum(d * u, axis=-1))


def lab_to_body(facing: Facing) -> np.ndarray:
    """Rotation (3, 3) taking lab vectors (z up) into body axes (x forward, y left, z up) for a
    subject facing the lab direction ``facing``."""
    forward = {"+x": (1.0, 0.0), "-x": (-1.0, 0.0), "+y": (0.0, 1.0), "-y": (0.0, -1.0)}
    if facing not in forward:
        raise InputError(f"facing {facing!r} is not a lab direction; expected one of "
                         f"{', '.join(forward)}.")
    fx, fy = forward[facing]
    # rows: body x (forward), body y (left = up × forward), body z (up), in lab coordinates
    return np.array([[fx, fy, 0.0], [-fy, fx, 0.0], [0.0, 0.0, 1.0]])


def task_of(trial_name: str) -> str:
    """The reach task a trial name states: ``"forward"`` (``...FR1``), ``"across"``
    (``...AR1``), else ``"other"``."""
    stem = re.sub(r"\.(csv|c3d|trc)(\.gz)?$", "", trial_name, flags=re.IGNORECASE)
    for task, pattern in _TASK_PATTERNS:
        if pattern.search(stem):
            return task
    return "other"


# ---------------------------------------------------------------------------- data
@dataclass(frozen=True)
class Subject:
    """The captured person: what the model is built from.

    Attributes:
        sex: ``"female"`` or ``"male"``.
        stature: [m].
        body_mass: [kg].
    """

    sex: Literal["female", "male"]
    stature: float
    body_mass: float

    def __post_init__(self) -> None:
        if self.sex not in ("female", "male"):
            raise InputError(f"sex {self.sex!r} is not known; expected 'female' or 'male'.")
        if not 0.5 <= self.stature <= 2.5:
            raise InputError(f"stature {self.stature!r} m is outside 0.5-2.5 m. Was it given in "
                             f"millimetres or centimetres?")
        if not 10.0 <= self.body_mass <= 300.0:
            raise InputError(f"body mass {self.body_mass!r} kg is outside 10-300 kg.")

    def model(self) -> Model:
        """The model built from sex, stature and mass."""
        return Model.from_anthropometry(sex=self.sex, stature=self.stature,
                                        body_mass=self.body_mass)


@dataclass(frozen=True)
class ArmPoints:
    """One arm posture in body axes, relative to the shoulder reference at the start [m].

    Attributes:
        shoulder_start: Glenohumeral centre at the start (3,).
        shoulder: Glenohumeral centre at the end (3,).
        elbow, wrist, fingertip: At the end (3,).
    """

    shoulder_start: np.ndarray
    shoulder: np.ndarray
    elbow: np.ndarray
    wrist: np.ndarray
    fingertip: np.ndarray

    def __post_init__(self) -> None:
        for name in ("shoulder_start", "shoulder", "elbow", "wrist", "fingertip"):
            value = np.array(getattr(self, name), dtype=float)
            if value.shape != (3,) or not np.all(np.isfinite(value)):
                raise InputError(f"arm point {name!r} is {value!r}; expected a finite 3-vector "
                                 f"(m).")
            value.setflags(write=False)
            object.__setattr__(self, name, value)

    def included_angle(self) -> float:
        """[rad], :func:`included_angle`."""
        return float(included_angle(self.shoulder, self.elbow, self.wrist))

    def swivel_angle(self, side: Side = "right") -> float:
        """[rad], :func:`swivel_angle`."""
        return float(swivel_angle(self.shoulder, self.elbow, self.wrist, side=side))

    def to_dict(self) -> dict[str, list[float]]:
        """Points in metres, rounded to 0.1 mm."""
        return {name: [round(float(v), 4) for v in getattr(self, name)]
                for name in ("shoulder_start", "shoulder", "elbow", "wrist", "fingertip")}


@dataclass(frozen=True)
class CapturedReach:
    """A captured reach reduced to the arm at its end.

    Attributes:
        trial: The trial's name (file name without folders and suffixes).
        task: ``"forward"``, ``"across"`` or ``"other"``.
        arm: The captured arm (:class:`ArmPoints`).
        start_frame, end_frame: The frames used (0-based).
        side: The reaching arm.
        origin: The shoulder reference at the start, lab axes (3,) [m] (None: not known).
        facing: The lab direction the subject faces.
    """

    trial: str
    task: str
    arm: ArmPoints
    start_frame: int
    end_frame: int
    side: Side = "right"
    origin: np.ndarray | None = None
    facing: Facing = "+y"


def _side_letter(side: Side) -> str:
    return "R" if side == "right" else "L"


def capture_reach(calibration: Any, marker_set: MarkerSet, trial: Any, *, name: str,
                  task: str | None = None, side: Side = "right", facing: Facing = "+y",
                  shoulder_reference: ShoulderReference = "centre",
                  fingertip: str | None = None) -> CapturedReach:
    """Reduce a captured reach to the arm at its end (module docstring, steps 1–3).

    Args:
        calibration: Landmarks on clusters from the static trial
            (:func:`vitruvian.mocap.landmarks.calibrate_landmarks`).
        marker_set: The protocol (clusters, landmarks, joint centres).
        trial: A :class:`vitruvian.io.MarkerTrial`-like object (``names``, ``positions``
            (n, m, 3) [m]).
        name: The trial's name (its task is read from it unless ``task`` is given).
        side: The reaching arm.
        facing: The lab direction the subject faces.
        shoulder_reference: ``"tubercle"`` (the GTH marker) or ``"centre"`` (glenohumeral).
        fingertip: The fingertip marker (default ``RFTP``/``LFTP``).

    Raises:
        InputError: a marker the protocol needs is missing, or no frame sees them all.
    """
    letter = _side_letter(side)
    tip = fingertip or f"{letter}FTP"
    names = list(trial.names)
    if tip not in names:
        raise InputError(f"trial {name!r} has no fingertip marker {tip!r} (it has "
                         f"{len(names)} markers); give --fingertip.")
    positions = np.asarray(trial.positions, dtype=float)
    landmarks = rebuild_landmarks(calibration, names, positions)
    points: dict[str, np.ndarray] = dict(landmarks)
    for k, marker in enumerate(names):
        points.setdefault(marker, positions[:, k])
    centres = joint_centres(marker_set, points)
    tubercle = f"{letter}GTH"
    # the glenohumeral centre: rebuilt from the girdle's cluster when it was calibrated there
    # (capture_reaches does), else the marker set's formula per frame
    shoulder = landmarks.get(f"{side}_shoulder", centres.get(f"{side}_shoulder"))
    found = {"shoulder": shoulder, "elbow": centres.get(f"{side}_elbow"),
             "wrist": centres.get(f"{side}_wrist"), "tubercle": landmarks.get(tubercle),
             "fingertip": positions[:, names.index(tip)]}
    needed: dict[str, np.ndarray] = {}
    for what, value in found.items():
        if value is None:
            raise InputError(f"marker set {marker_set.name!r} gives no {side} {what} "
                             f"(expected the joint centre '{side}_{what}' or landmark "
                             f"{tubercle!r}).")
        needed[what] = np.asarray(value)
    seen = np.all([np.all(np.isfinite(v), axis=-1) for v in needed.values()], axis=0)
    frames = np.flatnonzero(seen)
    if len(frames) == 0:
        raise InputError(f"trial {name!r}: no frame shows the {side} arm's clusters and "
                         f"{tip!r} together.")
    start, end = int(frames[0]), int(frames[-1])
    R = lab_to_body(facing)
    reference_name = "tubercle" if shoulder_reference == "tubercle" else "shoulder"
    if shoulder_reference not in ("tubercle", "centre"):
        raise InputError(f"shoulder reference {shoulder_reference!r}: expected 'tubercle' or "
                         f"'centre'.")
    origin = needed[reference_name][start]

    def body(point: np.ndarray) -> np.ndarray:
        return R @ (point - origin)

    arm = ArmPoints(shoulder_start=body(needed["shoulder"][start]),
                    shoulder=body(needed["shoulder"][end]), elbow=body(needed["elbow"][end]),
                    wrist=body(needed["wrist"][end]), fingertip=body(needed["fingertip"][end]))
    return CapturedReach(trial=name, task=task or task_of(name), arm=arm, start_frame=start,
                         end_frame=end, side=side, origin=np.array(origin, dtype=float),
                         facing=facing)


def _girdle_cluster(marker_set: MarkerSet, side: Side, fallback: str) -> str:
    """The cluster whose markers ride on the side's clavicle (the acromion cluster), else
    ``fallback``."""
    segment = {m.name: m.segment for m in marker_set.markers}
    for cluster, members in marker_set.clusters.items():
        if members and all(segment.get(m) == f"{side}_clavicle" for m in members):
            return cluster
    return fallback


def calibrate_shoulder_centres(marker_set: MarkerSet, static: Mapping[str, np.ndarray]
                               ) -> LandmarkCalibration:
    """:func:`~vitruvian.mocap.landmarks.calibrate_landmarks`, plus each side's glenohumeral
    centre (the marker set's joint centre in the static trial) as a landmark on the shoulder
    girdle's cluster (the acromion cluster: markers on the side's clavicle segment; else the
    cluster of the greater tubercle).

    The centre of the humeral head stays fixed on the scapula's glenoid, so it is rebuilt from
    the acromion cluster (CAST, Cappozzo et al. 1995), which follows the scapula well below
    about 100-120° of arm elevation (acromion marker cluster: Karduna, McClure, Michener &
    Sennett 2001, J Biomech Eng 123(2):184-190; van Andel, van Hutten, Eversdijk, Veeger &
    Harlaar 2009, Gait Posture 29(1):123-128). Rebuilding it from the upper-arm cluster instead
    carries that cluster's soft-tissue slide (several cm in these reaches) into the shoulder.

    Args:
        marker_set: The protocol.
        static: ``{name: (3,)}`` static-trial positions [m].
    """
    calibration = calibrate_landmarks(marker_set, static)
    names = {c.name for c in marker_set.joint_centres}
    if not {"right_shoulder", "left_shoulder"} & names:
        return calibration
    points = dict(static)
    points.update({name: point for name, (_, point) in calibration.landmarks.items()})
    centres = joint_centres(marker_set, points)
    landmarks = dict(calibration.landmarks)
    for side, letter in (("right", "R"), ("left", "L")):
        name, tubercle = f"{side}_shoulder", f"{letter}GTH"
        if name in centres and tubercle in calibration.landmarks:
            cluster = _girdle_cluster(marker_set, side,  # type: ignore[arg-type]
                                      calibration.landmarks[tubercle][0])
            landmarks[name] = (cluster, np.asarray(centres[name]))
    return LandmarkCalibration(clusters=calibration.clusters, landmarks=landmarks)


def capture_reaches(static: Any, trials: Mapping[str, Any], *,
                    marker_set: str | MarkerSet = "ue_adl_upper_limb", side: Side = "right",
                    facing: Facing = "+y", shoulder_reference: ShoulderReference = "centre",
                    tasks: Mapping[str, str] | None = None,
                    fingertip: str | None = None) -> list[CapturedReach]:
    """Calibrate the landmarks on the static trial and reduce every reach (:func:`capture_reach`).

    Args:
        static: The static trial (``names``, ``positions``).
        trials: ``{name: trial}`` in the order to report.
        marker_set: A shipped set name, a YAML path, or a :class:`MarkerSet`.
        tasks: ``{name: task}`` overriding the task read from the names.
    """
    the_set = marker_set if isinstance(marker_set, MarkerSet) else read_marker_set(marker_set)
    calibration = calibrate_shoulder_centres(the_set, static_positions(static.names,
                                                                       static.positions))
    if not trials:
        raise InputError("no reach trials given; pass at least one captured trial.")
    return [capture_reach(calibration, the_set, trial, name=name, side=side, facing=facing,
                          shoulder_reference=shoulder_reference, fingertip=fingertip,
                          task=(tasks or {}).get(name))
            for name, trial in trials.items()]


# ---------------------------------------------------------------------------- posture models
@dataclass(frozen=True)
class PostureModel:
    """A named posture model: the weighted objectives of the posture problem.

    Attributes:
        name: The label in tables (the spec it was parsed from).
        objectives: The problem's objectives.
    """

    name: str
    objectives: tuple[Measure, ...]


def posture_model(spec: str | PostureModel) -> PostureModel:
    """A posture model from a spec: a measure name (``human_like``, ``discomfort``,
    ``joint_displacement``, ``effort``, ``delta_potential_energy``) or a weighted sum
    ``"effort:0.5+joint_displacement:1"``.

    Raises:
        InputError: an unknown measure or a bad weight.
    """
    if isinstance(spec, PostureModel):
        return spec
    objectives = []
    text = str(spec).strip()
    for part in filter(None, (p.strip() for p in text.split("+"))):
        name, _, weight_text = part.partition(":")
        try:
            weight = float(weight_text) if weight_text else 1.0
        except ValueError as err:
            raise InputError(f"posture model {text!r}: weight {weight_text!r} of {name!r} is "
                             f"not a number.") from err
        if name.strip() == "vision":
            raise InputError(f"posture model {text!r}: 'vision' needs a looked-at point and is "
                             f"not a posture model for this study.")
        try:
            objectives.append(objective_from_name(name.strip(), weight))
        except ProblemError as err:
            raise InputError(f"posture model {text!r}: {err}") from err
    if not objectives:
        raise InputError(f"posture model {text!r} is empty; expected one of "
                         f"{', '.join(n for n in OBJECTIVES if n != 'vision')}.")
    return PostureModel(name=text, objectives=tuple(objectives))


def seated_state(model: Model, joints: Mapping[str, float] | None = None) -> State:
    """The seated start posture (default :data:`SEATED_JOINTS`)."""
    return model.state_from_joints(dict(SEATED_JOINTS if joints is None else joints),
                                   where="seated posture")


def reach_problem(model: Model, posture: PostureModel, *, seated: State,
                  side: Side = "right") -> PostureProblem:
    """The posture problem of the protocol: index fingertip on a target, only the arm free."""
    return PostureProblem(model, [Reach(f"{side}_index_tip")], posture.objectives,
                          free=[f"{side}_arm"], initial=seated)


def predict_reach(problem: PostureProblem, seated: State, captured: CapturedReach
                  ) -> tuple[ArmPoints, Any]:
    """Predict the captured reach (module docstring, step 4).

    Returns:
        The predicted :class:`ArmPoints` and the :class:`~vitruvian.posture.PostureResult`.

    Raises:
        NotConverged: the posture problem did not converge.
    """
    model, side = problem.model, captured.side
    start = Kinematics(model, seated.q)
    origin = np.asarray(start.position(f"{side}_shoulder"))
    target = origin + captured.arm.fingertip
    result = problem.solve(targets={f"{side}_index_tip": target}, initial=seated)
    end = Kinematics(model, result.state.q)

    def rel(kin: Kinematics, name: str) -> np.ndarray:
        return np.asarray(kin.position(f"{side}_{name}")) - origin

    arm = ArmPoints(shoulder_start=rel(start, "shoulder"), shoulder=rel(end, "shoulder"),
                    elbow=rel(end, "elbow"), wrist=rel(end, "wrist"),
                    fingertip=rel(end, "index_tip"))
    return arm, result


# ---------------------------------------------------------------------------- metrics
def _wrap(angle: float) -> float:
    return float((angle + np.pi) % (2 * np.pi) - np.pi)


@dataclass(frozen=True)
class TrialErrors:
    """Predicted against captured, one trial and one posture model (SI: m, rad).

    Attributes:
        elbow_error, wrist_error: Distances between predicted and captured points [m].
        shoulder_error: Distance between the predicted and captured shoulder displacements
            from start to end [m].
        included_angle, captured_included_angle: [rad] (:func:`included_angle`).
        swivel, captured_swivel: [rad] (:func:`swivel_angle`).
        target_error: Distance of the predicted fingertip from the target [m].
        joint_errors: ``{dof: predicted − captured}`` [rad] over the free DOFs, the captured
            angles by marker IK on the scaled model (:mod:`vitruvian.validation.joint_angles`);
            empty without it.
        ik_marker_rms: RMS residual of that IK's arm markers [m] (NaN without it).
        ik_trunk_error: RMS distance of its trunk markers from the model's [m] (NaN: none).
    """

    trial: str
    task: str
    model: str
    elbow_error: float
    wrist_error: float
    shoulder_error: float
    included_angle: float
    captured_included_angle: float
    swivel: float
    captured_swivel: float
    target_error: float
    joint_errors: Mapping[str, float] = field(default_factory=dict)
    ik_marker_rms: float = float("nan")
    ik_trunk_error: float = float("nan")

    @property
    def included_angle_error(self) -> float:
        """Predicted − captured included angle [rad]."""
        return self.included_angle - self.captured_included_angle

    @property
    def swivel_error(self) -> float:
        """Predicted − captured swivel angle [rad], wrapped into (−π, π]."""
        return _wrap(self.swivel - self.captured_swivel)

    @property
    def joint_rms(self) -> float:
        """RMS of the per-DOF joint-angle errors over the free DOFs [rad] (NaN without IK)."""
        if not self.joint_errors:
            return float("nan")
        return float(np.sqrt(np.mean(np.square(list(self.joint_errors.values())))))

    def to_dict(self) -> dict[str, Any]:
        """Distances in cm and angles in degrees (keys carry the unit)."""
        cm = lambda v: round(100.0 * v, 2)           # noqa: E731
        deg = lambda v: round(float(np.degrees(v)), 2)  # noqa: E731
        return {"trial": self.trial, "task": self.task, "model": self.model,
                "elbow_error_cm": cm(self.elbow_error), "wrist_error_cm": cm(self.wrist_error),
                "shoulder_error_cm": cm(self.shoulder_error),
                "included_angle_deg": deg(self.included_angle),
                "captured_included_angle_deg": deg(self.captured_included_angle),
                "included_angle_error_deg": deg(self.included_angle_error),
                "swivel_deg": deg(self.swivel), "captured_swivel_deg": deg(self.captured_swivel),
                "swivel_error_deg": deg(self.swivel_error),
                "target_error_cm": cm(self.target_error),
                **({f"{dof}_error_deg": deg(v) for dof, v in self.joint_errors.items()}
                   if self.joint_errors else {}),
                **({"joint_rms_deg": deg(self.joint_rms),
                    "ik_marker_rms_mm": round(1000.0 * self.ik_marker_rms, 1),
                    "ik_trunk_error_mm": round(1000.0 * self.ik_trunk_error, 1)}
                   if self.joint_errors else {})}


def compare_arms(captured: CapturedReach, predicted: ArmPoints, *, model: str,
                 angles: CapturedAngles | None = None, q: Any = None,
                 dof_names: Sequence[str] = ()) -> TrialErrors:
    """The metrics of one predicted arm against the captured one.

    Args:
        angles: The captured joint angles of the same trial (marker IK); with ``q`` (the
            predicted posture (n_dof,) [rad]) and ``dof_names`` (the model's), the per-DOF
            errors predicted − captured are added.
    """
    c, p = captured.arm, predicted
    side = captured.side
    joint_errors: dict[str, float] = {}
    ik_rms = ik_trunk = float("nan")
    if angles is not None and q is not None:
        names = list(dof_names)
        joint_errors = {dof: _wrap(float(q[names.index(dof)]) - float(value))
                        for dof, value in zip(angles.dofs, angles.angles, strict=True)}
        ik_rms, ik_trunk = angles.marker_rms, angles.trunk_error
    return TrialErrors(
        trial=captured.trial, task=captured.task, model=model,
        elbow_error=float(np.linalg.norm(p.elbow - c.elbow)),
        wrist_error=float(np.linalg.norm(p.wrist - c.wrist)),
        shoulder_error=float(np.linalg.norm((p.shoulder - p.shoulder_start)
                                            - (c.shoulder - c.shoulder_start))),
        included_angle=p.included_angle(), captured_included_angle=c.included_angle(),
        swivel=p.swivel_angle(side), captured_swivel=c.swivel_angle(side),
        target_error=float(np.linalg.norm(p.fingertip - c.fingertip)),
        joint_errors=joint_errors, ik_marker_rms=ik_rms, ik_trunk_error=ik_trunk)


def _metric(errors: TrialErrors, metric: str) -> float:
    """A metric in its edge unit (cm or degrees); angle errors as absolute values."""
    value = getattr(errors, metric)
    return 100.0 * value if METRICS[metric] == "cm" else abs(float(np.degrees(value)))


def _joint_medians(group: Sequence[TrialErrors]) -> dict[str, float]:
    """Medians of the joint-angle comparison: signed per-DOF errors [deg] (the bias: the
    sign says which way the model is off), the per-trial RMS over the DOFs [deg], the IK's
    marker residual [mm]; empty when the trials have no captured joint angles."""
    if not group or not all(e.joint_errors for e in group):
        return {}
    out = {f"{dof}_error_deg": round(statistics.median(
        float(np.degrees(e.joint_errors[dof])) for e in group), 2)
        for dof in group[0].joint_errors}
    out["joint_rms_deg"] = round(statistics.median(
        float(np.degrees(e.joint_rms)) for e in group), 2)
    out["ik_marker_rms_mm"] = round(statistics.median(
        1000.0 * e.ik_marker_rms for e in group), 1)
    out["ik_trunk_error_mm"] = round(statistics.median(
        1000.0 * e.ik_trunk_error for e in group), 1)
    return out


def summarise(errors: Sequence[TrialErrors]) -> dict[str, dict[str, dict[str, float]]]:
    """Median of every metric per model and task (and over all trials, ``"all"``): distances
    [cm], absolute angle errors [deg]; ``n`` the trial count. With captured joint angles also
    the signed median of each DOF's error ``<dof>_error_deg``, the median per-trial RMS over
    the DOFs ``joint_rms_deg``, and the IK's residuals (``ik_marker_rms_mm``,
    ``ik_trunk_error_mm``)."""
    out: dict[str, dict[str, dict[str, float]]] = {}
    for model in dict.fromkeys(e.model for e in errors):
        mine = [e for e in errors if e.model == model]
        groups = {task: [e for e in mine if e.task == task]
                  for task in dict.fromkeys(e.task for e in mine)}
        groups["all"] = mine
        out[model] = {task: {"n": float(len(group)),
                             **{f"{metric}_{unit}": round(statistics.median(
                                 _metric(e, metric) for e in group), 2)
                                for metric, unit in METRICS.items()},
                             **_joint_medians(group)}
                      for task, group in groups.items()}
    return out


@dataclass(frozen=True)
class ReachingStudy:
    """Every trial predicted by every posture model.

    Attributes:
        subject: The person.
        captured: The captured reaches.
        predicted: ``{model name: [ArmPoints per captured reach]}``.
        errors: One :class:`TrialErrors` per model and trial (model-major order).
        iterations: ``{model name: [solver iterations per trial]}``.
        captured_angles: The captured joint angles per trial (empty: not compared).
        predicted_q: ``{model name: [predicted posture (n_dof,) per trial]}`` [rad, m].
    """

    subject: Subject
    captured: tuple[CapturedReach, ...]
    predicted: Mapping[str, tuple[ArmPoints, ...]]
    errors: tuple[TrialErrors, ...]
    iterations: Mapping[str, tuple[int, ...]] = field(default_factory=dict)
    captured_angles: tuple[CapturedAngles, ...] = ()
    predicted_q: Mapping[str, tuple[np.ndarray, ...]] = field(default_factory=dict)

    def summary(self) -> dict[str, dict[str, dict[str, float]]]:
        """:func:`summarise` of the errors."""
        return summarise(self.errors)


def run_reaching_study(subject: Subject, captured: Sequence[CapturedReach],
                       models: Sequence[str | PostureModel] = ("human_like",), *,
                       seated_joints: Mapping[str, float] | None = None,
                       captured_angles: Sequence[CapturedAngles] | None = None
                       ) -> ReachingStudy:
    """Predict every captured reach with every posture model and compare (module docstring).

    Args:
        subject: Sex, stature, mass of the person.
        captured: From :func:`capture_reaches`.
        models: Posture-model specs (:func:`posture_model`).
        seated_joints: The seated start posture (default :data:`SEATED_JOINTS`).
        captured_angles: The captured joint angles of the trials
            (:func:`vitruvian.validation.capture_joint_angles`); then the per-DOF errors
            predicted − captured are reported too.

    Raises:
        NotConverged: a prediction did not converge.
        InputError: a bad model spec, no trials, two models of the same name, or captured
            angles of a trial that was not captured.
    """
    if not captured:
        raise InputError("no captured reaches to predict.")
    parsed = [posture_model(m) for m in models]
    names = [m.name for m in parsed]
    if len(set(names)) != len(names):
        raise InputError(f"posture models repeat a name: {names}; give each once.")
    angles_of = {a.trial: a for a in (captured_angles or ())}
    unknown = sorted(set(angles_of) - {c.trial for c in captured})
    if unknown:
        raise InputError(f"captured joint angles of trials that were not captured: {unknown}.")
    model = subject.model()
    seated = seated_state(model, seated_joints)
    all_q: dict[str, tuple[np.ndarray, ...]] = {}
    predicted: dict[str, tuple[ArmPoints, ...]] = {}
    iterations: dict[str, tuple[int, ...]] = {}
    errors: list[TrialErrors] = []
    for posture in parsed:
        problems: dict[str, PostureProblem] = {}
        arms, counts, postures = [], [], []
        for reach in captured:
            if reach.side not in problems:
                problems[reach.side] = reach_problem(model, posture, seated=seated,
                                                     side=reach.side)
            arm, result = predict_reach(problems[reach.side], seated, reach)
            arms.append(arm)
            counts.append(int(result.iterations))
            postures.append(np.array(result.state.q, dtype=float))
            errors.append(compare_arms(reach, arm, model=posture.name,
                                       angles=angles_of.get(reach.trial), q=result.state.q,
                                       dof_names=model.dof_names))
        predicted[posture.name] = tuple(arms)
        all_q[posture.name] = tuple(postures)
        iterations[posture.name] = tuple(counts)
    return ReachingStudy(subject=subject, captured=tuple(captured), predicted=predicted,
                         errors=tuple(errors), iterations=iterations,
                         captured_angles=tuple(captured_angles or ()), predicted_q=all_q)


__all__ = ["METRICS", "SEATED_JOINTS", "ArmPoints", "CapturedReach", "PostureModel",
           "ReachingStudy", "Subject", "TrialErrors", "calibrate_shoulder_centres",
           "capture_reach", "capture_reaches", "compare_arms", "included_angle", "lab_to_body",
           "posture_model", "predict_reach", "reach_problem", "run_reaching_study",
           "seated_state", "summarise", "swivel_angle", "task_of"]
