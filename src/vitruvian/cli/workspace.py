"""``vitruvian reach``, ``vitruvian zones`` and ``vitruvian population``: workspace analysis."""

from __future__ import annotations

import contextlib
import shlex
import sys
from collections.abc import Iterator
from pathlib import Path
from typing import Annotated

import typer

from vitruvian.cli.options import Mass, ModelFile, Percentile, Sex, Stature, build_model

Scheduler = Annotated[str, typer.Option(
    "--scheduler", help="local (Dask processes on this machine), threads, sync (no Dask) or "
                        "a Dask scheduler address such as tcp://host:8786.")]
Workers = Annotated[int | None, typer.Option("--workers", help="Local Dask workers "
                                                                  "(default 2).")]
Resume = Annotated[bool, typer.Option("--resume", help="Continue an interrupted run in the "
                                                        "output directory.")]
Overwrite = Annotated[bool, typer.Option(
    "--overwrite", help="Discard the finished chunks of an earlier run in the output directory "
                        "(without --resume or --overwrite such chunks are an error).")]


@contextlib.contextmanager
def _resume_hint(command: str) -> Iterator[None]:
    """On Ctrl-C: say how to continue (finished chunks are kept), exit 130."""
    try:
        yield
    except KeyboardInterrupt:
        typer.echo(f"\ninterrupted; the finished chunks are kept. Continue with: {command} "
                   "--resume", err=True)
        raise typer.Exit(130) from None


def _check_resolution(option: str, value: float | None, lower: float) -> None:
    from vitruvian.cli.options import check_number

    check_number(option, value, lower, 1.0, "m")


def reach_command(
    chain: Annotated[str, typer.Option(
        "--chain", help="DOF groups, e.g. spine,right_arm (21 DOFs) or left_arm.")
    ] = "spine,right_arm",
    posture: Annotated[str, typer.Option("--posture", help="standing or seated.")] = "standing",
    output: Annotated[Path, typer.Option("-o", "--output", help="Mesh file: .glb, .stl or "
                                                                ".obj.")] = Path("reach.glb"),
    resolution: Annotated[float, typer.Option("--resolution", help="Voxel size [m], "
                                                                   "0.005–1.")] = 0.025,
    samples: Annotated[int, typer.Option("--samples", help="Joint-space samples, "
                                                           "100–10000000.")] = 100_000,
    points: Annotated[Path | None, typer.Option("--points", help="Also write the boundary "
                                                   "point cloud (CSV, m).")] = None,
    volume: Annotated[Path | None, typer.Option("--volume", help="Also write the occupancy "
                                                   "volume (.nrrd or .vti).")] = None,
    environment: Annotated[Path | None, typer.Option(
        "--environment", help="A task, motion or zone file whose obstacles (primitives or CAD "
                              "meshes) clip the envelope: a cell counts only if it lies "
                              "outside every obstacle and the straight line from the shoulder "
                              "to it is clear.")] = None,
    scheduler: Scheduler = "sync", workers: Workers = None,
    sex: Sex = "male", percentile: Percentile = None, stature: Stature = None,
    mass: Mass = None, model_file: ModelFile = None,
) -> None:
    """Reach envelope of a chain: boundary mesh (faces wound outward), boundary points and
    occupancy volume; with --environment, clipped by the obstacles of a task file."""
    import numpy as np

    from vitruvian.errors import InputError
    from vitruvian.io.atomic import atomic_path, check_outputs
    from vitruvian.io.volume import write_nrrd, write_vti

    _check_resolution("--resolution", resolution, 0.005)
    if not 100 <= samples <= 10_000_000:
        raise InputError(f"--samples {samples} is outside the allowed range 100–10000000.")
    if output.suffix.lower() not in (".glb", ".stl", ".obj", ".ply"):
        raise InputError(f"-o {str(output)!r}: suffix {output.suffix or '(none)'} is not "
                         "supported; use .glb, .stl, .obj or .ply.")
    if volume is not None and volume.suffix.lower() not in (".nrrd", ".vti"):
        raise InputError(f"--volume {str(volume)!r}: use a .nrrd or .vti file.")
    check_outputs({"-o": output, "--points": points, "--volume": volume},
                  inputs=(model_file, environment))
    from vitruvian.workspace import chain_from_spec, reach_envelope

    obstacles = _environment_obstacles(environment) if environment is not None else []
    model = build_model(sex, percentile, stature, mass, model_file)
    c = chain_from_spec(model, chain, posture=posture)
    env = reach_envelope(c, resolution=resolution, samples=samples,
                         scheduler=None if scheduler == "sync" else scheduler, workers=workers,
                         progress=scheduler != "sync")
    if obstacles:
        from vitruvian.environment.clipping import clip_envelope

        env = clip_envelope(env, obstacles)
        if not env.occupancy.any():
            raise InputError(f"--environment {str(environment)!r}: the obstacles leave no "
                             "reachable cell (is the body placed inside them?).")
    with contextlib.ExitStack() as stack:     # all the files, or none
        if points is not None:
            np.savetxt(stack.enter_context(atomic_path(points)), env.boundary_points,
                       delimiter=",", header="x_m,y_m,z_m", comments="", fmt="%.6f")
        env.export(output)
    if volume is not None:
        occ = env.occupancy.astype(np.uint8)
        if volume.suffix.lower() == ".vti":
            write_vti(volume, {"reachable": occ}, spacing=env.grid.spacing,
                      origin=env.grid.origin)
        else:
            write_nrrd(volume, occ, spacing=env.grid.spacing, origin=env.grid.origin)
    typer.echo(f"{env.label} {env.chain}: volume {env.volume:.3f} m³, max reach "
               f"{env.max_reach():.3f} m from the shoulder -> {output}")


def _environment_obstacles(path: Path) -> list:
    """The obstacles of a task, motion or zone file (its ``obstacles`` list, meshes read
    relative to the file)."""
    from vitruvian.errors import InputError
    from vitruvian.io.taskfile import read_data, read_obstacles
    from vitruvian.posture.taskfile import build_obstacles

    where = f"--environment {str(path)!r}"
    if path.suffix.lower() in (".stl", ".obj", ".ply", ".glb", ".gltf"):
        raise InputError(f"{where} is a mesh; give a task file that places it, e.g. "
                         "'obstacles: [{type: mesh, file: cockpit.stl, units: mm}]'.")
    data = read_data(path, what="environment file")
    if isinstance(data, dict) and data.get("seat") is not None:
        raise InputError(f"{where} seats the manikin ('seat:'); 'reach' computes the envelope "
                         "of the standing or the built-in seated body at the origin, so the "
                         "task's seat placement would not apply. Predict reaches from the seat "
                         "with 'vitruvian posture TASK' or the reach tasks of a "
                         "'vitruvian study'.")
    if not isinstance(data, dict) or not data.get("obstacles"):
        raise InputError(f"{where}: expected a task file with an 'obstacles' list (sphere, "
                         "capsule, box, plane or mesh).")
    specs = read_obstacles(data["obstacles"], where=where)
    return build_obstacles(specs, path.parent, where)


def zones_command(
    task: Annotated[Path, typer.Argument(help="Task file (YAML/JSON): its first reach target "
                                              "is swept over the grid.")],
    output: Annotated[Path, typer.Option("-o", "--output", help="Output directory.")] = Path(
        "zones"),
    resolution: Annotated[float | None, typer.Option(
        "--resolution", help="Grid spacing [m], 0.005–1. Default 0.05 (one posture solve per "
                             "node: the coarse example takes minutes), unless --shape is "
                             "given.", show_default=False)] = None,
    shape: Annotated[int | None, typer.Option("--shape", help="Nodes per axis, 2–126 (instead "
                                                                 "of --resolution).")] = None,
    normalise: Annotated[str, typer.Option(
        "--normalise", help="max (f/f_max, as Abdel-Malek et al. 2006, §7) or range.")] = "max",
    scheduler: Scheduler = "local", workers: Workers = None, resume: Resume = False,
    overwrite: Overwrite = False,
    progress: Annotated[bool, typer.Option("--progress/--no-progress",
                                           help="Show a progress bar on stderr.")] = True,
    model_file: ModelFile = None,
    solver: Annotated[str, typer.Option(
        "--solver", help="auto: the Python SQP from the neighbouring node's posture, IPOPT "
                         "where it fails (the reference results). compiled: the SQP in "
                         "generated C first, about 1.3× faster; it keeps the optimum next to "
                         "the neighbour's posture, so a few per cent of the nodes land on "
                         "another local optimum than with auto.")] = "auto",
) -> None:
    """Zone differentiation: discomfort, effort and joint displacement over a grid.

    The body is the task file's ``human``, or --model FILE (a model written by
    'vitruvian model --json -o FILE', possibly edited), which replaces it. Finished chunks
    are saved as they come: after Ctrl-C, run the same command with --resume."""
    from vitruvian.errors import InputError
    from vitruvian.io.atomic import check_folder_writable
    from vitruvian.posture.taskfile import load_task
    from vitruvian.workspace import recipe_from_task, zones

    if resolution is None and shape is None:
        resolution = 0.05
    if resolution is not None and shape is not None:
        raise InputError("give --resolution or --shape, not both.")
    if resume and overwrite:
        raise InputError("give --resume or --overwrite, not both.")
    if solver not in ("auto", "compiled"):
        raise InputError(f"--solver {solver!r} is not known; expected auto or compiled.")
    _check_resolution("--resolution", resolution, 0.005)
    if shape is not None and not 2 <= shape <= 126:
        raise InputError(f"--shape {shape} is outside the allowed range 2–126 nodes per axis.")
    check_folder_writable(output, inputs=(task, model_file), what="-o")
    model = build_model(model_file=model_file) if model_file is not None else None
    rec = recipe_from_task(load_task(task), model=model)
    with _resume_hint(shlex.join(["vitruvian", *sys.argv[1:]]) if sys.argv[1:2] == ["zones"]
                      else f"vitruvian zones {shlex.quote(str(task))} -o "
                           f"{shlex.quote(str(output))}"):
        zv = zones(rec, output, resolution=resolution, shape=shape, normalise=normalise,
                   scheduler=scheduler, workers=workers, resume=resume, progress=progress,
                   overwrite=overwrite, solver="compiled" if solver == "compiled" else "auto")
    typer.echo(f"{int(zv.reachable.sum())} of {zv.grid.size} grid points reached "
               f"(grid {'x'.join(map(str, zv.grid.shape))}, h = {zv.grid.spacing:.3f} m) -> "
               f"{output}")


def population_command(
    output: Annotated[Path, typer.Option("-o", "--output", help="Output directory.")] = Path(
        "population"),
    bodies: Annotated[Path | None, typer.Option("--bodies", help="CSV of bodies, columns sex "
                      "(male/female), percentile (1–99) or stature [m], optional body_mass "
                      "[kg]; default the 5th, 50th and 95th percentile female and male."
                                                   )] = None,
    chain: Annotated[str, typer.Option("--chain", help="DOF groups of the reaching chain, "
                                                       "e.g. spine,right_arm or left_arm.")
                     ] = "spine,right_arm",
    posture: Annotated[str, typer.Option("--posture", help="standing or seated.")] = "standing",
    resolution: Annotated[float | None, typer.Option(
        "--resolution", help="Grid spacing [m], 0.005–1. Default 0.1, unless --shape is given.",
        show_default=False)] = None,
    shape: Annotated[int | None, typer.Option("--shape", help="Nodes per axis, 2–126 (instead "
                                                                 "of --resolution).")] = None,
    threshold: Annotated[float, typer.Option("--threshold", help="Comfort threshold: share of "
                                             "the population's largest discomfort, in (0, 1]."
                                             )] = 0.25,
    scheduler: Scheduler = "local", workers: Workers = None, resume: Resume = False,
    overwrite: Overwrite = False,
    progress: Annotated[bool, typer.Option("--progress/--no-progress",
                                           help="Show a progress bar on stderr.")] = True,
) -> None:
    """Population accommodation: share reaching each voxel, and reaching it comfortably.

    Writes, per share (reach, comfort), PNG slice stacks, .nrrd and .vti volumes and a CSV
    into OUTPUT; the chunks of every body are saved as they finish (continue an interrupted
    run with --resume)."""
    from vitruvian.errors import InputError
    from vitruvian.io.atomic import check_folder_writable
    from vitruvian.workspace import accommodation, read_bodies
    from vitruvian.workspace.population import DEFAULT_BODIES

    if resolution is None and shape is None:
        resolution = 0.1
    if resolution is not None and shape is not None:
        raise InputError("give --resolution or --shape, not both.")
    if resume and overwrite:
        raise InputError("give --resume or --overwrite, not both.")
    _check_resolution("--resolution", resolution, 0.005)
    if shape is not None and not 2 <= shape <= 126:
        raise InputError(f"--shape {shape} is outside the allowed range 2–126 nodes per axis.")
    if posture not in ("standing", "seated"):
        raise InputError(f"--posture {posture!r} is not known; choose standing or seated.")
    people = read_bodies(bodies) if bodies is not None else list(DEFAULT_BODIES)
    check_folder_writable(output, inputs=(bodies,), what="-o")
    with _resume_hint(f"vitruvian population -o {shlex.quote(str(output))}"):
        acc = accommodation(people, output, chain=chain, posture=posture,
                            resolution=resolution, shape=shape, threshold=threshold,
                            scheduler=scheduler, workers=workers, resume=resume,
                            progress=progress, overwrite=overwrite)
    typer.echo(f"{len(people)} bodies: {int((acc.reach > 0).sum())} voxels reached by someone, "
               f"{int((acc.reach == 1).sum())} by all -> {output}")


def register(app: typer.Typer) -> None:
    app.command("reach")(reach_command)
    app.command("zones")(zones_command)
    app.command("population")(population_command)
