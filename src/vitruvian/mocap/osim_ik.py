"""Marker inverse kinematics on OpenSim models, driven by OpenSim's own IK setup files.

:func:`read_ik_setup` reads an ``InverseKinematicsTool`` setup (model and marker files, time
range, accuracy, the ``IKTaskSet`` of marker and coordinate tasks, output names), resolving
relative paths against the setup's folder as OpenSim does. :class:`OsimMarkerIK` builds the
marker IK of an ``.osim`` model (its kinematics from :func:`vitruvian.muscles.osim.read_osim`,
SimmSpline couplings and coordinate couplers included, plus the model's ``MarkerSet``) on
:class:`vitruvian.mocap.solver.MarkerIK`. :func:`run_ik_setup` runs a setup end to end and
writes the ``.mot`` and the marker-error ``.sto`` as OpenSim 4's tool does.

The problem solved per frame is the one OpenSim's ``InverseKinematicsSolver`` hands to
Simbody's assembler (Sherman, Seth & Delp 2011, Procedia IUTAM 2:241–261, the assembler;
Delp et al. 2007, IEEE Trans Biomed Eng 54:1940–1950, OpenSim):

.. code-block:: text

   minimise  ½ Σᵢ wᵢ ‖pᵢ(q) − p̂ᵢ‖² / Σᵢ wᵢ  +  Σⱼ cⱼ (qⱼ − q̂ⱼ)²

over the unlocked independent coordinates, the first sum over the markers observed in the frame
(a marker missing in a frame drops out of both sums), clamped coordinates kept in their range,
locked ones held at their default, coupled coordinates following their coupler function, and
the model's point constraints (e.g. the acromioclavicular joint of a thoracoscapular model)
enforced when ``constraint_weight`` is infinite or added as w·½‖p₁ − p₂‖² when it is not. Markers
are tracked only when the task set applies a task to them and both the model and the trial have
them; the others are reported, not tracked.
"""

from __future__ import annotations

import math
import warnings
import xml.etree.ElementTree as ET
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Literal

import casadi
import numpy as np

from vitruvian.errors import InputError, ModelError, UnknownNameError
from vitruvian.io.atomic import check_writable
from vitruvian.io.markers import read_markers
from vitruvian.io.storage import IK_DESCRIPTION, StorageTable, read_storage, write_storage
from vitruvian.mocap.solver import MarkerIK, TrialSolution
from vitruvian.muscles.osim import OsimSkeleton, read_osim
from vitruvian.status import Status

_TOOL_TAGS = ("InverseKinematicsTool", "InverseKinemtaticsTool")   # the second: an old typo
_UNSET = ("", "Unassigned")


# ---------------------------------------------------------------------------------- setup
@dataclass(frozen=True)
class IKMarkerTask:
    """An ``IKMarkerTask``: track the marker ``name`` with ``weight`` when ``apply``."""

    name: str
    weight: float = 1.0
    apply: bool = True


@dataclass(frozen=True)
class IKCoordinateTask:
    """An ``IKCoordinateTask``: pull coordinate ``name`` towards a value with ``weight``.

    ``value_type`` is ``"default_value"`` (the model's default), ``"manual_value"`` (``value``,
    in radians or metres as in the model) or ``"from_file"`` (the setup's coordinate file).
    """

    name: str
    weight: float = 1.0
    apply: bool = True
    value_type: Literal["default_value", "manual_value", "from_file"] = "default_value"
    value: float = 0.0


@dataclass(frozen=True)
class IKSetup:
    """An OpenSim ``InverseKinematicsTool`` setup; paths are absolute (resolved against the
    setup file's folder) or None where the setup leaves them unassigned.

    Attributes:
        name: The tool's ``name`` attribute (OpenSim names its error file after it).
        model_file: The ``.osim`` model.
        marker_file: The marker trial (``.trc``, or any file :func:`read_markers` reads).
        coordinate_file: Coordinate values for ``from_file`` tasks (``.mot``/``.sto``).
        output_motion_file: Where OpenSim writes the coordinates.
        results_directory: Folder of the marker-error and marker-location files.
        time_range: (start, end) [s]; infinite ends mean the whole trial.
        accuracy: OpenSim's ``accuracy`` (its assembler's tolerance).
        constraint_weight: Weight of the model's constraints (``inf``: enforced).
        marker_tasks: The marker tasks, in file order.
        coordinate_tasks: The coordinate tasks, in file order.
        report_errors: Write the marker-error file (OpenSim's default: yes).
        report_marker_locations: Write the model marker locations.
        source: The setup file read.
    """

    name: str
    model_file: Path | None
    marker_file: Path | None
    coordinate_file: Path | None
    output_motion_file: Path | None
    results_directory: Path
    time_range: tuple[float, float]
    accuracy: float
    constraint_weight: float
    marker_tasks: tuple[IKMarkerTask, ...]
    coordinate_tasks: tuple[IKCoordinateTask, ...]
    report_errors: bool
    report_marker_locations: bool
    source: Path


def _text(element: ET.Element, tag: str) -> str | None:
    child = element.find(tag)
    if child is None or child.text is None:
        return None
    return child.text.strip()


def _bool(element: ET.Element, tag: str, default: bool, where: str) -> bool:
    text = _text(element, tag)
    if text is None or text == "":
        return default
    if text.lower() in ("true", "1", "yes"):
        return True
    if text.lower() in ("false", "0", "no"):
        return False
    raise InputError(f"{where}: <{tag}> is {text!r}; expected true or false.")


def _number(text: str | None, default: float, what: str) -> float:
    if text is None or text == "":
        return default
    try:
        return float(text.replace("Infinity", "inf").replace("infinity", "inf"))
    except ValueError:
        raise InputError(f"{what} is {text!r}; expected a number.") from None


def _path(folder: Path, text: str | None) -> Path | None:
    if text is None or text.strip() in _UNSET:
        return None
    path = Path(text.strip())
    return path if path.is_absolute() else folder / path


def _parse_xml(path: Path, what: str) -> ET.Element:
    if not path.exists():
        raise InputError(f"{what} {str(path)!r} does not exist.")
    try:
        return ET.parse(path).getroot()
    except ET.ParseError as err:
        raise InputError(f"{what} {str(path)!r} is not an XML file ({err}).") from err
    except OSError as err:
        raise InputError(f"cannot read {what} {str(path)!r}: {err.strerror}.") from err


def _read_tasks(task_set: ET.Element, source: Path
                ) -> tuple[list[IKMarkerTask], list[IKCoordinateTask]]:
    if task_set.get("file"):                       # <IKTaskSet file="tasks.xml"/>
        task_path = _path(source.parent, task_set.get("file"))
        assert task_path is not None
        root = _parse_xml(task_path, f"{source.name}: <IKTaskSet file=...>")
        found = root if root.tag == "IKTaskSet" else root.find(".//IKTaskSet")
        if found is None:
            raise InputError(f"{str(task_path)!r} (named by <IKTaskSet file=...> in "
                             f"{source.name}) holds no <IKTaskSet>.")
        task_set, source = found, task_path
    markers: list[IKMarkerTask] = []
    coordinates: list[IKCoordinateTask] = []
    for element in task_set.findall("./objects/*"):
        name = element.get("name", "")
        where = f"{source.name}: {element.tag} {name!r}"
        weight = _number(_text(element, "weight"), 1.0, f"{where} <weight>")
        if not (math.isfinite(weight) and weight >= 0):
            raise InputError(f"{where}: weight {weight}; expected a finite weight ≥ 0.")
        apply = _bool(element, "apply", True, where)
        if element.tag == "IKMarkerTask":
            markers.append(IKMarkerTask(name, weight, apply))
        elif element.tag == "IKCoordinateTask":
            kind = (_text(element, "value_type") or "default_value").lower()
            if kind not in ("default_value", "manual_value", "from_file"):
                raise InputError(f"{where}: <value_type> is {kind!r}; expected default_value, "
                                 "manual_value or from_file.")
            value = _number(_text(element, "value"), 0.0, f"{where} <value>")
            coordinates.append(IKCoordinateTask(name, weight, apply, kind, value))  # type: ignore[arg-type]
        else:
            raise InputError(f"{where}: unknown task type {element.tag!r}; expected "
                             "IKMarkerTask or IKCoordinateTask.")
    return markers, coordinates


def read_ik_setup(path: str | Path) -> IKSetup:
    """Read an OpenSim ``InverseKinematicsTool`` setup file.

    Args:
        path: The setup ``.xml``.

    Returns:
        The setup, with its file names resolved against the setup's folder.

    Raises:
        InputError: The file is missing, not XML, not an IK setup, or holds a malformed value.
    """
    path = Path(path).absolute()
    root = _parse_xml(path, "IK setup")
    tool = root if root.tag in _TOOL_TAGS else next(
        (child for child in root if child.tag in _TOOL_TAGS), None)
    if tool is None:
        raise InputError(f"{str(path)!r} is not an OpenSim IK setup (no <InverseKinematicsTool> "
                         f"element; the root is <{root.tag}>).")
    folder = path.parent
    task_set = tool.find("IKTaskSet")
    marker_tasks, coordinate_tasks = ([], []) if task_set is None else _read_tasks(task_set, path)
    time_text = (_text(tool, "time_range") or "").split()
    if time_text and len(time_text) != 2:
        raise InputError(f"{path.name}: <time_range> is {' '.join(time_text)!r}; expected two "
                         "times [s].")
    t0, t1 = ((_number(time_text[0], -math.inf, f"{path.name}: <time_range>"),
               _number(time_text[1], math.inf, f"{path.name}: <time_range>"))
              if time_text else (-math.inf, math.inf))
    if t1 < t0:
        raise InputError(f"{path.name}: <time_range> ends ({t1} s) before it starts ({t0} s).")
    results = _path(folder, _text(tool, "results_directory")) or folder
    return IKSetup(
        name=tool.get("name", "") or path.stem,
        model_file=_path(folder, _text(tool, "model_file")),
        marker_file=_path(folder, _text(tool, "marker_file")),
        coordinate_file=_path(folder, _text(tool, "coordinate_file")),
        output_motion_file=_path(folder, _text(tool, "output_motion_file")),
        results_directory=results,
        time_range=(t0, t1),
        accuracy=_number(_text(tool, "accuracy"), 1e-5, f"{path.name}: <accuracy>"),
        constraint_weight=_number(_text(tool, "constraint_weight"), math.inf,
                                  f"{path.name}: <constraint_weight>"),
        marker_tasks=tuple(marker_tasks), coordinate_tasks=tuple(coordinate_tasks),
        report_errors=_bool(tool, "report_errors", True, path.name),
        report_marker_locations=_bool(tool, "report_marker_locations", False, path.name),
        source=path)


# ---------------------------------------------------------------------------------- model
class OsimMarkerIK:
    """Marker IK of an OpenSim model for a fixed list of markers.

    The unknowns are the model's independent coordinates that are not locked; locked ones are
    held at their default value, coupled ones follow their coupler. Clamped coordinates are
    bounded by their range; the others are free, as in OpenSim.

    Args:
        skeleton: The model's skeleton (``read_osim(path).skeleton``), with its markers.
        markers: The model markers to track, in the order of the measured data.
        constraint_weight: OpenSim's ``constraint_weight`` for the model's point constraints:
            ``inf`` enforces them, a finite w adds w·½‖p₁ − p₂‖² (Simbody's constraint goal).
        compile: Compile the derivatives to C (False: CasADi's virtual machine).

    Raises:
        UnknownNameError: A marker the model does not have.
    """

    def __init__(self, skeleton: OsimSkeleton, markers: list[str] | tuple[str, ...], *,
                 constraint_weight: float = math.inf, compile: bool = True) -> None:
        self.skeleton = skeleton
        self.marker_names = tuple(markers)
        for name in self.marker_names:
            if name not in skeleton.markers:
                raise UnknownNameError("marker", name, sorted(skeleton.markers),
                                       where=f"model {skeleton.name!r}")
        independent = skeleton.coordinate_names
        info = skeleton.coordinates
        self.free = tuple(c for c in independent if not info[c].get("locked", False))
        self.locked = tuple(c for c in independent if info[c].get("locked", False))
        q = casadi.SX.sym("q", len(self.free))
        full: list[Any] = []
        for c in independent:
            full.append(q[self.free.index(c)] if c in self.free else info[c]["default"])
        poser = skeleton.poser(casadi.vertcat(*full))
        positions = []
        for name in self.marker_names:
            body, location = skeleton.markers[name]
            T = poser.segment_pose(body)
            positions.append(casadi.mtimes(T[:3, :3], casadi.DM(location)) + T[:3, 3])
        #: Every coordinate of the model (independent, locked and coupled), in model order.
        self.coordinate_names = tuple(skeleton.all_coordinates)
        values = casadi.vertcat(*[poser.coordinate(c) for c in self.coordinate_names])
        lower = np.array([info[c]["range"][0] if info[c].get("clamped") else -np.inf
                          for c in self.free])
        upper = np.array([info[c]["range"][1] if info[c].get("clamped") else np.inf
                          for c in self.free])
        gaps = []
        enforced = getattr(skeleton, "point_constraints", []) if constraint_weight > 0 else []
        for _, body_1, point_1, body_2, point_2 in enforced:
            T1, T2 = poser.segment_pose(body_1), poser.segment_pose(body_2)
            gaps.append(casadi.mtimes(T1[:3, :3], casadi.DM(point_1)) + T1[:3, 3]
                        - casadi.mtimes(T2[:3, :3], casadi.DM(point_2)) - T2[:3, 3])
        tag = f"osim_ik_{_identifier(skeleton.name)}_{len(self.free)}_{len(self.marker_names)}"
        self.solver = MarkerIK(q, casadi.vertcat(*positions), lower, upper,
                               coordinate_targets=values, name=tag, compile=compile,
                               constraints=casadi.vertcat(*gaps) if gaps else None,
                               constraint_weight=(constraint_weight if math.isinf(
                                   constraint_weight) else 0.5 * constraint_weight))
        self._values = casadi.Function(f"{tag}_values", [q], [values])
        self._markers = casadi.Function(f"{tag}_markers", [q], [casadi.vertcat(*positions)])
        self.q0 = np.array([info[c]["default"] for c in self.free])

    def coordinate_values(self, Q: np.ndarray) -> np.ndarray:
        """Every coordinate's value for free-coordinate rows ``Q`` (n_frames, n_free) →
        (n_frames, n_coordinates) [rad or m]."""
        Q = np.atleast_2d(Q)
        mapped = self._values.map(Q.shape[0])
        return np.asarray(mapped(Q.T).full()).T

    def marker_positions(self, Q: np.ndarray) -> np.ndarray:
        """Model marker positions in ground for rows ``Q``: (n_frames, m, 3) [m]."""
        Q = np.atleast_2d(Q)
        mapped = self._markers.map(Q.shape[0])
        return np.asarray(mapped(Q.T).full()).T.reshape(Q.shape[0], -1, 3)


def _identifier(text: str) -> str:
    return "".join(ch if ch.isalnum() else "_" for ch in text)[:40] or "model"


# ---------------------------------------------------------------------------------- running
@dataclass(frozen=True)
class OsimIKResult:
    """What :func:`run_ik_setup` computed and wrote.

    Attributes:
        time: Frame times, shape (n_frames,) [s].
        coordinate_names: Every model coordinate, in the model's order (the ``.mot`` columns).
        values: Coordinate values, shape (n_frames, n_coordinates) [rad or m].
        rotational: Which coordinates are rotational (written in degrees), shape (n_coords,).
        marker_names: The tracked markers.
        marker_errors: Per-marker distance model ↔ measured, shape (n_frames, m) [m], NaN
            where a marker is missing.
        total_squared_error: Σ of squared marker errors per frame [m²] (OpenSim's column).
        rms: Per-frame marker RMS over the observed tracked markers [m].
        max: Per-frame largest marker error [m].
        solution: The solver's per-frame record (iterations, status, wall time).
        ignored_markers: Marker tasks not tracked, with the reason.
        outputs: The files written.
        warnings: Everything reported along the way.
    """

    time: np.ndarray
    coordinate_names: tuple[str, ...]
    values: np.ndarray
    rotational: np.ndarray
    marker_names: tuple[str, ...]
    marker_errors: np.ndarray
    total_squared_error: np.ndarray
    rms: np.ndarray
    max: np.ndarray
    solution: TrialSolution
    ignored_markers: dict[str, str] = field(default_factory=dict)
    outputs: tuple[Path, ...] = ()
    warnings: tuple[str, ...] = ()

    def degrees(self) -> np.ndarray:
        """``values`` with rotational coordinates in degrees (the ``.mot`` table)."""
        out = self.values.copy()
        out[:, self.rotational] = np.degrees(out[:, self.rotational])
        return out


def _require(path: Path | None, element: str, setup: Path) -> Path:
    if path is None:
        raise InputError(f"{setup.name}: <{element}> is not set; name the file in the setup "
                         "or pass it explicitly.")
    if not path.exists():
        raise InputError(f"{setup.name}: <{element}> names {str(path)!r}, which does not "
                         "exist.")
    return path


def run_ik_setup(setup_path: str | Path, *, model: str | Path | None = None,
                 markers: str | Path | None = None, output: str | Path | None = None,
                 errors_output: str | Path | None = None,
                 locations_output: str | Path | None = None,
                 time_range: tuple[float, float] | None = None,
                 tolerance: float | None = None, compile: bool = True,
                 progress: Callable[[int, int], None] | None = None,
                 write: bool = True) -> OsimIKResult:
    """Run an OpenSim IK setup with vitruvian's solver and write OpenSim's files.

    Args:
        setup_path: The ``InverseKinematicsTool`` setup ``.xml``.
        model: Model file overriding the setup's ``model_file``.
        markers: Marker file overriding the setup's ``marker_file``.
        output: The ``.mot`` to write (default: the setup's ``output_motion_file``).
        errors_output: The marker-error ``.sto`` (default: when the setup reports errors,
            ``<name>_ik_marker_errors.sto`` beside the ``.mot``, OpenSim's name).
        locations_output: The model-marker-location ``.sto`` (default: when the setup reports
            them, ``<name>_ik_model_marker_locations.sto`` beside the ``.mot``).
        time_range: (start, end) [s] overriding the setup's.
        tolerance: Coordinate tolerance of the solver [rad or m] (default: the setup's
            accuracy, at most 1e-6).
        compile: Compile the derivatives to C.
        progress: Called as ``progress(frame_index, n_frames)`` after each frame.
        write: False computes without writing any file.

    Returns:
        The coordinates, marker errors and the files written.

    Raises:
        InputError: A missing or unreadable file (naming the setup element), no usable marker,
            a coordinate task on a coordinate the model lacks, an output equal to an input.
    """
    setup = read_ik_setup(setup_path)
    model_path = Path(model) if model is not None else _require(setup.model_file, "model_file",
                                                                 setup.source)
    marker_path = Path(markers) if markers is not None else _require(setup.marker_file,
                                                                     "marker_file", setup.source)
    for path, what in ((model_path, "model"), (marker_path, "marker file")):
        if not path.exists():
            raise InputError(f"{what} {str(path)!r} does not exist.")
    out_path: Path | None = Path(output) if output is not None else setup.output_motion_file
    inputs: tuple[Path, ...] = (setup.source, model_path, marker_path)
    if setup.coordinate_file is not None:
        inputs += (setup.coordinate_file,)
    outputs: list[Path] = []
    err_path = loc_path = None
    if write:
        if out_path is None:
            raise InputError(f"{setup.source.name}: <output_motion_file> is not set; give an "
                             "output file.")
        base = out_path.parent
        err_path = (Path(errors_output) if errors_output is not None else
                    base / f"{setup.name}_ik_marker_errors.sto" if setup.report_errors else None)
        loc_path = (Path(locations_output) if locations_output is not None else
                    base / f"{setup.name}_ik_model_marker_locations.sto"
                    if setup.report_marker_locations else None)
        planned: tuple[tuple[Path | None, str], ...] = (
            (out_path, "-o"), (err_path, "marker-error output"),
            (loc_path, "marker-location output"))
        for target, what in planned:
            if target is not None:
                check_writable(target, inputs=inputs, what=what)

    notes: list[str] = []
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        try:
            msk = read_osim(model_path)
        except ModelError as err:
            raise ModelError(f"model {str(model_path)!r}: {err}") from err
    notes += [str(w.message) for w in caught]
    skeleton = msk.skeleton
    trial = read_markers(marker_path)
    notes += list(trial.warnings)
    t0, t1 = time_range if time_range is not None else setup.time_range
    trial = trial.slice_time(t0 if math.isfinite(t0) else None,
                             t1 if math.isfinite(t1) else None)

    # Markers: a task that applies, a model marker, a trial marker (OpenSim's rule).
    ignored: dict[str, str] = {}
    chosen: list[str] = []
    weights: list[float] = []
    for task in setup.marker_tasks:
        if not task.apply:
            ignored[task.name] = "task not applied"
        elif task.name not in skeleton.markers:
            ignored[task.name] = "not in the model's MarkerSet"
        elif task.name not in trial.names:
            ignored[task.name] = f"not in the marker file {marker_path.name}"
        elif task.weight == 0.0:
            ignored[task.name] = "weight 0"
        elif task.name not in chosen:
            chosen.append(task.name)
            weights.append(task.weight)
    for name, reason in ignored.items():
        if reason != "task not applied":
            notes.append(f"marker task {name!r} ignored: {reason}")
    if not chosen:
        raise InputError(f"{setup.source.name}: no marker task names a marker that both the "
                         f"model {model_path.name} and the trial {marker_path.name} have; "
                         f"model markers: {sorted(skeleton.markers)[:8]}…, trial markers: "
                         f"{list(trial.names)[:8]}….")
    ik = OsimMarkerIK(skeleton, chosen, constraint_weight=setup.constraint_weight,
                      compile=compile)
    measured = trial.select(chosen).lab_positions()

    # Coordinate tasks (targets on any model coordinate).
    names = ik.coordinate_names
    n_frames = trial.n_frames
    values = np.full((n_frames, len(names)), np.nan)
    cweights = np.zeros(len(names))
    table: StorageTable | None = None
    for ctask in setup.coordinate_tasks:
        if not ctask.apply or ctask.weight == 0.0:
            continue
        if ctask.name not in names:
            raise UnknownNameError("coordinate", ctask.name, names,
                                   where=f"{setup.source.name} IKCoordinateTask")
        j = names.index(ctask.name)
        cweights[j] = ctask.weight
        if ctask.value_type == "default_value":
            values[:, j] = skeleton.coordinates[ctask.name]["default"]
        elif ctask.value_type == "manual_value":
            values[:, j] = ctask.value
        else:
            if table is None:
                coordinate_file = _require(setup.coordinate_file, "coordinate_file",
                                           setup.source)
                table = read_storage(coordinate_file)
            if ctask.name not in table.columns:
                raise UnknownNameError("column", ctask.name, table.columns,
                                       where=f"coordinate file {table.name!r}")
            column = table.column(ctask.name).astype(float)
            if table.in_degrees and skeleton.coordinates[ctask.name]["motion_type"] == \
                    "rotational":
                column = np.radians(column)
            values[:, j] = np.interp(trial.time, table.time, column)
    tol = tolerance if tolerance is not None else min(setup.accuracy, 1e-6)
    solution = ik.solver.solve_trial(measured, np.asarray(weights), ik.q0,
                                     coordinate_values=values, coordinate_weights=cweights,
                                     normalise_weights=True, tolerance=tol, progress=progress)
    bad = [i for i, s in enumerate(solution.status) if s is not Status.CONVERGED]
    if bad:
        notes.append(f"{len(bad)} of {n_frames} frames did not converge (first at t = "
                     f"{trial.time[bad[0]]:.4f} s: {solution.status[bad[0]].value})")
    all_values = ik.coordinate_values(solution.q)
    rotational = np.array([skeleton.coordinates[c]["motion_type"] == "rotational"
                           for c in names])
    squared = np.where(np.isfinite(solution.errors), solution.errors ** 2, 0.0)
    total = squared.sum(axis=1)
    result = OsimIKResult(time=np.asarray(trial.time, float).copy(), coordinate_names=names,
                          values=all_values, rotational=rotational, marker_names=tuple(chosen),
                          marker_errors=solution.errors, total_squared_error=total,
                          rms=solution.rms, max=solution.max, solution=solution,
                          ignored_markers=ignored, warnings=tuple(notes))
    if not write:
        return result
    assert out_path is not None
    write_storage(out_path, StorageTable(name="Coordinates", columns=names, time=result.time,
                                         data=result.degrees(), in_degrees=True,
                                         description=IK_DESCRIPTION))
    outputs.append(out_path)
    if err_path is not None:
        write_storage(err_path, StorageTable(
            name="Model Marker Errors from IK",
            columns=("total_squared_error", "marker_error_RMS", "marker_error_max"),
            time=result.time, data=np.column_stack([total, result.rms, result.max]),
            in_degrees=False))
        outputs.append(err_path)
    if loc_path is not None:
        positions = ik.marker_positions(solution.q)
        labels = tuple(f"{m}_{axis}" for m in chosen for axis in ("tx", "ty", "tz"))
        write_storage(loc_path, StorageTable(name="Model Marker Locations from IK",
                                             columns=labels, time=result.time,
                                             data=positions.reshape(n_frames, -1),
                                             in_degrees=False))
        outputs.append(loc_path)
    return OsimIKResult(**{**result.__dict__, "outputs": tuple(outputs)})


__all__ = ["IKCoordinateTask", "IKMarkerTask", "IKSetup", "OsimIKResult", "OsimMarkerIK",
           "read_ik_setup", "run_ik_setup"]
