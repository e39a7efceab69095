"""The task file: one schema and one reader for posture, motion and zone tasks and scenes.

A task file (YAML, or JSON by the ``.json`` suffix) describes a body, the DOFs it may move,
what it must reach and what it must keep clear of. Every program that reads one (``vitruvian
posture``, ``motion``, ``zones``, ``assess``, ``study``, pictures and the viewer) reads it here,
with the same rules and the same error messages.

```yaml
name: seated dashboard reach                # optional label; description too
human: {sex: male, percentile: 50}          # or {sex: female, stature: 1.62, mass: 60}
free: [spine, right_arm]                    # DOF groups or DOF names; default all
fixed: {pelvis_tz: 0.0}                     # DOF values held fixed [rad or m]
initial: start.json                         # posture file (relative to this file)
targets:
  - {point: right_index_tip, position: [0.55, -0.20, 1.10]}
  - {point: right_forearm, offset: [0, 0, -0.1], position: [0.3, -0.3, 0.9], key: forearm}
orientations:
  - {segment: right_hand, axis: [0, 0, 1], direction: [0, 0, -1]}
obstacles:                                  # [m], world frame
  - {type: box, center: [0.6, 0.0, 0.8], size: [0.3, 0.8, 0.05]}    # size: full edges
  - {type: sphere, center: [0.5, 0.4, 1.4], radius: 0.1}
  - {type: capsule, a: [0.4, -0.6, 0.2], b: [0.4, -0.6, 0.8], radius: 0.05}
  - {type: plane, point: [0, 0, 0.7], normal: [0, 0, 1]}
  - {type: mesh, file: desk.stl, units: mm, transform: {...}}
self_collision: true
measures: {discomfort: 1.0, vision: 0.2}    # weights; default {human_like: 1.0}
look_at: [0.6, 0.0, 1.0]                    # vision target; default the first target
seat: {...}                                 # seating; see vitruvian.posture.seat
```

A **motion task** adds (see :class:`MotionTaskSpec`) ``duration`` [s], ``time_steps``,
``control_points``, ``path`` and ``dynamics``; its defaults differ (``free: [spine,
right_arm]``, ``measures: {discomfort: 1.0}``) and it has no ``seat``. A **zone task**
(``vitruvian zones``) is a posture task whose first target is swept over a grid; a **scene**
(pictures, the viewer) is any task file, of which only ``targets`` and ``obstacles`` are drawn.

Capsule ends are ``a`` and ``b`` (as :class:`vitruvian.posture.CapsuleObstacle`); no shipped
file or document uses another spelling, so none is accepted. Unknown fields are errors
everywhere: a misspelt field would otherwise be silently ignored.

Errors are :class:`~vitruvian.errors.InputError` (exit code 2 from the CLI), one line naming
the file, the field path, the value given and what is allowed::

    task file 'desk.yaml': obstacles[2].radius: Input should be greater than 0 (got -0.1)
"""

from __future__ import annotations

import copy
import json
import typing
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Annotated, Any, Literal

from pydantic import BaseModel, ConfigDict, Field, ValidationError, field_validator, model_validator

from vitruvian.errors import InputError

if TYPE_CHECKING:
    from vitruvian.model import Model

#: Largest coordinate of a position in a task file [m]: targets, obstacles, look_at.
MAX_DISTANCE = 100.0
#: Most targets, orientations and obstacles a task may list (each adds constraints).
MAX_TARGETS, MAX_OBSTACLES = 100, 1000
#: Stature [m] and body mass [kg] accepted for a body (wider than any adult population).
STATURE_RANGE, MASS_RANGE = (0.5, 2.5), (10.0, 300.0)
#: Bounds of a motion task: time steps, duration [s], control points, loads.
MAX_TIME_STEPS, MAX_DURATION, MAX_CONTROL_POINTS = 2000, 600.0, 200
MAX_LOAD_MASS, MAX_FORCE, MAX_MOMENT = 1000.0, 1e5, 1e4        # [kg], [N], [N·m]

Coordinate = Annotated[float, Field(ge=-MAX_DISTANCE, le=MAX_DISTANCE)]
Vector3 = tuple[Coordinate, Coordinate, Coordinate]
Direction = tuple[float, float, float]
Weight = Annotated[float, Field(gt=0, le=1e6)]
ForceComponent = Annotated[float, Field(ge=-MAX_FORCE, le=MAX_FORCE)]
MomentComponent = Annotated[float, Field(ge=-MAX_MOMENT, le=MAX_MOMENT)]
Kind = Literal["posture", "motion"]


class Strict(BaseModel):
    """Base of every block of a task file: unknown fields, NaN and ±inf are refused."""

    model_config = ConfigDict(extra="forbid", allow_inf_nan=False)


# --------------------------------------------------------------------------- common parts
class HumanSpec(Strict):
    """``human``: the body built with :meth:`vitruvian.Model.from_anthropometry`."""

    sex: Literal["male", "female"] = "male"
    percentile: float | None = Field(default=None, ge=1, le=99)
    stature: float | None = Field(default=None, ge=STATURE_RANGE[0], le=STATURE_RANGE[1],
                                  description="[m]")
    mass: float | None = Field(default=None, ge=MASS_RANGE[0], le=MASS_RANGE[1],
                               description="[kg]")
    age: float = Field(default=30.0, gt=0, le=120)

    def build(self) -> Model:
        """The :class:`~vitruvian.Model` of this body."""
        from vitruvian.model import Model

        return Model.from_anthropometry(sex=self.sex, percentile=self.percentile,
                                        stature=self.stature, body_mass=self.mass, age=self.age)


class TargetSpec(Strict):
    """``targets[k]``: a point of the body (landmark or segment) and where it must be [m]."""

    point: str
    position: Vector3
    offset: Vector3 | None = None
    key: str | None = None


class OrientationSpec(Strict):
    """``orientations[k]``: a segment axis (segment frame) that must point along a direction."""

    segment: str
    axis: Direction = (0.0, 0.0, 1.0)
    direction: Direction


#: The fields each obstacle type takes (besides ``type``) and those it requires.
OBSTACLE_FIELDS: dict[str, tuple[tuple[str, ...], tuple[str, ...]]] = {
    "sphere": (("center", "radius"), ("center", "radius")),
    "capsule": (("a", "b", "radius"), ("a", "b", "radius")),
    "box": (("center", "size"), ("center", "size")),
    "plane": (("point", "normal"), ()),
    "mesh": (("file", "units", "transform"), ()),
}


class ObstacleSpec(Strict):
    """``obstacles[k]``: a sphere, capsule, box, plane or mesh the body keeps clear of [m]."""

    type: Literal["sphere", "capsule", "box", "plane", "mesh"]
    center: Vector3 | None = None
    radius: float | None = Field(default=None, gt=0, le=MAX_DISTANCE)
    size: Vector3 | None = None
    a: Vector3 | None = None
    b: Vector3 | None = None
    point: Vector3 | None = None
    normal: Direction | None = None
    file: str | None = Field(default=None, description="mesh file, relative to the task file")
    units: str | None = Field(default=None, description="mesh length unit: m or mm")
    transform: Any = Field(default=None, description="mesh placement: 4×4 or mapping")

    @model_validator(mode="after")
    def _fields_of_the_type(self) -> ObstacleSpec:
        allowed, required = OBSTACLE_FIELDS[self.type]
        given = set(self.fields()) - {"type"}
        for name in sorted(given - set(allowed)):
            what = ("applies to mesh obstacles only" if name in OBSTACLE_FIELDS["mesh"][0]
                    else f"is not a field of a {self.type} obstacle")
            raise ValueError(f"{name!r} {what}; a {self.type} takes {', '.join(allowed)}")
        missing = [name for name in required if name not in given]
        if missing:
            raise ValueError(f"a {self.type} obstacle needs {', '.join(map(repr, missing))} "
                             f"(it takes {', '.join(allowed)})")
        return self

    def fields(self) -> dict[str, Any]:
        """The fields given (``None`` dropped), the form :func:`obstacle_from_dict` takes."""
        return {k: v for k, v in self.model_dump().items() if v is not None}


# --------------------------------------------------------------------------- the task
class TaskSpec(Strict):
    """A posture task (also the common part of every task file)."""

    name: str = ""
    description: str = ""
    human: HumanSpec = HumanSpec()
    free: list[str] | None = None
    fixed: dict[str, float] = {}
    initial: str | None = None
    targets: list[TargetSpec] = Field(default=[], max_length=MAX_TARGETS)
    orientations: list[OrientationSpec] = Field(default=[], max_length=MAX_TARGETS)
    obstacles: list[ObstacleSpec] = Field(default=[], max_length=MAX_OBSTACLES)
    self_collision: bool = False
    measures: dict[str, Weight] = {"human_like": 1.0}
    look_at: Vector3 | None = None
    seat: dict[str, Any] | None = None      # seating; see vitruvian.posture.seat

    @field_validator("measures")
    @classmethod
    def _positive_weights(cls, value: dict[str, float]) -> dict[str, float]:
        if not value:
            raise ValueError("give at least one measure, e.g. {discomfort: 1.0}")
        for name, weight in value.items():
            if weight <= 0:
                raise ValueError(f"weight of {name!r} is {weight}; weights must be > 0")
        return value

    @property
    def target_positions(self) -> dict[str, Vector3]:
        """Target positions by task key (``key``, else ``point``) [m]."""
        return {t.key or t.point: t.position for t in self.targets}


# --------------------------------------------------------------------------- motion extension
class PathSpec(Strict):
    """``path``: the minimum-jerk path of the targets (Flash & Hogan 1985) and its via points."""

    type: Literal["minimum-jerk"] = "minimum-jerk"
    via: dict[str, Annotated[list[Vector3], Field(max_length=100)]] = Field(default_factory=dict)
    tolerance: float = Field(default=5e-4, gt=0, le=1.0, description="[m]")
    stop_at_via: bool = False


class TorqueSpec(Strict):
    """``dynamics.torque``: the dynamic-effort objective (weight, normalised by strength)."""

    weight: float = Field(default=1.0, gt=0)
    normalised: bool = False


class LoadSpec(Strict):
    """``dynamics.loads[k]``: a point mass [kg], a force [N] or a moment [N·m] on the body."""

    mass: float | None = Field(default=None, gt=0, le=MAX_LOAD_MASS, description="[kg]")
    force: tuple[ForceComponent, ForceComponent, ForceComponent] | None = None
    moment: tuple[MomentComponent, MomentComponent, MomentComponent] | None = None
    at: str | None = None
    segment: str | None = None
    offset: Vector3 | None = None

    def fields(self) -> dict[str, Any]:
        """The fields given (``None`` dropped), the form ``load_from_dict`` takes."""
        return {k: v for k, v in self.model_dump().items() if v is not None}


class DynamicsSpec(Strict):
    """``dynamics``: loads, the torque objective, torque limits [N·m] and balance (ZMP)."""

    loads: list[LoadSpec] = Field(default=[], max_length=100)
    torque: TorqueSpec | None = None
    torque_limits: dict[str, Annotated[float, Field(gt=0, le=MAX_MOMENT)]] = Field(
        default_factory=dict)
    balance: bool = False
    zmp_margin: float = Field(default=0.0, ge=-1.0, le=1.0, description="[m]")


class MotionTaskSpec(TaskSpec):
    """A motion task: a posture task plus timing, path and dynamics."""

    duration: float = Field(default=1.0, le=MAX_DURATION, description="[s]")  # > 0: problem
    time_steps: int = Field(default=43, ge=2, le=MAX_TIME_STEPS)
    control_points: int = Field(default=8, ge=1, le=MAX_CONTROL_POINTS)
    path: PathSpec = PathSpec()
    dynamics: DynamicsSpec | None = None
    measures: dict[str, float] = Field(default_factory=lambda: {"discomfort": 1.0})
    free: list[str] | None = Field(default_factory=lambda: ["spine", "right_arm"])


#: The top-level fields only a motion task has: a file with any of them is a motion task.
MOTION_FIELDS = frozenset(set(MotionTaskSpec.model_fields) - set(TaskSpec.model_fields))
SPECS: dict[str, type[TaskSpec]] = {"posture": TaskSpec, "motion": MotionTaskSpec}


def task_kind(data: Any) -> Kind:
    """``"motion"`` for a task mapping with any motion field (:data:`MOTION_FIELDS`),
    else ``"posture"``."""
    return "motion" if isinstance(data, dict) and MOTION_FIELDS & set(data) else "posture"


# --------------------------------------------------------------------------- errors
def _location(loc: tuple[Any, ...]) -> str:
    out = ""
    for part in loc:
        out += f"[{part}]" if isinstance(part, int) else (f".{part}" if out else str(part))
    return out


def _model_at(spec_class: type[BaseModel], loc: tuple[Any, ...]) -> type[BaseModel] | None:
    """The block class that holds the field at ``loc`` (``loc`` without its last part)."""
    current: Any = spec_class
    for part in loc:
        if isinstance(part, int):
            continue
        if not (isinstance(current, type) and issubclass(current, BaseModel)):
            return None
        field = current.model_fields.get(str(part))
        if field is None:
            return None
        current = _block_class(field.annotation)
    return current if isinstance(current, type) and issubclass(current, BaseModel) else None


def _block_class(annotation: Any) -> Any:
    """The BaseModel class inside ``X | None``, ``list[X]`` or ``dict[str, X]``."""
    if isinstance(annotation, type) and issubclass(annotation, BaseModel):
        return annotation
    for arg in typing.get_args(annotation):
        found = _block_class(arg)
        if found is not None:
            return found
    return None


def _value_at(data: Any, loc: tuple[Any, ...]) -> Any:
    for part in loc:
        try:
            data = data[part]
        except (KeyError, IndexError, TypeError):
            return None
    return data


def _message(item: Any, spec_class: type[BaseModel] | None, data: Any) -> str:
    loc = tuple(item["loc"])
    kind, msg = item["type"], str(item["msg"]).removeprefix("Value error, ")
    if kind == "extra_forbidden" and loc:
        parent = _value_at(data, loc[:-1])
        block = _model_at(spec_class, loc[:-1]) if spec_class is not None else None
        if block is ObstacleSpec and isinstance(parent, dict) and \
                parent.get("type") in OBSTACLE_FIELDS:
            allowed: list[str] = ["type", *OBSTACLE_FIELDS[parent["type"]][0]]
        else:
            allowed = list(block.model_fields) if block is not None else []
        msg = "unknown field" + (f"; allowed: {', '.join(allowed)}" if allowed else "")
        if block is ObstacleSpec and loc[-1] in ("start", "end"):
            msg += " (capsule ends are 'a' and 'b')"
    value = item.get("input")
    if kind == "missing" or isinstance(value, dict):      # the message names the field
        return f"{_location(loc) or 'file'}: {msg}"
    shown = repr(value)
    if len(shown) > 60:
        shown = shown[:57] + "..."
    return f"{_location(loc) or 'file'}: {msg} (got {shown})"


def format_errors(err: ValidationError, where: str, *, spec_class: type[BaseModel] | None = None,
                  data: Any = None, limit: int = 3) -> str:
    """One line for a pydantic error: the first ``limit`` problems, each with its field path
    (``obstacles[2].radius``), what is allowed and the value given, prefixed by ``where`` (the
    file). With ``spec_class`` and ``data``, an unknown field lists the allowed ones."""
    errors = err.errors()
    lines = [_message(item, spec_class, data) for item in errors[:limit]]
    more = f" (+{len(errors) - limit} more)" if len(errors) > limit else ""
    return f"{where}: " + "; ".join(lines) + more


def validate(spec_class: type[BaseModel], data: Any, where: str, *,
             expected: str = "a mapping of task fields (human, targets, ...)") -> Any:
    """Validate a task-file object (or one block of it, or another file kind read with the
    same rules, e.g. a stress case) against ``spec_class``; ``expected`` names what a
    non-mapping should have been.

    Raises:
        InputError: ``data`` is not a mapping or breaks the schema (one line, see
            :func:`format_errors`).
    """
    if not isinstance(data, dict):
        raise InputError(f"{where}: expected {expected}, got {type(data).__name__}.")
    try:
        return spec_class.model_validate(data)
    except ValidationError as err:
        raise InputError(format_errors(err, where, spec_class=spec_class, data=data)) from err
    except RecursionError as err:
        raise InputError(f"{where}: nested too deeply.") from err


# --------------------------------------------------------------------------- reading
def parse_text(text: str, *, source: str, json_format: bool = False) -> Any:
    """Parse YAML (safe loader) or, with ``json_format``, JSON text; errors name ``source``
    (e.g. ``"task file 'x.yaml'"``) and the line."""
    import yaml

    text = text.removeprefix("\ufeff")
    try:
        if json_format:
            try:
                return json.loads(text)
            except json.JSONDecodeError as err:
                raise InputError(f"{source} is not valid JSON: {err.msg} at line {err.lineno}, "
                                 f"column {err.colno}.") from err
        try:
            return yaml.safe_load(text)
        except yaml.YAMLError as err:
            mark = getattr(err, "problem_mark", None)
            place = f" at line {mark.line + 1}, column {mark.column + 1}" if mark else ""
            problem = getattr(err, "problem", None) or str(err).splitlines()[0]
            raise InputError(f"{source} is not valid YAML: {problem}{place}.") from err
    except RecursionError as err:
        raise InputError(f"{source} is nested too deeply.") from err


def read_data(path: str | Path, *, what: str = "task file") -> Any:
    """Read and parse a YAML or JSON file (JSON by the ``.json`` suffix); errors name the
    file and line (missing, binary, not UTF-8, bad syntax)."""
    from vitruvian.io.atomic import read_text_file

    path = Path(path)
    text = read_text_file(path, what=what)
    return parse_text(text, source=f"{what} {str(path)!r}",
                      json_format=path.suffix.lower() == ".json")


def resolve_path(value: str | None, base: Path | None) -> Path | None:
    """A path from a task file, relative to the file's folder ``base``."""
    if value is None:
        return None
    path = Path(value)
    return base / path if base is not None and not path.is_absolute() else path


@dataclass(frozen=True)
class TaskFile:
    """A validated task file: the spec, the mapping it came from and where it lives.

    Attributes:
        spec: The validated :class:`TaskSpec` (a :class:`MotionTaskSpec` for a motion task).
        data: The mapping as read (a deep copy; builders may take it apart).
        kind: ``"posture"`` or ``"motion"``.
        where: How errors name the file, e.g. ``"task file 'desk.yaml'"``.
        base: The folder relative paths (``initial``, mesh ``file``) are read from.
        path: The file, or ``None`` for a mapping given in memory.
    """

    spec: TaskSpec
    data: dict[str, Any]
    kind: Kind
    where: str
    base: Path | None
    path: Path | None

    @property
    def initial(self) -> Path | None:
        """The ``initial`` posture file, resolved against :attr:`base`."""
        return resolve_path(self.spec.initial, self.base)


def validate_task(data: Any, *, kind: Kind | Literal["auto"] = "auto", where: str = "task",
                  base: Path | None = None, path: Path | None = None) -> TaskFile:
    """Validate a task mapping as a posture or motion task (``"auto"``: by its fields).

    Raises:
        InputError: not a mapping, or a field breaks the schema (the field path, the value and
            what is allowed); a posture-only block (``seat``) in a motion task.
    """
    chosen: Kind = task_kind(data) if kind == "auto" else kind
    spec = validate(SPECS[chosen], data, where)
    if chosen == "motion" and spec.seat is not None:
        raise InputError(f"{where}: 'seat' is a posture-task block; a motion starts from its "
                         f"'initial' posture (seat the manikin with 'vitruvian posture' and "
                         f"give its result file as 'initial').")
    return TaskFile(spec=spec, data=copy.deepcopy(data), kind=chosen, where=where, base=base,
                    path=path)


def read_task_file(path: str | Path, *, kind: Kind | Literal["auto"] = "auto") -> TaskFile:
    """Read and validate a task file (YAML, or JSON by the suffix).

    Args:
        path: The file.
        kind: ``"posture"``, ``"motion"`` or ``"auto"`` (motion if it has a motion field).

    Raises:
        InputError: the file is missing or unreadable, not YAML/JSON, or breaks the schema.
    """
    path = Path(path)
    return validate_task(read_data(path), kind=kind, where=f"task file {str(path)!r}",
                         base=path.parent, path=path)


def read_obstacles(data: Any, *, where: str) -> list[ObstacleSpec]:
    """Validate an ``obstacles`` list on its own (errors name ``where`` and
    ``obstacles[k].field``)."""
    if not isinstance(data, list):
        raise InputError(f"{where}: obstacles: expected a list of obstacles (sphere, capsule, "
                         f"box, plane or mesh), got {type(data).__name__}.")
    holder = validate(_Obstacles, {"obstacles": data}, where)
    return list(holder.obstacles)


class _Obstacles(Strict):
    obstacles: list[ObstacleSpec] = Field(default=[], max_length=MAX_OBSTACLES)


__all__ = [
    "MOTION_FIELDS",
    "OBSTACLE_FIELDS",
    "DynamicsSpec",
    "HumanSpec",
    "LoadSpec",
    "MotionTaskSpec",
    "ObstacleSpec",
    "OrientationSpec",
    "PathSpec",
    "Strict",
    "TargetSpec",
    "TaskFile",
    "TaskSpec",
    "TorqueSpec",
    "Vector3",
    "format_errors",
    "parse_text",
    "read_data",
    "read_obstacles",
    "read_task_file",
    "resolve_path",
    "task_kind",
    "validate",
    "validate_task",
]
