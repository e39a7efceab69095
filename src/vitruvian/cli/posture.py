"""``vitruvian posture``: predict a posture from a task file."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import typer

from vitruvian.cli.options import TaskMass, TaskModelFile, TaskPercentile, TaskSex, TaskStature
from vitruvian.errors import NotConverged


def posture_command(
    task: Annotated[Path, typer.Argument(help="Task file (YAML or JSON): human, free groups, "
                                              "targets, orientations, obstacles, measures.")],
    output: Annotated[Path, typer.Option("-o", "--output", help="Result JSON to write.")] = Path(
        "result.json"),
    png: Annotated[Path | None, typer.Option("--png", help="Also draw the posture to a PNG.")
                   ] = None,
    view: Annotated[str, typer.Option(help="Picture view: iso, front, side or top.")] = "iso",
    solver: Annotated[str, typer.Option(help="auto (fast SQP, IPOPT fallback), sqp or ipopt.")
                      ] = "auto",
    sex: TaskSex = None,
    percentile: TaskPercentile = None,
    stature: TaskStature = None,
    mass: TaskMass = None,
    model_file: TaskModelFile = None,
) -> None:
    """Predict the posture that meets TASK's targets while minimising its measures.

    The result file is a posture file ({"joints": {dof: rad}}) plus status, landmarks [m],
    measures, objective, max_violation, target_errors [m], iterations, wall_time [s], the
    body ("human": sex, stature [m], body_mass [kg]) and, for a task with a seat: block, the
    seating checks ("seat"). The body options (--sex, --percentile, --stature, --mass,
    --model) override the task's human, so one task runs for any person.
    Exit 0 when converged; 1 when infeasible (a target out of reach: the closest posture is
    written) or failed; 2 for a bad task file.

    Task file example (YAML):

      human: {sex: male, percentile: 50}
      free: [spine, right_arm]
      targets:
        - {point: right_index_tip, position: [0.55, -0.20, 1.10]}
      measures: {discomfort: 1.0}

    Example: vitruvian posture examples/tasks/standing_overhead_reach.yaml -o out/r.json
    --png out/r.png --sex female --percentile 5
    """
    import contextlib

    from rich.console import Console
    from rich.table import Table

    from vitruvian.cli.options import body_summary, override_human
    from vitruvian.errors import InputError
    from vitruvian.io.atomic import atomic_path, check_outputs
    from vitruvian.io.model_file import write_json
    from vitruvian.posture import SolverOptions
    from vitruvian.posture.taskfile import parse_task, read_task_data, resolve_path

    if solver not in ("auto", "sqp", "ipopt"):
        raise InputError(f"--solver {solver!r} is not known; expected auto, sqp or ipopt.")
    if view not in ("iso", "front", "side", "top"):
        raise InputError(f"--view {view!r} is not known; expected iso, front, side or top.")
    data_in = read_task_data(task)
    body = override_human(data_in, sex=sex, percentile=percentile, stature=stature, mass=mass,
                          model_file=model_file)
    loaded = parse_task(data_in, where=f"task file {str(task)!r}", base=task.parent, model=body)
    inputs = (task, resolve_path(loaded.spec.initial, task.parent), model_file)
    check_outputs({"-o": output, "--png": png}, inputs=tuple(p for p in inputs if p))
    result = loaded.problem.solve(options=SolverOptions(solver=solver),  # type: ignore[arg-type]
                                  allow_failure=True)
    data = result.to_dict()
    data["human"] = body_summary(loaded.model)
    if loaded.spec.seat is not None:
        from vitruvian.environment.seating import seat_report

        data["seat"] = seat_report(loaded.spec.seat, loaded.model, result)
    with contextlib.ExitStack() as stack:
        # the picture first, into a temporary file: a failing picture leaves no JSON either
        if png is not None:
            from vitruvian.posture.render import posture_picture

            picture = stack.enter_context(atomic_path(png))
            posture_picture(loaded.model, result.q, picture, targets=loaded.targets,
                            obstacles=loaded.problem.obstacles, view=view,
                            # a seat's cushion and backrest are problem obstacles, not in
                            # the file: draw the problem's own obstacles then
                            scene=None if loaded.spec.seat is not None else task,
                            title=f"{loaded.spec.name or task.stem} — {result.status.value}")
        write_json(output, data)
    if result.extra_dofs:
        typer.echo("extra DOFs moved to clear the body from obstacles: "
                   + ", ".join(result.extra_dofs), err=True)
    for line in result.warnings:
        typer.echo(f"warning: {line}", err=True)
    console = Console(stderr=False)
    table = Table(title=f"posture: {result.status.value} ({result.solver}, "
                        f"{result.iterations} iterations, {result.wall_time * 1000:.1f} ms)")
    table.add_column("quantity")
    table.add_column("value", justify="right")
    for key, err in result.target_errors.items():
        table.add_row(f"target error {key}", f"{err * 1000:.3f} mm")
    table.add_row("objective", f"{result.objective:.6g}")
    for name, value in result.measures.items():
        table.add_row(name, f"{value:.6g}")
    table.add_row("max constraint violation", f"{result.max_violation:.3g}")
    console.print(table)
    typer.echo(f"wrote {output}" + (f" and {png}" if png else ""))
    if not result.status.ok:
        raise NotConverged(f"{result.message}; the closest posture was written to {output}",
                           result)


def register(app: typer.Typer) -> None:
    app.command("posture")(posture_command)
