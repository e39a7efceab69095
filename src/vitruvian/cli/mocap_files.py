"""``vitruvian mocap info`` (what a marker file holds) and ``vitruvian mocap convert``."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Annotated, Any

import numpy as np
import typer

from vitruvian.errors import InputError

InUnits = Annotated[str | None, typer.Option(
    "--units", help="Length unit of the file, overriding its header: mm, cm or m.")]
Up = Annotated[str | None, typer.Option(
    "--up", help="Vertical axis of the file's lab, overriding the format's convention: y or z "
                 "(default: TRC/.mot y, C3D from POINT:Y_SCREEN else z, Vicon CSV z).")]

_FORMATS = {".c3d": "C3D", ".trc": "TRC", ".csv": "Vicon Nexus CSV", ".mot": "OpenSim storage",
            ".sto": "OpenSim storage"}


def _format_of(path: Path) -> str:
    from vitruvian.io.markers import format_suffix

    return _FORMATS.get(format_suffix(path), "?")


def _up_of(T_world_lab: np.ndarray) -> str:
    return "z" if np.allclose(T_world_lab, np.eye(4)) else "y"


def info_dict(trial: Any, path: Path) -> dict[str, Any]:
    """The machine-readable summary ``mocap info --json`` prints."""
    gaps = trial.gap_fraction()
    out: dict[str, Any] = {
        "file": str(path),
        "format": _format_of(path),
        "rate_hz": trial.rate,
        "frames": trial.n_frames,
        "first_frame": trial.first_frame,
        "start_s": float(trial.time[0]),
        "duration_s": trial.duration,
        "units": trial.units,
        "up": _up_of(trial.T_world_lab),
        "T_world_lab": trial.T_world_lab.tolist(),
        "markers": [{"name": name, "gap_fraction": gaps[name]} for name in trial.names],
        "analogs": None,
        "force_plates": [],
        "warnings": list(trial.warnings),
    }
    if trial.analogs is not None:
        a = trial.analogs
        out["analogs"] = {"rate_hz": a.rate, "samples": int(a.values.shape[0]),
                          "channels": [{"name": n, "unit": u}
                                       for n, u in zip(a.names, a.units, strict=True)]}
    for plate in trial.force_plates:
        magnitude = np.linalg.norm(plate.force, axis=1)
        out["force_plates"].append({
            "index": plate.index, "type": plate.type, "channels": list(plate.channels),
            "centre_m": plate.centre.tolist(), "corners_m": plate.corners.tolist(),
            "max_force_n": (float(np.nanmax(magnitude))
                            if np.isfinite(magnitude).any() else None),
        })
    return out


def _print_info(data: dict[str, Any]) -> None:
    from rich.console import Console
    from rich.markup import escape
    from rich.table import Table

    console = Console()
    head = Table(title=f"{escape(data['file'])} ({data['format']})", show_header=False)
    head.add_row("rate", f"{data['rate_hz']:g} Hz")
    head.add_row("frames", f"{data['frames']} (first frame {data['first_frame']})")
    head.add_row("time", f"{data['start_s']:.4f} s + {data['duration_s']:.4f} s")
    head.add_row("units in the file", data["units"])
    head.add_row("lab vertical", f"{data['up']} (turned to world z up)")
    head.add_row("markers", str(len(data["markers"])))
    console.print(head)
    per_row = 3 if len(data["markers"]) > 12 else 1
    markers = Table(title="markers and the share of frames each is missing")
    for _ in range(per_row):
        markers.add_column("marker")
        markers.add_column("gaps", justify="right")
    cells = [(escape(m["name"]), f"{100 * m['gap_fraction']:.1f} %") for m in data["markers"]]
    rows = -(-len(cells) // per_row)
    for i in range(rows):
        row: list[str] = []
        for j in range(per_row):       # column-major, so the file's order reads downwards
            k = j * rows + i
            row += list(cells[k]) if k < len(cells) else ["", ""]
        markers.add_row(*row)
    console.print(markers)
    if data["analogs"]:
        analogs = Table(title=f"analog channels at {data['analogs']['rate_hz']:g} Hz")
        analogs.add_column("channel")
        analogs.add_column("unit")
        for channel in data["analogs"]["channels"]:
            analogs.add_row(escape(channel["name"]), escape(channel["unit"]))
        console.print(analogs)
    if data["force_plates"]:
        plates = Table(title="force plates")
        for column in ("plate", "type", "channels", "centre (m)", "max |F| (N)"):
            plates.add_column(column)
        for plate in data["force_plates"]:
            plates.add_row(str(plate["index"]), str(plate["type"]),
                           escape(", ".join(plate["channels"])),
                           " ".join(f"{v:.3f}" for v in plate["centre_m"]),
                           "—" if plate["max_force_n"] is None
                           else f"{plate['max_force_n']:.1f}")
        console.print(plates)
    for warning in data["warnings"]:
        console.print(f"warning: {escape(warning)}", style="yellow")


def info_command(
    marker_file: Annotated[Path, typer.Argument(
        help="A .c3d, .trc, Vicon Nexus .csv(.gz), .mot or .sto marker file.")],
    as_json: Annotated[bool, typer.Option("--json", help="Print JSON instead of tables.")] = False,
    units: InUnits = None,
    up: Up = None,
) -> None:
    """Describe a marker file: rate, frames, units, markers and gaps, analogs, force plates.

    Also lists what was repaired while reading (a frame count that lies, duplicate names,
    markers never seen, frames without any marker …).

    Examples:

      vitruvian mocap info walk.c3d

      vitruvian mocap info trial.trc --json
    """
    from vitruvian.io.markers import read_markers

    trial = read_markers(marker_file, units=units, up=up)
    data = info_dict(trial, marker_file)
    if as_json:
        typer.echo(json.dumps(data, indent=2))
    else:
        _print_info(data)


def convert_command(
    input_file: Annotated[Path, typer.Argument(
        help="The marker file to convert (.c3d, .trc, .csv(.gz), .mot, .sto).")],
    output: Annotated[Path, typer.Option(
        "-o", "--output", help="The file to write: .trc, .csv (Vicon Nexus layout) or .c3d.")],
    units: Annotated[str, typer.Option(
        "--units", help="Length unit written: mm or m (cm also accepted).")] = "mm",
    frame: Annotated[str, typer.Option(
        "--frame", help="Axes written: auto (TRC in OpenSim's y-up axes, CSV in the z-up "
                        "world, C3D in the file's lab axes), opensim (y up), world (z up) or "
                        "lab (the input's own axes).")] = "auto",
    input_units: Annotated[str | None, typer.Option(
        "--input-units", help="Length unit of the input, overriding its header: mm, cm or m."
    )] = None,
    up: Up = None,
) -> None:
    """Convert a marker file to TRC (e.g. a C3D for OpenSim) or CSV, written atomically.

    Re-reading the output with its format's default axes gives the same marker positions.

    Examples:

      vitruvian mocap convert walk.c3d -o walk.trc

      vitruvian mocap convert reach.csv.gz -o reach.trc --units m
    """
    from vitruvian.io.atomic import check_outputs
    from vitruvian.io.markers import read_markers, write_c3d, write_marker_csv, write_trc

    suffix = output.suffix.lower()
    if suffix not in (".trc", ".csv", ".c3d"):
        raise InputError(f"-o {str(output)!r}: suffix {suffix or '(none)'!r} is not one of "
                         ".trc, .csv, .c3d.")
    if frame not in ("auto", "opensim", "world", "lab"):
        raise InputError(f"--frame {frame!r} is not one of auto, opensim, world, lab.")
    if units.lower() not in ("mm", "cm", "m"):
        raise InputError(f"--units {units!r} is not one of mm, cm, m.")
    if suffix == ".c3d" and frame not in ("auto", "lab"):
        raise InputError("--frame: a C3D output keeps the lab axes; leave --frame at auto.")
    check_outputs({"-o": output}, inputs=(input_file,))
    trial = read_markers(input_file, units=input_units, up=up)
    chosen = frame if frame != "auto" else {".trc": "opensim", ".csv": "world"}.get(suffix, "lab")
    up_out = {"opensim": "y", "world": "z", "lab": None}[chosen]
    if suffix == ".trc":
        write_trc(trial, output, units=units.lower(), up=up_out)
    elif suffix == ".csv":
        write_marker_csv(trial, output, units=units.lower(), up=up_out)
    else:
        write_c3d(trial, output, units=units.lower())
    for warning in trial.warnings:
        typer.echo(f"warning: {warning}", err=True)
    typer.echo(f"wrote {output}: {trial.n_markers} markers, {trial.n_frames} frames at "
               f"{trial.rate:g} Hz, {units.lower()}, {chosen} axes")


def register(mocap_app: typer.Typer) -> None:
    """Add ``info`` and ``convert`` to the ``vitruvian mocap`` group."""
    mocap_app.command("info")(info_command)
    mocap_app.command("convert")(convert_command)
