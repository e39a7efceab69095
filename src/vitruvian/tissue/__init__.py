"""Muscle stress by NURBS isogeometric finite elements (Abdel-Malek et al. 2006, §9.2; Hughes,
Cottrell & Bazilevs 2005).

A muscle is a trivariate NURBS solid; the same rational basis carries the displacement
(isogeometric Galerkin FEM), in a total-Lagrangian large-strain formulation solved by Newton's
method, quasi-statically or with implicit Newmark (β = 1/4, γ = 1/2). The material is a nearly
incompressible neo-Hookean matrix plus Blemker et al. (2005) passive and active fibre terms
along the solid's w isocurves, with stiff tendon regions. SI units throughout.

Example::

    import vitruvian.tissue as vtt

    muscle = vtt.fusiform_muscle(length=0.30, belly_radius=0.018, tendon_radius=0.005,
                                 tendon_length=0.05).refine(degree=2, elements=(2, 2, 15))
    problem = vtt.StressProblem(muscle, vtt.MuscleMaterial(bulk_modulus=1e7),
                                supports=[vtt.FaceMotion("w0"), vtt.FaceMotion("w1")],
                                activation=1.0)
    result = problem.solve_static(steps=10)
    print(result.max_von_mises)                       # [Pa]
    vtt.write_vtu("out/biceps.vtu", problem, result)
    vtt.plot_section("out/biceps.png", problem, result)   # needs matplotlib

The package exports what that takes; the building blocks stay in their modules: NURBS solids and
``loft`` (:mod:`~vitruvian.tissue.nurbs`), more shapes (:mod:`~vitruvian.tissue.geometry`),
the material law (:mod:`~vitruvian.tissue.material`), stress fields
(:mod:`~vitruvian.tissue.stress`), case-file schema (:mod:`~vitruvian.tissue.case`) and the
closed-form checks (:mod:`~vitruvian.tissue.verify`).
"""

from __future__ import annotations

from vitruvian.tissue.boundary import FaceMotion
from vitruvian.tissue.case import CaseOutcome, load_case, run_case
from vitruvian.tissue.geometry import Muscle, fusiform_muscle, solid_for_muscle, strap_muscle
from vitruvian.tissue.material import MuscleMaterial
from vitruvian.tissue.output import plot_section, write_vtu
from vitruvian.tissue.results import DynamicResult, StressResult
from vitruvian.tissue.solve import NewtonOptions, StressProblem

__all__ = [
    "CaseOutcome",
    "DynamicResult",
    "FaceMotion",
    "Muscle",
    "MuscleMaterial",
    "NewtonOptions",
    "StressProblem",
    "StressResult",
    "fusiform_muscle",
    "load_case",
    "plot_section",
    "run_case",
    "solid_for_muscle",
    "strap_muscle",
    "write_vtu",
]
