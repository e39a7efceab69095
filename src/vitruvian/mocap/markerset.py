"""Marker sets: which skin marker sits on which model segment, and what a static trial gives.

A marker set is a small YAML file (format ``vitruvian-marker-set``, version 1)::

    format: vitruvian-marker-set
    version: 1
    name: ue_adl_upper_limb
    description: UE-ADL upper-limb protocol (Vicon, 4-marker clusters)
    free: [pelvis, right_arm, left_arm]   # DOF groups (or DOF names) the IK solves
    fixed: {right_hand: 0.0}              # base posture of fixed DOFs [rad] (else neutral)
    coordinate_weight: 1.0e-4             # optional: IK pull of the free DOFs toward the base
                                          # posture [1/rad², 1/m²] (redundant spines); default 0
    clusters:                             # technical clusters: rigid sets of >= 3 markers
      RUAR: [RUAR1, RUAR2, RUAR3, RUAR4]
    landmarks:                            # anatomical landmarks calibrated on a cluster
      RLEP: RUAR                          # (static trial only; rebuilt in every other trial)
    joint_centres:                        # named after the model landmark they locate
      right_elbow: {midpoint: [RLEP, RMEP], segment: right_upper_arm, axis: [0, 1, 0]}
      right_shoulder: {from: RGTH, toward: LGTH, distance: 0.035, segment: right_upper_arm,
                       axis: [0, 1, 0]}
      right_hip: {harrington: [RASI, LASI, RPSI, LPSI], side: right}   # regression
    lengths:                              # measured segment lengths (scaling)
      upper_arm: [[right_shoulder, right_elbow], [left_shoulder, left_elbow]]
    markers:
      RUAR1: {segment: right_upper_arm}              # offset placed from the static trial
      RFTP: {segment: right_hand, landmark: right_index_tip, weight: 2.0}
      STRN: {segment: upper_thorax, offset_stature: [0.05, 0.0, 0.03]}
      C7: {segment: upper_thorax, offset: [-0.06, 0.0, 0.04]}    # [m], segment frame

Marker ``offset`` values are [m] in the segment frame (segment frames are parallel to the world
at the model's zero posture: x anterior, y left, z up; origin at the proximal joint centre).
``offset_stature`` is the same as a fraction of stature (it scales with the model);
``landmark`` puts the marker on a model landmark (e.g. ``right_index_tip``). A marker with none
of them gets its offset from the static trial when the model is scaled
(:func:`vitruvian.mocap.scaling.scale_to_static`).

A joint centre's ``segment`` and ``axis`` tell the static calibration where its points sit on
the model: ``axis`` is the unit direction, in the segment frame at the zero posture, from the
first point to the second (``midpoint``), or from the ``from`` point to the centre
(``offset``). With them the static posture also gets the segment's rotation about its long
axis (e.g. the humeral rotation from the epicondyles). ``harrington`` names the right and left
ASIS and PSIS markers, in that order, and ``side`` the hip: the regression of Harrington et al.
2007 (:func:`vitruvian.mocap.landmarks.hip_joint_centres_harrington`).
"""

from __future__ import annotations

import difflib
import math
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any

import numpy as np

from vitruvian.errors import InputError, UnknownNameError
from vitruvian.model import Model

FORMAT = "vitruvian-marker-set"
VERSION = 1
DATA_DIR = Path(__file__).parent / "data"
_HAND_LENGTH = "hand_length"
_TRUNK = "trunk"           # mid-hip centre to suprasternale: the three de Leva trunk pieces


def _vector(value: Any, where: str) -> np.ndarray:
    try:
        array = np.array(value, dtype=float)
    except (TypeError, ValueError) as err:
        raise InputError(f"{where}: expected [x, y, z] numbers; got {value!r}.") from err
    if array.shape != (3,) or not np.all(np.isfinite(array)):
        raise InputError(f"{where}: expected [x, y, z] finite numbers; got {value!r}.")
    array.setflags(write=False)
    return array


@dataclass(frozen=True, eq=False)
class MarkerSpec:
    """One marker of a set.

    Attributes:
        name: Marker name as in the trial files (``RUAR1``).
        segment: Model segment the marker moves with.
        weight: IK weight (dimensionless, >= 0).
        offset: Position in the segment frame [m], or None when not known yet.
        offset_stature: Position in the segment frame as a fraction of stature, or None.
        landmark: Model landmark the marker sits on, or None.
        calibrated: True when ``offset`` was placed from a static trial.
    """

    name: str
    segment: str
    weight: float = 1.0
    offset: np.ndarray | None = None
    offset_stature: np.ndarray | None = None
    landmark: str | None = None
    calibrated: bool = False

    def has_prior(self) -> bool:
        """True when the position on the model is known before any static trial."""
        return self.offset is not None or self.offset_stature is not None or \
            self.landmark is not None

    def offset_on(self, model: Model) -> np.ndarray:
        """The marker position in its segment frame [m] on ``model``.

        Raises:
            InputError: the marker has no offset (not calibrated, no prior position).
        """
        if self.offset is not None:
            return np.asarray(self.offset)
        if self.offset_stature is not None:
            return np.asarray(self.offset_stature) * model.anthropometry.stature
        if self.landmark is not None:
            return landmark_in_segment(model, self.landmark, self.segment)
        raise InputError(
            f"marker {self.name!r} has no offset on segment {self.segment!r}: scale the model "
            f"with 'vitruvian mocap scale' (which places it from the static trial) or give "
            f"'offset' [m] in the marker set.")


@dataclass(frozen=True)
class JointCentre:
    """A joint centre computed from markers or landmarks (named after the model landmark).

    ``method`` is ``"midpoint"`` (mean of ``points``, e.g. the epicondyles), ``"offset"``
    (``points[0]`` moved ``distance`` [m] toward ``toward``, e.g. the greater tubercle moved
    medially toward the other shoulder) or ``"harrington"`` (the hip centre on ``side`` from
    the right/left ASIS and PSIS in ``points``; Harrington et al. 2007).
    """

    name: str
    method: str
    points: tuple[str, ...]
    toward: str | None = None
    distance: float = 0.0
    weight: float = 1.0
    segment: str | None = None
    axis: tuple[float, float, float] | None = None
    side: str | None = None


@dataclass(frozen=True)
class MarkerSet:
    """A parsed marker set (see the module docstring for the YAML format)."""

    name: str
    markers: tuple[MarkerSpec, ...]
    clusters: Mapping[str, tuple[str, ...]] = field(default_factory=dict)
    landmarks: Mapping[str, str] = field(default_factory=dict)
    joint_centres: tuple[JointCentre, ...] = ()
    lengths: Mapping[str, tuple[tuple[str, str], ...]] = field(default_factory=dict)
    free: tuple[str, ...] = ()
    fixed: Mapping[str, float] = field(default_factory=dict)
    description: str = ""
    source: str = ""
    coordinate_weight: float = 0.0

    # ------------------------------------------------------------------ names
    @property
    def marker_names(self) -> tuple[str, ...]:
        return tuple(m.name for m in self.markers)

    def marker(self, name: str) -> MarkerSpec:
        for spec in self.markers:
            if spec.name == name:
                return spec
        raise UnknownNameError("marker", name, self.marker_names, where=f"marker set {self.name!r}")

    def joint_centre(self, name: str) -> JointCentre:
        for centre in self.joint_centres:
            if centre.name == name:
                return centre
        raise UnknownNameError("joint centre", name, [c.name for c in self.joint_centres],
                               where=f"marker set {self.name!r}")

    def required_static_names(self) -> tuple[str, ...]:
        """Trial names the static calibration reads: clusters, landmarks, joint-centre points."""
        names: list[str] = []
        for members in self.clusters.values():
            names += members
        names += list(self.landmarks)
        centre_names = {c.name for c in self.joint_centres}
        for centre in self.joint_centres:
            names += [p for p in centre.points + ((centre.toward,) if centre.toward else ())
                      if p not in centre_names]
        return tuple(dict.fromkeys(names))

    # ------------------------------------------------------------------ checks and copies
    def check_model(self, model: Model) -> None:
        """Check every segment, landmark and free group against ``model``.

        Raises:
            UnknownNameError: a name the model does not have (with close suggestions).
        """
        for spec in self.markers:
            if spec.segment not in model._index["segment"]:
                raise UnknownNameError("segment", spec.segment, model.segment_names,
                                       where=f"marker {spec.name!r} of set {self.name!r}")
            if spec.landmark is not None and not model.has_landmark(spec.landmark):
                raise UnknownNameError("landmark", spec.landmark, model.landmark_names,
                                       where=f"marker {spec.name!r} of set {self.name!r}")
        for centre in self.joint_centres:
            if not model.has_landmark(centre.name):
                raise UnknownNameError("landmark", centre.name, model.landmark_names,
                                       where=f"joint centre of set {self.name!r}")
        for centre in self.joint_centres:
            if centre.segment is not None and centre.segment not in model._index["segment"]:
                raise UnknownNameError("segment", centre.segment, model.segment_names,
                                       where=f"joint centre {centre.name!r}")
        model.group_indices(self.free)
        model.group_indices(list(self.fixed))

    def check_trial(self, names: Iterable[str], *, needed: Sequence[str] | None = None,
                    what: str = "trial") -> None:
        """Raise InputError naming the first marker of the set that the trial lacks."""
        have = set(names)
        for name in (self.marker_names if needed is None else needed):
            if name not in have:
                close = difflib.get_close_matches(name, sorted(have), n=3)
                hint = f" Did you mean {', '.join(map(repr, close))}?" if close else ""
                raise InputError(f"marker {name!r} of marker set {self.name!r} is not in the "
                                 f"{what} (it has {len(have)} markers).{hint}")

    def with_offsets(self, offsets: Mapping[str, np.ndarray]) -> MarkerSet:
        """A copy with calibrated offsets [m] (segment frames) for the named markers."""
        markers = tuple(replace(m, offset=_vector(offsets[m.name], f"offset of {m.name!r}"),
                                offset_stature=None, calibrated=True)
                        if m.name in offsets else m for m in self.markers)
        return replace(self, markers=markers)

    def with_calibration_from(self, other: MarkerSet) -> MarkerSet:
        """A copy whose markers take ``other``'s calibrated offsets where the names match."""
        offsets = {m.name: m.offset for m in other.markers
                   if m.calibrated and m.offset is not None}
        return self.with_offsets(offsets)

    def to_dict(self) -> dict[str, Any]:
        """The YAML/JSON object of the set (round-trips through :func:`marker_set_from_dict`)."""
        markers: dict[str, Any] = {}
        for m in self.markers:
            entry: dict[str, Any] = {"segment": m.segment}
            if m.weight != 1.0:
                entry["weight"] = m.weight
            if m.offset is not None:
                entry["offset"] = [round(float(v), 6) for v in m.offset]
            if m.offset_stature is not None:
                entry["offset_stature"] = [float(v) for v in m.offset_stature]
            if m.landmark is not None:
                entry["landmark"] = m.landmark
            if m.calibrated:
                entry["calibrated"] = True
            markers[m.name] = entry
        centres: dict[str, Any] = {}
        for c in self.joint_centres:
            if c.method == "midpoint":
                centre: dict[str, Any] = {"midpoint": list(c.points)}
            elif c.method == "harrington":
                centre = {"harrington": list(c.points), "side": c.side}
            else:
                centre = {"from": c.points[0], "toward": c.toward, "distance": c.distance}
            if c.weight != 1.0:
                centre["weight"] = c.weight
            if c.segment is not None:
                centre["segment"] = c.segment
            if c.axis is not None:
                centre["axis"] = list(c.axis)
            centres[c.name] = centre
        out: dict[str, Any] = {
            "format": FORMAT, "version": VERSION, "name": self.name,
            "description": self.description, "source": self.source,
            "free": list(self.free), "fixed": dict(self.fixed)}
        if self.coordinate_weight:
            out["coordinate_weight"] = self.coordinate_weight
        out.update({"clusters": {k: list(v) for k, v in self.clusters.items()},
                    "landmarks": dict(self.landmarks), "joint_centres": centres,
                    "lengths": {k: [list(p) for p in v] for k, v in self.lengths.items()},
                    "markers": markers})
        return out


def landmark_in_segment(model: Model, landmark: str, segment: str) -> np.ndarray:
    """Position [m] of a model landmark in the frame of ``segment`` (model's neutral posture)."""
    from vitruvian.kinematics import Kinematics

    lm = model.landmark(landmark)
    if lm.segment == segment:
        return np.array(lm.position)
    kin = Kinematics(model, model.neutral)
    T_world_segment = np.asarray(kin.segment_pose(segment))
    p_world = np.asarray(kin.position(landmark))
    return np.linalg.solve(T_world_segment, np.append(p_world, 1.0))[:3]


# ---------------------------------------------------------------------- parsing
def _names(value: Any, where: str) -> tuple[str, ...]:
    if isinstance(value, str) or not isinstance(value, Sequence) or \
            not all(isinstance(v, str) for v in value):
        raise InputError(f"{where}: expected a list of names; got {value!r}.")
    return tuple(value)


def _number(value: Any, where: str, *, low: float = 0.0) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)) or \
            not math.isfinite(value) or value < low:
        raise InputError(f"{where}: expected a number >= {low:g}; got {value!r}.")
    return float(value)


def _mapping(value: Any, where: str) -> Mapping[str, Any]:
    if value is None:
        return {}
    if not isinstance(value, Mapping):
        raise InputError(f"{where}: expected a mapping; got {type(value).__name__}.")
    return value


_TOP_KEYS = {"format", "version", "name", "description", "source", "free", "fixed", "clusters",
             "landmarks", "joint_centres", "lengths", "markers", "coordinate_weight"}
_MARKER_KEYS = {"segment", "weight", "offset", "offset_stature", "landmark", "calibrated"}


def marker_set_from_dict(data: Any, *, where: str = "marker set") -> MarkerSet:
    """Parse and validate a marker-set object (the YAML/JSON content).

    Raises:
        InputError: a missing or malformed field (named, with what is allowed).
    """
    if not isinstance(data, Mapping):
        raise InputError(f"{where}: expected a mapping with 'markers'; got "
                         f"{type(data).__name__}.")
    if data.get("format", FORMAT) != FORMAT:
        raise InputError(f"{where}: 'format' is {data.get('format')!r}, expected {FORMAT!r}.")
    unknown = set(data) - _TOP_KEYS
    if unknown:
        key = min(unknown)
        close = difflib.get_close_matches(key, sorted(_TOP_KEYS), n=1)
        hint = f" Did you mean {close[0]!r}?" if close else ""
        raise InputError(f"{where}: unknown key {key!r}.{hint} Allowed: "
                         f"{', '.join(sorted(_TOP_KEYS))}.")
    name = str(data.get("name") or where)
    raw_markers = _mapping(data.get("markers"), f"{where}: 'markers'")
    if not raw_markers:
        raise InputError(f"{where}: 'markers' is empty; give at least one marker.")
    markers = []
    for marker_name, entry in raw_markers.items():
        at = f"{where}: marker {marker_name!r}"
        entry = _mapping(entry, at)
        bad = set(entry) - _MARKER_KEYS
        if bad:
            raise InputError(f"{at}: unknown key {min(bad)!r}; allowed: "
                             f"{', '.join(sorted(_MARKER_KEYS))}.")
        if not isinstance(entry.get("segment"), str):
            raise InputError(f"{at}: 'segment' (a model segment name) is required.")
        priors = [k for k in ("offset", "offset_stature", "landmark") if entry.get(k) is not None]
        if entry.get("calibrated") and "landmark" in priors:
            priors.remove("landmark")          # placed from a static trial; landmark kept
        if len(priors) > 1:
            raise InputError(f"{at}: give one of 'offset', 'offset_stature', 'landmark'; got "
                             f"{', '.join(priors)}.")
        landmark = entry.get("landmark")
        if landmark is not None and not isinstance(landmark, str):
            raise InputError(f"{at}: 'landmark' must be a model landmark name.")
        markers.append(MarkerSpec(
            name=str(marker_name), segment=entry["segment"],
            weight=_number(entry.get("weight", 1.0), f"{at}: 'weight'"),
            offset=None if entry.get("offset") is None
            else _vector(entry["offset"], f"{at}: 'offset' [m]"),
            offset_stature=None if entry.get("offset_stature") is None
            else _vector(entry["offset_stature"], f"{at}: 'offset_stature'"),
            landmark=landmark, calibrated=bool(entry.get("calibrated", False))))
    marker_names = {m.name for m in markers}
    clusters = {}
    for cluster, members in _mapping(data.get("clusters"), f"{where}: 'clusters'").items():
        members = _names(members, f"{where}: cluster {cluster!r}")
        if len(members) < 3:
            raise InputError(f"{where}: cluster {cluster!r} has {len(members)} markers; a rigid "
                             f"cluster needs at least 3.")
        clusters[str(cluster)] = members
    landmarks = {}
    for landmark_name, cluster in _mapping(data.get("landmarks"), f"{where}: 'landmarks'").items():
        if cluster not in clusters:
            raise UnknownNameError("cluster", str(cluster), list(clusters),
                                   where=f"landmark {landmark_name!r} of {where}")
        landmarks[str(landmark_name)] = str(cluster)
    centres = []
    for centre_name, entry in _mapping(data.get("joint_centres"),
                                       f"{where}: 'joint_centres'").items():
        at = f"{where}: joint centre {centre_name!r}"
        entry = _mapping(entry, at)
        weight = _number(entry.get("weight", 1.0), f"{at}: 'weight'")
        segment = entry.get("segment")
        if segment is not None and not isinstance(segment, str):
            raise InputError(f"{at}: 'segment' must be a model segment name.")
        axis = None
        if entry.get("axis") is not None:
            vector = _vector(entry["axis"], f"{at}: 'axis'")
            norm = float(np.linalg.norm(vector))
            if norm == 0 or segment is None:
                raise InputError(f"{at}: 'axis' must be a non-zero direction and needs "
                                 f"'segment'.")
            axis = tuple(float(v) for v in vector / norm)
        if "midpoint" in entry:
            points = _names(entry["midpoint"], f"{at}: 'midpoint'")
            if axis is not None and len(points) != 2:
                raise InputError(f"{at}: 'axis' needs exactly two midpoint points.")
            centres.append(JointCentre(str(centre_name), "midpoint", points, weight=weight,
                                       segment=segment, axis=axis))  # type: ignore[arg-type]
        elif "from" in entry:
            if not isinstance(entry.get("toward"), str):
                raise InputError(f"{at}: 'from' needs 'toward' (a marker or landmark name).")
            centres.append(JointCentre(str(centre_name), "offset", (str(entry["from"]),),
                                       toward=entry["toward"],
                                       distance=_number(entry.get("distance", 0.0),
                                                        f"{at}: 'distance' [m]"),
                                       weight=weight, segment=segment,
                                       axis=axis))  # type: ignore[arg-type]
        elif "harrington" in entry:
            points = _names(entry["harrington"], f"{at}: 'harrington'")
            if len(points) != 4:
                raise InputError(f"{at}: 'harrington' needs the right ASIS, left ASIS, right "
                                 f"PSIS and left PSIS markers; got {list(points)!r}.")
            if entry.get("side") not in ("right", "left"):
                raise InputError(f"{at}: 'side' must be 'right' or 'left' with 'harrington'; "
                                 f"got {entry.get('side')!r}.")
            if axis is not None:
                raise InputError(f"{at}: 'axis' goes with 'midpoint' or 'from', not "
                                 f"'harrington'.")
            centres.append(JointCentre(str(centre_name), "harrington", points, weight=weight,
                                       segment=segment, side=str(entry["side"])))
        else:
            raise InputError(f"{at}: give 'midpoint: [A, B]', 'from: A, toward: B, "
                             f"distance: metres' or 'harrington: [RASIS, LASIS, RPSIS, LPSIS], "
                             f"side: right|left'.")
    centre_names = {c.name for c in centres}
    known_points = marker_names | set(landmarks) | centre_names | \
        {m for members in clusters.values() for m in members}
    for centre in centres:
        for point in centre.points + ((centre.toward,) if centre.toward else ()):
            if point not in known_points:
                raise UnknownNameError("point", point, sorted(known_points),
                                       where=f"joint centre {centre.name!r} of {where}")
    from vitruvian.anthropometry.body import LENGTH_SEGMENTS

    lengths = {}
    allowed = LENGTH_SEGMENTS + (_HAND_LENGTH, _TRUNK)
    for segment, pairs in _mapping(data.get("lengths"), f"{where}: 'lengths'").items():
        if segment not in allowed:
            raise UnknownNameError("segment length", str(segment), allowed,
                                   where=f"'lengths' of {where}")
        if isinstance(pairs, Sequence) and pairs and isinstance(pairs[0], str):
            pairs = [pairs]
        parsed = []
        for pair in pairs if isinstance(pairs, Sequence) else [pairs]:
            pair = _names(pair, f"{where}: length {segment!r}")
            if len(pair) != 2:
                raise InputError(f"{where}: length {segment!r}: each entry is [from, to]; got "
                                 f"{list(pair)!r}.")
            for point in pair:
                if point not in centre_names and point not in marker_names:
                    raise UnknownNameError("joint centre or marker", point,
                                           sorted(centre_names | marker_names),
                                           where=f"length {segment!r} of {where}")
            parsed.append((pair[0], pair[1]))
        lengths[str(segment)] = tuple(parsed)
    free = _names(data.get("free", []), f"{where}: 'free'")
    fixed = {str(k): _number(v, f"{where}: fixed value of {k!r} [rad or m]", low=-10.0)
             for k, v in _mapping(data.get("fixed"), f"{where}: 'fixed'").items()}
    return MarkerSet(name=name, markers=tuple(markers), clusters=clusters, landmarks=landmarks,
                     joint_centres=tuple(centres), lengths=lengths, free=free, fixed=fixed,
                     description=str(data.get("description") or ""),
                     source=str(data.get("source") or ""),
                     coordinate_weight=_number(data.get("coordinate_weight", 0.0),
                                               f"{where}: 'coordinate_weight' [1/rad²]"))


def read_marker_set(path: str | Path) -> MarkerSet:
    """Read a marker-set YAML (or JSON) file; a bare name reads a shipped set.

    Shipped sets: :func:`shipped_marker_sets` (``ue_adl_upper_limb`` ...).

    Raises:
        InputError: missing file, bad YAML or an invalid field.
    """

    path = Path(path)
    if not path.exists() and path.suffix == "" and (DATA_DIR / f"{path.name}.yaml").exists():
        path = DATA_DIR / f"{path.name}.yaml"
    try:
        text = path.read_text(encoding="utf-8")
    except FileNotFoundError as err:
        shipped = ", ".join(shipped_marker_sets())
        raise InputError(f"marker set {str(path)!r} does not exist (shipped sets: "
                         f"{shipped}).") from err
    except OSError as err:
        raise InputError(f"cannot read marker set {str(path)!r}: {err.strerror}.") from err
    from vitruvian.io.taskfile import parse_text

    data = parse_text(text, source=f"marker set {str(path)!r}")
    return marker_set_from_dict(data, where=f"marker set {path.name!r}")


def write_marker_set(marker_set: MarkerSet, path: str | Path) -> Path:
    """Write a marker set as YAML (atomically)."""
    import yaml

    from vitruvian.io.atomic import write_text_atomic

    return write_text_atomic(path, yaml.safe_dump(marker_set.to_dict(), sort_keys=False,
                                                  allow_unicode=True))


def shipped_marker_sets() -> tuple[str, ...]:
    """Names of the marker sets shipped with vitruvian (``vitruvian/mocap/data``)."""
    return tuple(sorted(p.stem for p in DATA_DIR.glob("*.yaml")))


__all__ = ["JointCentre", "MarkerSet", "MarkerSpec", "landmark_in_segment",
           "marker_set_from_dict", "read_marker_set", "shipped_marker_sets", "write_marker_set"]
