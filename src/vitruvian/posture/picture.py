"""A clean matplotlib stick-figure picture of a posture with its targets and obstacles.

Used by ``vitruvian posture --png`` when the skinned renderer is not installed.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from vitruvian.errors import MissingDependency
from vitruvian.kinematics import Kinematics
from vitruvian.model import Model
from vitruvian.render.shapes import obstacle_triangles

_VIEWS = {"iso": (20, -60), "front": (0, 0), "side": (0, -90), "top": (90, -90)}


#: Most triangles drawn per obstacle (matplotlib draws each one; larger meshes are thinned).
MAX_DRAWN_TRIANGLES = 6000


def _draw_triangles(ax: Any, obstacle: Any) -> np.ndarray:
    """Draw an obstacle's ``triangles()`` translucent; return points to frame the view."""
    # mpl_toolkits (matplotlib's 3-D toolkit) ships no py.typed marker
    from mpl_toolkits.mplot3d.art3d import Poly3DCollection  # type: ignore[import-untyped]

    vertices, faces = obstacle_triangles(obstacle)
    vertices, faces = np.asarray(vertices, dtype=float), np.asarray(faces)
    if len(faces) > MAX_DRAWN_TRIANGLES:      # every k-th triangle: the shape stays readable
        faces = faces[::int(np.ceil(len(faces) / MAX_DRAWN_TRIANGLES))]
    small = len(faces) <= 64
    ax.add_collection3d(Poly3DCollection(
        vertices[faces], facecolor="#2ca02c", alpha=0.15 if obstacle.type == "plane" else 0.25,
        edgecolor="#2ca02c" if small else "none", linewidths=0.6))
    lo, hi = vertices.min(axis=0), vertices.max(axis=0)
    return np.array([lo, hi]) if obstacle.type != "plane" else vertices.mean(axis=0)[None]


def draw_posture(model: Model, q: np.ndarray, path: str | Path, *,
                 targets: Mapping[str, Any] | None = None, obstacles: Sequence[Any] = (),
                 view: str = "iso", title: str = "") -> Path:
    """Draw the skeleton (segments as lines, joints as dots) and write a PNG.

    Args:
        q: Posture (n_dof,) [rad, m].
        targets: ``{name: (x, y, z)}`` [m] drawn as red crosses.
        obstacles: Obstacles (sphere, capsule, box, plane, mesh), each drawn translucent from
            its ``triangles()``.
        view: "iso", "front", "side" or "top".
    """
    try:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError as err:  # pragma: no cover
        raise MissingDependency("posture pictures", "plot", err) from err
    if view not in _VIEWS:
        from vitruvian.errors import ProblemError

        raise ProblemError(f"view {view!r} is not known; expected one of {', '.join(_VIEWS)}.")
    kin = Kinematics(model, np.asarray(q, dtype=float))
    fig = plt.figure(figsize=(7, 8), dpi=110)
    ax = fig.add_subplot(projection="3d")
    points = []
    for k, seg in enumerate(model.segments):
        T = kin.segment_pose(k)
        a = T[:3, 3]
        b = T[:3, :3] @ seg.tip + a
        width = 3.0 if seg.mass > 0 else 1.6
        color = "#1f4e79" if "right" in seg.name else ("#7a3b1f" if "left" in seg.name
                                                       else "#333333")
        ax.plot(*np.stack([a, b]).T, color=color, lw=width, solid_capstyle="round")
        points += [a, b]
    # connect each segment to its parent where they do not meet (hips, shoulder girdle)
    for k, seg in enumerate(model.segments):
        if seg.parent_segment is None:
            continue
        parent = model.segment(seg.parent_segment)
        Tp = kin.segment_pose(parent.name)
        parent_tip = Tp[:3, :3] @ parent.tip + Tp[:3, 3]
        origin = kin.segment_pose(k)[:3, 3]
        if np.linalg.norm(parent_tip - origin) > 1e-6 and seg.mass > 0 or \
                seg.name.endswith("clavicle"):
            ax.plot(*np.stack([Tp[:3, 3], origin]).T, color="#333333", lw=2.4)
    head = kin.position("head_top")
    pts = np.array(points + [head])
    for name in ("head_top", "eye_mid"):
        p = kin.position(name)
        ax.scatter(*p, color="#333333", s=12)
    for name, xyz in (targets or {}).items():
        ax.scatter(*xyz, color="#d62728", marker="x", s=80, linewidths=2.5)
        ax.text(*xyz, f"  {name}", color="#d62728", fontsize=7)
        pts = np.vstack([pts, xyz])
    for obstacle in obstacles:
        pts = np.vstack([pts, _draw_triangles(ax, obstacle)])
    # floor grid
    lo, hi = pts.min(axis=0), pts.max(axis=0)
    centre = (lo + hi) / 2
    half = max(hi - lo) / 2 + 0.1
    gx = np.linspace(centre[0] - half, centre[0] + half, 9)
    gy = np.linspace(centre[1] - half, centre[1] + half, 9)
    for x in gx:
        ax.plot([x, x], [gy[0], gy[-1]], [0, 0], color="#cccccc", lw=0.6)
    for y in gy:
        ax.plot([gx[0], gx[-1]], [y, y], [0, 0], color="#cccccc", lw=0.6)
    ax.set_xlim(centre[0] - half, centre[0] + half)
    ax.set_ylim(centre[1] - half, centre[1] + half)
    ax.set_zlim(max(0.0, centre[2] - half) if lo[2] >= 0 else centre[2] - half,
                max(0.0, centre[2] - half) + 2 * half if lo[2] >= 0 else centre[2] + half)
    ax.set_box_aspect((1, 1, 1))
    ax.view_init(*_VIEWS[view])
    ax.set_xlabel("x anterior [m]")
    ax.set_ylabel("y left [m]")
    ax.set_zlabel("z up [m]")
    if title:
        ax.set_title(title, fontsize=10)
    fig.tight_layout()
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path)
    plt.close(fig)
    return path
