"""``vitruvian stress``: muscle stress by NURBS isogeometric finite elements (Abdel-Malek et al.
2006, §9.2).

Two shapes share one command::

    vitruvian stress CASE.yaml -o out/                  # solve a case, write .vtu + .png
    vitruvian stress verify uniaxial --stretch 1.5 --json
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Annotated

import typer
from typer.core import TyperGroup

_STRESS_HELP = """Muscle stress by NURBS isogeometric finite elements (Abdel-Malek et al. 2006,
§9.2).

\b
  vitruvian stress CASE.yaml -o OUT/     solve a case (= 'stress run')
  vitruvian stress verify uniaxial --stretch S --json
                                         check the solver (closed form)

A case file (YAML; metres, pascals, degrees) gives the muscle solid
(fusiform or strap), mesh, material (Blemker et al. 2005 defaults),
activation 0..1, the motion of the two ends (bones) and a quasi-static
or Newmark dynamic analysis. Examples: examples/stress/biceps_active.yaml
(full isometric activation) and biceps_passive.yaml (passive stretch).
"""


class _CaseOrCommandGroup(TyperGroup):
    """A group whose first argument may be a case file instead of a sub-command."""

    def parse_args(self, ctx: typer.Context, args: list[str]) -> list[str]:  # type: ignore[override]
        if args and not args[0].startswith("-") and args[0] not in self.commands:
            args = ["run", *args]
        return super().parse_args(ctx, args)


stress_app = typer.Typer(cls=_CaseOrCommandGroup, help=_STRESS_HELP, no_args_is_help=True,
                         add_completion=False, rich_markup_mode="rich")
verify_app = typer.Typer(help="Closed-form checks of the solver; run them on your machine.",
                         no_args_is_help=True,
                         add_completion=False, rich_markup_mode="rich")
stress_app.add_typer(verify_app, name="verify")


def _format_stress(pascal: float) -> str:
    return f"{pascal / 1e3:10.1f} kPa  ({pascal / 1e4:8.1f} N/cm²)"


@stress_app.command("run")
def run_command(
    case_file: Annotated[Path, typer.Argument(
        metavar="CASE.yaml", help="Stress case file (YAML).",
        show_default=False)],
    output: Annotated[Path, typer.Option(
        "-o", "--output", help="Output folder (created).")] = Path("out"),
    as_json: Annotated[bool, typer.Option("--json", help="Print the summary as JSON.")] = False,
) -> None:
    """Solve a muscle stress case; write a .vtu (ParaView) and a picture.

    The muscle is a NURBS solid, used directly as the finite-element mesh
    (isogeometric analysis: no meshing step). Newton's method solves the
    large-strain equilibrium while the end motions and the activation ramp
    up (quasi-static), or step by step in time (implicit Newmark). Prints
    DOFs, Newton iterations, time and the peak von Mises stress in the
    tendons and in the belly; a progress bar runs on stderr.

    \b
    Files written to OUT/:
      NAME.vtu            deformed solid with displacement \\[m], cauchy_stress,
                          von_mises, fibre_stress \\[Pa], fibre_stretch,
                          volume_ratio, tendon (colour by von_mises)
      NAME_section.png    von Mises and fibre stress on the mid-section
      NAME_summary.json   the printed numbers, SI units

    Exit codes: 0 success; 1 Newton did not converge (the last converged
    load step is still written, "converged": false in the summary); 2 bad
    case file.

    \b
    Example:
      vitruvian stress examples/stress/biceps_active.yaml -o out/stress
    """
    from rich.console import Console
    from rich.progress import BarColumn, Progress, TextColumn, TimeElapsedColumn

    from vitruvian.io.atomic import check_folder_writable
    from vitruvian.tissue import load_case, run_case

    case = load_case(case_file)
    check_folder_writable(output, inputs=(case_file,), what="-o")
    console = Console(stderr=True)
    with Progress(TextColumn("[bold]stress[/] {task.description}"), BarColumn(),
                  TextColumn("{task.percentage:>3.0f}%"), TimeElapsedColumn(),
                  console=console, transient=True) as bar:
        task = bar.add_task(case.name, total=1.0)

        def progress(fraction: float, message: str) -> None:
            bar.update(task, completed=fraction, description=f"{case.name}: {message}")

        outcome = run_case(case, output, progress=progress)
    summary = outcome.summary
    if as_json:
        typer.echo(json.dumps(summary, indent=2))
        return
    lines = [
        f"case {case.name}: activation {summary['activation']:.2f}, {case.analysis.type}",
        (f"  DOFs {summary['n_dofs']} ({summary['n_free_dofs']} free), {summary['n_elements']} "
         f"elements, {summary['load_steps']} steps, {summary['newton_iterations']} Newton "
         f"iterations, {summary['wall_time_s']:.2f} s"),
        f"  peak von Mises, tendon: {_format_stress(float(summary['max_von_mises_tendon_Pa']))}",
        f"  peak von Mises, belly:  {_format_stress(float(summary['max_von_mises_belly_Pa']))}",
        f"  volume ratio J in [{summary['min_volume_ratio']:.4f}, "
        f"{summary['max_volume_ratio']:.4f}]",
    ]
    lines += [f"wrote {path}" for path in outcome.files.values()]
    typer.echo("\n".join(lines))


@verify_app.command("uniaxial")
def uniaxial_command(
    stretch: Annotated[float, typer.Option("--stretch", help="Axial stretch S, e.g. 1.5 "
                                           "(below 1 compresses).", show_default=False)],
    shear_modulus: Annotated[float, typer.Option("--shear-modulus", help="mu \\[Pa].")] = 1.0e3,
    bulk_modulus: Annotated[float, typer.Option("--bulk-modulus", help="kappa \\[Pa].")] = 1.0e6,
    as_json: Annotated[bool, typer.Option("--json", help="Print one JSON object.")] = False,
) -> None:
    """Stretch a neo-Hookean cube with the IGA solver; compare to the closed form.

    Symmetry rollers hold three faces of a unit cube; the opposite x face
    moves by S - 1; W = mu/2 (I1bar - 3) + kappa/2 (J - 1)^2. The Cauchy
    stress along the stretch must match the closed form (vitruvian.tissue.verify);
    it typically agrees to 1e-12, 'passed' means within 0.1 %.

    \b
    JSON keys: stretch, shear_modulus \\[Pa], bulk_modulus \\[Pa],
    sigma_computed \\[Pa], sigma_exact \\[Pa], relative_error,
    lateral_stretch_computed, lateral_stretch_exact, n_dofs,
    newton_iterations, passed.

    \b
    Example:
      vitruvian stress verify uniaxial --stretch 1.5 --json
    """
    from vitruvian.cli.options import check_number
    from vitruvian.tissue.verify import verify_uniaxial

    check_number("--stretch", stretch, 0.2, 5.0)
    check_number("--shear-modulus", shear_modulus, 1e-3, 1e12, "Pa")
    check_number("--bulk-modulus", bulk_modulus, 1e-3, 1e15, "Pa")
    check = verify_uniaxial(stretch, shear_modulus=shear_modulus, bulk_modulus=bulk_modulus)
    data = check.to_dict()
    data["passed"] = check.relative_error <= 1e-3
    if as_json:
        typer.echo(json.dumps(data))
        return
    typer.echo(
        f"uniaxial stretch {check.stretch:g} (μ = {check.shear_modulus:g} Pa, κ = "
        f"{check.bulk_modulus:g} Pa)\n"
        f"  Cauchy σ11 computed {check.sigma_computed:.6f} Pa, exact {check.sigma_exact:.6f} Pa, "
        f"relative error {check.relative_error:.2e} ({'passed' if data['passed'] else 'FAILED'})\n"
        f"  lateral stretch computed {check.lateral_stretch_computed:.8f}, exact "
        f"{check.lateral_stretch_exact:.8f}; {check.n_dofs} DOFs, {check.newton_iterations} Newton "
        "iterations"
    )


def register(app: typer.Typer) -> None:
    """Add the ``stress`` command group to the vitruvian app."""
    app.add_typer(stress_app, name="stress")
