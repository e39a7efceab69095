"""``vitruvian motion``: predict a motion from a motion task file."""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING, Annotated

import typer

from vitruvian.cli.options import TaskMass, TaskModelFile, TaskPercentile, TaskSex, TaskStature
from vitruvian.errors import NotConverged

if TYPE_CHECKING:
    from vitruvian.motion import MotionLibrary, MotionProblem


def motion_command(
    task: Annotated[Path, typer.Argument(help="Motion task file (YAML or JSON): a posture task "
                                              "plus duration, path, time_steps, dynamics.")],
    output: Annotated[Path, typer.Option("-o", "--output", help="Motion JSON to write.")] = Path(
        "motion.json"),
    bvh: Annotated[Path | None, typer.Option("--bvh", help="Also write a BVH file.")] = None,
    plot: Annotated[Path | None, typer.Option("--plot", help="Also plot angles, torques and "
                                                                "the path to a PNG.")] = None,
    time_steps: Annotated[int | None, typer.Option(
        help="Override the task's time_steps (2–2000).")] = None,
    library: Annotated[Path | None, typer.Option(
        "--library", show_default=False,
        help="Motion library (JSON) from 'vitruvian motion-library TASK -o LIB': the motion "
             "starts from its nearest solved motion instead of the IK track of the path "
             "(a better local optimum in fewer SQP iterations). It must be built for this "
             "task's layout (free DOFs, time steps, control points, measures, initial "
             "posture); another body or target is fine.")] = None,
    sex: TaskSex = None,
    percentile: TaskPercentile = None,
    stature: TaskStature = None,
    mass: TaskMass = None,
    model_file: TaskModelFile = None,
) -> None:
    """Predict how the body moves to TASK's targets (B-spline joint trajectories along a
    minimum-jerk path), with joint torques from inverse dynamics.

    The motion file holds frames (t, joints, velocities, accelerations, torques, landmarks,
    measures) and totals (work, peak torque per joint, status, wall time). Exit 0 when
    converged; 1 when the motion could not be found (the file is still written and the
    message lists the time steps that cannot be met); 2 for a bad task file. The body
    options (--sex, --percentile, --stature, --mass, --model) override the task's human; the
    motion file records the body ("model").

    Fast path, for many motions of one task from scripts: --library LIB (built once with
    'vitruvian motion-library') starts the SQP from the library's nearest solved motion; the
    motion file's "message" says so. A library of another layout or an unreadable file
    exits 2 naming the difference or the file.

    Example: vitruvian motion examples/motion/reach_21dof.yaml -o out/m.json --plot out/m.png

    Example: vitruvian motion reach.yaml -o out/m.json --library out/reach_motions.json
    """
    import contextlib
    import dataclasses

    import numpy as np

    from vitruvian.cli.options import load_task_for_body
    from vitruvian.io.atomic import atomic_path, check_outputs
    from vitruvian.io.motion_file import write_motion

    loaded, inputs = load_task_for_body(task, motion=True, time_steps=time_steps, sex=sex,
                                        percentile=percentile, stature=stature, mass=mass,
                                        model_file=model_file)
    check_outputs({"-o": output, "--bvh": bvh, "--plot": plot},
                  inputs=inputs + ((library,) if library else ()))
    problem = loaded.problem
    start = None if library is None else load_motion_library(library, problem)
    result = problem.solve(initial_guess=start, allow_failure=True)
    if start is not None:
        nearest = start.nearest(problem.library_parameters())
        targets = loaded.spec.target_positions
        away = max((float(np.linalg.norm(np.asarray(v) - np.asarray(targets[k])))
                    for k, v in nearest.targets.items() if k in targets), default=0.0)
        result = dataclasses.replace(result, message=(
            f"{result.message} (started from the nearest of the {len(start)} motion"
            f"{'' if len(start) == 1 else 's'} of the motion library {str(library)!r}, its "
            f"target {away * 1000:.1f} mm away)"))
    with contextlib.ExitStack() as stack:     # all the files, or none
        if bvh is not None:
            from vitruvian.io.bvh import write_bvh

            write_bvh(stack.enter_context(atomic_path(bvh)), loaded.model, result.times,
                      result.q)
        if plot is not None:
            from vitruvian.motion.plot import plot_motion

            plot_motion(stack.enter_context(atomic_path(plot)), loaded.model, result,
                        problem=problem,
                        title=f"{loaded.spec.name or task.stem} — {result.status.value}")
        write_motion(output, loaded.model, result, problem=problem, name=loaded.spec.name)
    worst = max((float(v.max()) for v in result.path_errors.values()), default=0.0)
    joints = [k for k, d in enumerate(loaded.model.dofs) if d.group != "pelvis"]
    peak = float(abs(result.tau[:, joints]).max())
    typer.echo(f"motion {result.status.value}: {len(result.times)} steps over "
               f"{result.duration:g} s, {result.iterations} iterations, "
               f"{result.wall_time * 1000:.0f} ms; worst path error {worst * 1000:.3f} mm; "
               f"peak torque {peak:.1f} N·m")
    if start is not None:
        typer.echo(f"solved by the SQP: {result.message}")
    written = [str(output)] + [str(p) for p in (bvh, plot) if p is not None]
    typer.echo("wrote " + ", ".join(written))
    if not result.status.ok:
        raise NotConverged(problem.failure_text(result), result)


def load_motion_library(path: Path, problem: MotionProblem) -> MotionLibrary:
    """The motion library in ``path``, checked against ``problem``'s layout.

    Raises:
        InputError: the file is missing or not a motion library (naming the file), or it was
            built for another layout (naming the file and the first field that differs).
    """
    from vitruvian.errors import InputError, ProblemError
    from vitruvian.motion import MotionLibrary

    build = "build one with 'vitruvian motion-library TASK -o LIB'"
    if not path.is_file():
        raise InputError(f"--library {str(path)!r} is not a file; {build}.")
    try:
        return MotionLibrary.load(problem, path)
    except InputError as err:
        raise InputError(f"--library: {err} ({build})") from err
    except ProblemError as err:
        # the library's own message names the field; the fix here is a CLI command
        text = str(err).split(": ", 1)[-1].split("; build one for this problem", 1)[0]
        raise InputError(f"--library {str(path)!r} was built for another motion layout: "
                         f"{text}; {build} for this task.") from err


def register(app: typer.Typer) -> None:
    app.command("motion")(motion_command)
