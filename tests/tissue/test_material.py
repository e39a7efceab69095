"""Muscle law: published fibre-stress values, closed forms, and exact derivatives."""

from __future__ import annotations

import numpy as np
import pytest

import vitruvian.tissue as vtt
from vitruvian.errors import ModelError, ProblemError
from vitruvian.tissue.geometry import block
from vitruvian.tissue.material import (
    active_force_length,
    evaluate_law,
    evaluate_stress,
    fibre_stress,
    green_strain_voigt,
    passive_force_length,
    voigt_to_tensor,
)
from vitruvian.tissue.verify import uniaxial_closed_form


@pytest.fixture
def rng():
    return np.random.default_rng(7)


# Fibre Cauchy stress [kPa] with the Blemker et al. (2005) constants, evaluated by hand.
FIBRE_TABLE = [  # stretch, alpha = 0, alpha = 1
    (0.8, 0.0, 201.6),
    (1.0, 0.0, 300.0),
    (1.2, 49.4, 351.8),
    (1.4, 273.3, 424.5),
    (1.5, 500.9, 541.4),
]


@pytest.mark.parametrize("stretch,passive,active", FIBRE_TABLE)
def test_fibre_stress_matches_the_blemker_table(stretch, passive, active):
    zero_below = vtt.MuscleMaterial(passive_below_optimal="zero")  # the table's convention
    assert fibre_stress(stretch, 0.0, zero_below) / 1e3 == pytest.approx(passive, abs=0.06)
    assert fibre_stress(stretch, 1.0, zero_below) / 1e3 == pytest.approx(active, abs=0.06)
    if stretch >= 1.0:  # the default (FEBio) form differs only below the optimal stretch
        assert fibre_stress(stretch, 1.0) / 1e3 == pytest.approx(active, abs=0.06)


def test_default_passive_curve_is_smooth_through_the_optimal_stretch():
    material = vtt.MuscleMaterial()
    h = 1e-6
    f = passive_force_length(np.array([1 - h, 1.0, 1 + h]), material)
    assert f[1] == 0.0
    slope = material.passive_scale * material.passive_exponent
    assert (f[1] - f[0]) / h == pytest.approx(slope, rel=1e-4)
    assert (f[2] - f[1]) / h == pytest.approx(slope, rel=1e-4)
    assert passive_force_length(0.8, material) < 0  # small compressive passive stress


def test_active_curve_peaks_at_optimal_length_and_vanishes_outside():
    rho = np.array([0.3, 0.4, 0.5, 1.0, 1.5, 1.6, 1.8])
    np.testing.assert_allclose(active_force_length(rho), [0, 0, 0.09, 1.0, 0.09, 0, 0],
                               atol=1e-12)


def _cauchy(F, material, activation=0.0, tendon=0.0, fibre=(0.0, 0.0, 1.0)):
    F = np.asarray(F, dtype=float)[None]
    params = material.parameters(activation, tendon)
    _, S = evaluate_stress(green_strain_voigt(F), np.array([fibre], dtype=float), params)
    S = voigt_to_tensor(S)[0]
    return F[0] @ S @ F[0].T / np.linalg.det(F[0])


def test_simple_shear_of_neo_hookean_matrix_matches_closed_form():
    mu, gamma = 1.0e3, 0.4
    material = vtt.MuscleMaterial.neo_hookean(mu, 1e9)
    F = np.eye(3)
    F[0, 1] = gamma  # isochoric: J = 1 exactly
    sigma = _cauchy(F, material)
    assert sigma[0, 1] == pytest.approx(mu * gamma, rel=1e-9)
    assert sigma[0, 0] - sigma[1, 1] == pytest.approx(mu * gamma**2, rel=1e-9)
    assert sigma[1, 1] - sigma[2, 2] == pytest.approx(0.0, abs=1e-9)


def test_isochoric_fibre_stretch_gives_the_fibre_stress_deviator():
    """σ = σ_f dev(a⊗a) + μ dev(b) for an isochoric stretch along the fibre (J = 1)."""
    material = vtt.MuscleMaterial()
    lam = 1.2
    F = np.diag([lam**-0.5, lam**-0.5, lam])
    sigma = _cauchy(F, material, activation=0.6)
    sigma_f = float(fibre_stress(lam, 0.6, material))
    b = F @ F.T
    expected_diff = sigma_f + material.shear_modulus * (b[2, 2] - b[0, 0])
    assert sigma[2, 2] - sigma[0, 0] == pytest.approx(expected_diff, rel=1e-9)


@pytest.mark.parametrize("tendon,activation", [(0.0, 0.0), (0.0, 0.7), (1.0, 0.0)])
def test_stress_and_tangent_are_exact_derivatives(tendon, activation, rng):
    material = vtt.MuscleMaterial(bulk_modulus=1e5, passive_below_optimal="zero")
    F = np.eye(3) + 0.15 * rng.standard_normal((3, 3))
    a0 = rng.standard_normal(3)
    a0 /= np.linalg.norm(a0)
    E = green_strain_voigt(F[None])
    params = material.parameters(activation, tendon)
    _, S, D = evaluate_law(E, a0[None], params)
    h = 1e-7
    for k in range(6):
        step = np.zeros((1, 6))
        step[0, k] = h
        Wp, Sp = evaluate_stress(E + step, a0[None], params)
        Wm, Sm = evaluate_stress(E - step, a0[None], params)
        assert (Wp - Wm)[0] / (2 * h) == pytest.approx(S[0, k], rel=1e-5, abs=1e-3)
        np.testing.assert_allclose((Sp - Sm)[0] / (2 * h), D[0, :, k], rtol=1e-5,
                                   atol=1e-6 * np.abs(D).max())
    np.testing.assert_allclose(D[0], D[0].T, rtol=1e-10, atol=1e-8 * np.abs(D).max())


def test_uniaxial_closed_form_matches_the_reference_table():
    # Closed form of the uniaxial stretch (uniaxial_closed_form's equations): μ = 1 kPa, λ =
    # 1.5, σ11 [Pa] for κ = 1e4 .. 1e7 Pa.
    table = {1e4: 1435.2, 1e5: 1566.2, 1e6: 1581.6, 1e7: 1583.2}
    for kappa, sigma in table.items():
        computed, _ = uniaxial_closed_form(1.5, 1e3, kappa)
        assert computed == pytest.approx(sigma, abs=0.06)
    incompressible = 1e3 * (1.5**2 - 1 / 1.5)
    assert uniaxial_closed_form(1.5, 1e3, 1e12)[0] == pytest.approx(incompressible, rel=1e-6)


@pytest.mark.parametrize("field", ["shear_modulus", "bulk_modulus", "tendon_modulus", "density"])
def test_non_positive_moduli_are_rejected_by_name(field):
    with pytest.raises(ModelError, match=rf"{field} must be finite and"):
        vtt.MuscleMaterial(**{field: -1.0})


@pytest.mark.parametrize("activation", [-0.1, 1.5, float("nan")])
def test_activation_outside_unit_interval_is_rejected(activation):
    with pytest.raises(ProblemError, match=r"activation must be in \[0, 1\]"):
        fibre_stress(1.0, activation)
    muscle = block().refine(degree=1, elements=(1, 1, 1))
    with pytest.raises(ProblemError, match=r"activation must be in \[0, 1\]"):
        vtt.StressProblem(muscle, vtt.MuscleMaterial(), [vtt.FaceMotion("w0")],
                          activation=activation)
