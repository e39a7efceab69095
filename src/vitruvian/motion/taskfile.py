"""Motion task files: the motion problem built from a task file read by
:mod:`vitruvian.io.taskfile` (a posture task plus timing, path and dynamics).

```yaml
human: {sex: male, percentile: 50}
free: [spine, right_arm]
initial: start.json                 # start posture (default neutral)
targets:
  - {point: right_index_tip, position: [0.45, -0.25, 1.20]}
measures: {discomfort: 1.0}         # posture measures, averaged over the steps
duration: 1.0                       # [s]
time_steps: 43
control_points: 8
path: {type: minimum-jerk, via: {right_index_tip: [[0.4, -0.3, 1.0]]}, tolerance: 0.0005,
       stop_at_via: false}          # Flash & Hogan's smooth via-point path (or stop at each)
dynamics:
  loads: [{mass: 10, at: right_palm}]
  torque: {weight: 1.0, normalised: false}     # add the dynamic-effort objective
  torque_limits: {right_elbow_flexion: 80}
  balance: true                                # ZMP inside the support polygon
```
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any

from vitruvian.dynamics.loads import load_from_dict
from vitruvian.errors import InputError, VitruvianError
from vitruvian.io.taskfile import (
    MAX_CONTROL_POINTS,
    MAX_DURATION,
    MAX_FORCE,
    MAX_LOAD_MASS,
    MAX_MOMENT,
    MAX_TIME_STEPS,
    DynamicsSpec,
    LoadSpec,
    MotionTaskSpec,
    PathSpec,
    TaskFile,
    TorqueSpec,
    read_data,
    resolve_path,
    validate_task,
)
from vitruvian.model import Model
from vitruvian.motion.objectives import TorqueEffort
from vitruvian.motion.problem import MotionProblem
from vitruvian.posture.objectives import objective_from_name
from vitruvian.posture.taskfile import build_obstacles
from vitruvian.tasks import Reach


@dataclass(frozen=True)
class MotionTask:
    """A loaded motion task: its specification, the model and the problem built from it."""

    spec: MotionTaskSpec
    model: Model
    problem: MotionProblem
    path: Path | None


def build_motion_task(task: TaskFile, *, model: Model | None = None) -> MotionTask:
    """The model and motion problem of a validated motion task file (``model`` overrides the
    task's ``human``).

    Raises:
        InputError: an unknown name, a bad value for the problem, an unreadable ``initial``
            or mesh file (each naming the file).
    """
    spec, where, base = task.spec, task.where, task.base
    if not isinstance(spec, MotionTaskSpec):
        raise InputError(f"{where}: read as a {task.kind} task, not a motion task.")
    try:
        model = spec.human.build() if model is None else model
        objectives: list[Any] = [objective_from_name(n, w) for n, w in spec.measures.items()
                                 if n != "torque"]
        dyn = spec.dynamics or DynamicsSpec()
        if dyn.torque is not None:
            objectives.append(TorqueEffort(weight=dyn.torque.weight,
                                           normalised=dyn.torque.normalised))
        problem = MotionProblem(
            model, [Reach(t.point, offset=t.offset, key=t.key) for t in spec.targets],
            objectives, free=spec.free, fixed=spec.fixed,
            initial=resolve_path(spec.initial, base), duration=spec.duration,
            time_steps=spec.time_steps, control_points=spec.control_points,
            targets=spec.target_positions, via=spec.path.via,
            path_tolerance=spec.path.tolerance, stop_at_via=spec.path.stop_at_via,
            obstacles=build_obstacles(spec.obstacles, base, where),
            self_collision=spec.self_collision,
            loads=[load_from_dict(load.fields()) for load in dyn.loads],
            torque_limits=dyn.torque_limits, balance=dyn.balance, zmp_margin=dyn.zmp_margin,
            look_at=spec.look_at)
    except VitruvianError as err:
        if isinstance(err, InputError) or not isinstance(err, ValueError):
            raise
        raise InputError(f"{where}: {err}") from err
    return MotionTask(spec=spec, model=model, problem=problem, path=task.path)


def parse_motion_task(data: Any, *, where: str = "task", base: Path | None = None,
                      model: Model | None = None) -> MotionTask:
    """Validate a motion task object and build its model and problem (``model`` overrides the
    task's ``human``)."""
    return build_motion_task(validate_task(data, kind="motion", where=where, base=base),
                             model=model)


def load_motion_task(path: str | Path, *, model: Model | None = None) -> MotionTask:
    """Load and validate a motion task file (YAML or JSON); ``model`` overrides its human."""
    path = Path(path)
    task = validate_task(read_data(path, what="task file"), kind="motion",
                         where=f"task file {str(path)!r}", base=path.parent, path=path)
    return build_motion_task(task, model=model)


__all__ = [
    "MAX_CONTROL_POINTS",
    "MAX_DURATION",
    "MAX_FORCE",
    "MAX_LOAD_MASS",
    "MAX_MOMENT",
    "MAX_TIME_STEPS",
    "DynamicsSpec",
    "LoadSpec",
    "MotionTask",
    "MotionTaskSpec",
    "PathSpec",
    "TorqueSpec",
    "build_motion_task",
    "load_motion_task",
    "parse_motion_task",
]
