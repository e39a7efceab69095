"""BVH export (Biovision hierarchy) of a motion, for Blender, MotionBuilder and other tools.

Layout of the file:

* one BVH joint per segment, named as the segment and nested as ``Segment.parent_segment``;
  the rest pose is the zero posture (every segment frame parallel to the world frame), so a
  joint's ``OFFSET`` is its origin minus its parent's origin at that posture (the root's:
  its origin); a segment without children ends in an ``End Site`` at its ``tip``;
* the root (pelvis) has ``Xposition Yposition Zposition Yrotation Xrotation Zrotation``: its
  world position (absolute, as Blender reads and writes it: not added to the ``OFFSET``) and
  orientation (heading, then tilt, then lateral lean); every other joint
  has ``Xrotation Zrotation Yrotation``, its rotation relative to its parent segment as
  flexion (about the left axis), then abduction (about the forward axis), then axial rotation
  (about the long axis of a limb at rest), as in the ISB joint coordinate systems; angles in
  degrees, the rotation is ``R = R_first R_second R_third`` (intrinsic, in channel order);
* axes as BVH files usually have them: **y up, the body facing +z**, x to its left. A world
  point ``(x anterior, y left, z up)`` is written as ``(y, z, x)``; lengths in centimetres;
* ``Frame Time`` is the (constant) spacing of the motion's times.

In Blender: File › Import › Motion Capture (.bvh) with Scale 0.01 (centimetres → metres) and
the default axes (Forward −Z, Up Y); tick "Update Scene FPS" and "Update Scene Duration" to
play it at its own frame rate. BVH frame k (from 0) becomes Blender frame ``Start Frame + k``.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from vitruvian.errors import InputError
from vitruvian.geometry import rotation_x, rotation_y, rotation_z
from vitruvian.io.atomic import write_text_atomic
from vitruvian.kinematics import Kinematics
from vitruvian.model import Model

SCALE = 100.0   # m → cm

# world (x anterior, y left, z up) → BVH (x left, y up, z front); the same map as glTF's
C = np.array([[0.0, 1.0, 0.0], [0.0, 0.0, 1.0], [1.0, 0.0, 0.0]])

ROOT_ORDER = "YXZ"    # heading, tilt, lean
JOINT_ORDER = "XZY"   # flexion, abduction, axial rotation


_AXIS_ROTATIONS = {"X": rotation_x, "Y": rotation_y, "Z": rotation_z}


def euler_matrix(order: str, angles_deg) -> np.ndarray:
    """Rotation ``R_a(α) R_b(β) R_c(γ)`` for ``order`` = "abc" (axes X, Y, Z) and angles [deg]."""
    R = np.eye(3)
    for axis, angle in zip(order, angles_deg, strict=True):
        R = R @ _AXIS_ROTATIONS[axis](math.radians(angle))
    return R


def euler_angles(R: np.ndarray, order: str) -> tuple[float, float, float]:
    """Angles [deg] in ``order`` ("XZY" or "YXZ") with ``R = R_a R_b R_c`` (a 3×3 rotation).

    The middle angle is within ±90°; at ±90° (gimbal lock) the first angle is taken from the
    matrix as far as it is defined and the third one absorbs the rest, so the angles always
    reproduce ``R``.
    """
    R = np.asarray(R, dtype=float)
    if order == "XZY":        # R = Rx(a) Rz(b) Ry(c): R[0] = (cb cc, -sb, cb sc)
        b = math.atan2(-R[0, 1], math.hypot(R[0, 0], R[0, 2]))
        a = math.atan2(R[2, 1], R[1, 1])
    elif order == "YXZ":      # R = Ry(a) Rx(b) Rz(c): R[1] = (cb sc, cb cc, -sb)
        b = math.atan2(-R[1, 2], math.hypot(R[1, 0], R[1, 1]))
        a = math.atan2(R[0, 2], R[2, 2])
    else:
        raise InputError(f"Euler order {order!r} is not supported; use 'XZY' or 'YXZ'.")
    # the third angle from what is left once the first two are undone (exact at the lock too)
    M = (_AXIS_ROTATIONS[order[0]](a) @ _AXIS_ROTATIONS[order[1]](b)).T @ R
    c = math.atan2(M[0, 2], M[0, 0]) if order[2] == "Y" else math.atan2(M[1, 0], M[0, 0])
    return math.degrees(a), math.degrees(b), math.degrees(c)


def _channels(order: str) -> str:
    return " ".join(f"{axis}rotation" for axis in order)


def _numbers(values, digits: int) -> str:
    return " ".join(f"{round(float(v), digits) + 0.0:.{digits}f}" for v in values)


def _check_frames(model: Model, times, q) -> tuple[np.ndarray, np.ndarray]:
    q = np.atleast_2d(np.asarray(q, dtype=float))
    times = np.atleast_1d(np.asarray(times, dtype=float))
    if q.ndim != 2 or q.shape[1] != model.n_dof:
        raise InputError(f"q has shape {q.shape}; expected (frames, {model.n_dof}) joint values "
                         f"[rad or m] in Model.dof_names order.")
    if times.shape != (len(q),):
        raise InputError(f"times has shape {times.shape}; expected ({len(q)},), one time [s] "
                         f"per frame of q.")
    if not np.all(np.isfinite(times)) or not np.all(np.isfinite(q)):
        raise InputError("times and q must be finite numbers (no NaN or infinity).")
    if len(times) > 1:
        steps = np.diff(times)
        if np.any(steps <= 0):
            raise InputError("times must increase strictly (one BVH frame per time) [s].")
        if np.ptp(steps) > 1e-6 * max(float(np.mean(steps)), 1e-12) + 1e-9:
            raise InputError(f"times must be evenly spaced for BVH (it has one Frame Time); the "
                             f"steps range from {steps.min():.6g} to {steps.max():.6g} s. "
                             f"Resample the motion (MotionResult.evaluate) at even times.")
    return times, q


def to_bvh(model: Model, times, q) -> str:
    """BVH text of a motion: frames ``q`` (frames, n_dof) [rad or m] at evenly spaced
    ``times`` (frames,) [s]. See the module docstring for the layout.

    Raises:
        InputError: the shapes do not match the model, or the times are not evenly spaced.
    """
    times, q = _check_frames(model, times, q)
    segments = model.segments
    children: dict[str | None, list[int]] = {}
    for k, seg in enumerate(segments):
        children.setdefault(seg.parent_segment, []).append(k)
    zero = Kinematics(model, np.zeros(model.n_dof))
    origin0 = {k: np.asarray(zero.segment_pose(k))[:3, 3] for k in range(len(segments))}
    kin = Kinematics(model, q)
    poses = {k: np.asarray(kin.segment_pose(k)) for k in range(len(segments))}
    lines = ["HIERARCHY"]
    order: list[int] = []

    def write(k: int, depth: int) -> None:
        seg = segments[k]
        pad = "  " * depth
        parent = seg.parent_segment
        # the root's rest pose stands where the zero posture does
        offset = (origin0[k] if parent is None
                  else origin0[k] - origin0[model.segment_index(parent)])
        lines.append(f"{pad}{'ROOT' if parent is None else 'JOINT'} {seg.name}")
        lines.append(f"{pad}{{")
        lines.append(f"{pad}  OFFSET {_numbers(C @ offset * SCALE, 6)}")
        if parent is None:
            lines.append(f"{pad}  CHANNELS 6 Xposition Yposition Zposition {_channels(ROOT_ORDER)}")
        else:
            lines.append(f"{pad}  CHANNELS 3 {_channels(JOINT_ORDER)}")
        order.append(k)
        kids = children.get(seg.name, [])
        for c in kids:
            write(c, depth + 1)
        if not kids:
            lines.append(f"{pad}  End Site")
            lines.append(f"{pad}  {{")
            lines.append(f"{pad}    OFFSET {_numbers(C @ seg.tip * SCALE, 6)}")
            lines.append(f"{pad}  }}")
        lines.append(f"{pad}}}")

    for root in children.get(None, []):
        write(root, 0)
    dt = float(times[-1] - times[0]) / (len(times) - 1) if len(times) > 1 else 1.0 / 30
    lines += ["MOTION", f"Frames: {len(q)}", f"Frame Time: {dt:.9f}"]
    for j in range(len(q)):
        values: list[float] = []
        for k in order:
            seg = segments[k]
            T = poses[k][j] if poses[k].ndim == 3 else poses[k]
            if seg.parent_segment is None:
                values += list(C @ T[:3, 3] * SCALE)
                values += euler_angles(C @ T[:3, :3] @ C.T, ROOT_ORDER)
            else:
                Tp = poses[model.segment_index(seg.parent_segment)]
                Tp = Tp[j] if Tp.ndim == 3 else Tp
                values += euler_angles(C @ (Tp[:3, :3].T @ T[:3, :3]) @ C.T, JOINT_ORDER)
        lines.append(_numbers(values, 6))
    return "\n".join(lines) + "\n"


def write_bvh(path: str | Path, model: Model, times, q) -> Path:
    """Write :func:`to_bvh` of a motion to ``path`` atomically; parent folders are created.

    Args:
        path: Output ``.bvh`` file.
        model: The model the motion is for.
        times: Frame times (frames,) [s], evenly spaced.
        q: Joint values (frames, n_dof) [rad or m].
    """
    return write_text_atomic(path, to_bvh(model, times, q))


__all__ = ["euler_angles", "euler_matrix", "to_bvh", "write_bvh"]
