"""``vitruvian mocap scale`` (model to subject) and ``vitruvian mocap ik`` (marker IK)."""

from __future__ import annotations

import json
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Annotated, Any

import numpy as np
import typer

from vitruvian.cli.options import Mass, Percentile, Sex, Stature
from vitruvian.errors import InputError
from vitruvian.mocap.markerset import shipped_marker_sets

_SHIPPED = ", ".join(shipped_marker_sets())

MarkerSetOption = Annotated[str | None, typer.Option(
    "--marker-set", help=f"Marker-set YAML, or the name of a shipped set ({_SHIPPED}); "
                         "required by scale, optional for ik (default: the model file's).",
    show_default=False)]
Units = Annotated[str | None, typer.Option(
    "--units", help="Length unit of the marker file, overriding its header: mm, cm or m.")]
Up = Annotated[str | None, typer.Option(
    "--up", help="Vertical axis of the marker file's lab: y or z (default: the format's).")]
AsJson = Annotated[bool, typer.Option("--json", help="Print the summary as one JSON object.")]


@contextmanager
def _progress_bar(label: str, enabled: bool) -> Iterator[Callable[[int, int], None] | None]:
    """A rich progress bar on stderr (transient); yields the solver's progress callback."""
    if not enabled:
        yield None
        return
    from rich.console import Console
    from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeElapsedColumn

    with Progress(TextColumn(label), BarColumn(), MofNCompleteColumn(), TimeElapsedColumn(),
                  console=Console(stderr=True), transient=True) as bar:
        task = bar.add_task(label, total=None)

        def progress(frame: int, total: int) -> None:
            bar.update(task, completed=frame + 1, total=total)

        yield progress


def _read_trial(path: Path, units: str | None, up: str | None) -> Any:
    from vitruvian.io.markers import read_markers

    return read_markers(path, units=units, up=up)


def scale_command(
    static: Annotated[Path, typer.Argument(help="Static trial: C3D, TRC or Vicon CSV(.gz).",
                                           show_default=False)],
    output: Annotated[Path, typer.Option("-o", "--output", help="Model file (JSON) to write.",
                                         show_default=False)],
    marker_set: MarkerSetOption = None,
    sex: Sex = "male",
    percentile: Percentile = None,
    stature: Stature = None,
    mass: Mass = None,
    age: Annotated[float, typer.Option("--age", help="Age (years).")] = 30.0,
    marker_set_out: Annotated[Path | None, typer.Option(
        "--marker-set-out", help="Also write the calibrated marker set as YAML here.",
        show_default=False)] = None,
    units: Units = None,
    up: Up = None,
    as_json: AsJson = False,
) -> None:
    """Scale vitruvian's model to the subject of a STATIC trial.

    Segment lengths come from marker distances (shoulder -> elbow centre, elbow ->
    wrist centre, wrist centre -> fingertip, shoulder width), the rest from
    stature and mass (--stature/--mass, or --percentile; default the 50th
    percentile of --sex). The static posture is solved by marker IK on the scaled
    model and every marker is placed on its segment. The model file holds the
    calibrated marker set: give it to 'vitruvian mocap ik --model' (and, like any
    model file, to every command's --model).

    \b
    Example:
      vitruvian mocap scale ADL001_static.csv.gz --marker-set ue_adl_upper_limb \\
          --sex female --stature 1.702 --mass 96 -o subject.json
    """
    from vitruvian.io.atomic import check_outputs
    from vitruvian.mocap.markerset import read_marker_set, write_marker_set
    from vitruvian.mocap.scaling import save_subject, scale_to_static

    if marker_set is None:
        raise InputError("--marker-set is required: a marker-set YAML or a shipped set name "
                         f"({_SHIPPED}).")
    check_outputs({"-o": output, "--marker-set-out": marker_set_out},
                  inputs=(static, Path(marker_set)))
    the_set = read_marker_set(marker_set)
    trial = _read_trial(static, units, up)
    subject = scale_to_static(the_set, trial.names, trial.positions, sex=sex, stature=stature,
                              body_mass=mass, percentile=percentile, age=age)
    save_subject(subject, output)
    if marker_set_out is not None:
        write_marker_set(subject.marker_set, marker_set_out)
    report = subject.report()
    report["output"] = str(output)
    if as_json:
        typer.echo(json.dumps(report, indent=2))
        return
    body = subject.model.anthropometry
    lines = [(f"subject: {body.sex}, stature {body.stature:.3f} m, mass {body.body_mass:.1f} kg, "
             f"hand length (wrist crease to middle fingertip) {body.hand_length * 1000:.0f} mm")]
    for name, value in subject.lengths.items():
        sides = ", ".join(f"{v * 1000:.1f}" for v in subject.length_samples[name])
        lines.append(f"  {name:<15} {value * 1000:6.1f} mm  (measured: {sides})")
    worst = max(subject.static_errors.items(), key=lambda kv: kv[1])
    lines.append(f"static posture: RMS {subject.static_rms * 1000:.1f} mm over "
                 f"{len(subject.static_errors)} targets (largest {worst[0]} "
                 f"{worst[1] * 1000:.1f} mm)")
    lines.append(f"placed {len(report['calibrated_markers'])} markers; wrote {output}")
    if marker_set_out is not None:
        lines.append(f"wrote {marker_set_out}")
    typer.echo("\n".join(lines))


def _vitruvian_ik(trial_path: Path, model_path: Path, marker_set: str | None, output: Path,
                  free: str | None, start: float | None, end: float | None, compile: bool,
                  units: str | None, up: str | None, quiet: bool) -> dict[str, Any]:
    from vitruvian.io.atomic import check_outputs
    from vitruvian.io.model_file import write_json
    from vitruvian.mocap.ik import marker_ik, motion_dict
    from vitruvian.mocap.markerset import read_marker_set
    from vitruvian.mocap.scaling import load_subject

    inputs: tuple[Path, ...] = (trial_path, model_path) + \
        ((Path(marker_set),) if marker_set else ())
    check_outputs({"-o": output}, inputs=inputs)
    model, calibrated = load_subject(model_path)
    if marker_set is not None:
        the_set = read_marker_set(marker_set)
        if calibrated is not None:
            the_set = the_set.with_calibration_from(calibrated)
    elif calibrated is not None:
        the_set = calibrated
    else:
        raise InputError(f"model file {str(model_path)!r} has no calibrated marker set; give "
                         f"--marker-set or scale the model with 'vitruvian mocap scale'.")
    trial = _read_trial(trial_path, units, up)
    if start is not None or end is not None:
        trial = trial.slice_time(start, end)
    groups = [g.strip() for g in free.split(",") if g.strip()] if free else None
    static_q = _static_posture(model_path, model)
    with _progress_bar(f"mocap ik {trial_path.name}", not quiet) as progress:
        result = marker_ik(model, the_set, trial.names, trial.positions, times=trial.time,
                           free=groups, initial=static_q, compile=compile, progress=progress)
    data = motion_dict(model, result, name=trial_path.stem, source=str(trial_path))
    write_json(output, data)
    totals = dict(data["totals"])
    totals.update(output=str(output), frames=len(result.times),
                  markers=len(result.names), marker_set=the_set.name)
    return totals


def _static_posture(model_path: Path, model: Any) -> np.ndarray | None:
    """The static posture saved by ``mocap scale`` (the start of the first frame), if any."""
    from vitruvian.io.model_file import read_json

    data = read_json(model_path, what="model file")
    joints = data.get("static_posture") if isinstance(data, dict) else None
    if not isinstance(joints, dict):
        return None
    return model.state_from_joints(joints, clamp=True).q


def ik_command(
    trial: Annotated[Path | None, typer.Argument(
        help="Marker trial (C3D, TRC, Vicon CSV); not with --osim-setup.",
        show_default=False)] = None,
    output: Annotated[Path | None, typer.Option(
        "-o", "--output", help="Motion file to write: vitruvian motion JSON, or the .mot with "
                               "--osim-setup (default: the setup's).", show_default=False)] = None,
    model: Annotated[Path | None, typer.Option(
        "--model", help="Scaled model file from 'mocap scale' (or an .osim with "
                        "--osim-setup).", show_default=False)] = None,
    marker_set: MarkerSetOption = None,
    free: Annotated[str | None, typer.Option(
        "--free", help="DOF groups (or DOF names) to solve, comma-separated, e.g. "
                       "pelvis,right_arm (default: the marker set's 'free' list).",
        show_default=False)] = None,
    start: Annotated[float | None, typer.Option("--start", help="First time to solve (s).",
                                                show_default=False)] = None,
    end: Annotated[float | None, typer.Option("--end", help="Last time to solve (s).",
                                              show_default=False)] = None,
    compile: Annotated[bool, typer.Option(
        "--compile/--no-compile", help="Compile the derivatives to C: faster per frame, but "
                                       "each subject compiles anew (minutes); for long "
                                       "trials.")] = False,
    osim_setup: Annotated[Path | None, typer.Option(
        "--osim-setup", help="An OpenSim InverseKinematicsTool setup .xml: run it on its "
                             ".osim model and write OpenSim's .mot and marker-error .sto.",
        show_default=False)] = None,
    markers: Annotated[Path | None, typer.Option(
        "--markers", help="Marker file overriding the setup's (with --osim-setup).",
        show_default=False)] = None,
    errors_output: Annotated[Path | None, typer.Option(
        "--errors-output", help="Marker-error .sto (with --osim-setup; default beside the "
                                ".mot when the setup reports errors).",
        show_default=False)] = None,
    units: Units = None,
    up: Up = None,
    quiet: Annotated[bool, typer.Option("--quiet", help="No progress bar.")] = False,
    as_json: AsJson = False,
) -> None:
    """Marker inverse kinematics of a TRIAL on a scaled model (or an OpenSim IK setup).

    Per frame, the free DOFs minimise the weighted squared marker errors within
    the joint limits, starting from the previous frame. The motion file has
    frames with t, joints (rad), landmarks (m), markers, virtual_markers and
    marker_errors (m); 'vitruvian serve --motion' plays it with the markers,
    'vitruvian export gltf --motion' and vitruvian.io.bvh.write_bvh read it.

    \b
    Examples:
      vitruvian mocap ik ADL001FR1.csv.gz --model subject.json -o fr1.json
      vitruvian mocap ik --osim-setup subject01_Setup_IK.xml -o walk_ik.mot
    """
    if osim_setup is not None:
        if trial is not None:
            raise InputError("give either a TRIAL (vitruvian's model) or --osim-setup, not both;"
                             " use --markers to override the setup's marker file.")
        from vitruvian.mocap.osim_ik import read_ik_setup, run_ik_setup

        with _progress_bar(f"mocap ik {osim_setup.name}", not quiet) as progress:
            time_range = None
            if start is not None or end is not None:
                setup = read_ik_setup(osim_setup)
                time_range = (setup.time_range[0] if start is None else start,
                              setup.time_range[1] if end is None else end)
            result = run_ik_setup(osim_setup, model=model, markers=markers, output=output,
                                  errors_output=errors_output, time_range=time_range,
                                  compile=compile, progress=progress)
        summary: dict[str, Any] = {"setup": str(osim_setup), "frames": len(result.time),
                                   "files": [str(path) for path in result.outputs],
                                   "warnings": list(result.warnings)}
        if np.isfinite(result.rms).any():
            summary["marker_rms_mean"] = float(np.nanmean(result.rms))
        if as_json:
            typer.echo(json.dumps(summary, indent=2))
        else:
            extra = f", mean marker RMS {summary['marker_rms_mean'] * 1000:.1f} mm" \
                if "marker_rms_mean" in summary else ""
            typer.echo(f"OpenSim setup {osim_setup.name}{extra}")
            for path in summary["files"]:
                typer.echo(f"wrote {path}")
        return
    if trial is None:
        raise InputError("give a marker TRIAL (with --model subject.json) or --osim-setup.")
    if model is None:
        raise InputError("--model is required: the model file written by 'vitruvian mocap "
                         "scale'.")
    if output is None:
        raise InputError("-o is required: the motion file (JSON) to write.")
    if markers is not None or errors_output is not None:
        raise InputError("--markers and --errors-output go with --osim-setup only.")
    totals = _vitruvian_ik(trial, model, marker_set, output, free, start, end, compile, units,
                           up, quiet or as_json)
    if as_json:
        typer.echo(json.dumps(totals, indent=2))
        return
    not_converged = totals["frames"] - totals["frames_converged"]
    lines = [(f"{totals['frames']} frames, {totals['markers']} markers "
             f"({totals['marker_set']}), {len(totals['free_dofs'])} free DOFs")]
    if totals["marker_rms_mean"] is not None:
        lines.append(f"marker RMS per frame: mean {totals['marker_rms_mean'] * 1000:.1f} mm, "
                     f"max {totals['marker_rms_max'] * 1000:.1f} mm; largest marker error "
                     f"{totals['marker_error_max'] * 1000:.1f} mm")
    if not_converged:
        typer.echo(f"warning: {not_converged} frames stopped at the iteration limit "
                   f"(kept; see 'frames_converged').", err=True)
    lines.append(f"wrote {totals['output']}")
    typer.echo("\n".join(lines))


def register(mocap_app: typer.Typer) -> None:
    """Add ``scale`` and ``ik`` to the ``vitruvian mocap`` group."""
    mocap_app.command("scale")(scale_command)
    mocap_app.command("ik")(ik_command)
