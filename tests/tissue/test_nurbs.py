"""NURBS basis and solids: Cox–de Boor against scipy, exact circles, exact refinement."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.interpolate import BSpline

import vitruvian.tissue as vtt
from vitruvian.errors import ModelError
from vitruvian.tissue import basis
from vitruvian.tissue.assembly import Discretisation
from vitruvian.tissue.geometry import (
    block,
    disk_surface,
    fibre_directions,
    muscle_from_hill,
    quarter_annulus,
)
from vitruvian.tissue.nurbs import NurbsSolid


@pytest.fixture
def rng():
    return np.random.default_rng(20260514)


@pytest.mark.parametrize("degree", [1, 2, 3, 4])
def test_cox_de_boor_matches_scipy_bspline(degree, rng):
    interior = [0.2, 0.5, 0.5, 0.7] if degree >= 2 else [0.2, 0.5, 0.7]
    knots = np.concatenate([[0.0] * (degree + 1), interior, [1.0] * (degree + 1)])
    n = basis.n_functions(knots, degree)
    x = np.concatenate([rng.random(40), [0.0, 0.5, 1.0]])
    A = basis.collocation_matrix(knots, degree, x)
    expected = BSpline.design_matrix(x, knots, degree).toarray()
    np.testing.assert_allclose(A, expected, atol=1e-13)
    span, _, dN = basis.basis_and_derivative(knots, degree, x)
    for i in range(n):
        coefficients = np.zeros(n)
        coefficients[i] = 1.0
        derivative = BSpline(knots, coefficients, degree).derivative()(x)
        local = i - (span - degree)
        mine = np.where((local >= 0) & (local <= degree),
                        dN[np.arange(x.size), np.clip(local, 0, degree)], 0.0)
        np.testing.assert_allclose(mine, derivative, atol=1e-11)


def test_disk_edges_are_exact_circles():
    disk = disk_surface(0.02)
    t = np.linspace(0, 1, 101)
    for u, v in ((t, 0 * t), (t, 1 + 0 * t), (0 * t, t), (1 + 0 * t, t)):
        radius = np.hypot(*disk.evaluate(u, v)[:, :2].T)
        np.testing.assert_allclose(radius, 0.02, rtol=1e-14)


def test_quarter_annulus_arcs_are_exact_and_volume_is_right():
    a, b, h = 1.0, 2.0, 0.3
    solid = quarter_annulus(a, b, h).solid.refine(elevate=(0, 1, 0), subdivide=(3, 2, 1))
    t = np.linspace(0, 1, 57)
    for v, radius in ((0.0, a), (1.0, b)):
        X = solid.evaluate(t, v, 0.5)
        np.testing.assert_allclose(np.hypot(X[:, 0], X[:, 1]), radius, rtol=1e-14)
    disc = Discretisation(vtt.Muscle("a", solid), vtt.MuscleMaterial(), n_gauss=6)
    assert disc.volume == pytest.approx(np.pi * (b**2 - a**2) / 4 * h, rel=1e-8)


def test_rational_basis_is_a_partition_of_unity_and_reproduces_position(rng):
    muscle = vtt.fusiform_muscle(length=0.3, belly_radius=0.02, tendon_radius=0.005,
                                 tendon_length=0.05)
    solid = muscle.refine(degree=3, elements=(2, 3, 10)).solid
    u, v, w = rng.random((3, 200))
    index, R, dR = solid.basis(u, v, w)
    np.testing.assert_allclose(R.sum(axis=1), 1.0, atol=1e-13)
    np.testing.assert_allclose(dR.sum(axis=1), 0.0, atol=1e-10)
    X = np.einsum("na,nac->nc", R, solid.control_points.reshape(-1, 3)[index])
    np.testing.assert_allclose(X, solid.evaluate(u, v, w), atol=1e-15)


def test_geometric_jacobian_matches_central_differences(rng):
    solid = vtt.fusiform_muscle(length=0.3, belly_radius=0.02, tendon_radius=0.005,
                                tendon_length=0.05).solid
    u, v, w = 0.1 + 0.8 * rng.random((3, 20))
    h = 1e-6
    J = solid.jacobian(u, v, w)
    for axis in range(3):
        plus = [u, v, w]
        minus = [u, v, w]
        plus[axis] = plus[axis] + h
        minus[axis] = minus[axis] - h
        fd = (solid.evaluate(*plus) - solid.evaluate(*minus)) / (2 * h)
        np.testing.assert_allclose(J[:, :, axis], fd, atol=1e-8)


@pytest.mark.parametrize("elevate,subdivide", [(0, 3), (1, 1), (2, 2), ((1, 0, 2), (2, 3, 1))])
def test_refinement_keeps_the_geometry_exactly(elevate, subdivide, rng):
    coarse = vtt.fusiform_muscle(length=0.3, belly_radius=0.02, tendon_radius=0.006,
                                 tendon_length=0.04).solid
    fine = coarse.refine(elevate=elevate, subdivide=subdivide)
    assert fine.n_control_points > coarse.n_control_points
    u, v, w = rng.random((3, 300))
    np.testing.assert_allclose(fine.evaluate(u, v, w), coarse.evaluate(u, v, w), atol=1e-14)


def test_fusiform_muscle_has_the_requested_size():
    muscle = vtt.fusiform_muscle(length=0.3, belly_radius=0.018, tendon_radius=0.005,
                                 tendon_length=0.05)
    solid = muscle.solid
    t = np.linspace(0, 1, 41)
    mid = solid.evaluate(t, 0.0, 0.5)  # boundary arc at mid-length
    np.testing.assert_allclose(np.hypot(mid[:, 0], mid[:, 1]), 0.018, rtol=1e-12)
    np.testing.assert_allclose(mid[:, 2], 0.15, atol=1e-15)
    end = solid.evaluate(t, 1.0, 0.1)  # inside the origin tendon
    np.testing.assert_allclose(np.hypot(end[:, 0], end[:, 1]), 0.005, rtol=1e-12)
    assert solid.evaluate(0.5, 0.5, 1.0)[2] == pytest.approx(0.3)
    # fibres (w isocurves) run along the axis on the axis
    a0 = fibre_directions(solid, [0.5], [0.5], [0.3])
    np.testing.assert_allclose(a0, [[0.0, 0.0, 1.0]], atol=1e-12)
    assert muscle.is_tendon([0.05, 0.5, 0.95]).tolist() == [True, False, True]


def test_strap_volume_and_muscle_from_hill_size():
    strap = vtt.strap_muscle(length=0.2, width=0.04, thickness=0.01, tendon_length=0.02)
    disc = Discretisation(strap.refine(degree=2, elements=(2, 2, 6)), vtt.MuscleMaterial())
    assert disc.volume == pytest.approx(0.2 * 0.04 * 0.01, rel=1e-12)
    muscle = muscle_from_hill(max_isometric_force=300.0, optimal_fibre_length=0.12,
                              tendon_slack_length=0.20)
    belly = muscle.solid.evaluate(np.linspace(0, 1, 9), 0.0, 0.5)
    area = np.pi * np.hypot(belly[:, 0], belly[:, 1]).mean() ** 2
    assert area == pytest.approx(300.0 / 3e5, rel=1e-9)
    assert muscle.length == pytest.approx(0.32)


def test_bad_geometry_is_reported_clearly():
    with pytest.raises(ModelError, match="tendon_radius 0.03 m must be below belly_radius"):
        vtt.fusiform_muscle(length=0.3, belly_radius=0.02, tendon_radius=0.03, tendon_length=0.05)
    with pytest.raises(ModelError, match="length must be a positive length"):
        vtt.fusiform_muscle(length=-0.3, belly_radius=0.02, tendon_radius=0.005, tendon_length=0.05)
    with pytest.raises(ModelError, match="knots must be non-decreasing"):
        basis.check_knots([0, 0, 1, 0.5, 1, 1], 1)
    with pytest.raises(ModelError, match="weights must be positive"):
        solid = block().solid
        NurbsSolid(solid.knots, solid.degrees, solid.control_points, -solid.weights)


def test_every_muscle_of_the_upper_extremity_model_can_be_meshed():
    from vitruvian.model import Model
    from vitruvian.muscles.upper_extremity import upper_extremity

    model = upper_extremity(Model.from_anthropometry(stature=1.75, body_mass=72.0, sex="male"))
    for line in model.muscles:
        known_lengths = line.optimal_fiber_length > 0
        muscle = vtt.solid_for_muscle(line, length=None if known_lengths else 0.25)
        belly = muscle.solid.evaluate(np.linspace(0, 1, 9), 0.0, 0.5)
        area = np.pi * np.hypot(belly[:, 0], belly[:, 1]).mean() ** 2
        expected = line.pcsa if line.pcsa > 0 else line.max_isometric_force / 3e5
        assert area == pytest.approx(expected, rel=1e-9), line.name
        total = line.optimal_fiber_length + line.tendon_slack_length if known_lengths else 0.25
        assert muscle.length == pytest.approx(total)
        Discretisation(muscle.refine(degree=2, elements=(1, 1, 5)), vtt.MuscleMaterial())
    assert len(model.muscles) >= 30
    with pytest.raises(ModelError, match=r"muscle 'trapezius_upper': a solid needs"):
        vtt.solid_for_muscle(model.muscles[0])
