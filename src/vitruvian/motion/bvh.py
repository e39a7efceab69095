"""BVH export (Biovision hierarchy; opens in Blender, MotionBuilder): one BVH joint per
segment, offsets from the zero posture, rotations as Z-X-Y Euler angles of each segment
relative to its parent segment, the root (pelvis) with position channels. Units: centimetres.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from vitruvian.kinematics import Kinematics
from vitruvian.model import Model

SCALE = 100.0   # m → cm


def _euler_zxy(R: np.ndarray) -> tuple[float, float, float]:
    """Angles (z, x, y) [deg] with R = Rz(z) Rx(x) Ry(y)."""
    x = math.asin(max(-1.0, min(1.0, R[2, 1])))
    z = math.atan2(-R[0, 1], R[1, 1])
    y = math.atan2(-R[2, 0], R[2, 2])
    return math.degrees(z), math.degrees(x), math.degrees(y)


def to_bvh(model: Model, times: np.ndarray, q: np.ndarray) -> str:
    """BVH text of a motion (frames ``q`` (ts, n_dof) at ``times`` [s], evenly spaced)."""
    q = np.atleast_2d(np.asarray(q, dtype=float))
    times = np.asarray(times, dtype=float)
    segments = model.segments
    children: dict[str | None, list[int]] = {}
    for k, seg in enumerate(segments):
        children.setdefault(seg.parent_segment, []).append(k)
    zero = Kinematics(model, np.zeros(model.n_dof))
    origin0 = {k: zero.segment_pose(k)[:3, 3] for k in range(len(segments))}
    kin = Kinematics(model, q)
    poses = {k: kin.segment_pose(k) for k in range(len(segments))}
    lines = ["HIERARCHY"]
    order: list[int] = []

    def write(k: int, depth: int) -> None:
        seg = segments[k]
        pad = "  " * depth
        parent = seg.parent_segment
        offset = origin0[k] - (origin0[model.segment_index(parent)] if parent else 0.0) \
            if parent else origin0[k] * 0
        keyword = "ROOT" if parent is None else "JOINT"
        lines.append(f"{pad}{keyword} {seg.name}")
        lines.append(f"{pad}{{")
        lines.append(f"{pad}  OFFSET {' '.join(f'{v * SCALE:.4f}' for v in offset)}")
        if parent is None:
            lines.append(f"{pad}  CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation "
                         f"Yrotation")
        else:
            lines.append(f"{pad}  CHANNELS 3 Zrotation Xrotation Yrotation")
        order.append(k)
        kids = children.get(seg.name, [])
        for c in kids:
            write(c, depth + 1)
        if not kids:
            lines.append(f"{pad}  End Site")
            lines.append(f"{pad}  {{")
            lines.append(f"{pad}    OFFSET {' '.join(f'{v * SCALE:.4f}' for v in seg.tip)}")
            lines.append(f"{pad}  }}")
        lines.append(f"{pad}}}")

    for root in children.get(None, []):
        write(root, 0)
    dt = float(times[1] - times[0]) if len(times) > 1 else 1.0 / 30
    lines += ["MOTION", f"Frames: {len(q)}", f"Frame Time: {dt:.6f}"]
    for j in range(len(q)):
        values: list[float] = []
        for k in order:
            seg = segments[k]
            T = poses[k][j]
            if seg.parent_segment is None:
                values += list(T[:3, 3] * SCALE)
                R = T[:3, :3]
            else:
                Tp = poses[model.segment_index(seg.parent_segment)][j]
                R = Tp[:3, :3].T @ T[:3, :3]
            values += list(_euler_zxy(R))
        lines.append(" ".join(f"{v:.5f}" for v in values))
    return "\n".join(lines) + "\n"


def write_bvh(path: str | Path, model: Model, times: np.ndarray, q: np.ndarray) -> Path:
    """Write a BVH file; parent folders are created."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(to_bvh(model, times, q), encoding="utf-8")
    return path


__all__ = ["to_bvh", "write_bvh"]
