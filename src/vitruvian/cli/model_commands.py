"""``vitruvian model`` and ``vitruvian landmarks``."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Annotated

import numpy as np
import typer

from vitruvian.cli.options import Mass, ModelFile, Percentile, Sex, Stature, build_model
from vitruvian.model import Model


def print_model_summary(model: Model) -> None:
    """Print the model's body, DOF count and segments as rich tables (used by `vitruvian model`
    and the demo)."""
    from rich.console import Console
    from rich.table import Table

    body = model.anthropometry
    console = Console()
    head = Table(title=f"vitruvian model — {body.source}", show_header=False)
    head.add_row("sex", body.sex)
    head.add_row("stature", f"{body.stature:.3f} m")
    head.add_row("body mass", f"{model.total_mass:.1f} kg")
    head.add_row("hand length / breadth", f"{body.hand_length * 1000:.0f} / "
                                          f"{body.hand_breadth * 1000:.0f} mm")
    head.add_row("DOFs", str(model.n_dof))
    head.add_row("segments / landmarks", f"{len(model.segments)} / {len(model.landmarks)}")
    console.print(head)
    groups = Table(title="DOF groups")
    groups.add_column("group")
    groups.add_column("DOFs", justify="right")
    groups.add_column("first … last")
    for name, members in model.groups.items():
        groups.add_row(name, str(len(members)), f"{members[0]} … {members[-1]}")
    console.print(groups)
    segs = Table(title="segments with mass (de Leva 1996)")
    for col in ("segment", "mass (kg)", "length (m)", "CoM from origin (m)"):
        segs.add_column(col, justify="left" if col == "segment" else "right")
    for seg in model.segments:
        if seg.mass > 0:
            segs.add_row(seg.name, f"{seg.mass:.2f}", f"{seg.length:.3f}",
                         f"{np.linalg.norm(seg.com):.3f}")
    console.print(segs)


def model_command(
    as_json: Annotated[bool, typer.Option("--json", help="Print the model as JSON.")] = False,
    output: Annotated[Path | None, typer.Option(
        "-o", "--output", help="Also write the model JSON to this file.")] = None,
    sex: Sex = "male", percentile: Percentile = None, stature: Stature = None, mass: Mass = None,
    model_file: ModelFile = None,
) -> None:
    """Build a human model and describe it: DOFs, groups, limits, segments, landmarks.

    With no body options: the 50th-percentile male of ANSUR II (1.755 m, 84.6 kg). Limits and
    neutral values are in rad (m for the pelvis translations).

    Examples:

      vitruvian model --sex female --percentile 5

      vitruvian model --stature 1.80 --mass 80 --json -o model.json
    """
    from vitruvian.io import model_to_dict, save_model
    from vitruvian.io.atomic import check_outputs

    check_outputs({"-o": output}, inputs=(model_file,))
    model = build_model(sex, percentile, stature, mass, model_file)
    if output is not None:
        save_model(model, output)
    if as_json:
        typer.echo(json.dumps(model_to_dict(model), indent=2))
    else:
        print_model_summary(model)


def landmarks_command(
    posture: Annotated[Path, typer.Argument(help='Posture JSON: {"joints": {"<dof>": rad}}; '
                                                 "DOFs left out stay neutral.")],
    as_json: Annotated[bool, typer.Option("--json", help="Print JSON.")] = False,
    clamp: Annotated[bool, typer.Option(
        "--clamp", help="Clip out-of-limit joint values instead of rejecting them.")] = False,
    sex: Sex = "male", percentile: Percentile = None, stature: Stature = None, mass: Mass = None,
    model_file: ModelFile = None,
) -> None:
    """World positions of every landmark and of the centre of mass for a posture.

    Output (--json): {"landmarks": {name: [x, y, z]}, "com": [x, y, z]} in metres, world frame
    (x anterior, y left, z up, origin on the floor between the heels).

    Example:

      echo '{"joints": {"right_elbow_flexion": 1.57}}' > p.json && vitruvian landmarks p.json --json
    """
    from vitruvian import kinematics
    from vitruvian.io import read_posture

    model = build_model(sex, percentile, stature, mass, model_file)
    state = read_posture(model, posture, clamp=clamp)
    positions = kinematics.landmark_positions(model, state.q)
    com = kinematics.center_of_mass(model, state.q)
    if as_json:
        typer.echo(json.dumps({"landmarks": {k: [float(c) for c in v]
                                             for k, v in positions.items()},
                               "com": [float(c) for c in com]}, indent=2))
        return
    from rich.console import Console
    from rich.table import Table

    table = Table(title="landmarks (m), world frame")
    for col in ("landmark", "x", "y", "z"):
        table.add_column(col, justify="left" if col == "landmark" else "right")
    for name, p in positions.items():
        table.add_row(name, *(f"{c:.4f}" for c in p))
    table.add_row("centre of mass", *(f"{c:.4f}" for c in com))
    Console().print(table)


def register(app: typer.Typer) -> None:
    app.command("model")(model_command)
    app.command("landmarks")(landmarks_command)
