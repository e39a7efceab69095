"""Observed convergence rates (h and p) and IGA against scikit-fem linear elements.

Problem: quarter of a thick cylinder in plane strain, inner wall pushed out, outer wall free
(Lamé's thick-cylinder solution). The geometry is exact in NURBS; linear triangles
approximate the arcs by chords.
"""

from __future__ import annotations

import numpy as np
import pytest

from vitruvian.tissue.verify import thick_cylinder_displacement, verify_thick_cylinder

INNER, OUTER, DELTA = 1.0, 2.0, 1e-6
E, NU = 1.0e3, 0.3
MU, KAPPA = E / (2 * (1 + NU)), E / (3 * (1 - 2 * NU))


def _slope(h, error):
    return float(np.polyfit(np.log(h), np.log(error), 1)[0])


@pytest.mark.parametrize("degree", [2, 3])
def test_h_refinement_converges_at_rate_p_plus_one(degree):
    elements = [2, 4, 8]
    errors = [verify_thick_cylinder(degree, n, shear_modulus=MU, bulk_modulus=KAPPA).l2_error
              for n in elements]
    rate = _slope(1.0 / np.array(elements), errors)
    assert degree + 1 - 0.3 <= rate <= degree + 1 + 0.5, (degree, errors, rate)


def test_p_refinement_converges_exponentially():
    errors = [verify_thick_cylinder(p, 2, shear_modulus=MU, bulk_modulus=KAPPA).l2_error
              for p in (2, 3, 4)]
    ratios = np.array(errors[:-1]) / np.array(errors[1:])
    # log(error) falls linearly with p: every degree elevation gains a similar factor > 4
    assert np.all(ratios > 4.0), (errors, ratios)
    slope = np.polyfit([2, 3, 4], np.log(errors), 1)[0]
    assert slope < -1.5, (errors, slope)


def _skfem_linear_triangles(n):
    """P1 plane-strain solution of the same problem; returns (relative L2 error, free DOFs)."""
    skfem = pytest.importorskip("skfem")
    from skfem.models.elasticity import linear_elasticity

    polar = skfem.MeshTri.init_tensor(np.linspace(INNER, OUTER, n + 1),
                                      np.linspace(0.0, np.pi / 2, 2 * n + 1))
    r, t = polar.p
    mesh = skfem.MeshTri(np.vstack([r * np.cos(t), r * np.sin(t)]), polar.t)
    basis = skfem.Basis(mesh, skfem.ElementVector(skfem.ElementTriP1()))
    lam = KAPPA - 2 * MU / 3
    K = skfem.asm(linear_elasticity(lam, MU), basis)
    X, Y = mesh.p
    nodal = basis.nodal_dofs
    inner = np.isclose(np.hypot(X, Y), INNER)
    x = np.zeros(basis.N)
    x[nodal[0, inner]] = DELTA * X[inner] / INNER
    x[nodal[1, inner]] = DELTA * Y[inner] / INNER
    fixed = np.unique(np.concatenate([nodal[0, inner], nodal[1, inner],
                                      nodal[1, np.isclose(Y, 0.0)], nodal[0, np.isclose(X, 0.0)]]))
    x = skfem.solve(*skfem.condense(K, x=x, D=fixed))

    def exact(w):
        xx, yy = w.x
        rr = np.sqrt(xx**2 + yy**2)
        ur = thick_cylinder_displacement(rr, inner=INNER, outer=OUTER, wall_displacement=DELTA,
                                         shear_modulus=MU, bulk_modulus=KAPPA)
        return ur * xx / rr, ur * yy / rr

    @skfem.Functional
    def error2(w):
        ux, uy = exact(w)
        return (w["uh"][0] - ux) ** 2 + (w["uh"][1] - uy) ** 2

    @skfem.Functional
    def norm2(w):
        ux, uy = exact(w)
        return ux**2 + uy**2

    quadrature = skfem.Basis(mesh, skfem.ElementVector(skfem.ElementTriP1()), intorder=4)
    error = np.sqrt(error2.assemble(quadrature, uh=quadrature.interpolate(x))
                    / norm2.assemble(quadrature))
    return float(error), int(basis.N - fixed.size)


def test_iga_reaches_linear_fem_accuracy_with_far_fewer_dofs(record_property):
    fem = [_skfem_linear_triangles(n) for n in (8, 16, 32)]
    # linear triangles converge at rate 2 in L2 (a sanity check of the peer solution)
    assert 1.8 <= _slope(1.0 / np.array([8, 16, 32]), [e for e, _ in fem]) <= 2.2
    fem_error, fem_dofs = fem[-1]
    iga = None
    for n in (1, 2, 4, 8, 16):
        check = verify_thick_cylinder(2, n, shear_modulus=MU, bulk_modulus=KAPPA)
        if check.l2_error <= fem_error:
            iga = check
            break
    assert iga is not None
    report = (f"scikit-fem P1: L2 error {fem_error:.3e} with {fem_dofs} free DOFs; "
              f"IGA p=2 ({iga.elements}x{iga.elements} elements): {iga.l2_error:.3e} with "
              f"{iga.n_free_dofs} free DOFs ({fem_dofs / iga.n_free_dofs:.0f}x fewer)")
    record_property("iga_vs_skfem", report)
    print(report)
    assert iga.n_free_dofs * 5 <= fem_dofs, report
