"""``vitruvian muscles ...``: muscle forces, OpenSim moment arms, static optimisation."""

from __future__ import annotations

import json
import math
from pathlib import Path
from typing import Annotated

import numpy as np
import typer

from vitruvian.cli.options import Mass, ModelFile, Percentile, Sex, Stature, build_model
from vitruvian.errors import InputError, NotConverged

muscles_app = typer.Typer(help="Muscle paths, moment arms and muscle forces "
                               "(Abdel-Malek et al. 2006, §9).", no_args_is_help=True)


def _read_json(path: Path, what: str) -> object:
    from vitruvian.io.atomic import read_text_file
    from vitruvian.io.taskfile import parse_text

    return parse_text(read_text_file(path, what=what), source=f"{what} {str(path)!r}",
                      json_format=True)


@muscles_app.command("forces")
def forces_command(
    task: Annotated[Path, typer.Argument(help='Posture {"joints": {...}} or motion {"time": '
                                              '[...], "frames": [{"joints": {...}}, ...]} JSON.')],
    output: Annotated[Path, typer.Option("-o", "--output", help="Activations CSV.")] =
    Path("activations.csv"),
    load_kg: Annotated[float, typer.Option("--load-kg", help="Load held in the hand [kg].")] = 0.0,
    side: Annotated[str, typer.Option("--side", help="Arm: right or left.")] = "right",
    reserves: Annotated[float | None, typer.Option(
        "--reserves", help="Reserve actuators of this optimal torque [N·m] on every DOF.")] = None,
    plot: Annotated[Path | None, typer.Option("--plot", help="Save a PNG of activations.")]
    = None,
    render: Annotated[Path | None, typer.Option(
        "--render", help="Save a picture (PNG) of the last frame: skeleton and muscle lines "
                         "coloured by activation.")] = None,
    view: Annotated[str, typer.Option("--view", help="Camera for --render: front, side, top, "
                                                     "iso.")] = "iso",
    sex: Sex = "male", percentile: Percentile = None, stature: Stature = None, mass: Mass = None,
    model_file: ModelFile = None,
) -> None:
    """Muscle activations of the upper-extremity model for a posture or motion (static
    optimisation, Abdel-Malek et al. 2006, Eq. 25) under gravity and a hand load (quasi-static
    torques).

    The CSV has a row per frame: frame, time [s], one activation per action line, then the
    reserve torque of every DOF that needed one. Exit code 1 (CSV still written) when a
    torque could not be met; the report on stderr names every DOF and frame.

    Example: vitruvian muscles forces examples/muscles/lift_posture.json --load-kg 5 -o a.csv
    """
    import contextlib

    from vitruvian.cli.options import check_number
    from vitruvian.io.atomic import atomic_path, check_outputs, write_text_atomic
    from vitruvian.io.posture_file import posture_from_dict
    from vitruvian.muscles import (
        MuscleGeometry,
        muscle_activations,
        static_torques,
        upper_extremity,
    )

    check_number("--load-kg", load_kg, 0.0, 1000.0, "kg")
    check_number("--reserves", reserves, 1e-6, 1e5, "N·m")
    if side not in ("right", "left"):
        raise InputError(f"--side {side!r} is not known; choose right or left.")
    check_outputs({"-o": output, "--plot": plot, "--render": render},
                  inputs=(task, model_file))
    model = build_model(sex, percentile, stature, mass, model_file)
    data = _read_json(task, "task file")
    if isinstance(data, dict) and "frames" in data:
        frames = data["frames"]
        if not isinstance(frames, list) or not frames:
            raise InputError(f"motion {str(task)!r}: 'frames' must be a non-empty list.")
        states = [posture_from_dict(model, f, where=f"{task} frame {i}")
                  for i, f in enumerate(frames)]
        times = data.get("time", list(range(len(frames))))
        if len(times) != len(frames):
            raise InputError(f"motion {str(task)!r}: {len(times)} times for {len(frames)} "
                             f"frames.")
    else:
        states = [posture_from_dict(model, data, where=str(task))]
        times = [0.0]
    if view not in ("front", "side", "top", "iso"):
        raise InputError(f"--view {view!r} is not known; choose front, side, top or iso.")
    q = np.array([s.q for s in states])
    msk = upper_extremity(model, side=side)
    tau = static_torques(model, q, load_mass=load_kg, hands=(f"{side}_palm",))
    geometry = MuscleGeometry(msk, coordinates=model.group(f"{side}_arm"))
    result = muscle_activations(msk, q, tau, dofs=model.group(f"{side}_arm"), reserves=reserves,
                                geometry=geometry, allow_failure=True)
    short_dofs = sorted({s.dof for s in result.shortfalls}, key=result.dofs.index)
    header = ["frame", "time"] + list(result.muscles) + [f"reserve_{d}" for d in short_dofs]
    lines = [",".join(header)]
    for f in range(q.shape[0]):
        row = [str(f), f"{float(times[f]):.6g}"] + [f"{a:.6f}" for a in result.activations[f]]
        row += [f"{result.reserve_torques[f, result.dofs.index(d)]:.6f}" for d in short_dofs]
        lines.append(",".join(row))
    with contextlib.ExitStack() as stack:     # all the files, or none
        if plot is not None:
            from vitruvian.muscles.plot import plot_activations

            plot_activations(result, stack.enter_context(atomic_path(plot)),
                             times=np.asarray(times, dtype=float))
        if render is not None:
            from vitruvian.muscles.render import render_muscles

            render_muscles(geometry, q[-1], result.activations[-1],
                           stack.enter_context(atomic_path(render)), view=view)
        write_text_atomic(output, "\n".join(lines) + "\n")
    typer.echo(f"wrote {output} ({q.shape[0]} frames, {len(result.muscles)} lines); "
               f"{result.message}")
    for written in (plot, render):
        if written is not None:
            typer.echo(f"wrote {written}")
    if result.shortfalls:
        typer.echo(result.report(), err=True)
    if result.status.value in ("infeasible", "failed"):
        raise NotConverged(result.message, result=result)


@muscles_app.command("moment-arms")
def moment_arms_command(
    model_path: Annotated[Path, typer.Argument(help="OpenSim 4.x .osim model.")],
    coordinate: Annotated[str, typer.Option("--coordinate", help="Coordinate to sweep.")],
    range_deg: Annotated[tuple[float, float] | None, typer.Option(
        "--range-deg", help="Sweep from A to B [deg] (default: the coordinate's range).")] = None,
    steps: Annotated[int, typer.Option("--steps", help="Number of angles.")] = 11,
    set_values: Annotated[list[str] | None, typer.Option(
        "--set", help="OTHER=VALUE_DEG: hold another coordinate at a value (repeatable).")]
    = None,
    as_json: Annotated[bool, typer.Option("--json", help="Print JSON.")] = False,
) -> None:
    """Muscle lengths and moment arms (−∂L/∂q) of an OpenSim model over one coordinate.

    Other coordinates stay at their defaults unless set with --set NAME=DEG.

    Output (--json): {"coordinate": NAME, "angles": [rad], "length": {muscle: [m]},
    "moment_arm": {muscle: [m]}}.

    Example: vitruvian muscles moment-arms arm26.osim --coordinate r_elbow_flex --json
    """
    from vitruvian.muscles import MuscleGeometry, read_osim

    if not 1 <= steps <= 10_000:
        raise InputError(f"--steps {steps} is outside the allowed range 1–10000.")
    for bound in range_deg or ():
        if not (math.isfinite(bound) and abs(bound) <= 3600):
            raise InputError(f"--range-deg {bound!r} must be a finite angle within ±3600°.")
    msk = read_osim(model_path)
    sk = msk.skeleton
    values = {}
    for item in set_values or []:
        name, sep, value = item.partition("=")
        if not sep:
            raise InputError(f"--set {item!r}: expected NAME=VALUE_DEG.")
        try:
            values[name.strip()] = math.radians(float(value))
        except ValueError as err:
            raise InputError(f"--set {item!r}: {value!r} is not a number of degrees.") from err
        if not math.isfinite(values[name.strip()]):
            raise InputError(f"--set {item!r}: {value!r} must be a finite number of degrees.")
    q0 = sk.q_from(values)
    i = list(sk.coordinate_names).index(coordinate) if coordinate in sk.coordinate_names \
        else None
    if i is None:
        from vitruvian.errors import UnknownNameError

        raise UnknownNameError("coordinate", coordinate, sk.coordinate_names)
    lo, hi = (math.radians(range_deg[0]), math.radians(range_deg[1])) if range_deg \
        else (sk.lower[i], sk.upper[i])
    angles = np.linspace(lo, hi, steps)
    Q = np.tile(q0, (steps, 1))
    Q[:, i] = angles
    geometry = MuscleGeometry(msk, coordinates=[coordinate])
    L, R = geometry.evaluate(Q)
    out = {"coordinate": coordinate, "angles": angles.tolist(),
           "length": {m: L[:, k].tolist() for k, m in enumerate(msk.muscle_names)},
           "moment_arm": {m: R[:, 0, k].tolist() for k, m in enumerate(msk.muscle_names)}}
    if as_json:
        typer.echo(json.dumps(out))
        return
    typer.echo(f"{coordinate}: {steps} angles from {math.degrees(lo):.1f}° to "
               f"{math.degrees(hi):.1f}°")
    for k, m in enumerate(msk.muscle_names):
        typer.echo(f"  {m:24s} length {L[:, k].min():.4f}–{L[:, k].max():.4f} m, moment arm "
                   f"{R[:, 0, k].min() * 1000:.1f}–{R[:, 0, k].max() * 1000:.1f} mm")


@muscles_app.command("static-opt")
def static_opt_command(
    problem: Annotated[Path, typer.Argument(help='{"muscles": [...], "torques": {dof: N·m}, '
                                                 '"coefficients": {dof: [N·m per muscle]}}')],
    as_json: Annotated[bool, typer.Option("--json", help="Print JSON.")] = False,
    reserves: Annotated[float | None, typer.Option(
        "--reserves", help="Reserve actuators of this optimal torque [N·m].")] = None,
) -> None:
    """Solve one static-optimisation problem given directly (Abdel-Malek et al. 2006, §9.1.2):
    minimise Σ a²
    subject to Σ c_ji a_i = τ_j and 0 ≤ a ≤ 1, with c = r·x·F_max [N·m] per muscle.

    Output (--json): {"status": ..., "activations": {muscle: a}, "objective": J, "report": ...}.
    Exit code 1 when the torques cannot be met.

    Example: vitruvian muscles static-opt examples/muscles/seed_elbow_problem.json --json
    """
    from vitruvian.cli.options import check_number
    from vitruvian.muscles import solve_static

    check_number("--reserves", reserves, 1e-6, 1e5, "N·m")
    data = _read_json(problem, "problem file")
    if not isinstance(data, dict) or not {"muscles", "torques", "coefficients"} <= set(data):
        raise InputError(f"problem file {str(problem)!r}: expected an object with 'muscles', "
                         f"'torques' and 'coefficients'.")
    result = solve_static(data["coefficients"], data["torques"], data["muscles"],
                          reserves=reserves, allow_failure=True)
    activations = {m: float(a) for m, a in zip(result.muscles, result.activations[0],
                                                strict=True)}
    out = {"status": result.status.value, "activations": activations,
           "objective": float(result.objective[0]), "report": result.message}
    if as_json:
        typer.echo(json.dumps(out, indent=2))
    else:
        for m, a in activations.items():
            typer.echo(f"{m:24s} {a:.4f}")
        typer.echo(f"J = {out['objective']:.4f}; {result.message}")
    if result.status.value in ("infeasible", "failed"):
        raise NotConverged(result.message, result=result)


def register(app: typer.Typer) -> None:
    app.add_typer(muscles_app, name="muscles")


__all__ = ["register"]
