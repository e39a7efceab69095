"""Options shared by several commands: the body (sex, percentile or stature/mass, model file)."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import typer

from vitruvian.errors import InputError
from vitruvian.model import Model

Sex = Annotated[str, typer.Option("--sex", help="Body sex: male or female.",
                                  rich_help_panel="Body")]
Percentile = Annotated[float | None, typer.Option(
    "--percentile", help="Stature/mass percentile 1–99 (ANSUR II). Default 50.",
    rich_help_panel="Body")]
Stature = Annotated[float | None, typer.Option(
    "--stature", help="Explicit stature [m], e.g. 1.80 (instead of --percentile).",
    rich_help_panel="Body")]
Mass = Annotated[float | None, typer.Option(
    "--mass", help="Explicit body mass [kg] (with or without --stature).",
    rich_help_panel="Body")]
ModelFile = Annotated[Path | None, typer.Option(
    "--model", help="A model JSON written by 'vitruvian model --json -o FILE' "
                    "(overrides the body options).", rich_help_panel="Body")]


def build_model(sex: str = "male", percentile: float | None = None,
                stature: float | None = None, mass: float | None = None,
                model_file: Path | None = None) -> Model:
    """The model the body options describe."""
    if model_file is not None:
        from vitruvian.io import load_model

        if any(v is not None for v in (percentile, stature, mass)):
            raise InputError("--model cannot be combined with --percentile/--stature/--mass.")
        return load_model(model_file)
    return Model.from_anthropometry(sex=sex, percentile=percentile, stature=stature,
                                    body_mass=mass)
