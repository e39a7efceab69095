"""Motion files (JSON): frames with time, joint angles, velocities, accelerations, landmarks,
torques and measures, plus totals; :func:`read_motion` gives arrays back (viewer API).

```json
{"format": "vitruvian-motion", "version": 1, "duration": 1.0, "dof_names": [...],
 "frames": [{"t": 0.0, "joints": {dof: rad}, "velocities": {...}, "accelerations": {...},
             "torques": {dof: N·m}, "landmarks": {name: [x, y, z]}, "measures": {...}}, ...],
 "totals": {"work": J, "positive_work": J, "peak_torque": {dof: N·m}, "status": "converged",
            "wall_time": s, ...},
 "model": {...}}          # the body (model file object, as 'vitruvian model --json')
```
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from vitruvian import measures
from vitruvian.dynamics.balance import joint_power, mechanical_work
from vitruvian.errors import InputError, ProblemError, UnknownNameError
from vitruvian.io.atomic import read_text_file, write_text_atomic
from vitruvian.io.model_file import model_from_dict, model_to_dict, parse_json
from vitruvian.kinematics import Kinematics
from vitruvian.model import Model

FORMAT = "vitruvian-motion"


@dataclass(frozen=True)
class MotionData:
    """A motion read back from a file: arrays by frame (what a viewer plays).

    Attributes:
        times: (ts,) [s]. q, dq, ddq, tau: (ts, n_dof) [rad, rad/s, rad/s², N·m] in
        ``dof_names`` order (missing entries 0). landmarks: ``{name: (ts, 3)}`` [m].
        measures: ``{name: (ts,)}``. totals: the file's totals. model_data: the model the
        motion was predicted for (the ``"model"`` object of the file; ``None`` in files
        written before it was recorded); :meth:`model` builds it.
    """

    times: np.ndarray
    dof_names: tuple[str, ...]
    q: np.ndarray
    dq: np.ndarray
    ddq: np.ndarray
    tau: np.ndarray
    landmarks: dict[str, np.ndarray]
    measures: dict[str, np.ndarray]
    totals: dict[str, Any]
    model_data: dict[str, Any] | None = None

    def model(self) -> Model | None:
        """The :class:`~vitruvian.model.Model` the motion was predicted for, or ``None``."""
        if self.model_data is None:
            return None
        return model_from_dict(self.model_data)

    def torque(self, dof: str) -> np.ndarray:
        """Torque history (ts,) [N·m] of one DOF."""
        if dof not in self.dof_names:
            raise UnknownNameError("DOF", dof, self.dof_names)
        return self.tau[:, self.dof_names.index(dof)]

    def at(self, t: float) -> np.ndarray:
        """Joint values (n_dof,) at time ``t`` [s], linearly interpolated between frames."""
        return np.array([np.interp(t, self.times, self.q[:, k]) for k in range(self.q.shape[1])])


def frame_measures(model: Model, q: np.ndarray, *, dofs: Any = None, q_initial: Any = None,
                   look_at: Any = None) -> dict[str, np.ndarray]:
    """The five posture measures a motion file records at every frame (ts,) (batched numpy).

    Args:
        model: The body.
        q: Joint values (ts, n_dof) [rad or m].
        dofs: The DOFs that move (indices; default all), for discomfort, joint displacement
            and effort.
        q_initial: The starting posture (n_dof,) for effort; default the neutral posture.
        look_at: The point looked at (3,) [m] for vision; default (1, 0, 1.6).
    """
    q_initial = model.neutral if q_initial is None else np.asarray(q_initial, dtype=float)
    look = np.array([1.0, 0.0, 1.6]) if look_at is None else np.asarray(look_at, dtype=float)
    return {
        "discomfort": np.asarray(measures.discomfort(model, q, dofs=dofs)),
        "joint_displacement": np.asarray(measures.joint_displacement(model, q, dofs=dofs)),
        "effort": np.asarray(measures.effort(model, q, np.broadcast_to(q_initial, q.shape),
                                             dofs=dofs)),
        "delta_potential_energy": np.asarray(measures.delta_potential_energy(model, q)),
        "vision": np.asarray(measures.vision(model, q, look)),
    }


def motion_to_dict(model: Model, result: Any, *, problem: Any = None,
                   name: str = "") -> dict[str, Any]:
    """The motion-file object of a :class:`~vitruvian.motion.MotionResult`."""
    q, dq, ddq, tau = result.q, result.dq, result.ddq, result.tau
    kin = Kinematics(model, q)
    landmarks = {lm: np.asarray(kin.position(lm)) for lm in model.landmark_names}
    dofs = None if problem is None else problem.free_indices
    look = None
    if problem is not None and problem.look_at is not None:
        look = problem.look_at
    elif problem is not None and problem.reaches:
        landmark_end = np.asarray(Kinematics(model, q[-1]).position(problem.reaches[0].point,
                                                                    problem.reaches[0].offset))
        look = landmark_end                       # the first end-effector's final position
    values = frame_measures(model, q, dofs=dofs,
                            q_initial=None if problem is None else problem.q_initial,
                            look_at=look)
    power = joint_power(tau, dq)
    work = mechanical_work(result.times, power)
    names = model.dof_names
    frames = []
    for j, t in enumerate(result.times):
        frames.append({
            "t": float(t),
            "joints": {d: float(v) for d, v in zip(names, q[j], strict=True)},
            "velocities": {d: float(v) for d, v in zip(names, dq[j], strict=True)},
            "accelerations": {d: float(v) for d, v in zip(names, ddq[j], strict=True)},
            "torques": {d: float(v) for d, v in zip(names, tau[j], strict=True)},
            "landmarks": {k: [float(c) for c in v[j]] for k, v in landmarks.items()},
            "measures": {k: float(v[j]) for k, v in values.items()},
        })
    moving = [k for k in range(len(names)) if np.any(tau[:, k] != 0)]
    totals = {
        "status": result.status.value,
        "message": result.message,
        "objective": result.objective,
        "costs": dict(result.costs),
        "work": float(np.sum(work)),
        "positive_work": float(np.sum(mechanical_work(result.times, np.maximum(power, 0.0)))),
        "absolute_work": float(np.sum(mechanical_work(result.times, power, absolute=True))),
        "peak_torque": {names[k]: float(np.max(np.abs(tau[:, k]))) for k in moving},
        "max_path_error": {k: float(np.max(v)) for k, v in result.path_errors.items()},
        "max_violation": result.max_violation,
        "infeasible_steps": {k: list(v) for k, v in result.infeasible_steps.items()},
        "iterations": result.iterations,
        "wall_time": result.wall_time,
    }
    return {"format": FORMAT, "version": 1, "name": name, "duration": result.duration,
            "time_steps": len(result.times), "dof_names": list(names), "frames": frames,
            "control_points": {d: [float(v) for v in result.control_points[:, k]]
                               for k, d in enumerate(names)},
            "totals": totals,
            "model": model_to_dict(model)}     # the body it was predicted for (exact)


def write_motion(path: str | Path, model: Model, result: Any, *, problem: Any = None,
                 name: str = "") -> Path:
    """Write a motion file (JSON), atomically; parent folders are created.

    Raises:
        ProblemError: the motion holds NaN or ±inf (nothing is written).
    """
    try:
        text = json.dumps(motion_to_dict(model, result, problem=problem, name=name), indent=1,
                          allow_nan=False)
    except ValueError as err:
        raise ProblemError(f"refusing to write {str(path)!r}: the motion holds non-finite "
                           "numbers (NaN or infinity); check the inputs' magnitudes.") from err
    return write_text_atomic(path, text)


def read_motion(path: str | Path) -> MotionData:
    """Read a motion file into arrays (times, q, dq, ddq, torques by DOF, landmarks).

    Raises:
        InputError: the file is missing, not JSON or not a motion file (with the reason).
    """
    path = Path(path)
    data = parse_json(read_text_file(path, what="motion file"), what="motion file", path=path)
    if not isinstance(data, dict) or not isinstance(data.get("frames"), list) or \
            not data["frames"]:
        raise InputError(f"motion file {str(path)!r} has no 'frames' list; expected a file "
                         f"written by 'vitruvian motion'.")
    frames = data["frames"]
    names = tuple(data.get("dof_names") or frames[0].get("joints", {}).keys())

    def table(key: str) -> np.ndarray:
        out = np.zeros((len(frames), len(names)))
        for j, frame in enumerate(frames):
            values = frame.get(key) or {}
            for k, dof in enumerate(names):
                v = values.get(dof, 0.0)
                out[j, k] = float(v) if v is not None and math.isfinite(float(v)) else 0.0
        return out

    try:
        times = np.array([float(f["t"]) for f in frames])
    except (KeyError, TypeError, ValueError) as err:
        raise InputError(f"motion file {str(path)!r}: every frame needs a time 't' [s].") from err
    if np.any(np.diff(times) <= 0):
        raise InputError(f"motion file {str(path)!r}: frame times must increase.")
    lm_names = list(frames[0].get("landmarks", {}).keys())
    landmarks = {k: np.array([f["landmarks"][k] for f in frames], dtype=float) for k in lm_names}
    m_names = list(frames[0].get("measures", {}).keys())
    values = {k: np.array([f["measures"][k] for f in frames], dtype=float) for k in m_names}
    return MotionData(times=times, dof_names=names, q=table("joints"), dq=table("velocities"),
                      ddq=table("accelerations"), tau=table("torques"), landmarks=landmarks,
                      measures=values, totals=dict(data.get("totals", {})),
                      model_data=data.get("model") if isinstance(data.get("model"), dict)
                      else None)


__all__ = ["FORMAT", "MotionData", "frame_measures", "motion_to_dict", "read_motion",
           "write_motion"]
