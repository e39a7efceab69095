"""Scale vitruvian's model to a subject from a static trial, stature and mass.

1. The static trial's marker positions are averaged over its frames; joint centres follow from
   the anatomical landmarks (:func:`vitruvian.mocap.landmarks.joint_centres`).
2. Each length of the marker set (``lengths``: e.g. shoulder centre → elbow centre for the
   upper arm, elbow → wrist centre for the forearm, wrist centre → fingertip for the hand) is
   measured, averaged over the sides, and given to
   :meth:`vitruvian.anthropometry.Anthropometry.from_measurements` with stature and mass; the
   model is rebuilt from that body (de Leva 1996 fractions for every length not measured).
   A length between two model points that is not a de Leva segment length itself (the hand:
   wrist centre → index fingertip) scales the model quantity by measured / model distance;
   so do ``trunk`` (e.g. mid-hip centre → jugular notch: the three de Leva trunk pieces,
   split in their proportions) and lengths whose end-points are markers with an ``offset``
   prior instead of a landmark (e.g. heel → forefoot marker for the foot).
3. The static posture is solved by marker IK on the scaled model from the joint centres, the
   landmark pairs about them (which fix each segment's rotation about its long axis) and the
   markers with a prior position; a weak pull toward the base posture (1e-4 per rad²) settles
   the redundant DOFs (clavicles).
4. Every marker of the set seen in the static trial is placed on its segment: its static
   position expressed in the segment frame at that posture (as OpenSim's marker placement).

The scaled model and the calibrated marker set are saved together in one model file
(:func:`save_subject`): a normal vitruvian model file (every command's ``--model`` reads it)
with two extra keys, ``marker_set`` (the set, offsets [m] in segment frames) and
``scaling`` (what was measured).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from vitruvian.anthropometry import Anthropometry
from vitruvian.anthropometry.body import LENGTH_SEGMENTS
from vitruvian.errors import InputError
from vitruvian.kinematics import Kinematics
from vitruvian.mocap.ik import VitruvianMarkerIK, base_posture, free_indices
from vitruvian.mocap.landmarks import joint_centres, static_positions
from vitruvian.mocap.markerset import MarkerSet, landmark_in_segment, marker_set_from_dict
from vitruvian.model import Model
from vitruvian.tasks import Marker

_TRUNK_PIECES = ("lower_trunk", "middle_trunk", "upper_trunk")
STATIC_COORDINATE_WEIGHT = 1e-4     # [1/rad²] pull toward the base posture in the static solve
AXIS_WEIGHT = 0.1                   # weight of the landmark pairs about a centre, × its weight


@dataclass(frozen=True)
class ScaledSubject:
    """A model scaled to a subject, with its calibrated marker set.

    Attributes:
        model: The scaled model.
        marker_set: The set with every static-trial marker placed (``calibrated``).
        lengths: Measured lengths by name (mean over sides) [m].
        length_samples: The per-side values behind each length [m].
        static_q: The solved static posture (n_dof,) [rad or m].
        static_errors: Distance of each static target from the model after the solve [m].
        static_rms: RMS of ``static_errors`` [m].
        centres: Joint centres of the static trial [m] (lab/world frame).
    """

    model: Model
    marker_set: MarkerSet
    lengths: Mapping[str, float]
    length_samples: Mapping[str, tuple[float, ...]]
    static_q: np.ndarray
    static_errors: Mapping[str, float]
    static_rms: float
    centres: Mapping[str, np.ndarray] = field(default_factory=dict)

    def report(self) -> dict[str, Any]:
        """What was measured, JSON-ready (lengths [m], errors [m])."""
        body = self.model.anthropometry
        return {
            "marker_set": self.marker_set.name,
            "stature": body.stature, "body_mass": body.body_mass, "sex": body.sex,
            "hand_length": body.hand_length,
            "lengths": dict(self.lengths),
            "length_samples": {k: list(v) for k, v in self.length_samples.items()},
            "static_rms": self.static_rms,
            "static_errors": dict(self.static_errors),
            "calibrated_markers": [m.name for m in self.marker_set.markers if m.calibrated],
        }


def _model_point_of(model: Model, marker_set: MarkerSet, name: str) -> str:
    """The model landmark a length end-point corresponds to."""
    if name in {c.name for c in marker_set.joint_centres}:
        return name
    spec = marker_set.marker(name)
    if spec.landmark is None:
        raise InputError(f"length end-point {name!r} of marker set {marker_set.name!r} is a "
                         f"marker without 'landmark'; give the model landmark it sits on (or "
                         f"its 'offset' on the segment).")
    return spec.landmark


def _model_position(model: Model, kin: Kinematics, marker_set: MarkerSet, name: str
                    ) -> np.ndarray:
    """World position [m] on ``model`` (posture of ``kin``) of a length end-point.

    A joint centre or a marker on a model landmark is that landmark; a marker with an
    ``offset`` or ``offset_stature`` prior is its point on its segment (e.g. the heel and
    forefoot markers of a foot length, the jugular notch of the trunk).
    """
    if name not in {c.name for c in marker_set.joint_centres}:
        spec = marker_set.marker(name)
        if spec.landmark is None and spec.has_prior():
            return np.asarray(kin.position(spec.segment, spec.offset_on(model)), dtype=float)
    return np.asarray(kin.position(_model_point_of(model, marker_set, name)), dtype=float)


def measure_lengths(marker_set: MarkerSet, points: Mapping[str, np.ndarray]
                    ) -> dict[str, tuple[float, ...]]:
    """Per-side lengths [m] of the set's ``lengths`` from static positions/joint centres."""
    out = {}
    for name, pairs in marker_set.lengths.items():
        values = []
        for a, b in pairs:
            for point in (a, b):
                if point not in points:
                    raise InputError(f"length {name!r} needs {point!r}, which the static "
                                     f"trial does not give.")
            values.append(float(np.linalg.norm(np.asarray(points[a]) - np.asarray(points[b]))))
        out[name] = tuple(values)
    return out


def static_targets(model: Model, marker_set: MarkerSet, static: Mapping[str, np.ndarray],
                   centres: Mapping[str, np.ndarray]) -> tuple[list[Marker], np.ndarray]:
    """Points on ``model`` and their measured static positions for the static-posture IK."""
    points: list[Marker] = []
    measured: list[np.ndarray] = []
    for centre in marker_set.joint_centres:
        lm = model.landmark(centre.name)
        points.append(Marker(centre.name, lm.segment, np.array(lm.position), centre.weight))
        measured.append(np.asarray(centres[centre.name]))
        if centre.segment is None or centre.axis is None:
            continue
        c = landmark_in_segment(model, centre.name, centre.segment)
        axis = np.asarray(centre.axis)
        if centre.method == "midpoint":
            a, b = centre.points
            if a in static and b in static:
                half = 0.5 * float(np.linalg.norm(static[b] - static[a]))
                for point, sign in ((a, -1.0), (b, 1.0)):
                    points.append(Marker(point, centre.segment, c + sign * half * axis,
                                             AXIS_WEIGHT * centre.weight))
                    measured.append(np.asarray(static[point]))
        elif centre.points[0] in static:
            points.append(Marker(centre.points[0], centre.segment,
                                     c - centre.distance * axis, centre.weight))
            measured.append(np.asarray(static[centre.points[0]]))
    for spec in marker_set.markers:
        if spec.has_prior() and spec.name in static:
            points.append(Marker(spec.name, spec.segment, spec.offset_on(model), spec.weight))
            measured.append(np.asarray(static[spec.name]))
    if not points:
        raise InputError(f"marker set {marker_set.name!r} gives nothing to solve the static "
                         f"posture from: add joint centres or markers with a landmark/offset.")
    return points, np.array(measured)


def scale_to_static(marker_set: MarkerSet, names: Sequence[str], positions: np.ndarray, *,
                    sex: str = "male", stature: float | None = None,
                    body_mass: float | None = None, percentile: float | None = None,
                    age: float = 30.0, compile: bool = False) -> ScaledSubject:
    """Scale vitruvian's model to the subject of a static trial (see the module docstring).

    Args:
        marker_set: The protocol's marker set.
        names: Marker names of the static trial (m,).
        positions: (n, m, 3) [m], vitruvian's world axes (z up); NaN gaps.
        sex: "male" or "female".
        stature: [m]; with ``body_mass`` [kg] (or ``percentile``) the body the lengths are
            not measured for comes from (default the 50th percentile of ``sex``).
        percentile: ANSUR II stature percentile instead of stature/mass.
        age: [years].
        compile: Compile the static IK's derivatives to C (one frame: not worth it).

    Raises:
        InputError: a marker or landmark of the set absent from the static trial (named).
    """
    if percentile is not None and (stature is not None or body_mass is not None):
        raise InputError("give either a percentile or stature/mass, not both.")
    static = static_positions(list(names), positions)
    marker_set.check_trial(static, needed=marker_set.required_static_names(),
                           what="static trial")
    centres = joint_centres(marker_set, static)
    everything = {**static, **centres}
    samples = measure_lengths(marker_set, everything)
    if percentile is not None:
        generic_body = Anthropometry.from_percentile(sex, percentile, age=age)
    else:
        generic_body = Anthropometry.from_measurements(sex=sex, stature=stature,
                                                       body_mass=body_mass, age=age)
    generic = Model.from_body(generic_body)
    marker_set.check_model(generic)
    base = base_posture(generic, marker_set.fixed)
    kin = Kinematics(generic, base)
    lengths = {k: float(np.mean(v)) for k, v in samples.items()}
    current = generic_body.segment_lengths()
    segment_lengths: dict[str, float] = {}
    hand_length = generic_body.hand_length
    for name, pairs in marker_set.lengths.items():
        a, b = (_model_position(generic, kin, marker_set, p) for p in pairs[0])
        model_distance = float(np.linalg.norm(a - b))
        ratio = lengths[name] / model_distance
        if name in LENGTH_SEGMENTS:
            segment_lengths[name] = current[name] * ratio
        elif name == "trunk":          # split by from_measurements in de Leva's proportions
            segment_lengths[name] = sum(current[k] for k in _TRUNK_PIECES) * ratio
        else:
            hand_length = generic_body.hand_length * ratio
    body = Anthropometry.from_measurements(
        sex=sex, stature=generic_body.stature, body_mass=generic_body.body_mass,
        hand_length=hand_length, hand_breadth=generic_body.hand_breadth * hand_length
        / generic_body.hand_length, age=age, segment_lengths=segment_lengths)
    model = Model.from_body(body)
    base = base_posture(model, marker_set.fixed)
    points, measured = static_targets(model, marker_set, static, centres)
    ik = VitruvianMarkerIK(model, points, free_indices(model, marker_set), base,
                           compile=compile)
    solution = ik.solve(measured[None], coordinate_weight=STATIC_COORDINATE_WEIGHT)
    q = solution.q[0]
    errors = {p.name: float(e) for p, e in zip(points, solution.errors[0], strict=True)}
    kin = Kinematics(model, q)
    offsets = {}
    for spec in marker_set.markers:
        if spec.name in static:
            T_world_segment = np.asarray(kin.segment_pose(spec.segment))
            offsets[spec.name] = np.linalg.solve(T_world_segment,
                                                 np.append(static[spec.name], 1.0))[:3]
        elif not spec.has_prior():
            raise InputError(f"marker {spec.name!r} of marker set {marker_set.name!r} is not in "
                             f"the static trial, and the set gives no position for it.")
    calibrated = marker_set.with_offsets(offsets)
    return ScaledSubject(model=model, marker_set=calibrated, lengths=lengths,
                         length_samples=samples, static_q=q, static_errors=errors,
                         static_rms=float(solution.rms[0]), centres=centres)


def subject_to_dict(subject: ScaledSubject) -> dict[str, Any]:
    """The model-file object of a scaled subject (model + ``marker_set`` + ``scaling``)."""
    from vitruvian.io.model_file import model_to_dict

    data = model_to_dict(subject.model)
    data["marker_set"] = subject.marker_set.to_dict()
    data["scaling"] = subject.report()
    data["static_posture"] = {d: float(v) for d, v in zip(subject.model.dof_names,
                                                          subject.static_q, strict=True)}
    return data


def save_subject(subject: ScaledSubject, path: str | Path) -> Path:
    """Write the scaled model with its calibrated marker set (atomically)."""
    from vitruvian.io.model_file import write_json

    return write_json(path, subject_to_dict(subject))


def load_subject(path: str | Path) -> tuple[Model, MarkerSet | None]:
    """Read a model file; also its calibrated marker set when it has one (else None)."""
    from vitruvian.io.model_file import model_from_dict, read_json

    data = read_json(path, what="model file")
    if not isinstance(data, dict):
        raise InputError(f"model file {str(path)!r} must hold a JSON object.")
    model = model_from_dict(data)
    marker_set = None
    if isinstance(data.get("marker_set"), dict):
        marker_set = marker_set_from_dict(data["marker_set"],
                                          where=f"marker set of {Path(path).name!r}")
    return model, marker_set


__all__ = ["ScaledSubject", "load_subject", "measure_lengths", "save_subject",
           "scale_to_static", "static_targets", "subject_to_dict"]
