"""Posture files: ``{"joints": {"<dof>": value, ...}}`` — [rad] for rotations, [m] for the
pelvis translations; DOFs left out stay neutral. Commands that write postures add fields
(``status``, ``landmarks``, ...); readers ignore fields they do not know.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

from vitruvian.errors import InputError
from vitruvian.io.model_file import read_json, write_json
from vitruvian.model import Model, State


def posture_from_dict(model: Model, data: Any, *, clamp: bool = False,
                      where: str = "posture") -> State:
    """A State from a posture-file object (see the module docstring)."""
    if not isinstance(data, dict):
        raise InputError(f"{where}: expected a JSON object with a 'joints' field, got "
                         f"{type(data).__name__}.")
    if "joints" not in data:
        raise InputError(f"{where}: missing the 'joints' field, e.g. "
                         '{"joints": {"right_elbow_flexion": 1.2}} (angles in rad).')
    joints = data["joints"]
    if not isinstance(joints, dict):
        raise InputError(f"{where}: 'joints' must be an object of DOF name → value, got "
                         f"{type(joints).__name__}.")
    return model.state_from_joints(joints, clamp=clamp, where=where)


def read_posture(model: Model, path: str | Path, *, clamp: bool = False) -> State:
    """Read a posture file into a State (unknown DOFs and out-of-limit values are errors)."""
    return posture_from_dict(model, read_json(path, what="posture file"), clamp=clamp,
                             where=f"posture file {str(path)!r}")


def posture_to_dict(model: Model, state: State, **extra: Any) -> dict[str, Any]:
    """The posture-file object of ``state``, with any ``extra`` fields after ``joints``."""
    return {"joints": model.joints_dict(state.q), **extra}


def write_posture(model: Model, state: State, path: str | Path, **extra: Any) -> Path:
    """Write a posture file."""
    return write_json(path, posture_to_dict(model, state, **extra))
