"""Stress case files (YAML, validated with pydantic) and running them end to end.

A case names a muscle shape, mesh, material, activation, the motion of its two ends and the
analysis. Lengths are metres, moduli pascals, angles degrees (``rotation_deg``). Example::

    name: biceps_active
    muscle: {shape: fusiform, length: 0.30, belly_radius: 0.018, tendon_radius: 0.005,
             tendon_length: 0.05}
    mesh: {degree: 2, elements: [2, 2, 15]}
    material: {bulk_modulus: 1.0e7, tendon_bulk_modulus: 1.0e9, tendon_shear_modulus: 1.0e6}
    activation: 1.0
    origin: {}                                 # clamped (bone fixed)
    insertion: {translation: [0, 0, 0]}        # clamped: isometric
    analysis: {type: quasi_static, steps: 10}
"""

from __future__ import annotations

import json
import math
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Annotated, Literal

from pydantic import BaseModel, ConfigDict, Field, model_validator

from vitruvian.errors import NotConverged
from vitruvian.tissue.geometry import Muscle, fusiform_muscle, strap_muscle
from vitruvian.tissue.material import MuscleMaterial
from vitruvian.tissue.solve import (
    DynamicResult,
    FaceMotion,
    NewtonOptions,
    StressProblem,
    StressResult,
)

Positive = Annotated[float, Field(gt=0)]
Vector3 = tuple[float, float, float]


class _Strict(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True)


class MuscleSpec(_Strict):
    """Muscle shape and size [m]."""

    shape: Literal["fusiform", "strap"] = "fusiform"
    length: Positive
    belly_radius: Positive | None = None
    tendon_radius: Positive | None = None
    tendon_length: float = Field(default=0.0, ge=0)
    width: Positive | None = None
    thickness: Positive | None = None

    @model_validator(mode="after")
    def _needs(self) -> MuscleSpec:
        if self.shape == "fusiform":
            missing = [n for n in ("belly_radius", "tendon_radius") if getattr(self, n) is None]
            missing += ["tendon_length"] if self.tendon_length <= 0 else []
        else:
            missing = [n for n in ("width", "thickness") if getattr(self, n) is None]
        if missing:
            raise ValueError(f"a {self.shape} muscle needs {', '.join(missing)} (positive, metres)")
        return self

    def build(self, name: str) -> Muscle:
        """The coarse muscle solid."""
        if self.shape == "fusiform":
            return fusiform_muscle(length=self.length,
                                   belly_radius=self.belly_radius,  # type: ignore[arg-type]
                                   tendon_radius=self.tendon_radius,  # type: ignore[arg-type]
                                   tendon_length=self.tendon_length,
                                   name=name)
        return strap_muscle(length=self.length, width=self.width, thickness=self.thickness,  # type: ignore[arg-type]
                            tendon_length=self.tendon_length, name=name)


class MeshSpec(_Strict):
    """NURBS degree, elements (u, v across the muscle, w along it) and volumetric treatment."""

    degree: int = Field(default=2, ge=1, le=4)
    volumetric: Literal["pointwise", "linear_pressure", "mean_dilatation"] = "pointwise"
    elements: tuple[Annotated[int, Field(ge=1, le=64)], Annotated[int, Field(ge=1, le=64)],
                    Annotated[int, Field(ge=1, le=200)]] = (2, 2, 15)


class MaterialSpec(_Strict):
    """Material constants; omitted ones take :class:`MuscleMaterial` defaults."""

    shear_modulus: float | None = None
    bulk_modulus: float | None = None
    max_isometric_stress: float | None = None
    optimal_fibre_stretch: float | None = None
    passive_scale: float | None = None
    passive_exponent: float | None = None
    linear_stretch: float | None = None
    tendon_modulus: float | None = None
    tendon_shear_modulus: float | None = None
    tendon_bulk_modulus: float | None = None
    density: float | None = None
    passive_below_optimal: Literal["zero", "exponential"] | None = None

    def build(self) -> MuscleMaterial:
        """Validated material (raises ModelError for non-positive moduli)."""
        return MuscleMaterial(**{k: v for k, v in self.model_dump().items() if v is not None})


class EndSpec(_Strict):
    """Motion of one muscle end (its bone); all zeros clamps it; ``free: true`` releases it."""

    free: bool = False
    translation: Vector3 = (0.0, 0.0, 0.0)
    rotation_deg: Vector3 = (0.0, 0.0, 0.0)
    centre: Vector3 | None = None

    def motion(self, face: Literal["w0", "w1"]) -> FaceMotion | None:
        """The face motion, or None for a free end."""
        if self.free:
            return None
        return FaceMotion(face, translation=self.translation,
                          rotation=tuple(math.radians(a) for a in self.rotation_deg),  # type: ignore[arg-type]
                          centre=self.centre)


class AnalysisSpec(_Strict):
    """Quasi-static load stepping, or Newmark dynamics (β = 1/4, γ = 1/2)."""

    type: Literal["quasi_static", "dynamic"] = "quasi_static"
    steps: int = Field(default=10, ge=1, le=10_000)
    time_step: Positive = 0.01
    duration: Positive = 0.2
    ramp_time: Positive | None = None
    tolerance: float = Field(default=1e-8, gt=0, lt=1)
    max_iterations: int = Field(default=25, ge=1)


class OutputSpec(_Strict):
    """What to write."""

    vtu: bool = True
    png: bool = True
    samples_per_element: int = Field(default=2, ge=1, le=8)


class StressCase(_Strict):
    """A whole stress analysis."""

    # a plain file name: the outputs are <name>.vtu etc. inside the output folder
    name: str = Field(default="muscle", pattern=r"^[A-Za-z0-9][A-Za-z0-9._-]{0,99}$",
                      description="plain file name: letters, digits, '.', '_', '-'")
    muscle: MuscleSpec
    mesh: MeshSpec = MeshSpec()
    material: MaterialSpec = MaterialSpec()
    activation: float = Field(default=0.0, ge=0.0, le=1.0)
    origin: EndSpec = EndSpec()
    insertion: EndSpec = EndSpec()
    analysis: AnalysisSpec = AnalysisSpec()
    output: OutputSpec = OutputSpec()

    def problem(self) -> StressProblem:
        """Build the refined muscle and the stress problem."""
        muscle = self.muscle.build(self.name).refine(degree=self.mesh.degree,
                                                     elements=self.mesh.elements)
        supports = [m for m in (self.origin.motion("w0"),
                                self.insertion.motion("w1")) if m is not None]
        return StressProblem(muscle, self.material.build(), supports, activation=self.activation,
                             volumetric=self.mesh.volumetric)


def parse_case(data: object, *, source: str = "case") -> StressCase:
    """Validate a case from a mapping (e.g. loaded YAML).

    Raises:
        InputError: naming each bad field, its value and what is allowed.
    """
    from vitruvian.io.taskfile import validate

    return validate(StressCase, data, source, expected="a stress case: a mapping of fields")


def load_case(path: str | Path) -> StressCase:
    """Read and validate a YAML stress case.

    Raises:
        InputError: if the file is missing, is not YAML, or a field is invalid.
    """
    from vitruvian.io.atomic import read_data_file

    path = Path(path)
    data = read_data_file(path, what="stress case")
    return parse_case(data, source=str(path))


@dataclass(frozen=True)
class CaseOutcome:
    """What :func:`run_case` produced."""

    case: StressCase
    problem: StressProblem
    result: StressResult
    dynamics: DynamicResult | None
    files: dict[str, Path]
    summary: dict[str, float | int]


def run_case(case: StressCase, out_dir: str | Path, *,
             progress: Callable[[float, str], None] | None = None) -> CaseOutcome:
    """Solve a case and write ``<name>.vtu``, ``<name>_section.png`` and ``<name>_summary.json``.

    Args:
        case: The validated case.
        out_dir: Output folder (created).
        progress: ``progress(fraction, message)`` during the solve.

    Raises:
        NotConverged: if Newton fails; the last converged state is still written (its summary
            has ``"converged": false`` and the ``load_factor`` reached) before re-raising.
    """
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    problem = case.problem()
    options = NewtonOptions(tolerance=case.analysis.tolerance,
                            max_iterations=case.analysis.max_iterations)
    dynamics = None
    try:
        if case.analysis.type == "quasi_static":
            result = problem.solve_static(steps=case.analysis.steps, options=options,
                                          progress=progress)
        else:
            ramp = case.analysis.ramp_time or 0.5 * case.analysis.duration
            dynamics = problem.solve_dynamic(time_step=case.analysis.time_step,
                                             duration=case.analysis.duration,
                                             load=lambda t: min(1.0, t / ramp), options=options,
                                             progress=progress)
            result = dynamics.final
    except NotConverged as err:
        if isinstance(err.result, StressResult):
            _write(case, problem, err.result, out, converged=False)
        raise
    files, summary = _write(case, problem, result, out, converged=True)
    return CaseOutcome(case, problem, result, dynamics, files, summary)


def _write(case: StressCase, problem: StressProblem, result: StressResult, out: Path, *,
           converged: bool) -> tuple[dict[str, Path], dict[str, float | int]]:
    from vitruvian.io.atomic import atomic_path, inside_folder, write_text_atomic
    from vitruvian.tissue import output

    files: dict[str, Path] = {}
    if case.output.vtu:
        files["vtu"] = inside_folder(out, f"{case.name}.vtu", what="case name")
        with atomic_path(files["vtu"]) as temporary:
            output.write_vtu(temporary, problem, result,
                             per_element=case.output.samples_per_element)
    if case.output.png:
        files["png"] = inside_folder(out, f"{case.name}_section.png", what="case name")
        with atomic_path(files["png"]) as temporary:
            output.plot_section(temporary, problem, result,
                                title=case.name + ("" if converged else " (NOT CONVERGED)"))
    summary = output.summary(problem, result)
    summary["case"] = case.name  # type: ignore[assignment]
    summary["converged"] = converged
    summary["status"] = result.status.value  # type: ignore[assignment]
    files["summary"] = inside_folder(out, f"{case.name}_summary.json", what="case name")
    write_text_atomic(files["summary"], json.dumps(summary, indent=2) + "\n")
    return files, summary
