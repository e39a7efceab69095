"""Motion plots: joint angles, joint torques and the end-effector path against time."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from vitruvian.errors import MissingDependency


def plot_motion(path: str | Path, model: Any, result: Any, *, problem: Any = None,
                title: str = "", max_joints: int = 8) -> Path:
    """Draw joint angles [deg], torques [N·m] and end-effector coordinates [m] vs time [s]."""
    try:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError as err:  # pragma: no cover
        raise MissingDependency("motion plots", "plot", err) from err
    from vitruvian.kinematics import Kinematics

    t = result.times
    moving = np.argsort(-np.ptp(result.q, axis=0))[:max_joints]
    joints = np.array([d.group != "pelvis" for d in model.dofs])   # pelvis: root residual
    peak = np.where(joints, np.max(np.abs(result.tau), axis=0), -1.0)
    loaded = [k for k in np.argsort(-peak)[:max_joints] if peak[k] > 0]
    fig, axes = plt.subplots(3, 1, figsize=(9, 10), sharex=True)
    for k in moving:
        axes[0].plot(t, np.degrees(result.q[:, k]), label=model.dof_names[k])
    axes[0].set_ylabel("joint angle [deg]")
    axes[0].legend(fontsize=7, ncol=2)
    for k in loaded:
        axes[1].plot(t, result.tau[:, k], label=model.dof_names[k])
    axes[1].set_ylabel("joint torque [N·m]")
    axes[1].legend(fontsize=7, ncol=2)
    kin = Kinematics(model, result.q)
    keys = list(result.path_errors) or ["right_index_tip"]
    for key in keys:
        point = key
        if problem is not None:
            point = next((r.point for r in problem.reaches if r.key == key), key)
        x = np.asarray(kin.position(point))
        for c, axis in enumerate("xyz"):
            axes[2].plot(t, x[:, c], label=f"{key} {axis}")
        if problem is not None:
            target = problem.paths().get(key)
            if target is not None:
                ref = target.evaluate(result.times / result.duration)
                for c in range(3):
                    axes[2].plot(t, ref[:, c], "k:", lw=0.8)
    axes[2].set_ylabel("end-effector [m] (dotted: path)")
    axes[2].set_xlabel("time [s]")
    axes[2].legend(fontsize=7, ncol=3)
    fig.suptitle(title or f"motion: {result.status.value}")
    fig.tight_layout()
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=90)
    plt.close(fig)
    return path


__all__ = ["plot_motion"]
