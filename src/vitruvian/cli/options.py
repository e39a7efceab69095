"""Options shared by several commands: the body (sex, percentile or stature/mass, model file)."""

from __future__ import annotations

import math
from pathlib import Path
from typing import Annotated, Any

import typer

from vitruvian.errors import InputError
from vitruvian.model import Model

Sex = Annotated[str, typer.Option("--sex", help="Body sex: male or female.",
                                  rich_help_panel="Body")]
Percentile = Annotated[float | None, typer.Option(
    "--percentile", help="Stature/mass percentile 1–99 (ANSUR II). Default 50.",
    rich_help_panel="Body")]
Stature = Annotated[float | None, typer.Option(
    "--stature", help="Explicit stature (m), 0.5–2.5, e.g. 1.80 (instead of --percentile).",
    rich_help_panel="Body")]
Mass = Annotated[float | None, typer.Option(
    "--mass", help="Explicit body mass (kg), 10–300 (with or without --stature).",
    rich_help_panel="Body")]
ModelFile = Annotated[Path | None, typer.Option(
    "--model", help="A model JSON written by 'vitruvian model --json -o FILE' "
                    "(overrides the body options).", rich_help_panel="Body")]


def check_number(option: str, value: float | None, lower: float, upper: float,
                 unit: str = "") -> None:
    """Refuse a non-finite option value or one outside ``[lower, upper]`` (one line naming the
    option, the value and the range)."""
    if value is None:
        return
    if not (math.isfinite(value) and lower <= value <= upper):
        units = f" {unit}" if unit else ""
        raise InputError(f"{option} {value!r} is outside {lower:g}–{upper:g}{units}, the "
                         "allowed range.")


def build_model(sex: str = "male", percentile: float | None = None,
                stature: float | None = None, mass: float | None = None,
                model_file: Path | None = None) -> Model:
    """The model the body options describe (ranges checked: percentile 1–99, stature
    0.5–2.5 m, mass 10–300 kg)."""
    from vitruvian.posture.taskfile import MASS_RANGE, STATURE_RANGE

    # non-positive values and percentiles outside 1–99 get the anthropometry's own messages
    if percentile is not None and not math.isfinite(percentile):
        raise InputError(f"--percentile {percentile!r} must be a finite number in 1–99.")
    for option, value, (lower, upper), unit in (("--stature", stature, STATURE_RANGE, "m"),
                                                ("--mass", mass, MASS_RANGE, "kg")):
        if value is not None and (not math.isfinite(value) or value > 0):
            check_number(option, value, lower, upper, unit)
    if model_file is not None:
        from vitruvian.io import load_model

        if any(v is not None for v in (percentile, stature, mass)):
            raise InputError("--model cannot be combined with --percentile/--stature/--mass.")
        return load_model(model_file)
    return Model.from_anthropometry(sex=sex, percentile=percentile, stature=stature,
                                    body_mass=mass)


def check_body_options(sex: str | None, percentile: float | None, stature: float | None,
                       mass: float | None, model_file: Path | None) -> None:
    """Refuse bad body options up front (one line naming the option and the range)."""
    from vitruvian.posture.taskfile import MASS_RANGE, STATURE_RANGE

    if sex is not None and sex not in ("male", "female"):
        raise InputError(f"--sex {sex!r} is not known; expected male or female.")
    check_number("--percentile", percentile, 1.0, 99.0)
    check_number("--stature", stature, *STATURE_RANGE, unit="m")
    check_number("--mass", mass, *MASS_RANGE, unit="kg")
    if model_file is not None and any(v is not None for v in (sex, percentile, stature, mass)):
        raise InputError("--model cannot be combined with --sex/--percentile/--stature/--mass.")
    if percentile is not None and stature is not None:
        raise InputError("give --percentile or --stature, not both (the percentile sets the "
                         "stature).")


def override_human(data: Any, *, sex: str | None = None, percentile: float | None = None,
                   stature: float | None = None, mass: float | None = None,
                   model_file: Path | None = None) -> Model | None:
    """Apply the body options to a task mapping: they override its ``human`` block.

    ``--sex``, ``--percentile``, ``--stature`` and ``--mass`` replace the matching fields of
    ``data["human"]`` in place (a percentile drops the task's stature and mass, a stature
    drops its percentile); ``--model`` returns the model file's body, which replaces the
    task's human altogether. Returns that model, else None.
    """
    check_body_options(sex, percentile, stature, mass, model_file)
    if model_file is not None:
        from vitruvian.io import load_model

        return load_model(model_file)
    if not isinstance(data, dict) or all(v is None for v in (sex, percentile, stature, mass)):
        return None
    human = data.get("human")
    human = dict(human) if isinstance(human, dict) else {}
    if sex is not None:
        human["sex"] = sex
    if percentile is not None:
        human["percentile"] = percentile
        human.pop("stature", None)
        if mass is None:
            human.pop("mass", None)
    if stature is not None:
        human["stature"] = stature
        human.pop("percentile", None)
    if mass is not None:
        human["mass"] = mass
    data["human"] = human
    return None


def load_task_for_body(task: Path, *, motion: bool = False, time_steps: int | None = None,
                       sex: str | None = None, percentile: float | None = None,
                       stature: float | None = None, mass: float | None = None,
                       model_file: Path | None = None) -> tuple[Any, tuple[Path, ...]]:
    """A task file parsed for the body options (:func:`override_human`): a posture task, or
    with ``motion`` a motion task (``time_steps`` replacing the file's). Returns the loaded
    task and the files it was read from (the task, its initial posture, the model file), the
    inputs an output must not overwrite (:func:`vitruvian.io.atomic.check_outputs`)."""
    from vitruvian.posture.taskfile import parse_task, read_task_data, resolve_path

    data = read_task_data(task)
    if motion and time_steps is not None and isinstance(data, dict):
        data["time_steps"] = time_steps
    body = override_human(data, sex=sex, percentile=percentile, stature=stature, mass=mass,
                          model_file=model_file)
    where = f"task file {str(task)!r}"
    loaded: Any
    if motion:
        from vitruvian.motion.taskfile import parse_motion_task

        loaded = parse_motion_task(data, where=where, base=task.parent, model=body)
    else:
        loaded = parse_task(data, where=where, base=task.parent, model=body)
    initial = resolve_path(loaded.spec.initial, task.parent)
    return loaded, tuple(p for p in (task, initial, model_file) if p)


def body_summary(model: Model) -> dict[str, Any]:
    """The body a result was computed for: sex, stature (m), body mass (kg), percentile."""
    body = model.anthropometry
    return {"sex": body.sex, "stature": float(body.stature), "body_mass": float(body.body_mass),
            "percentile": None if body.percentile is None else float(body.percentile),
            "source": body.source}


#: The body options of the task commands: each overrides the task file's ``human``.
TaskSex = Annotated[str | None, typer.Option(
    "--sex", help="Body sex, male or female (overrides the task's human).",
    rich_help_panel="Body", show_default=False)]
TaskPercentile = Annotated[float | None, typer.Option(
    "--percentile", help="Stature/mass percentile 1–99 (ANSUR II), overriding the task's.",
    rich_help_panel="Body", show_default=False)]
TaskStature = Annotated[float | None, typer.Option(
    "--stature", help="Explicit stature (m), 0.5–2.5, overriding the task's.",
    rich_help_panel="Body", show_default=False)]
TaskMass = Annotated[float | None, typer.Option(
    "--mass", help="Explicit body mass (kg), 10–300, overriding the task's.",
    rich_help_panel="Body", show_default=False)]
TaskModelFile = Annotated[Path | None, typer.Option(
    "--model", help="A model JSON ('vitruvian model --json -o FILE') used instead of the "
                    "task's human.", rich_help_panel="Body", show_default=False)]
