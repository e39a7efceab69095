"""Writing a reaching study: tables (CSV, JSON, markdown) and pictures (PNG).

Files (:func:`write_study`): ``errors.csv`` (one row per posture model and trial),
``trials.json`` (every trial's captured and predicted arm points and metrics; with captured
joint angles also the IK's and each model's arm angles),
``summary.json`` and ``summary.md`` (medians per model and task; with captured joint angles
also the per-DOF table and the IK residuals per trial), ``arms.png`` (captured and
predicted arms side by side, side and top views) and ``trials.png`` (the errors over trials).
"""

from __future__ import annotations

import csv
import io
import json
from pathlib import Path
from typing import Any

import numpy as np

from vitruvian.errors import MissingDependency
from vitruvian.validation.reaching import METRICS, ReachingStudy

#: Done-when thresholds of issue 16 (median, per task): elbow [cm], |angle errors| [deg].
TARGETS = {"elbow_error_cm": 3.0, "included_angle_error_deg": 10.0, "swivel_error_deg": 10.0}
_COLOURS = ("tab:red", "tab:blue", "tab:green", "tab:orange", "tab:purple", "tab:brown")


def _pyplot() -> Any:
    try:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError as err:  # pragma: no cover - exercised only without the extra
        raise MissingDependency("validation pictures", "plot", err) from err
    return plt


def summary_table(study: ReachingStudy) -> str:
    """The summary as a markdown table: one row per model and task, medians of the metrics
    (distances [cm], absolute angle errors [deg])."""
    header = ["model", "task", "n", *(f"{m} ({u})" for m, u in METRICS.items())]
    lines = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    for model, tasks in study.summary().items():
        for task, values in tasks.items():
            cells = [model, task, str(int(values["n"]))]
            cells += [f"{values[f'{m}_{u}']:.1f}" for m, u in METRICS.items()]
            lines.append("| " + " | ".join(cells) + " |")
    return "\n".join(lines)


def _short(dof: str) -> str:
    """A DOF name without its side: ``right_elbow_flexion`` → ``elbow_flexion``."""
    for prefix in ("right_", "left_"):
        if dof.startswith(prefix):
            return dof[len(prefix):]
    return dof


def joint_angle_table(study: ReachingStudy) -> str:
    """The joint-angle comparison as a markdown table (empty without captured angles): per
    model and task the median of each free DOF's error predicted − IK [deg] (signed), the
    median per-trial RMS over the DOFs [deg] and the IK's median arm-marker residual [mm]."""
    if not study.captured_angles:
        return ""
    dofs = study.captured_angles[0].dofs
    header = ["model", "task", *(f"{_short(d)} (deg)" for d in dofs), "RMS (deg)",
              "IK markers RMS (mm)"]
    lines = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    for model, tasks in study.summary().items():
        for task, values in tasks.items():
            if "joint_rms_deg" not in values:
                continue
            cells = [model, task, *(f"{values[f'{d}_error_deg']:+.1f}" for d in dofs),
                     f"{values['joint_rms_deg']:.1f}", f"{values['ik_marker_rms_mm']:.1f}"]
            lines.append("| " + " | ".join(cells) + " |")
    return "\n".join(lines)


def ik_table(study: ReachingStudy) -> str:
    """The captured joint angles' IK per trial as a markdown table (empty without them):
    arm-marker RMS and largest residual [mm], the trunk markers' distance [mm] (placement
    check), convergence, and the IK angles [deg]."""
    if not study.captured_angles:
        return ""
    dofs = study.captured_angles[0].dofs
    header = ["trial", "task", "markers RMS (mm)", "largest (mm)", "trunk (mm)", "converged",
              *(f"{_short(d)} (deg)" for d in dofs)]
    lines = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    for a in study.captured_angles:
        cells = [a.trial, a.task, f"{1000 * a.marker_rms:.1f}", f"{1000 * a.marker_max:.1f}",
                 f"{1000 * a.trunk_error:.1f}", "yes" if a.converged else "no",
                 *(f"{np.degrees(v):.1f}" for v in a.angles)]
        lines.append("| " + " | ".join(cells) + " |")
    return "\n".join(lines)


def errors_csv(study: ReachingStudy) -> str:
    """One CSV row per model and trial (the :meth:`TrialErrors.to_dict` columns)."""
    rows = [e.to_dict() for e in study.errors]
    buffer = io.StringIO()
    writer = csv.DictWriter(buffer, fieldnames=list(rows[0]), lineterminator="\n")
    writer.writeheader()
    writer.writerows(rows)
    return buffer.getvalue()


def trials_json(study: ReachingStudy) -> dict[str, Any]:
    """Every trial: the captured arm, each model's predicted arm and metrics."""
    by_key = {(e.model, e.trial): e for e in study.errors}
    angles = {a.trial: a for a in study.captured_angles}
    dof_names = list(study.subject.model().dof_names) if angles else []
    trials = []
    for k, reach in enumerate(study.captured):
        joint: dict[str, Any] = {}
        if reach.trial in angles:
            captured = angles[reach.trial]
            joint = {"captured_ik": captured.to_dict(),
                     "predicted_angles_deg": {
                         model: {d: round(float(np.degrees(q[k][dof_names.index(d)])), 2)
                                 for d in captured.dofs}
                         for model, q in study.predicted_q.items()}}
        trials.append({
            "trial": reach.trial, "task": reach.task, "side": reach.side,
            "start_frame": reach.start_frame, "end_frame": reach.end_frame,
            "captured_m": reach.arm.to_dict(),
            "predicted": {model: {"arm_m": arms[k].to_dict(),
                                  "metrics": by_key[(model, reach.trial)].to_dict()}
                          for model, arms in study.predicted.items()}, **joint})
    subject = study.subject
    return {"subject": {"sex": subject.sex, "stature_m": subject.stature,
                        "body_mass_kg": subject.body_mass},
            "models": list(study.predicted), "trials": trials}


def _draw_arm(ax: Any, arm: Any, axes: tuple[int, int], **style: Any) -> None:
    points = np.array([arm.shoulder, arm.elbow, arm.wrist, arm.fingertip]) * 100.0
    ax.plot(points[:, axes[0]], points[:, axes[1]], marker="o", ms=4, **style)


def plot_arms(study: ReachingStudy, path: str | Path) -> Path:
    """Captured (black) and predicted arms side by side: one row per task (its first trial),
    a side view (forward–up) and a top view (forward–left), shoulder reference at the origin
    [cm]."""
    from vitruvian.io.atomic import atomic_path

    plt = _pyplot()
    firsts: dict[str, int] = {}
    for k, reach in enumerate(study.captured):
        firsts.setdefault(reach.task, k)
    fig, axes = plt.subplots(len(firsts), 2, figsize=(10, 4.2 * len(firsts)), squeeze=False)
    views = (((0, 2), "side view", "up (cm)"), ((0, 1), "top view", "left (cm)"))
    for row, (task, k) in enumerate(firsts.items()):
        reach = study.captured[k]
        for col, (axes_ids, title, ylabel) in enumerate(views):
            ax = axes[row][col]
            _draw_arm(ax, reach.arm, axes_ids, color="black", lw=3, label="captured")
            for colour, (model, arms) in zip(_COLOURS * 4, study.predicted.items(), strict=False):
                _draw_arm(ax, arms[k], axes_ids, color=colour, lw=1.5, label=model)
            ax.plot(0, 0, "k+", ms=12)
            ax.set_aspect("equal", adjustable="datalim")
            ax.grid(alpha=0.3)
            ax.set_title(f"{reach.trial} ({task}): {title}")
            ax.set_xlabel("forward (cm)")
            ax.set_ylabel(ylabel)
        axes[row][0].legend(fontsize=8, loc="best")
    fig.suptitle("shoulder → elbow → wrist → fingertip at the target (+: shoulder at start)")
    fig.tight_layout()
    with atomic_path(path) as temporary:
        fig.savefig(temporary, dpi=110)
    plt.close(fig)
    return Path(path)


def plot_trials(study: ReachingStudy, path: str | Path) -> Path:
    """Elbow error [cm], included-angle and swivel errors [deg] over the trials, one line per
    posture model; dashed: the issue's targets (±)."""
    from vitruvian.io.atomic import atomic_path

    plt = _pyplot()
    trials = [r.trial for r in study.captured]
    panels = (("elbow_error", "elbow error (cm)", 100.0, TARGETS["elbow_error_cm"]),
              ("included_angle_error", "included-angle error (deg)", float(np.degrees(1.0)),
               TARGETS["included_angle_error_deg"]),
              ("swivel_error", "swivel error (deg)", float(np.degrees(1.0)),
               TARGETS["swivel_error_deg"]))
    fig, axes = plt.subplots(len(panels), 1, figsize=(max(8, 0.8 * len(trials) + 3), 9),
                             sharex=True)
    x = np.arange(len(trials))
    for ax, (metric, label, scale, target) in zip(axes, panels, strict=True):
        for colour, model in zip(_COLOURS * 4, study.predicted, strict=False):
            values = [scale * getattr(e, metric) for e in study.errors if e.model == model]
            ax.plot(x, values, marker="o", color=colour, label=model)
        ax.axhline(target, color="grey", ls="--", lw=0.8)
        if metric != "elbow_error":
            ax.axhline(-target, color="grey", ls="--", lw=0.8)
        ax.axhline(0.0, color="black", lw=0.5)
        ax.set_ylabel(label)
        ax.grid(alpha=0.3)
    axes[0].legend(fontsize=8, ncol=2)
    axes[-1].set_xticks(x)
    axes[-1].set_xticklabels(trials, rotation=30, ha="right")
    fig.suptitle("predicted − captured, per trial (dashed: issue 16 targets)")
    fig.tight_layout()
    with atomic_path(path) as temporary:
        fig.savefig(temporary, dpi=110)
    plt.close(fig)
    return Path(path)


#: The files :func:`write_study` writes, in order.
STUDY_FILES = ("errors.csv", "trials.json", "summary.json", "summary.md", "arms.png",
               "trials.png")


def summary_markdown(study: ReachingStudy) -> str:
    """``summary.md``: the summary table; with captured joint angles also the per-DOF table
    and the IK per trial."""
    parts = [summary_table(study)]
    if study.captured_angles:
        parts += ["Joint angles, predicted − captured by marker IK on the scaled model "
                  "(medians; signed per DOF):", joint_angle_table(study),
                  "Marker IK of the captured end postures:", ik_table(study)]
    return "\n\n".join(parts) + "\n"


def write_study(study: ReachingStudy, folder: str | Path, *, pictures: bool = True
                ) -> list[Path]:
    """Write the study's files (module docstring) into ``folder`` (which must exist).

    Returns:
        The paths written.
    """
    from vitruvian.io.atomic import write_text_atomic

    folder = Path(folder)
    summary = study.summary()
    written = [write_text_atomic(folder / "errors.csv", errors_csv(study)),
               write_text_atomic(folder / "trials.json",
                                 json.dumps(trials_json(study), indent=1) + "\n"),
               write_text_atomic(folder / "summary.json",
                                 json.dumps({"targets": TARGETS, "medians": summary},
                                            indent=1) + "\n"),
               write_text_atomic(folder / "summary.md", summary_markdown(study))]
    if pictures:
        written += [plot_arms(study, folder / "arms.png"),
                    plot_trials(study, folder / "trials.png")]
    return written


def meets_targets(study: ReachingStudy, model: str) -> dict[str, bool]:
    """Per task (forward, across, ...): does ``model`` meet every issue-16 target?"""
    tasks = study.summary()[model]
    return {task: all(values[k] <= v for k, v in TARGETS.items())
            for task, values in tasks.items() if task != "all"}


__all__ = ["STUDY_FILES", "TARGETS", "errors_csv", "ik_table", "joint_angle_table",
           "meets_targets", "plot_arms", "plot_trials", "summary_markdown", "summary_table",
           "trials_json", "write_study"]
