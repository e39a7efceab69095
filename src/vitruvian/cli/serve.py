"""``vitruvian serve``: the interactive viewer in the browser."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated, Optional

import typer


def register(app: typer.Typer) -> None:
    @app.command()
    def serve(
        task: Annotated[Optional[Path], typer.Argument(
            help="Task file (YAML/JSON); default a free right-hand reach.")] = None,
        host: Annotated[str, typer.Option(
            help="Interface to bind; 127.0.0.1 keeps the viewer on this machine.")]
            = "127.0.0.1",
        port: Annotated[int, typer.Option(help="TCP port.")] = 8080,
        output: Annotated[Path, typer.Option(help="Folder for exported files.")]
            = Path("out/viewer"),
        body: Annotated[str, typer.Option(
            help="Body mesh: skin (anthropometric skin when available) or capsules.")]
            = "skin",
    ) -> None:
        """Open the interactive viewer: drag hot points and watch the posture follow (seed
        §3.4). Prints the address to open, then serves until Ctrl-C."""
        from vitruvian.errors import InputError

        if body not in ("skin", "capsules"):
            raise InputError(f"--body {body!r} is not known; choose skin or capsules.")
        from vitruvian.viewer import ViewerApp

        viewer = ViewerApp(task, host=host, port=port, output=output, body=body)
        typer.echo(f"vitruvian viewer: open {viewer.url}  (Ctrl-C to stop)")
        viewer.serve_forever()
