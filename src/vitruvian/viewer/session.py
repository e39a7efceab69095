"""The viewer's session part: the editable task, its posture problem, the hot points, the
warm start and the published results, with the IK worker that solves them. No viser here.

Drag events arrive faster than postures can be solved only when a solve is slow (an
unreachable hot point falls back to IPOPT's closest posture): the loop keeps just the latest
request ("latest wins"), so the avatar never lags behind the mouse. Advanced IK re-solves the
:class:`~vitruvian.posture.PostureProblem` warm-started; standard IK is damped least squares
on the reach Jacobians (no human-performance measure).

A task-structure change (hot points added or removed, free groups, obstacles, weights, body)
rebuilds the problem on the worker; its compiled SQP is prepared by a background thread
while the worker answers with IPOPT, so the page never freezes.

:class:`IKSession` is the only viewer code that touches the posture problem: it solves each
task's problem in its own :class:`~vitruvian.posture.session.PostureSession` (made on the
worker's task rebuild, used only by the worker thread), which owns the warm start.
"""

from __future__ import annotations

import copy
import threading
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Literal

import numpy as np

from vitruvian.errors import InputError, VitruvianError
from vitruvian.geometry import as_vector3
from vitruvian.kinematics import landmark_positions, position, position_jacobian, segment_poses
from vitruvian.model import Model
from vitruvian.posture import SolverOptions
from vitruvian.posture.taskfile import Task, parse_task, read_task_data

IKMode = Literal["advanced", "standard"]
DEFAULT_TASK: dict = {
    "name": "free reach", "human": {"sex": "male", "percentile": 50},
    "free": ["spine", "right_arm"],
    "targets": [{"point": "right_index_tip", "position": [0.45, -0.25, 1.20]}],
    "measures": {"discomfort": 1.0},
}
HAND_AXIS = (0.0, 0.0, -1.0)          # the hand's long axis in its segment frame (fingers)


@dataclass(frozen=True)
class Frame:
    """One published posture and what produced it."""

    q: np.ndarray
    status: str                      # "converged", "infeasible", ... or "standard ik"
    ok: bool
    measures: dict[str, float]
    costs: dict[str, float]
    target_errors: dict[str, float]
    solve_time: float                # [s] solver only
    latency: float                   # [s] update arrived → posture handed to the publishers
    solver: str
    message: str
    sequence: int
    targets: dict[str, tuple[float, float, float]] = field(default_factory=dict)


class IKSession:
    """The editable task, its problem and the worker that solves it.

    Args:
        data: A task object (the task-file form, see :mod:`vitruvian.posture.taskfile`).
        base: Folder that relative paths in the task (``initial``) refer to.
        publish: Called on the worker with each new :class:`Frame`.
        on_error: Called with a message when a task edit is refused (the old task stays).
    """

    def __init__(self, data: dict, *, base: Path | None = None,
                 publish: Callable[[Frame], None] | None = None,
                 on_error: Callable[[str], None] | None = None,
                 on_task: Callable[[Task], None] | None = None) -> None:
        self.base = base
        self.publish = publish or (lambda frame: None)
        self.on_error = on_error or (lambda message: None)
        self.on_task = on_task or (lambda task: None)
        self.on_compiled: Callable[[], None] = lambda: None
        self.mode: IKMode = "advanced"
        self._lock = threading.Condition()
        self._pending: dict[str, Any] | None = None
        self._pending_time = 0.0
        self._rebuild: dict | None = None
        self._building: dict | None = None       # the task object being rebuilt now
        self._stop = False
        self._sequence = 0
        self.compiled = False                    # the fast SQP is ready for this problem
        self.task: Task = parse_task(copy.deepcopy(data), base=base)
        self._solver = self.task.problem.session()    # warm starts; used on the worker only
        self.data = copy.deepcopy(data)
        self.q = np.array(self.task.problem.q_initial)
        self.targets = dict(self.task.targets)
        self.orientations = {o.key: tuple(o.direction) for o in self.task.problem.orientations}
        self.last: Frame | None = None
        self._compile_thread: threading.Thread | None = None
        self._thread = threading.Thread(target=self._run, name="vitruvian-ik", daemon=True)
        self._thread.start()
        self._start_compile()

    # ---------------------------------------------------------------- public
    @property
    def model(self) -> Model:
        return self.task.model

    def update(self, targets: dict[str, Any] | None = None,
               orientations: dict[str, Any] | None = None) -> None:
        """Queue new hot-point positions/directions (latest wins); returns at once."""
        with self._lock:
            if targets:
                self.targets.update({k: as_vector3(v, f"hot point {k!r}")
                                     for k, v in targets.items()})
            if orientations:
                self.orientations.update({k: tuple(float(x) for x in v)
                                          for k, v in orientations.items()})
            self._pending = {"targets": dict(self.targets),
                             "orientations": dict(self.orientations)}
            self._pending_time = time.perf_counter()
            self._lock.notify_all()

    def set_mode(self, mode: IKMode) -> None:
        """Solve with ``"advanced"`` (the optimised posture problem) or ``"standard"`` IK
        (damped least squares), and re-solve the current hot points."""
        if mode not in ("advanced", "standard"):
            raise InputError(f"IK mode {mode!r} is not known; choose 'advanced' or 'standard'.")
        self.mode = mode
        self.update()

    def add_target(self, landmark: str) -> None:
        """Make ``landmark`` a hot point where it is now; the limb that moves it (an arm for a
        hand or finger point) becomes free if the task lists its free groups.

        Raises:
            InputError: the model has no such landmark.
        """
        model = self.model
        if not model.has_landmark(landmark):
            raise InputError(f"no landmark named {landmark!r}; see Model.landmark_names.")
        if landmark in self.targets:
            return
        where = np.asarray(landmark_positions(model, self.q)[landmark], float)
        group = limb_group(model, landmark)

        def change(data: dict) -> None:
            data.setdefault("targets", []).append(
                {"point": landmark, "position": [round(float(x), 5) for x in where]})
            free = data.get("free")
            if free is not None and group is not None and group not in free:
                data["free"] = list(free) + [group]       # let the limb move to reach it
        self.edit(change)

    def remove_target(self, key: str) -> None:
        """Drop hot point ``key`` (and the orientation of its hand, for a fingertip)."""
        def change(data: dict) -> None:
            data["targets"] = [t for t in data.get("targets", [])
                               if (t.get("key") or t["point"]) != key]
            data["orientations"] = [o for o in data.get("orientations", [])
                                    if not key.startswith(o["segment"].split("_")[0])
                                    or not key.endswith("_tip")]
        self.edit(change)

    def set_orientation(self, segment: str, on: bool) -> None:
        """Turn the orientation hot point of ``segment`` (e.g. right_hand) on, aiming where
        the fingers point now, or off."""
        poses = segment_poses(self.model, self.q)
        direction = np.asarray(poses[segment])[:3, :3] @ np.array(HAND_AXIS)

        def change(data: dict) -> None:
            rest = [o for o in data.get("orientations", []) if o["segment"] != segment]
            if on:
                rest.append({"segment": segment, "axis": list(HAND_AXIS),
                             "direction": [round(float(x), 5) for x in direction]})
            data["orientations"] = rest
        self.edit(change)

    def turn(self, key: str, R_world_segment: np.ndarray) -> None:
        """Aim orientation hot point ``key`` along the hand axis of a segment rotated by
        ``R_world_segment`` (3, 3); queued like :meth:`update`."""
        direction = np.asarray(R_world_segment, float) @ np.array(HAND_AXIS)
        self.update(orientations={key: tuple(float(x) for x in direction)})

    def edit(self, change: Callable[[dict], None]) -> None:
        """Change the task structure: ``change(data)`` edits a copy of the task object; the
        problem is rebuilt on the worker (an invalid edit is reported and dropped)."""
        with self._lock:
            # on the latest task asked for: a pending edit, else the one being rebuilt (two
            # quick edits must not lose the first), else the current task
            latest = next(d for d in (self._rebuild, self._building, self.data) if d is not None)
            data = copy.deepcopy(latest)
            for t in data.get("targets", []):
                key = t.get("key") or t["point"]
                if key in self.targets:
                    t["position"] = list(self.targets[key])
            change(data)
            self._rebuild = data
            self._lock.notify_all()

    def replace(self, data: dict, *, base: Path | None = None) -> None:
        """Load a whole new task object (e.g. an uploaded task file)."""
        with self._lock:
            self.base = base if base is not None else self.base
            self._rebuild = copy.deepcopy(data)
            self._rebuild["__reset__"] = True
            self._lock.notify_all()

    def current_data(self) -> dict:
        """The task object with the hot points where they are now."""
        data = copy.deepcopy(self.data)
        if data.get("initial") and self.base is not None and \
                not Path(data["initial"]).is_absolute():
            data["initial"] = str((self.base / data["initial"]).resolve())
        for t in data.get("targets", []):
            key = t.get("key") or t["point"]
            if key in self.targets:
                t["position"] = [round(float(x), 5) for x in self.targets[key]]
        for o in data.get("orientations", []):
            for name, d in self.orientations.items():
                if (name or "").startswith(o["segment"] + ":"):
                    o["direction"] = [round(float(x), 5) for x in d]
        return data

    def wait_idle(self, timeout: float = 30.0) -> bool:
        """Block until no request is pending (tests, benchmarks)."""
        end = time.time() + timeout
        with self._lock:
            while self._pending is not None or self._rebuild is not None or self._busy:
                remaining = end - time.time()
                if remaining <= 0:
                    return False
                self._lock.wait(remaining)
        return True

    def wait_compiled(self, timeout: float = 300.0) -> bool:
        thread = self._compile_thread
        if thread is not None:
            thread.join(timeout)
        return self.compiled

    def close(self) -> None:
        with self._lock:
            self._stop = True
            self._lock.notify_all()
        self._thread.join(5)

    # ---------------------------------------------------------------- worker
    _busy = False

    def _run(self) -> None:
        while True:
            with self._lock:
                while not self._stop and self._pending is None and self._rebuild is None:
                    self._lock.wait()
                if self._stop:
                    return
                rebuild, self._rebuild = self._rebuild, None
                if rebuild is not None:
                    self._building = {k: v for k, v in copy.deepcopy(rebuild).items()
                                      if k != "__reset__"}
                request, self._pending = self._pending, None
                arrived = self._pending_time
                self._busy = True
            try:
                if rebuild is not None:
                    self._do_rebuild(rebuild)
                    request = {"targets": dict(self.targets),
                               "orientations": dict(self.orientations)}
                    arrived = time.perf_counter()
                if request is not None:
                    self._solve(request, arrived)
            except VitruvianError as err:          # a bad value entered in the page
                self.on_error(str(err))
            finally:
                with self._lock:
                    self._busy = False
                    self._building = None
                    self._lock.notify_all()

    def _do_rebuild(self, data: dict) -> None:
        reset = data.pop("__reset__", False)
        task = parse_task(copy.deepcopy(data), base=self.base)   # raises → old task kept
        old_model = self.task.model
        self.task, self.data = task, data
        self._solver = task.problem.session()
        self.compiled = False
        if reset:
            self.targets = dict(task.targets)
        else:
            self.targets = {k: self.targets.get(k, v) for k, v in task.targets.items()}
        self.orientations = {o.key: self.orientations.get(o.key, tuple(o.direction))
                             for o in task.problem.orientations}
        if reset or task.model.n_dof != old_model.n_dof or task.model is not old_model and \
                task.spec.human != getattr(self, "_human", task.spec.human):
            self.q = np.array(task.problem.q_initial)
        self._human = task.spec.human
        self.on_task(task)
        self._start_compile()

    def _start_compile(self) -> None:
        """Prepare the compiled SQP of this problem on a twin problem (the C code is cached
        on disk, so the live problem then loads it at once)."""
        data, base, task = copy.deepcopy(self.data), self.base, self.task

        def work() -> None:
            try:
                twin = parse_task(data, base=base).problem
                twin.solve(allow_failure=True)
                twin.solve(allow_failure=True)
                twin.solve(allow_failure=True)
            except VitruvianError:
                return
            if self.task is task:
                self.compiled = True
                self.on_compiled()

        self._compile_thread = threading.Thread(target=work, name="vitruvian-compile",
                                                daemon=True)
        self._compile_thread.start()

    def _solve(self, request: dict, arrived: float) -> None:
        problem = self.task.problem
        reach_keys = {r.key for r in problem.reaches}
        targets = {k: v for k, v in request["targets"].items() if k in reach_keys}
        orient_keys = {o.key for o in problem.orientations}
        orientations = {k: v for k, v in request["orientations"].items() if k in orient_keys}
        started = time.perf_counter()
        if self.mode == "standard" and not orientations:
            q, errors = standard_ik(self.model, self.q, problem, targets)
            solve_time = time.perf_counter() - started
            from vitruvian.posture import measure_values

            values = measure_values(self.model, q, dofs=problem.free_indices,
                                    q_initial=problem.q_initial)
            worst = max(errors.values(), default=0.0)
            ok = worst < 1e-3
            frame = Frame(q, "standard ik" if ok else "unreachable", ok, values, {}, errors,
                          solve_time, 0.0, "dls", "damped least squares", 0, targets)
        else:
            options = SolverOptions() if self.compiled else SolverOptions(solver="ipopt",
                                                                          compile=False)
            initial = None if self._solver.warm is not None else self.q
            result = self._solver.solve(targets=targets, orientations=orientations or None,
                                        initial=initial, options=options, allow_failure=True)
            q = np.array(result.q)
            solve_time = time.perf_counter() - started
            frame = Frame(q, result.status.value, result.status.ok, dict(result.measures),
                          dict(result.costs), dict(result.target_errors), solve_time, 0.0,
                          result.solver, result.message, 0, targets)
        self.q = q
        self._sequence += 1
        frame = _with(frame, sequence=self._sequence)
        self.publish(frame)
        frame = _with(frame, latency=time.perf_counter() - arrived)
        self.last = frame


def _with(frame: Frame, **changes: Any) -> Frame:
    from dataclasses import replace

    return replace(frame, **changes)


def standard_ik(model: Model, q0: np.ndarray, problem: Any, targets: dict[str, Any], *,
                iterations: int = 30, damping: float = 0.02) -> tuple[np.ndarray, dict]:
    """Damped-least-squares IK over the problem's free DOFs, within the joint limits."""
    q = np.array(q0, float)
    free = problem.free_indices
    lower, upper = model.lower[free], model.upper[free]
    reaches = [r for r in problem.reaches if r.key in targets]

    def residual(q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        rows, jac = [], []
        for r in reaches:
            p = np.asarray(position(model, q, r.point, r.offset), float).ravel()
            J = np.asarray(position_jacobian(model, q, r.point, r.offset), float)
            rows.append(np.asarray(targets[r.key], float) - p)
            jac.append(J[:, free])
        return np.concatenate(rows) if rows else np.zeros(0), \
            np.vstack(jac) if jac else np.zeros((0, len(free)))

    for _ in range(iterations):
        e, J = residual(q)
        if e.size == 0 or np.linalg.norm(e) < 1e-6:
            break
        dx = J.T @ np.linalg.solve(J @ J.T + damping ** 2 * np.eye(len(e)), e)
        step = np.linalg.norm(dx)
        if step > 0.3:
            dx *= 0.3 / step
        q[free] = np.clip(q[free] + dx, lower, upper)
    errors = {}
    for r in reaches:
        p = np.asarray(position(model, q, r.point, r.offset), float).ravel()
        errors[r.key] = float(np.linalg.norm(np.asarray(targets[r.key]) - p))
    return q, errors


def limb_group(model: Model, landmark: str) -> str | None:
    """The DOF group that moves a landmark: its arm for a finger or hand point."""
    segment = model.segment(model.landmark(landmark).segment)
    group = model.dofs[segment.parent_dof].group
    if group.endswith("_hand"):
        group = group.replace("_hand", "_arm")
    return group if group in model.groups else None


def default_chain(task: Task) -> str:
    """The envelope chain of the first hot point's arm, with the spine."""
    reaches = task.problem.reaches
    side = "left" if reaches and reaches[0].point.startswith("left_") else "right"
    return f"spine,{side}_arm"


def posture_task_data(data: Any, where: str = "task") -> Any:
    """A posture task object from a task object that may be a motion task (``vitruvian
    motion`` files add ``duration``, ``time_steps``, ``path``, ``dynamics``…): the motion
    fields are validated, then dropped; a motion task's defaults (free spine and right arm)
    are kept. Anything else is returned unchanged.

    Raises:
        InputError: a bad motion field (named, with the allowed values).
    """
    if not isinstance(data, dict):
        return data
    from vitruvian.motion.taskfile import MotionTaskSpec
    from vitruvian.posture.taskfile import TaskSpec, validate_spec

    motion_keys = set(MotionTaskSpec.model_fields) - set(TaskSpec.model_fields)
    if not motion_keys & set(data):
        return data
    validate_spec(MotionTaskSpec, data, where)
    out = {k: v for k, v in data.items() if k not in motion_keys}
    if "free" not in out:
        default_free = MotionTaskSpec.model_fields["free"].get_default(call_default_factory=True)
        out["free"] = list(default_free)
    measures = {k: v for k, v in (out.get("measures") or {}).items() if k != "torque"}
    out["measures"] = measures or {"discomfort": 1.0}
    return out


def task_data(task: str | Path | dict | None) -> tuple[dict, Path | None]:
    """The task object of a task file, a task object or None (a free reach), and the folder
    its relative paths refer to.

    Raises:
        InputError: a bad task file (named).
    """
    if task is None:
        return dict(DEFAULT_TASK), None
    if isinstance(task, dict):
        return posture_task_data(task), None
    from vitruvian.posture.taskfile import parse_task

    path = Path(task)
    where = f"task file {str(path)!r}"
    data = posture_task_data(read_task_data(path), where)
    if not isinstance(data, dict):
        raise InputError(f"{where}: expected a mapping of task fields.")
    parse_task(copy.deepcopy(data), where=where, base=path.parent)   # errors name the file
    return data, path.parent
