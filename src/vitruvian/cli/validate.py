"""``vitruvian validate``: predicted postures against captured people."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Annotated, Any

import typer

from vitruvian.errors import InputError

VALIDATE_HELP = """Validation studies: predicted postures against captured people.

\b
  vitruvian validate reaching TRIAL... --static STATIC --sex female --stature 1.70 \\
      --mass 96 --model human_like --model discomfort -o study/
"""

validate_app = typer.Typer(help=VALIDATE_HELP, no_args_is_help=True, add_completion=False,
                           rich_markup_mode=None)


def _read(path: Path, what: str) -> Any:
    from vitruvian.io.markers import read_markers

    if not path.is_file():
        raise InputError(f"{what} {str(path)!r} does not exist or is not a file.")
    return read_markers(path)


def _trial_name(path: Path) -> str:
    name = path.name
    for suffix in (".gz", ".csv", ".c3d", ".trc"):
        if name.lower().endswith(suffix):
            name = name[: -len(suffix)]
    return name


@validate_app.command("reaching")
def reaching_command(
    trials: Annotated[list[Path], typer.Argument(
        help="Captured reach trials (Vicon CSV, C3D, TRC; .gz accepted). The task is read "
             "from the name: ...FR<n> forward, ...AR<n> across, else 'other'.")],
    static: Annotated[Path, typer.Option(
        "--static", help="The static trial the anatomical landmarks are calibrated on.")],
    output: Annotated[Path, typer.Option(
        "-o", "--output", help="Folder for errors.csv, trials.json, summary.json, summary.md, "
                               "arms.png, trials.png (created if missing).")],
    sex: Annotated[str, typer.Option("--sex", help="Subject's sex: female or male.")],
    stature: Annotated[float, typer.Option("--stature", help="Subject's stature (m).")],
    mass: Annotated[float, typer.Option("--mass", help="Subject's body mass (kg).")],
    model: Annotated[list[str] | None, typer.Option(
        "--model", help="Posture model, repeatable: human_like (the default model), "
                        "discomfort (Santos), joint_displacement, effort, "
                        "delta_potential_energy, or a weighted sum such as "
                        "'effort:0.5+joint_displacement:1'. Default: human_like, discomfort, "
                        "joint_displacement, effort.")] = None,
    marker_set: Annotated[str, typer.Option(
        "--marker-set", help="Marker protocol: a shipped set name or a marker-set YAML file "
                             "(clusters, landmarks, joint centres).")] = "ue_adl_upper_limb",
    side: Annotated[str, typer.Option("--side", help="Reaching arm: right or left.")] = "right",
    facing: Annotated[str, typer.Option(
        "--facing", help="Lab direction the subject faces: +x, -x, +y or -y.")] = "+y",
    shoulder_reference: Annotated[str, typer.Option(
        "--shoulder-reference", help="Captured point the target and arm are placed relative "
                                     "to: centre (glenohumeral centre of the marker set, "
                                     "rebuilt from the acromion cluster) or tubercle "
                                     "(greater-tubercle marker).")] = "centre",
    fingertip: Annotated[str | None, typer.Option(
        "--fingertip", help="Fingertip marker (default RFTP or LFTP by --side).")] = None,
    joint_angles: Annotated[bool, typer.Option(
        "--joint-angles/--no-joint-angles",
        help="Also capture the arm's joint angles by marker IK on the model scaled to the "
             "static trial (same free DOFs as the prediction) and report the per-DOF errors "
             "predicted - captured (deg) and the IK's marker residuals (mm).")] = True,
    pictures: Annotated[bool, typer.Option(
        "--pictures/--no-pictures", help="Write arms.png and trials.png.")] = True,
    check: Annotated[bool, typer.Option(
        "--check", help="Exit 1 when the first model misses the issue-16 targets (median "
                        "elbow error <= 3 cm, |included-angle| and |swivel| errors <= 10 deg, "
                        "per task).")] = False,
    as_json: Annotated[bool, typer.Option("--json", help="Print the summary as JSON.")] = False,
) -> None:
    """Run the seated-reaching validation protocol on captured TRIALS.

    The model built from --sex, --stature and --mass sits as in
    examples/tasks/seated.json with only the reaching arm free; its
    fingertip target is the captured fingertip at the end of the trial,
    relative to the shoulder reference at the start. Reported per trial
    and as medians per task: elbow, wrist and shoulder errors (cm),
    included-angle and swivel-angle errors (deg); with --joint-angles (the
    default) also the arm's joint angles against marker IK on the model
    scaled to the static trial: per-DOF errors (deg), their RMS, and the
    IK's marker residuals (mm); see docs/validation.md.
    Exit 0 done, 1 a prediction did not converge (or --check failed),
    2 bad input.
    """
    from vitruvian.io.atomic import check_folder_writable
    from vitruvian.validation import (
        Subject,
        capture_joint_angles,
        capture_reaches,
        posture_model,
        run_reaching_study,
        scale_subject,
    )
    from vitruvian.validation.report import (
        ik_table,
        joint_angle_table,
        meets_targets,
        summary_table,
        write_study,
    )

    if side not in ("right", "left"):
        raise InputError(f"--side {side!r}: expected right or left.")
    if shoulder_reference not in ("tubercle", "centre"):
        raise InputError(f"--shoulder-reference {shoulder_reference!r}: expected tubercle or "
                         f"centre.")
    if facing not in ("+x", "-x", "+y", "-y"):
        raise InputError(f"--facing {facing!r}: expected +x, -x, +y or -y.")
    subject = Subject(sex=sex, stature=stature, body_mass=mass)  # type: ignore[arg-type]
    models = [posture_model(m) for m in (model or ["human_like", "discomfort",
                                                   "joint_displacement", "effort"])]
    names = [_trial_name(p) for p in trials]
    if len(set(names)) != len(names):
        raise InputError(f"two trials share a name: {names}; give each trial once.")
    check_folder_writable(output, inputs=(static, *trials), what="-o")
    static_trial = _read(static, "static trial")
    reaches = {n: _read(p, "trial") for n, p in zip(names, trials, strict=True)}
    captured = capture_reaches(static_trial, reaches,
                               marker_set=marker_set, side=side,  # type: ignore[arg-type]
                               facing=facing,                      # type: ignore[arg-type]
                               shoulder_reference=shoulder_reference,  # type: ignore[arg-type]
                               fingertip=fingertip)
    angles = None
    if joint_angles:
        scaled = scale_subject(subject, static_trial, marker_set=marker_set)
        angles = capture_joint_angles(scaled, reaches, captured)
    study = run_reaching_study(subject, captured, models, captured_angles=angles)
    written = write_study(study, output, pictures=pictures)
    if as_json:
        typer.echo(json.dumps({"medians": study.summary(),
                               "files": [str(p) for p in written]}, indent=1))
    else:
        typer.echo(summary_table(study))
        if angles:
            typer.echo("\njoint angles, predicted - captured by marker IK (medians, deg):")
            typer.echo(joint_angle_table(study))
            typer.echo("\nmarker IK of the captured end postures:")
            typer.echo(ik_table(study))
        typer.echo(f"wrote {len(written)} files to {output}")
    if check:
        verdict = meets_targets(study, models[0].name)
        if not all(verdict.values()):
            missed = ", ".join(task for task, ok in verdict.items() if not ok)
            typer.echo(f"{models[0].name} misses the targets on: {missed}", err=True)
            raise typer.Exit(1)


def register(app: typer.Typer) -> None:
    """Add ``vitruvian validate`` and its sub-commands to ``app``."""
    app.add_typer(validate_app, name="validate")
