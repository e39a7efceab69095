"""Posture task files: the problem built from a task file read by :mod:`vitruvian.io.taskfile`.

The file format (YAML, JSON accepted), its schema and its error messages live in
:mod:`vitruvian.io.taskfile`; this module turns a validated task into a
:class:`~vitruvian.posture.PostureProblem`:

```yaml
human: {sex: male, percentile: 50}
free: [spine, right_arm]
targets:
  - {point: right_index_tip, position: [0.55, -0.20, 1.10]}
obstacles:
  - {type: box, center: [0.6, 0.0, 0.8], size: [0.3, 0.8, 0.05]}
measures: {discomfort: 1.0}
```
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any

from vitruvian.errors import InputError, VitruvianError
from vitruvian.io.taskfile import (
    MASS_RANGE,
    MAX_DISTANCE,
    MAX_OBSTACLES,
    MAX_TARGETS,
    STATURE_RANGE,
    HumanSpec,
    ObstacleSpec,
    OrientationSpec,
    TargetSpec,
    TaskFile,
    TaskSpec,
    Vector3,
    format_errors,
    read_data,
    resolve_path,
    validate,
    validate_task,
)
from vitruvian.model import Model
from vitruvian.posture.objectives import objective_from_name
from vitruvian.posture.problem import PostureProblem
from vitruvian.posture.seat import seat_task_problem
from vitruvian.tasks import Orientation, Reach
from vitruvian.tasks.obstacles import obstacle_from_dict

# the schema's names, kept importable from here (the viewer, study and workspace use them)
validate_spec = validate
format_validation = format_errors


def build_obstacles(specs: list[ObstacleSpec], base: Path | None, where: str) -> list[Any]:
    """The obstacles of a task, motion or zone file; a mesh file is read relative to ``base``
    and errors name the obstacle (``task file 'x.yaml': obstacles[2]: ...``)."""
    return [obstacle_from_dict(spec.fields(), base=base, where=f"{where}: obstacles[{k}]")
            for k, spec in enumerate(specs)]


@dataclass(frozen=True)
class Task:
    """A loaded task: its specification, the model and the problem built from it."""

    spec: TaskSpec
    model: Model
    problem: PostureProblem
    path: Path | None

    @property
    def targets(self) -> dict[str, Vector3]:
        """Target positions by task key [m]."""
        return self.spec.target_positions


def _as_input_error(err: VitruvianError, where: str) -> VitruvianError:
    """A model or problem error raised while building from a file, prefixed by the file."""
    if isinstance(err, InputError) or not isinstance(err, ValueError):
        return err
    return InputError(f"{where}: {err}")


def build_task(task: TaskFile, *, model: Model | None = None) -> Task:
    """The model and posture problem of a validated task file (``model`` overrides the
    task's ``human``).

    Raises:
        InputError: an unknown name, a value outside a joint's limits, an unreadable
            ``initial`` or mesh file (each naming the file).
    """
    spec, where, base = task.spec, task.where, task.base
    try:
        model = spec.human.build() if model is None else model
        initial = resolve_path(spec.initial, base)
        tasks: list[Any] = [Reach(t.point, offset=t.offset, key=t.key) for t in spec.targets]
        tasks += [Orientation(o.segment, axis=o.axis, direction=o.direction)
                  for o in spec.orientations]
        problem = PostureProblem(
            model, tasks, [objective_from_name(name, weight) for name, weight in
                           spec.measures.items()],
            free=spec.free, fixed=spec.fixed, initial=initial,
            obstacles=build_obstacles(spec.obstacles, base, where),
            self_collision=spec.self_collision, targets=spec.target_positions,
            look_at=spec.look_at)
        if spec.seat is not None:
            problem = seat_task_problem(spec.seat, problem, free=spec.free, fixed=spec.fixed,
                                        initial=initial, where=f"{where}: seat")
    except VitruvianError as err:
        raised = _as_input_error(err, where)
        if raised is err:
            raise
        raise raised from err
    return Task(spec=spec, model=model, problem=problem, path=task.path)


def parse_task(data: Any, *, where: str = "task", base: Path | None = None,
               model: Model | None = None) -> Task:
    """Validate a task object as a posture task and build its model and problem (``model``
    overrides the task's ``human``)."""
    return build_task(validate_task(data, kind="posture", where=where, base=base), model=model)


def read_task_data(path: str | Path) -> Any:
    """Parse a YAML or JSON task file, with errors naming the file and line."""
    return read_data(path, what="task file")


def load_task(path: str | Path, *, model: Model | None = None) -> Task:
    """Load and validate a posture task file; build its model (or use ``model``) and problem."""
    path = Path(path)
    return build_task(validate_task(read_task_data(path), kind="posture",
                                    where=f"task file {str(path)!r}", base=path.parent,
                                    path=path), model=model)


__all__ = [
    "MASS_RANGE",
    "MAX_DISTANCE",
    "MAX_OBSTACLES",
    "MAX_TARGETS",
    "STATURE_RANGE",
    "HumanSpec",
    "ObstacleSpec",
    "OrientationSpec",
    "TargetSpec",
    "Task",
    "TaskSpec",
    "Vector3",
    "build_obstacles",
    "build_task",
    "format_validation",
    "load_task",
    "parse_task",
    "read_task_data",
    "resolve_path",
    "validate_spec",
]
