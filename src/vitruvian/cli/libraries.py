"""``vitruvian start-library`` and ``vitruvian motion-library``: build, once, the libraries of
solved postures and motions that make the cold solves of ``vitruvian posture --start-library``
and ``vitruvian motion --library`` fast."""

from __future__ import annotations

import math
import time
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Annotated

import typer

from vitruvian.cli.options import TaskMass, TaskModelFile, TaskPercentile, TaskSex, TaskStature

#: A progress callback: (steps done, steps in all).
Progress = Callable[[int, int], None]


@contextmanager
def progress_bar(description: str) -> Iterator[Progress]:
    """A rich progress bar on stderr, driven by a ``progress(done, total)`` callback. The bar
    appears at the first call (a library loaded from the cache shows none); the total may
    change between calls (a refinement pass follows the samples)."""
    from rich.console import Console
    from rich.progress import (
        BarColumn,
        MofNCompleteColumn,
        TextColumn,
        TimeElapsedColumn,
        TimeRemainingColumn,
    )
    from rich.progress import Progress as Bar

    bar: Bar | None = None
    task = None

    def update(done: int, total: int) -> None:
        nonlocal bar, task
        if bar is None:
            bar = Bar(TextColumn("{task.description}"), BarColumn(), MofNCompleteColumn(),
                      TimeElapsedColumn(), TextColumn("eta"), TimeRemainingColumn(),
                      console=Console(stderr=True))
            bar.start()
            task = bar.add_task(description, total=total)
        assert task is not None
        bar.update(task, completed=done, total=total)

    try:
        yield update
    finally:
        if bar is not None:
            bar.stop()


def start_library_command(
    task: Annotated[Path, typer.Argument(help="Posture task file (YAML or JSON), as for "
                                              "'vitruvian posture'; every target a reach "
                                              "target.")],
    output: Annotated[Path, typer.Option("-o", "--output",
                                         help="Start library to write (.npz).")],
    samples: Annotated[int, typer.Option(
        min=1, max=1_000_000,
        help="Random postures to solve; the library keeps the converged ones. 1000 cover "
             "the 21-DOF spine and arm chain (1–2 min to build); a shorter chain needs "
             "fewer.")] = 1000,
    seed: Annotated[int, typer.Option(
        min=0, help="Random seed of the sampled postures: equal seeds give equal libraries, "
                    "bit for bit.")] = 0,
    workers: Annotated[int, typer.Option(
        min=1, max=256,
        help="Processes that solve the samples; the library is the same, bit for bit, for "
             "any number (2 on a 2-core machine: about 1.6× faster).")] = 1,
    cache: Annotated[bool, typer.Option(
        "--cache/--no-cache",
        help="Reuse (and keep) a library built before with the same task and settings, in "
             "$VITRUVIAN_START_LIBRARY_DIR (default ~/.cache/vitruvian/starts).")] = True,
    sex: TaskSex = None,
    percentile: TaskPercentile = None,
    stature: TaskStature = None,
    mass: TaskMass = None,
    model_file: TaskModelFile = None,
) -> None:
    """Build the start library of a posture TASK: solved postures at sampled reach targets,
    for fast cold solves with 'vitruvian posture TASK --start-library LIB'.

    Postures sampled uniformly within the free DOFs' limits (seeded) give reachable targets
    (m, world frame) by forward kinematics; the task is solved at each (the compiled SQP, then
    IPOPT from the task's initial posture, the lower optimum kept), and a refinement pass
    re-solves every entry from its neighbours. A progress bar runs on stderr. The file is
    written atomically. The library fits any task of the same layout (model, free DOFs,
    constraint rows, target points): other weights, target positions or another body (the
    body options --sex, --percentile, --stature, --mass, --model work as for 'vitruvian
    posture') still give valid starts; 'vitruvian posture' refuses a library of another
    layout. Exit 0 when written; 2 for a bad task file or a task whose targets are not reach
    targets.

    Example: vitruvian start-library reach.yaml -o out/reach.npz --samples 200 --seed 0
    --workers 2

    Then: vitruvian posture reach.yaml -o out/r.json --start-library out/reach.npz
    """
    from vitruvian.cli.options import load_task_for_body
    from vitruvian.io.atomic import check_outputs
    from vitruvian.solvers import StartLibrary

    loaded, inputs = load_task_for_body(task, sex=sex, percentile=percentile, stature=stature,
                                        mass=mass, model_file=model_file)
    check_outputs({"-o": output}, inputs=inputs)
    problem = loaded.problem
    calls = 0
    started = time.perf_counter()
    with progress_bar(f"start library, {samples} samples") as bar:
        def progress(done: int, total: int) -> None:
            nonlocal calls
            calls += 1
            bar(done, total)

        library = StartLibrary.for_problem(problem, samples=samples, seed=seed,
                                           progress=progress, cache=cache, workers=workers)
    elapsed = time.perf_counter() - started
    library.save(output)
    how = f"built in {elapsed:.1f} s" if calls else "loaded from the cache"
    typer.echo(f"start library: {len(library)} solved postures of {samples} samples (seed "
               f"{seed}), {library.x.shape[1]} free DOFs, {how}")
    typer.echo(f"wrote {output}")


def motion_library_command(
    task: Annotated[Path, typer.Argument(help="Motion task file (YAML or JSON), as for "
                                              "'vitruvian motion'.")],
    output: Annotated[Path, typer.Option("-o", "--output",
                                         help="Motion library to write (JSON).")],
    half_width: Annotated[float, typer.Option(
        min=0.0, max=0.5,
        help="Half the edge of the cube of targets (m), 0–0.5.")] = 0.05,
    points: Annotated[int, typer.Option(
        min=1, max=7, help="Targets per axis of the cube, 1–7 (points³ motions).")] = 3,
    centre: Annotated[tuple[float, float, float] | None, typer.Option(
        "--centre", show_default=False,
        help="Centre X Y Z of the cube (m), world frame; default the task's target.")] = None,
    key: Annotated[str | None, typer.Option(
        "--key", show_default=False,
        help="Which target the cube moves (its task key, e.g. right_index_tip); default "
             "the task's first target. Other targets stay at the task's positions.")] = None,
    refine: Annotated[int, typer.Option(
        min=0, max=5, help="Passes re-solving every entry from its neighbours' motions, "
                           "0–5 (each costs about 6 solves per entry).")] = 1,
    time_steps: Annotated[int | None, typer.Option(
        help="Override the task's time_steps (2–2000); 'vitruvian motion --library' then "
             "needs the same --time-steps.")] = None,
    sex: TaskSex = None,
    percentile: TaskPercentile = None,
    stature: TaskStature = None,
    mass: TaskMass = None,
    model_file: TaskModelFile = None,
) -> None:
    """Build the motion library of a motion TASK: motions solved for a cube of targets
    around the task's target, for fast starts with 'vitruvian motion TASK --library LIB'.

    Each of the points³ targets, spaced evenly over centre ± half-width (m) on each axis, is
    solved from the IK track of its path; then every entry is re-solved from the motions of
    its 6 nearest entries and the lowest objective kept (--refine passes), so that a good
    local optimum found at one target spreads to its neighbours (Hauser 2017). The file is
    written atomically. The library serves tasks of the same layout: free DOFs, time steps,
    control points, measures and initial posture ('vitruvian motion --library' refuses
    another); other targets or another body are accepted, though its starts are best near
    its cube and for its own body (the body options --sex, --percentile, --stature, --mass,
    --model work as for 'vitruvian motion'). A spinner runs on stderr. Exit 0 when written;
    2 for a bad task file or option, or when no motion of the cube converged.

    Example: vitruvian motion-library reach.yaml -o out/reach_motions.json --half-width 0.08
    --points 3

    Then: vitruvian motion reach.yaml -o out/m.json --library out/reach_motions.json
    """
    from rich.console import Console

    from vitruvian.cli.options import load_task_for_body
    from vitruvian.errors import InputError
    from vitruvian.io.atomic import check_outputs
    from vitruvian.motion import MotionLibrary

    loaded, inputs = load_task_for_body(task, motion=True, time_steps=time_steps, sex=sex,
                                        percentile=percentile, stature=stature, mass=mass,
                                        model_file=model_file)
    targets = loaded.spec.target_positions
    if not targets:
        raise InputError(f"task file {str(task)!r} has no targets; a motion library is a "
                         "cube of targets around one of them.")
    if key is None:
        key = next(iter(targets))
    elif key not in targets:
        raise InputError(f"--key {key!r} is not a target of the task; expected one of "
                         f"{', '.join(targets)}.")
    if centre is not None and not all(math.isfinite(c) for c in centre):
        raise InputError(f"--centre {centre} must be three finite numbers (m).")
    middle = tuple(float(c) for c in (centre if centre is not None else targets[key]))
    check_outputs({"-o": output}, inputs=inputs)
    count = points ** 3
    solves = count * (1 + 6 * refine)
    with Console(stderr=True).status(f"motion library: solving {count} motions "
                                     f"(up to {solves} solves with refinement)…"):
        library = MotionLibrary.grid(loaded.problem, key, centre=middle,
                                     half_width=half_width, points=points, refine=refine)
    library.save(output)
    where = ", ".join(f"{c:.3f}" for c in middle)
    solved = f"{len(library)} solved motion" + ("" if len(library) == 1 else "s")
    typer.echo(f"motion library: {solved} of {count} targets "
               f"({points}×{points}×{points} for {key} over ({where}) ± {half_width:g} m), "
               f"built in {library.build_time:.1f} s")
    typer.echo(f"wrote {output}")


def register(app: typer.Typer) -> None:
    app.command("start-library")(start_library_command)
    app.command("motion-library")(motion_library_command)
