"""``vitruvian assess``: ergonomic assessment of a posture or a motion.

Two shapes share one command::

    vitruvian assess INPUT [--method rula,reba] [--load KG] [--json] [--csv F] [--html F]
    vitruvian assess niosh --load L --h H --v V ...       # revised NIOSH lifting equation
"""

from __future__ import annotations

import importlib
import importlib.util
import json
from pathlib import Path
from typing import Annotated, Any

import typer
from typer.core import TyperGroup

from vitruvian.cli.options import (
    TaskMass,
    TaskModelFile,
    TaskPercentile,
    TaskSex,
    TaskStature,
    build_model,
    check_body_options,
)

_ASSESS_HELP = """Ergonomic assessment: RULA, REBA, OWAS, L5/S1 load, strength, fatigue;
NIOSH lifting.

\b
  vitruvian assess INPUT [--method M1,M2] [--load KG] [--json] [--csv F] [--html F]
                                         score a posture or a motion (= 'assess run')
  vitruvian assess niosh --load L --h H --v V --d D --a A ...
                                         revised NIOSH lifting equation

INPUT is a posture file ({"joints": ...}), a posture result ('vitruvian
posture -o'), a task file (predicted first) or a motion file ('vitruvian
motion -o', predicted or captured). A motion is scored frame by frame:
maximum, worst frame and share of time per action level.
"""

_DEFAULT_METHODS = "rula,reba,owas,l5s1,strength,fatigue"


class _InputOrCommandGroup(TyperGroup):
    """A group whose first argument may be an input file instead of a sub-command."""

    def parse_args(self, ctx: typer.Context, args: list[str]) -> list[str]:  # type: ignore[override]
        if args and args[0] not in self.commands and args[0] not in ("--help", "-h"):
            args = ["run", *args]
        return super().parse_args(ctx, args)


assess_app = typer.Typer(cls=_InputOrCommandGroup, help=_ASSESS_HELP, no_args_is_help=True,
                         add_completion=False, rich_markup_mode="rich")


@assess_app.command("run")
def run_command(
    input_file: Annotated[Path, typer.Argument(
        metavar="INPUT", help="Posture file, posture result, task file or motion file.",
        show_default=False)],
    method: Annotated[str, typer.Option(
        "--method", "-m", help="Comma-separated methods: rula, reba, owas, l5s1, strength, "
                               "fatigue.")] = _DEFAULT_METHODS,
    load: Annotated[float | None, typer.Option(
        "--load", help="Mass held in the hands (kg), shared by both palms. Default: the "
                       "load the input file states, else 0.", show_default=False)] = None,
    duration: Annotated[float, typer.Option(
        "--duration", help="How long a single posture is held (s), for fatigue.")] = 60.0,
    as_json: Annotated[bool, typer.Option("--json", help="Print the assessment as JSON.")
                       ] = False,
    csv_file: Annotated[Path | None, typer.Option(
        "--csv", help="Write one row per frame, one column per score.", metavar="FILE",
        show_default=False)] = None,
    html_file: Annotated[Path | None, typer.Option(
        "--html", help="Write the self-contained HTML report.", metavar="REPORT.html",
        show_default=False)] = None,
    picture: Annotated[str, typer.Option(
        "--picture", help="Body pictures in the report: skin (shaded skin, slower), stick "
                          "(stick figure) or none.")] = "stick",
    sex: TaskSex = None,
    percentile: TaskPercentile = None,
    stature: TaskStature = None,
    mass: TaskMass = None,
    model_file: TaskModelFile = None,
) -> None:
    """Score a posture or a motion with RULA, REBA, OWAS, L5/S1 load, strength and fatigue.

    Prints a table per method (worst score, action level, share of time per
    level for a motion). The body options (--sex, --percentile, --stature,
    --mass, --model; default a 50th-percentile male) give the body of a
    posture file and override the human of a task file; a motion file keeps
    the body it records. Fatigue needs
    torques: a motion file's own, else inverse dynamics from its velocities
    and accelerations; a single posture is held for --duration seconds.

    Exit codes: 0 success; 1 a task could not be predicted; 2 bad input
    (unknown method, negative load, missing file, a motion without torques
    for fatigue, an angle outside the anatomical range).

    \b
    Examples:
      vitruvian assess out/r.json --method rula,reba --load 5
      vitruvian assess box_lift_motion.json --load 10 --html report.html
    """
    from vitruvian.ergonomics.assess import assess, check_load, check_methods, load_input
    from vitruvian.errors import InputError
    from vitruvian.io.atomic import check_writable

    methods = check_methods(method)
    if load is not None:
        check_load(load)
    if picture not in ("skin", "stick", "none"):
        raise InputError(f"--picture {picture!r} is not known; expected skin, stick or none.")
    outputs = [(p, w) for p, w in ((csv_file, "--csv"), (html_file, "--html")) if p is not None]
    for path, what in outputs:
        check_writable(path, inputs=(input_file,), what=what)
    if csv_file is not None and html_file is not None and \
            csv_file.resolve() == html_file.resolve():
        raise InputError("--csv and --html name the same file; give two names.")
    check_body_options(sex, percentile, stature, mass, model_file)
    loaded = _task_with_body(input_file, sex, percentile, stature, mass, model_file)
    options_given = any(v is not None for v in (sex, percentile, stature, mass, model_file))
    if loaded is None:
        loaded = load_input(input_file, build_model=(lambda: build_model(
            sex=sex or "male", percentile=percentile, stature=stature, mass=mass,
            model_file=model_file)) if options_given else None)
        if options_given and loaded.is_motion and "body from the motion file" in loaded.notes:
            raise InputError(f"motion file {str(input_file)!r} records the body it was "
                             "predicted for; the body options cannot change it (predict the "
                             "motion for that body with 'vitruvian motion TASK --sex ...').")
    load_kg = load if load is not None else (loaded.load_kg or 0.0)
    if "fatigue" in methods and loaded.is_motion and loaded.torques is None and \
            (loaded.dq is None or loaded.ddq is None):
        raise InputError(f"motion file {str(input_file)!r} has no torques (and no velocities "
                         f"and accelerations to compute them): fatigue cannot be scored; "
                         f"predict it with 'vitruvian motion' or leave out --method fatigue.")
    result = assess(loaded.model, loaded.q, methods=methods, load_kg=load_kg,
                    times=loaded.times, dq=loaded.dq, ddq=loaded.ddq, torques=loaded.torques,
                    duration=None if loaded.is_motion else duration,
                    inputs={"source": str(input_file), "input_kind": loaded.kind,
                            "input_notes": list(loaded.notes),
                            "load_source": "--load" if load is not None else
                            ("input file" if loaded.load_kg is not None else "default 0")})
    if csv_file is not None:
        result.to_csv(csv_file)
    if html_file is not None:
        from vitruvian.ergonomics.report import write_report

        write_report(result, html_file, picture=picture)  # type: ignore[arg-type]
    written = [str(p) for p, _ in outputs]
    if as_json:
        typer.echo(json.dumps(result.to_dict(), allow_nan=False))
        return
    _print_tables(result)
    if written:
        typer.echo("wrote " + ", ".join(written))


def _task_with_body(path: Path, sex: str | None, percentile: float | None,
                    stature: float | None, mass: float | None,
                    model_file: Path | None) -> Any:
    """A task file (posture or motion) predicted for the body options, or None when no body
    option is given or the input is not a task file (then ``load_input`` reads it)."""
    if all(v is None for v in (sex, percentile, stature, mass, model_file)) or \
            not path.is_file():
        return None
    from vitruvian.cli.options import override_human
    from vitruvian.ergonomics.assess import predict_task
    from vitruvian.io.taskfile import task_kind
    from vitruvian.posture.taskfile import read_task_data

    data = read_task_data(path)
    if not isinstance(data, dict) or "joints" in data or "frames" in data or \
            not ("targets" in data or "human" in data):
        return None
    body = override_human(data, sex=sex, percentile=percentile, stature=stature, mass=mass,
                          model_file=model_file)
    return predict_task(path, data=data, model=body, note="body from the body options",
                        motion=task_kind(data) == "motion")


def _print_tables(result: Any) -> None:
    from rich.console import Console
    from rich.table import Table

    from vitruvian.ergonomics.assess import SCORES, format_score

    console = Console()
    body = result.model_summary()
    what = (f"motion, {result.n_frames} frames over {result.inputs['duration_s']:.3g} s"
            if result.is_motion else "posture")
    console.print(f"[bold]assessment[/] of {result.inputs.get('source', 'a posture')} ({what}); "
                  f"{body['sex']}, {body['stature_m']:.3f} m, {body['body_mass_kg']:.1f} kg; "
                  f"hand load {result.inputs['load_kg']:g} kg", highlight=False)
    table = Table(title="scores (worst frame)")
    table.add_column("method")
    table.add_column("score")
    table.add_column("worst", justify="right")
    table.add_column("action level")
    if result.is_motion:
        table.add_column("worst at", justify="right")
        table.add_column("share of time per level")
    for name, series in result.methods.items():
        label, unit, _ = SCORES[name]
        worst = series.worst_frame
        band = next(b for b in series.levels if b.level == int(series.action_level[worst]))
        value = format_score(series.maximum, unit)
        row = [name.upper(), label, value, f"{band.level}: {band.label}"]
        if result.is_motion:
            share = series.time_share()
            row += [f"{result.times[worst]:.3g} s",
                    "  ".join(f"{k}: {v * 100:.0f}%" for k, v in share.items())]
        table.add_row(*row)
    console.print(table)
    for name in ("rula", "reba", "owas"):
        series = result.methods.get(name)
        if series is None or not series.part_scores:
            continue
        worst = series.worst_frame
        parts = Table(title=f"{name.upper()} part scores at the worst frame ({worst})")
        parts.add_column("part")
        sided = any(p.endswith(("_right", "_left")) for p in series.part_scores)
        for column in (("right", "left") if sided else ("score",)):
            parts.add_column(column, justify="right")
        rows: dict[str, dict[str, float]] = {}
        for part, values in series.part_scores.items():
            side = next((s for s in ("right", "left") if part.endswith("_" + s)), "")
            base = part[: -len(side) - 1] if side else part
            rows.setdefault(base, {})[side or "both"] = float(values[worst])
        for base, by_side in rows.items():
            if sided:
                cells = [f"{by_side.get(s, by_side.get('both', float('nan'))):g}"
                         for s in ("right", "left")]
            else:
                cells = [f"{by_side['both']:g}"]
            parts.add_row(base.replace("_", " "), *cells)
        console.print(parts)


def _register_niosh() -> None:
    """Add E2's ``niosh`` sub-command when its module exists."""
    if importlib.util.find_spec("vitruvian.cli.assess_niosh") is not None:
        importlib.import_module("vitruvian.cli.assess_niosh").register(assess_app)


_register_niosh()


def register(app: typer.Typer) -> None:
    """Add the ``assess`` command group to the vitruvian app."""
    app.add_typer(assess_app, name="assess")
