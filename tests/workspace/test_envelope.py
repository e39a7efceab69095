"""Reach envelopes: planar 2R closed form, the 21-DOF chain, the library, bad input."""

import math

import numpy as np
import pytest

import vitruvian as vt
from vitruvian import workspace as ws
from vitruvian.errors import InputError, UnknownNameError
from vitruvian.workspace.chain import PlanarArm
from vitruvian.workspace.envelope import (
    analytic_2r_boundary,
    augmented_jacobian,
    boundary_gaps,
    distance_to_points,
    limit_patches,
    planar_2r_area,
    rank_deficiency,
    sample_joints,
)
from vitruvian.workspace.grid import box_grid

L1, L2, Q1, Q2U = 0.3, 0.25, (0.0, math.pi / 2), 2 * math.pi / 3


@pytest.fixture(scope="module")
def arm():
    return PlanarArm((L1, L2), (Q1[0], 0.0), (Q1[1], Q2U))


@pytest.fixture(scope="module")
def arm_env(arm):
    return ws.reach_envelope(arm, resolution=0.002, samples=400_000, refine=0, seed=1)


def test_planar_area_matches_closed_form(arm_env):
    exact = planar_2r_area(L1, L2, Q1, Q2U)
    assert exact == pytest.approx(0.17671, abs=1e-5)
    # voxel discretisation adds about half a cell along the perimeter (~1.5 %)
    assert arm_env.volume == pytest.approx(exact, rel=0.025)


def test_planar_sampled_boundary_on_closed_form(arm_env):
    ana = analytic_2r_boundary(L1, L2, Q1, Q2U)
    assert distance_to_points(arm_env.boundary_points, ana).max() < 2 * 0.002
    assert distance_to_points(arm_env.vertices, ana).max() < 2 * 0.002
    assert distance_to_points(ana, arm_env.boundary_points).max() < 4 * 0.002


def test_planar_limit_patches_are_the_closed_form(arm, arm_env):
    lp = limit_patches(arm, envelope=arm_env)
    ana = analytic_2r_boundary(L1, L2, Q1, Q2U)
    assert distance_to_points(lp.points, ana).max() < 1e-3       # every patch point on it
    assert distance_to_points(ana, lp.points).max() < 5e-3       # and all four pieces found
    assert lp.deficiency.max() < 1e-9                            # H_q* singular on them


def test_augmented_jacobian_shape_and_rank():
    J = np.arange(12.0).reshape(3, 4)
    H = augmented_jacobian(J, np.zeros(4), -np.ones(4), np.ones(4))
    assert H.shape == (7, 8)
    np.testing.assert_allclose(H[3:, :4], np.eye(4))
    H = augmented_jacobian(J, np.ones(4), -np.ones(4), np.ones(4))   # all at limits
    assert np.linalg.matrix_rank(H) < 7


@pytest.fixture(scope="module")
def human():
    model = vt.Model.from_anthropometry(sex="male", percentile=50)
    chain = ws.chain_from_spec(model, "spine,right_arm")
    return chain, ws.cached_envelope(chain)


def test_21dof_random_postures_inside(human):
    chain, env = human
    assert chain.n == 21
    x = np.random.default_rng(2024).uniform(chain.lower, chain.upper, (3000, 21))
    assert env.contains(chain.fk(x)).mean() >= 0.99


def test_21dof_beyond_max_reach_outside(human):
    _, env = human
    dirs = ws.chain.fibonacci_directions(200)
    far = env.anchor + dirs * (env.max_reach() + 0.1)
    assert not env.contains(far).any()


def test_21dof_ray_boundary_is_rank_deficient(human):
    chain, _ = human
    rb = ws.ray_boundary(chain, directions=12)
    x = np.random.default_rng(3).uniform(chain.lower, chain.upper, (12, 21))
    interior = np.array([rank_deficiency(chain, v) for v in x])
    assert np.median(rb.deficiency) < 1e-3 < np.median(interior)


def test_21dof_singular_and_sampled_boundaries_agree(human):
    """The two independent constructions agree within 2 cm along rays from the shoulder:
    IPOPT ray maximisation (rank-deficient H_q*) against joint sampling + boundary growth
    (no Jacobian, no optimiser), compared at the sampled voxel centres."""
    chain, env = human
    rb = ws.ray_boundary(chain, directions=40)
    assert len(rb.points) == 40 and np.median(rb.deficiency) < 1e-3
    gaps = np.abs(boundary_gaps(env, rb))
    # measured: median 0.7 cm, 95th percentile 1.7 cm, largest 2.9 cm
    assert np.median(gaps) < 0.01
    assert np.percentile(gaps, 95) < 0.02
    assert gaps.max() < 0.04
    # the sampled boundary points are reachable postures, so none lies far beyond the
    # Jacobian boundary along its ray
    rel = env.boundary_points - rb.centre
    for d, t in zip(rb.directions, rb.distance, strict=True):
        along = rel @ d
        near = np.linalg.norm(rel - along[:, None] * d, axis=1) < 0.01
        assert not near.any() or along[near].max() < t + 0.005


def test_plain_sampling_misses_the_boundary_growth_finds_it(human):
    """Without boundary growth, sampling stays centimetres inside the Jacobian boundary
    (the gap the growth closes) — the agreement above is not a tautology."""
    chain, env = human
    rb = ws.ray_boundary(chain, directions=12, starts=2, neighbours=0)
    plain = ws.reach_envelope(chain, samples=50_000, refine=0)
    assert np.median(boundary_gaps(plain, rb)) > 0.04
    assert np.median(boundary_gaps(env, rb)) < 0.01


def test_serial_map_matches_tree_kinematics():
    model = vt.Model.from_anthropometry(sex="female", percentile=5)
    for spec, posture in (("spine,right_arm", "standing"), ("left_arm", "seated"),
                          ("spine,left_arm", "seated")):
        chain = ws.chain_from_spec(model, spec, posture=posture)
        assert chain.serial is not None
        x = sample_joints(chain, 300, seed=7)
        np.testing.assert_allclose(chain.fk(x), chain.fk_tree(x), atol=1e-12)
        p, J = chain.jacobians(x[:20])
        np.testing.assert_allclose(p, chain.fk_tree(x[:20]), atol=1e-12)
        for k in range(20):
            np.testing.assert_allclose(J[k], chain.jacobian(x[k]), atol=1e-12)


def test_growth_reaches_the_planar_closed_form(arm):
    """Uniform samples (no limit bias) leave gaps along the closed-form boundary; growth
    closes them."""
    ana = analytic_2r_boundary(L1, L2, Q1, Q2U)
    h = 0.005
    kw = {"resolution": h, "samples": 3000, "limit_probability": 0.0, "seed": 3}
    plain = ws.reach_envelope(arm, refine=0, **kw)
    grown = ws.reach_envelope(arm, refine=40, **kw)
    assert distance_to_points(ana, plain.boundary_points).max() > 2 * h
    assert distance_to_points(ana, grown.boundary_points).max() < 2 * h
    assert distance_to_points(grown.boundary_points, ana).max() < 2 * h
    # a half-cell band along the perimeter (~3 %) comes on top of the exact area
    assert grown.volume == pytest.approx(planar_2r_area(L1, L2, Q1, Q2U), rel=0.05)


def test_is_reachable_and_mesh():
    assert ws.is_reachable((0.4, -0.3, 1.2), ("male", 50))
    assert not ws.is_reachable((2.5, 0.0, 1.2), ("male", 50))
    v, f = ws.envelope_mesh(("male", 50))
    assert v.shape[1] == 3 and f.shape[1] == 3 and len(f) > 100


def test_envelope_roundtrip(tmp_path, human):
    _, env = human
    env2 = ws.ReachEnvelope.load(env.save(tmp_path / "e.npz"))
    assert np.array_equal(env2.occupancy, env.occupancy) and env2.token == env.token
    for suffix in (".glb", ".stl", ".obj"):
        assert env.export(tmp_path / f"m{suffix}").stat().st_size > 1000


def test_bad_input():
    model = vt.Model.from_anthropometry()
    with pytest.raises(UnknownNameError, match="rite_arm"):
        ws.chain_from_spec(model, "spine,rite_arm")
    with pytest.raises(InputError, match="right_arm, left_arm"):
        ws.chain_from_spec(model, "spine")
    with pytest.raises(InputError, match="posture"):
        ws.chain_from_spec(model, "right_arm", posture="kneeling")
    with pytest.raises(InputError, match="resolution"):
        box_grid((0, 0, 0), (1, 1, 1), resolution=0)
    with pytest.raises(InputError, match="resolution"):
        box_grid((0, 0, 0), (1, 1, 1), resolution=-0.1)
    with pytest.raises(InputError, match="no volume"):
        box_grid((0, 0, 0), (1, 0, 1), resolution=0.1)
    with pytest.raises(InputError, match="resolution"):
        ws.reach_envelope(ws.chain_from_spec(model, "right_arm"), resolution=0)


def test_library_is_cached_on_disk(tmp_path, monkeypatch):
    import time

    from vitruvian.workspace import library

    monkeypatch.setattr(library, "cache_dir", lambda: tmp_path)
    env = ws.library_envelope("female", 5, chain="right_arm")
    files = list(tmp_path.glob("reach-*.npz"))
    assert len(files) == 1
    t = time.perf_counter()
    again = ws.library_envelope("female", 5, chain="right_arm")
    assert time.perf_counter() - t < 1.0
    np.testing.assert_array_equal(again.occupancy, env.occupancy)
    assert "female" in env.label and env.chain == "right_arm"
    # the 95th-percentile male reaches farther than the 5th-percentile female
    big = ws.library_envelope("male", 95, chain="right_arm")
    assert big.max_reach() > env.max_reach() + 0.05
