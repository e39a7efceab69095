"""Benchmark: muscle stress by NURBS isogeometric FEM (vitruvian.tissue).

1. The biceps full-activation quasi-static solve (examples/stress/biceps_active.yaml):
   median wall time over a few runs, DOFs, load steps and Newton iterations (budget: 30 s).
2. FE assembly (residual + consistent tangent, and residual only) against the number of DOFs.
3. IGA against scikit-fem linear triangles on the plane-strain thick cylinder (Lamé):
   relative L2 displacement error and free DOFs.

Run: make bench   (or .venv/bin/python benchmarks/bench_tissue.py)
"""

from __future__ import annotations

import statistics
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from _machine import machine_report, markdown_table

import vitruvian.tissue as vtt
from vitruvian.tissue.assembly import Discretisation
from vitruvian.tissue.verify import thick_cylinder_displacement, verify_thick_cylinder

ROOT = Path(__file__).resolve().parents[1]


def timed(fn, repeats: int) -> tuple[float, float, object]:
    times, out = [], None
    for _ in range(repeats):
        t0 = time.perf_counter()
        out = fn()
        times.append(time.perf_counter() - t0)
    times.sort()
    p90 = times[min(len(times) - 1, round(0.9 * (len(times) - 1)))]
    return statistics.median(times), p90, out


def biceps_table() -> str:
    rows = []
    for name in ("biceps_active", "biceps_passive"):
        case = vtt.load_case(ROOT / "examples" / "stress" / f"{name}.yaml")

        def solve(case=case):
            problem = case.problem()
            return problem.solve_static(steps=case.analysis.steps)

        median, p90, result = timed(solve, 3)
        field = result.field
        rows.append([
            name, result.n_dofs, result.n_free_dofs, result.steps, result.newton_iterations,
            f"{median:.2f}", f"{p90:.2f}",
            f"{field.von_mises[field.tendon].max() / 1e3:.0f}",
            f"{field.von_mises[~field.tendon].max() / 1e3:.0f}",
        ])
    return markdown_table(
        ["case (mesh 2x2x15, p=2)", "DOFs", "free DOFs", "load steps", "Newton iterations",
         "median [s]", "p90 [s]", "peak vM tendon [kPa]", "peak vM belly [kPa]"], rows)


def assembly_table() -> str:
    rows = []
    base = vtt.fusiform_muscle(length=0.3, belly_radius=0.018, tendon_radius=0.005,
                               tendon_length=0.05)
    rng = np.random.default_rng(3)
    for degree, elements in ((2, (2, 2, 15)), (2, (3, 3, 30)), (2, (4, 4, 45)), (3, (2, 2, 15)),
                             (3, (3, 3, 30))):
        muscle = base.refine(degree=degree, elements=elements)
        disc = Discretisation(muscle, vtt.MuscleMaterial())
        u = 1e-6 * rng.standard_normal(disc.n_dofs)  # small: no element may invert
        disc.assemble(u, 1.0)  # warm-up (CasADi map for this size)
        full, _, _ = timed(lambda disc=disc, u=u: disc.assemble(u, 1.0), 5)
        residual, _, _ = timed(lambda disc=disc, u=u: disc.assemble(u, 1.0, tangent=False), 5)
        rows.append([degree, "x".join(map(str, elements)), disc.n_elements, disc.n_dofs,
                     disc.n_elements * disc.n_gauss, disc.nnz, f"{1e3 * full:.1f}",
                     f"{1e3 * residual:.1f}"])
    return markdown_table(
        ["degree", "elements", "n_el", "DOFs", "Gauss points", "nnz(K)", "residual+tangent [ms]",
         "residual only [ms]"], rows)


def skfem_error(n: int) -> tuple[float, int]:
    import skfem
    from skfem.models.elasticity import linear_elasticity

    inner, outer, delta = 1.0, 2.0, 1e-6
    mu, kappa = 1e3 / 2.6, 1e3 / 1.2
    polar = skfem.MeshTri.init_tensor(np.linspace(inner, outer, n + 1),
                                      np.linspace(0, np.pi / 2, 2 * n + 1))
    r, t = polar.p
    mesh = skfem.MeshTri(np.vstack([r * np.cos(t), r * np.sin(t)]), polar.t)
    basis = skfem.Basis(mesh, skfem.ElementVector(skfem.ElementTriP1()))
    K = skfem.asm(linear_elasticity(kappa - 2 * mu / 3, mu), basis)
    X, Y = mesh.p
    nodal = basis.nodal_dofs
    on_inner = np.isclose(np.hypot(X, Y), inner)
    x = np.zeros(basis.N)
    x[nodal[0, on_inner]] = delta * X[on_inner]
    x[nodal[1, on_inner]] = delta * Y[on_inner]
    fixed = np.unique(np.concatenate([nodal[0, on_inner], nodal[1, on_inner],
                                      nodal[1, np.isclose(Y, 0)], nodal[0, np.isclose(X, 0)]]))
    x = skfem.solve(*skfem.condense(K, x=x, D=fixed))

    def exact(w):
        rr = np.sqrt(w.x[0] ** 2 + w.x[1] ** 2)
        ur = thick_cylinder_displacement(rr, inner=inner, outer=outer, wall_displacement=delta,
                                         shear_modulus=mu, bulk_modulus=kappa)
        return ur * w.x[0] / rr, ur * w.x[1] / rr

    @skfem.Functional
    def error2(w):
        ux, uy = exact(w)
        return (w["uh"][0] - ux) ** 2 + (w["uh"][1] - uy) ** 2

    @skfem.Functional
    def norm2(w):
        ux, uy = exact(w)
        return ux**2 + uy**2

    q = skfem.Basis(mesh, skfem.ElementVector(skfem.ElementTriP1()), intorder=4)
    error = np.sqrt(error2.assemble(q, uh=q.interpolate(x)) / norm2.assemble(q))
    return float(error), int(basis.N - fixed.size)


def comparison_table() -> str:
    rows = []
    for degree, n in ((2, 2), (2, 4), (2, 8), (3, 2), (3, 4), (3, 8)):
        t0 = time.perf_counter()
        check = verify_thick_cylinder(degree, n)
        rows.append([f"IGA NURBS p={degree}", f"{n}x{n}", check.n_free_dofs,
                     f"{check.l2_error:.2e}",
                     f"{time.perf_counter() - t0:.2f}"])
    try:
        for n in (8, 16, 32, 64):
            t0 = time.perf_counter()
            error, dofs = skfem_error(n)
            rows.append(["scikit-fem P1 triangles", f"{n}x{2 * n}", dofs, f"{error:.2e}",
                         f"{time.perf_counter() - t0:.2f}"])
    except ImportError:
        rows.append(["scikit-fem P1 triangles", "not installed", "", "", ""])
    return markdown_table(["method", "mesh", "free DOFs", "relative L2 error", "time [s]"], rows)


def main() -> None:
    print("## vitruvian.tissue: muscle stress by NURBS isogeometric FEM\n")
    print("### Biceps quasi-static solves (median of 3)\n")
    print(biceps_table())
    print("\n### Assembly time against DOFs (median of 5)\n")
    print(assembly_table())
    print("\n### Thick cylinder (plane strain, Lamé): IGA vs scikit-fem linear elements\n")
    print("IGA DOFs count both control layers of the 3-D slab (the 2-D equivalent is half).\n")
    print(comparison_table())
    print()
    print(machine_report(("skfem",)))


if __name__ == "__main__":
    main()
