"""``vitruvian motion``: predict a motion from a motion task file."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import typer

from vitruvian.cli.options import TaskMass, TaskModelFile, TaskPercentile, TaskSex, TaskStature
from vitruvian.errors import NotConverged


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

    Example: vitruvian motion examples/motion/reach_21dof.yaml -o out/m.json --plot out/m.png
    """
    import contextlib

    from vitruvian.cli.options import override_human
    from vitruvian.io.atomic import atomic_path, check_outputs
    from vitruvian.io.motion_file import write_motion
    from vitruvian.motion.taskfile import parse_motion_task
    from vitruvian.posture.taskfile import read_task_data, resolve_path

    data = read_task_data(task)
    if time_steps is not None and isinstance(data, dict):
        data["time_steps"] = time_steps
    body = override_human(data, sex=sex, percentile=percentile, stature=stature, mass=mass,
                          model_file=model_file)
    loaded = parse_motion_task(data, where=f"task file {str(task)!r}", base=task.parent,
                               model=body)
    inputs = (task, resolve_path(loaded.spec.initial, task.parent), model_file)
    check_outputs({"-o": output, "--bvh": bvh, "--plot": plot},
                  inputs=tuple(p for p in inputs if p))
    problem = loaded.problem
    result = problem.solve(allow_failure=True)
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
    written = [str(output)] + [str(p) for p in (bvh, plot) if p is not None]
    typer.echo("wrote " + ", ".join(written))
    if not result.status.ok:
        raise NotConverged(problem.failure_text(result), result)


def register(app: typer.Typer) -> None:
    app.command("motion")(motion_command)
