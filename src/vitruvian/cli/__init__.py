"""The ``vitruvian`` command line: a thin typer layer over the library.

Commands live in one module each (``cli/<name>.py``) with a ``register(app)`` function; add the
module name to ``COMMAND_MODULES``. Commands never catch errors: :class:`VitruvianCommandGroup`
maps :class:`~vitruvian.errors.NotConverged` to exit 1 and any other
:class:`~vitruvian.errors.VitruvianError` to exit 2, with one line on stderr.
"""

from __future__ import annotations

import importlib
import re
import sys
from typing import Any

from vitruvian.errors import MissingDependency, NotConverged, VitruvianError

try:
    import typer
    from typer.core import TyperGroup
except ImportError as err:  # pragma: no cover - exercised only without the extra
    raise MissingDependency("the vitruvian command line", "cli", err) from err

# Modules under vitruvian.cli, each with register(app: typer.Typer).
COMMAND_MODULES = ["model_commands", "export", "posture", "heart", "stress", "muscles",
                   "skin_commands", "serve", "workspace", "motion", "mocap", "assess", "validate",
                   "study", "libraries"]


# An opening bracket that rich would read as the start of a markup tag ("[m]", "[kg]",
# "[0.55, -0.20]"), unless it is escaped already ("\\[m]").
_MARKUP_OPEN = re.compile(r"(?<!\\)\[(?=[^\]\n]*\])")


def _escape_markup(text: str | None) -> str | None:
    """Help text with every bracket shown literally by rich ("[m]" stays "[m]")."""
    return None if text is None else _MARKUP_OPEN.sub(r"\\[", text)


_LIST_ITEM = re.compile(r"^(?:[-*•]|\d+[.)])\s")


def _reflow(text: str | None) -> str | None:
    """Help text with each paragraph's wrapped lines joined, so that rich wraps it to the
    terminal once (rich keeps a docstring's line breaks: at 80 columns every line of a text
    wrapped at 90 would break twice). Indented lines (examples, file excerpts) and list items
    keep their own lines; blank lines still separate paragraphs."""
    if text is None:
        return None
    out: list[str] = []
    for line in text.splitlines():
        joinable = bool(line.strip()) and not line[:1].isspace() and not _LIST_ITEM.match(line)
        previous = out[-1] if out else ""
        if joinable and previous.strip() and not previous[:1].isspace():
            out[-1] = f"{previous.rstrip()} {line.strip()}"
        else:
            out.append(line.rstrip())
    return "\n".join(out)


def _literal_help(command: Any) -> None:
    """Escape the help of ``command``, its options and its sub-commands once, so that units
    in brackets survive rich's markup (``Explicit stature [m]`` would print as
    ``Explicit stature ,``)."""
    if getattr(command, "_vitruvian_literal", False):
        return
    command._vitruvian_literal = True
    command.help = _escape_markup(_reflow(command.help))
    command.epilog = _escape_markup(command.epilog)
    if command.short_help:
        command.short_help = _escape_markup(command.short_help)
    for param in command.params:      # typer's own parameter classes: duck-typed
        if isinstance(getattr(param, "help", None), str):
            param.help = _escape_markup(param.help)
    for sub in getattr(command, "commands", {}).values():
        _literal_help(sub)


class VitruvianCommandGroup(TyperGroup):
    """A typer group that turns library errors into exit codes and one line on stderr, and
    shows bracketed units in every help text literally."""

    def get_command(self, ctx: Any, cmd_name: str) -> Any:
        command = super().get_command(ctx, cmd_name)
        if command is not None:
            _literal_help(command)
        return command

    def format_help(self, ctx: Any, formatter: Any) -> None:
        _literal_help(self)
        super().format_help(ctx, formatter)

    def invoke(self, ctx: typer.Context):  # type: ignore[override]
        try:
            return super().invoke(ctx)
        except NotConverged as err:
            typer.echo(f"not converged: {err}", err=True)
            raise typer.Exit(1) from err
        except VitruvianError as err:
            typer.echo(f"error: {err}", err=True)
            raise typer.Exit(2) from err


app = typer.Typer(
    name="vitruvian",
    cls=VitruvianCommandGroup,
    help="vitruvian — an optimisation-based virtual human for ergonomics and biomechanics.\n\n"
    "Exit codes: 0 success, 1 not converged or infeasible (results still written), 2 bad input.",
    no_args_is_help=True,
    pretty_exceptions_enable=False,
    add_completion=False,
)

for _name in COMMAND_MODULES:
    importlib.import_module(f"vitruvian.cli.{_name}").register(app)


def main() -> None:
    """Console entry point (``vitruvian``)."""
    sys.exit(app(standalone_mode=True))


__all__ = ["COMMAND_MODULES", "app", "main"]
