"""IGA solver: uniaxial closed form, patch test, consistent tangent, Newmark energy, failures."""

from __future__ import annotations

import numpy as np
import pytest
import scipy.linalg

import vitruvian as vt
import vitruvian.tissue as vtt
from vitruvian.errors import ModelError, NotConverged, ProblemError
from vitruvian.tissue.assembly import Discretisation
from vitruvian.tissue.geometry import block
from vitruvian.tissue.nurbs import NurbsSolid
from vitruvian.tissue.verify import verify_uniaxial


@pytest.fixture
def rng():
    return np.random.default_rng(11)


@pytest.mark.parametrize("stretch", [0.8, 1.2, 1.5, 2.0])
def test_uniaxial_stretch_matches_the_closed_form(stretch):
    mu, kappa = 1.0e3, 1.0e6
    check = verify_uniaxial(stretch, shear_modulus=mu, bulk_modulus=kappa)
    # Independent of our closed-form helper: the incompressible formula μ(λ² − 1/λ) is within
    # 0.5 % at κ/μ = 1000, and the nearly incompressible closed form within 0.1 %.
    assert check.relative_error < 1e-3
    assert check.sigma_computed == pytest.approx(mu * (stretch**2 - 1 / stretch), rel=5e-3)
    assert check.lateral_stretch_computed == pytest.approx(stretch**-0.5, rel=1e-3)


def _distorted_block(rng, weight_variation):
    solid = block((1.0, 0.8, 1.2)).solid.refine(elevate=1, subdivide=2)
    P = np.array(solid.control_points)
    W = np.array(solid.weights)
    interior = (slice(1, -1),) * 3
    P[interior] += 0.05 * rng.standard_normal(P[interior].shape)
    W[interior] *= 1 + weight_variation * rng.random(W[interior].shape)
    return vtt.Muscle("patch", NurbsSolid(solid.knots, solid.degrees, P, W))


@pytest.mark.parametrize(
    "scale,weight_variation,n_gauss,atol,volumetric",
    [
        (1e-6, 0.0, None, 1e-18, "pointwise"),  # small strain, polynomial (B-spline) map: exact
        (0.25, 0.0, None, 1e-13, "pointwise"),  # large strain, polynomial map: exact
        (0.25, 0.0, None, 1e-13, "linear_pressure"),
        (0.25, 0.3, 8, 1e-10, "pointwise"),     # rational weights: exact up to quadrature
    ],
)
def test_patch_test_reproduces_an_affine_field(scale, weight_variation, n_gauss, atol, volumetric,
                                               rng):
    """Distorted block, u = H X + b on all faces: interior control points must follow."""
    muscle = _distorted_block(rng, weight_variation)
    H = scale * np.array([[0.3, 0.1, -0.2], [0.05, -0.1, 0.15], [0.2, 0.0, 0.25]])
    b = np.array([0.01, -0.02, 0.03]) * scale
    supports = [vtt.FaceMotion(face, translation=tuple(b), gradient=tuple(map(tuple, H)),
                               centre=(0.0, 0.0, 0.0))
                for face in ("u0", "u1", "v0", "v1", "w0", "w1")]
    problem = vtt.StressProblem(muscle, vtt.MuscleMaterial.neo_hookean(1e3, 1e5), supports,
                                n_gauss=n_gauss, volumetric=volumetric)
    result = problem.solve_static(steps=2, options=vtt.NewtonOptions(tolerance=1e-12))
    P = muscle.solid.control_points.reshape(-1, 3)
    assert result.n_free_dofs == 24
    np.testing.assert_allclose(result.displacement, P @ H.T + b, rtol=0, atol=atol + 1e-12 * scale)
    sigma = result.field.cauchy
    np.testing.assert_allclose(sigma, np.broadcast_to(sigma[0], sigma.shape),
                               atol=1e-6 * np.abs(sigma).max())


@pytest.mark.parametrize("volumetric", ["pointwise", "linear_pressure", "mean_dilatation"])
def test_assembled_tangent_matches_finite_differences_of_the_residual(volumetric, rng):
    muscle = vtt.fusiform_muscle(length=0.1, belly_radius=0.01, tendon_radius=0.004,
                                 tendon_length=0.02).refine(degree=2, elements=(2, 2, 5))
    disc = Discretisation(muscle, vtt.MuscleMaterial(bulk_modulus=1e6, tendon_modulus=1e7),
                          volumetric=volumetric)
    u = 2e-4 * rng.standard_normal(disc.n_dofs)
    _, f, K, _ = disc.assemble(u, 0.8)
    du = 1e-9 * rng.standard_normal(disc.n_dofs)
    ep, fp, _, _ = disc.assemble(u + du, 0.8, tangent=False)
    em, fm, _, _ = disc.assemble(u - du, 0.8, tangent=False)
    np.testing.assert_allclose((fp - fm) / 2, K @ du, atol=1e-6 * np.abs(K @ du).max())
    assert (ep - em) / 2 == pytest.approx(f @ du, rel=1e-6)
    assert abs(K - K.T).max() <= 1e-9 * abs(K).max()


@pytest.mark.slow
def test_newmark_conserves_energy_of_an_undamped_vibration():
    """Average-acceleration Newmark: energy constant within 1 % over 100 periods."""
    muscle = block((0.2, 0.2, 1.0)).refine(degree=2, elements=(1, 1, 2))
    material = vtt.MuscleMaterial.neo_hookean(1e4, 1e5, density=1000.0)
    problem = vtt.StressProblem(muscle, material, [vtt.FaceMotion("w0")])
    disc, free = problem.discretisation, problem.free
    _, _, K, _ = disc.assemble(np.zeros(disc.n_dofs), 0.0)
    M = disc.mass_matrix()
    omega2 = scipy.linalg.eigh(K[free][:, free].toarray(), M[free][:, free].toarray(),
                               eigvals_only=True)
    period = 2 * np.pi / np.sqrt(omega2[0])
    z = muscle.solid.control_points.reshape(-1, 3)[:, 2]
    v0 = np.zeros((disc.n_control_points, 3))
    v0[:, 0] = 1e-3 * z  # sway of the free end, small amplitude
    result = problem.solve_dynamic(time_step=period / 10, duration=100 * period, load=lambda t: 0.0,
                                   initial_velocity=v0)
    total = result.total_energy
    assert len(result.times) == 1001
    assert np.abs(total - total[0]).max() <= 0.01 * total[0]
    # the energy really sloshes between kinetic and strain (a vibration, not a rest state)
    assert result.strain_energy.max() > 0.5 * total[0]


def test_diverging_newton_reports_step_and_residual():
    muscle = block().refine(degree=2, elements=(1, 1, 1))
    problem = vtt.StressProblem(muscle, vtt.MuscleMaterial.neo_hookean(1e3, 1e6),
                                [vtt.FaceMotion("w0"),
                                 vtt.FaceMotion("w1", translation=(0.0, 0.0, 2.0))])
    options = vtt.NewtonOptions(max_iterations=1, max_step_cuts=1)
    with pytest.raises(NotConverged, match=r"load step 1 .*residual [0-9.e+-]+ N") as info:
        problem.solve_static(steps=1, options=options)
    assert info.value.result.load_factor == 0.0  # the last converged state, not a wrong answer
    assert info.value.result.status is vt.Status.FAILED and not info.value.result.status.ok


def test_inverted_solid_is_rejected():
    solid = block().solid
    P = np.array(solid.control_points)
    P[..., 0] *= -1.0  # mirror: left-handed parametrisation
    muscle = vtt.Muscle("mirrored", NurbsSolid(solid.knots, solid.degrees, P, solid.weights))
    with pytest.raises(ModelError, match=r"inverted or degenerate .*det\(dX/d\(u,v,w\)\)"):
        vtt.StressProblem(muscle, vtt.MuscleMaterial(), [vtt.FaceMotion("w0")])


def test_boundary_condition_mistakes_are_reported():
    muscle = block().refine(degree=1, elements=(1, 1, 1))
    with pytest.raises(ProblemError, match="supports is empty"):
        vtt.StressProblem(muscle, vtt.MuscleMaterial(), [])
    with pytest.raises(ProblemError, match="not a face"):
        vtt.FaceMotion("top")  # type: ignore[arg-type]
    with pytest.raises(ProblemError, match="supports disagree"):
        vtt.StressProblem(muscle, vtt.MuscleMaterial(),
                          [vtt.FaceMotion("w0"), vtt.FaceMotion("u0", translation=(0.1, 0, 0))])
