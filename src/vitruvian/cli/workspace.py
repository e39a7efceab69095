"""``vitruvian reach``, ``vitruvian zones`` and ``vitruvian population``: workspace analysis."""

from __future__ import annotations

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


def reach_command(
    chain: Annotated[str, typer.Option("--chain", help="DOF groups, e.g. spine,right_arm "
                                                       "(21 DOFs) or left_arm.")] = "spine,right_arm",
    posture: Annotated[str, typer.Option("--posture", help="standing or seated.")] = "standing",
    output: Annotated[Path, typer.Option("-o", "--output", help="Mesh file: .glb, .stl or "
                                                                ".obj.")] = Path("reach.glb"),
    resolution: Annotated[float, typer.Option("--resolution", help="Voxel size [m].")] = 0.025,
    samples: Annotated[int, typer.Option("--samples", help="Joint-space samples.")] = 100_000,
    points: Annotated[Path | None, typer.Option("--points", help="Also write the boundary "
                                                   "point cloud (CSV, m).")] = None,
    volume: Annotated[Path | None, typer.Option("--volume", help="Also write the occupancy "
                                                   "volume (.nrrd or .vti).")] = None,
    scheduler: Scheduler = "sync", workers: Workers = None,
    sex: Sex = "male", percentile: Percentile = None, stature: Stature = None,
    mass: Mass = None, model_file: ModelFile = None,
) -> None:
    """Reach envelope of a chain: boundary mesh, boundary points and occupancy volume."""
    import numpy as np

    from vitruvian.io.volume import write_nrrd, write_vti
    from vitruvian.workspace import chain_from_spec, reach_envelope

    model = build_model(sex, percentile, stature, mass, model_file)
    c = chain_from_spec(model, chain, posture=posture)
    env = reach_envelope(c, resolution=resolution, samples=samples,
                         scheduler=None if scheduler == "sync" else scheduler, workers=workers,
                         progress=scheduler != "sync")
    env.export(output)
    if points is not None:
        np.savetxt(points, env.boundary_points, delimiter=",", header="x_m,y_m,z_m",
                   comments="", fmt="%.6f")
    if volume is not None:
        occ = env.occupancy.astype(np.uint8)
        if volume.suffix == ".vti":
            write_vti(volume, {"reachable": occ}, spacing=env.grid.spacing,
                      origin=env.grid.origin)
        else:
            write_nrrd(volume, occ, spacing=env.grid.spacing, origin=env.grid.origin)
    typer.echo(f"{env.label} {env.chain}: volume {env.volume:.3f} m³, max reach "
               f"{env.max_reach():.3f} m from the shoulder -> {output}")


def zones_command(
    task: Annotated[Path, typer.Argument(help="Task file (YAML/JSON): its first reach target "
                                              "is swept over the grid.")],
    output: Annotated[Path, typer.Option("-o", "--output", help="Output directory.")] = Path(
        "zones"),
    resolution: Annotated[float | None, typer.Option("--resolution",
                                                        help="Grid spacing [m].")] = None,
    shape: Annotated[int | None, typer.Option("--shape", help="Nodes per axis (instead of "
                                                                 "--resolution).")] = None,
    normalise: Annotated[str, typer.Option("--normalise", help="max (seed: f/f_max) or range."
                                           )] = "max",
    scheduler: Scheduler = "local", workers: Workers = None, resume: Resume = False,
    progress: Annotated[bool, typer.Option("--progress/--no-progress")] = True,
    model_file: ModelFile = None,
) -> None:
    """Zone differentiation: discomfort, effort and joint displacement over a grid.

    The body is the task file's ``human``, or --model FILE (a model written by
    'vitruvian model --json -o FILE', possibly edited), which replaces it."""
    from vitruvian.errors import InputError
    from vitruvian.posture.taskfile import load_task
    from vitruvian.workspace import recipe_from_task, zones

    if resolution is None and shape is None:
        resolution = 0.05
    if resolution is not None and shape is not None:
        raise InputError("give --resolution or --shape, not both.")
    model = build_model(model_file=model_file) if model_file is not None else None
    rec = recipe_from_task(load_task(task), model=model)
    zv = zones(rec, output, resolution=resolution, shape=shape, normalise=normalise,
               scheduler=scheduler, workers=workers, resume=resume, progress=progress)
    typer.echo(f"{int(zv.reachable.sum())} of {zv.grid.size} grid points reached "
               f"(grid {'x'.join(map(str, zv.grid.shape))}, h = {zv.grid.spacing:.3f} m) -> "
               f"{output}")


def population_command(
    output: Annotated[Path, typer.Option("-o", "--output", help="Output directory.")] = Path(
        "population"),
    bodies: Annotated[Path | None, typer.Option("--bodies", help="CSV of bodies (sex, "
                      "percentile or stature, body_mass); default 5th–95th female and male."
                                                   )] = None,
    chain: Annotated[str, typer.Option("--chain")] = "spine,right_arm",
    posture: Annotated[str, typer.Option("--posture")] = "standing",
    resolution: Annotated[float | None, typer.Option("--resolution")] = None,
    shape: Annotated[int | None, typer.Option("--shape")] = None,
    threshold: Annotated[float, typer.Option("--threshold", help="Comfort threshold: share of "
                                             "the population's largest discomfort.")] = 0.25,
    scheduler: Scheduler = "local", workers: Workers = None, resume: Resume = False,
    progress: Annotated[bool, typer.Option("--progress/--no-progress")] = True,
) -> None:
    """Population accommodation: share reaching each voxel, and reaching it comfortably."""
    from vitruvian.workspace import accommodation, read_bodies
    from vitruvian.workspace.population import DEFAULT_BODIES

    if resolution is None and shape is None:
        resolution = 0.1
    people = read_bodies(bodies) if bodies is not None else list(DEFAULT_BODIES)
    acc = accommodation(people, output, chain=chain, posture=posture, resolution=resolution,
                        shape=shape, threshold=threshold, scheduler=scheduler,
                        workers=workers, resume=resume, progress=progress)
    typer.echo(f"{len(people)} bodies: {int((acc.reach > 0).sum())} voxels reached by someone, "
               f"{int((acc.reach == 1).sum())} by all -> {output}")


def register(app: typer.Typer) -> None:
    app.command("reach")(reach_command)
    app.command("zones")(zones_command)
    app.command("population")(population_command)
