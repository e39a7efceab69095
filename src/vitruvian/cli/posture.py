"""``vitruvian posture``: predict a posture from a task file."""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING, Annotated

import typer

from vitruvian.cli.options import TaskMass, TaskModelFile, TaskPercentile, TaskSex, TaskStature
from vitruvian.errors import NotConverged

if TYPE_CHECKING:
    from vitruvian.posture import PostureProblem
    from vitruvian.solvers import StartLibrary


def posture_command(
    task: Annotated[Path, typer.Argument(help="Task file (YAML or JSON): human, free groups, "
                                              "targets, orientations, obstacles, measures.")],
    output: Annotated[Path, typer.Option("-o", "--output", help="Result JSON to write.")] = Path(
        "result.json"),
    png: Annotated[Path | None, typer.Option("--png", help="Also draw the posture to a PNG.")
                   ] = None,
    view: Annotated[str, typer.Option(help="Picture view: iso, front, side or top.")] = "iso",
    solver: Annotated[str, typer.Option(
        help="auto (IPOPT: one posture from the initial posture is a cold solve), compiled "
             "(the SQP whose whole iteration runs in generated C, from the --start-library "
             "postures, IPOPT as fallback; without a library the cold solve is IPOPT's, as "
             "auto), sqp (the SQP only, no fallback) or ipopt.")] = "auto",
    start_library: Annotated[Path | None, typer.Option(
        "--start-library", show_default=False,
        help="Start library (.npz) from 'vitruvian start-library TASK -o LIB': the cold "
             "solve runs the compiled SQP from the library's nearest solved postures "
             "(IPOPT only as fallback). Implies --solver compiled; refused with sqp or "
             "ipopt.")] = None,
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

    Fast path: --start-library LIB (built once with 'vitruvian start-library') runs the
    compiled SQP from the library's nearest solved postures, often a lower optimum than
    IPOPT's from the initial posture. A library for another layout (other free DOFs, targets
    or constraints) or an unreadable file exits 2 naming the difference or the file. The
    result says which path solved it: "solver" and "message" in the JSON (e.g. "compiled
    SQP", "start library: compiled SQP from nearest posture 1 of 3 tried ...") and the line
    under the table. One command pays the process start (about 1.5 s); for many targets of
    one task use 'vitruvian posture-batch', where each library solve takes milliseconds.

    Task file example (YAML):

      human: {sex: male, percentile: 50}
      free: [spine, right_arm]
      targets:
        - {point: right_index_tip, position: [0.55, -0.20, 1.10]}
      measures: {discomfort: 1.0}

    Example: vitruvian posture examples/tasks/standing_overhead_reach.yaml -o out/r.json
    --png out/r.png --sex female --percentile 5

    Example: vitruvian posture reach.yaml -o out/r.json --start-library out/reach.npz
    """
    import contextlib

    from rich.console import Console
    from rich.table import Table

    from vitruvian.cli.options import body_summary, load_task_for_body
    from vitruvian.errors import InputError
    from vitruvian.io.atomic import atomic_path, check_outputs
    from vitruvian.io.model_file import write_json
    from vitruvian.posture import SolverOptions

    solver = _checked_solver(solver, start_library)
    if view not in ("iso", "front", "side", "top"):
        raise InputError(f"--view {view!r} is not known; expected iso, front, side or top.")
    loaded, inputs = load_task_for_body(task, sex=sex, percentile=percentile, stature=stature,
                                        mass=mass, model_file=model_file)
    check_outputs({"-o": output, "--png": png},
                  inputs=inputs + ((start_library,) if start_library else ()))
    library = None if start_library is None else load_start_library(start_library,
                                                                     loaded.problem)
    options = SolverOptions(solver=solver, start_library=library)  # type: ignore[arg-type]
    result = loaded.problem.solve(options=options, allow_failure=True)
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
    typer.echo(f"solved by {result.solver}: {result.message}")
    typer.echo(f"wrote {output}" + (f" and {png}" if png else ""))
    if not result.status.ok:
        raise NotConverged(f"{result.message}; the closest posture was written to {output}",
                           result)


#: Most rows a targets file of ``vitruvian posture-batch`` may hold.
MAX_BATCH_ROWS = 100_000


def posture_batch_command(
    task: Annotated[Path, typer.Argument(help="Task file (YAML or JSON), as for 'vitruvian "
                                              "posture'.")],
    targets: Annotated[Path, typer.Option(
        "--targets", show_default=False,
        help="Targets CSV (m, world frame), one posture per row, with a header: x,y,z for a "
             "task with one target, else KEY_x,KEY_y,KEY_z for each target key to move (the "
             "others keep the task's position).")],
    output: Annotated[Path, typer.Option(
        "-o", "--output", help="Results CSV to write, one row per target row.")] = Path(
        "postures.csv"),
    solver: Annotated[str, typer.Option(
        help="auto, compiled, sqp or ipopt, as for 'vitruvian posture'.")] = "auto",
    start_library: Annotated[Path | None, typer.Option(
        "--start-library", show_default=False,
        help="Start library (.npz) from 'vitruvian start-library TASK -o LIB'; implies "
             "--solver compiled.")] = None,
    sex: TaskSex = None,
    percentile: TaskPercentile = None,
    stature: TaskStature = None,
    mass: TaskMass = None,
    model_file: TaskModelFile = None,
) -> None:
    """Predict one posture of TASK per row of a targets CSV, in one process.

    The way to run many postures of one task from a script: the process start, about 1.5 s,
    is paid once, and with --start-library each posture takes milliseconds.

    Every row is a cold solve, independent of the others: its posture is the one 'vitruvian
    posture' finds for that target with the same options. The results CSV has the columns
    row, the target columns as given (m), status, solver, objective, max_violation,
    error_KEY (m, remaining distance of each target), iterations, solve_ms, then the free
    DOFs' values (rad; m for a translation), as in posture files. A progress bar runs on
    stderr. Exit 0 when every row converged; 1 when some did not (the file is still written,
    with their closest postures); 2 for a bad task or targets file.

    Targets file example (CSV, metres):

      x,y,z
      0.45,-0.30,1.35
      0.30,-0.45,1.05

    Example: vitruvian posture-batch reach.yaml --targets targets.csv -o out/postures.csv
    --start-library out/reach.npz
    """
    import csv
    import io
    import statistics

    from vitruvian.cli.libraries import progress_bar
    from vitruvian.cli.options import load_task_for_body
    from vitruvian.io.atomic import check_outputs, write_text_atomic
    from vitruvian.posture import SolverOptions

    solver = _checked_solver(solver, start_library)
    loaded, inputs = load_task_for_body(task, sex=sex, percentile=percentile, stature=stature,
                                        mass=mass, model_file=model_file)
    keys = list(loaded.targets)
    rows = read_targets(targets, keys)
    check_outputs({"-o": output},
                  inputs=inputs + ((start_library,) if start_library else ()) + (targets,))
    problem = loaded.problem
    library = None if start_library is None else load_start_library(start_library, problem)
    options = SolverOptions(solver=solver, start_library=library)  # type: ignore[arg-type]
    model = loaded.model
    free = [model.dofs[int(i)].name for i in problem.free_indices]
    columns = list(rows[0][0])
    buffer = io.StringIO()
    writer = csv.writer(buffer, lineterminator="\n")
    writer.writerow(["row", *columns, "status", "solver", "objective", "max_violation",
                     *(f"error_{key}" for key in keys), "iterations", "solve_ms", *free])
    failed: list[int] = []
    last_failure = None
    solvers: dict[str, int] = {}
    times: list[float] = []
    with progress_bar(f"postures, {len(rows)} targets") as bar:
        for number, (given, goal) in enumerate(rows, 1):
            problem.reset()                       # every row a cold solve, as on its own
            result = problem.solve(targets=goal, options=options, allow_failure=True)
            if not result.status.ok:
                failed.append(number)
                last_failure = result
            solvers[result.solver] = solvers.get(result.solver, 0) + 1
            times.append(result.wall_time)
            writer.writerow([number, *(given[c] for c in columns), result.status.value,
                             result.solver, repr(float(result.objective)),
                             repr(float(result.max_violation)),
                             *(repr(float(result.target_errors.get(key, 0.0))) for key in keys),
                             result.iterations, f"{result.wall_time * 1000:.3f}",
                             *(repr(float(result.joints[name])) for name in free)])
            bar(number, len(rows))
    write_text_atomic(output, buffer.getvalue())
    used = ", ".join(f"{name} {count}" for name, count in sorted(solvers.items()))
    typer.echo(f"postures: {len(rows) - len(failed)} of {len(rows)} converged ({used}); "
               f"median solve {statistics.median(times) * 1000:.2f} ms, total "
               f"{sum(times):.2f} s")
    typer.echo(f"wrote {output}")
    if failed:
        shown = ", ".join(map(str, failed[:10])) + (", …" if len(failed) > 10 else "")
        which = "row" if len(failed) == 1 else "rows"
        raise NotConverged(f"{len(failed)} of {len(rows)} postures did not converge ({which} "
                           f"{shown}); their closest postures were written to {output}",
                           last_failure)


def read_targets(path: Path, keys: list[str]
                 ) -> list[tuple[dict[str, float], dict[str, tuple[float, float, float]]]]:
    """The rows of a targets CSV: ``(values by column, targets by key)`` [m].

    Args:
        path: The CSV file (header ``x,y,z`` for a one-target task, else ``KEY_x,KEY_y,KEY_z``
            per target key to move).
        keys: The task's target keys, in task order.

    Raises:
        InputError: naming the file, and the row and column where it is wrong.
    """
    import csv
    import io
    import math

    from vitruvian.errors import InputError
    from vitruvian.io.atomic import read_text_file

    where = f"targets file {str(path)!r}"
    text = read_text_file(path, what="targets file")
    reader = csv.reader(io.StringIO(text, newline=""))
    header = [cell.strip() for cell in next(reader, [])]
    if not keys:
        raise InputError(f"{where}: the task has no targets to move.")
    names = {f"{key}_{axis}": (key, k) for key in keys for k, axis in enumerate("xyz")}
    if len(keys) == 1:
        names.update({axis: (keys[0], k) for k, axis in enumerate("xyz")})
    allowed = ("x, y, z or " if len(keys) == 1 else "") + ", ".join(
        f"{key}_x/_y/_z" for key in keys)
    if not header or header == [""]:
        raise InputError(f"{where} is empty; expected a header row ({allowed}) and one row of "
                         "targets (m) per posture.")
    for name in header:
        if name not in names:
            raise InputError(f"{where}: column {name!r} is not known; expected {allowed}.")
    if len(set(header)) != len(header) or len({names[n] for n in header}) != len(header):
        raise InputError(f"{where}: a coordinate appears twice in the header {header}.")
    # the column of each coordinate of each moved target: {key: [x column, y, z]}
    moved: dict[str, list[str]] = {}
    for key in keys:
        given = {names[n][1]: n for n in header if names[n][0] == key}
        if not given:
            continue
        if sorted(given) != [0, 1, 2]:
            raise InputError(f"{where}: target {key!r} needs all three columns x, y and z; "
                             f"the header has {', '.join(given.values())}.")
        moved[key] = [given[0], given[1], given[2]]
    rows: list[tuple[dict[str, float], dict[str, tuple[float, float, float]]]] = []
    for line, cells in enumerate(reader, 2):
        if not cells or all(not c.strip() for c in cells):
            continue
        if len(cells) != len(header):
            raise InputError(f"{where}: line {line} has {len(cells)} values; the header "
                             f"has {len(header)}.")
        values: dict[str, float] = {}
        for name, cell in zip(header, cells, strict=True):
            try:
                value = float(cell)
            except ValueError:
                value = math.nan
            if not math.isfinite(value) or abs(value) > 100.0:
                raise InputError(f"{where}: line {line}, column {name!r}: {cell.strip()!r} "
                                 "is not a coordinate in metres (a finite number, |x| ≤ 100).")
            values[name] = value
        rows.append((values, {key: (values[x], values[y], values[z])
                              for key, (x, y, z) in moved.items()}))
        if len(rows) > MAX_BATCH_ROWS:
            raise InputError(f"{where} has more than {MAX_BATCH_ROWS} rows; split it.")
    if not rows:
        raise InputError(f"{where} has a header but no targets; add one row (m) per posture.")
    return rows


def _checked_solver(solver: str, start_library: Path | None) -> str:
    """The solver to use: ``--solver`` checked, and "compiled" with a start library."""
    from vitruvian.errors import InputError

    if solver not in ("auto", "compiled", "sqp", "ipopt"):
        raise InputError(f"--solver {solver!r} is not known; expected auto, compiled, sqp or "
                         "ipopt.")
    if start_library is not None:
        if solver not in ("auto", "compiled"):
            raise InputError(f"--start-library runs the compiled SQP; it cannot be combined "
                             f"with --solver {solver} (use --solver compiled or leave it out).")
        return "compiled"
    if solver == "compiled":
        typer.echo("note: --solver compiled without --start-library: the cold solve is "
                   "IPOPT's (build a library with 'vitruvian start-library TASK -o LIB').",
                   err=True)
    return solver


def load_start_library(path: Path, problem: PostureProblem) -> StartLibrary:
    """The start library in ``path``, checked against ``problem``'s layout.

    Raises:
        InputError: the file is missing or not a start library (naming the file), or it was
            built for another layout (naming the file and the first field that differs).
    """
    import zipfile

    from vitruvian.errors import InputError, ProblemError
    from vitruvian.solvers import StartLibrary

    build = "build one with 'vitruvian start-library TASK -o LIB'"
    if not path.is_file():
        raise InputError(f"--start-library {str(path)!r} is not a file; {build}.")
    if not zipfile.is_zipfile(path):
        raise InputError(f"--start-library {str(path)!r} is not a start library (not an .npz "
                         f"archive); {build}.")
    library = StartLibrary.load(path)
    try:
        library.check(problem.session().start_layout())
    except ProblemError as err:
        # the library's own message, told for the command line: the fix is a CLI command
        text = str(err).removeprefix("start library does not match this problem: ")
        text = text.split("; build one for it with", 1)[0].rstrip(".")
        raise InputError(f"--start-library {str(path)!r} was built for another task layout: "
                         f"{text}; build one for this task with 'vitruvian start-library "
                         f"TASK -o LIB'.") from err
    return library


def register(app: typer.Typer) -> None:
    app.command("posture")(posture_command)
    app.command("posture-batch")(posture_batch_command)
