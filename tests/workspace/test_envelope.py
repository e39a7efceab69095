"""Reach envelopes: planar 2R closed form, the 21-DOF chain, the library, bad input."""

import math

import numpy as np
import pytest

import vitruvian as vt
from vitruvian import workspace as ws
from vitruvian.errors import InputError, UnknownNameError
from vitruvian.workspace.envelope import (analytic_2r_boundary, distance_to_points,
                                          planar_2r_area)

L1, L2, Q1, Q2U = 0.3, 0.25, (0.0, math.pi / 2), 2 * math.pi / 3


@pytest.fixture(scope="module")
def arm():
    return ws.PlanarArm((L1, L2), (Q1[0], 0.0), (Q1[1], Q2U))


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
    lp = ws.limit_patches(arm, envelope=arm_env)
    ana = analytic_2r_boundary(L1, L2, Q1, Q2U)
    assert distance_to_points(lp.points, ana).max() < 1e-3       # every patch point on it
    assert distance_to_points(ana, lp.points).max() < 5e-3       # and all four pieces found
    assert lp.deficiency.max() < 1e-9                            # H_q* singular on them


def test_augmented_jacobian_shape_and_rank():
    J = np.arange(12.0).reshape(3, 4)
    H = ws.augmented_jacobian(J, np.zeros(4), -np.ones(4), np.ones(4))
    assert H.shape == (7, 8)
    np.testing.assert_allclose(H[3:, :4], np.eye(4))
    H = ws.augmented_jacobian(J, np.ones(4), -np.ones(4), np.ones(4))   # all at limits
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
    chain, env = human
    dirs = ws.chain.fibonacci_directions(200)
    far = env.anchor + dirs * (env.max_reach() + 0.1)
    assert not env.contains(far).any()


def test_21dof_ray_boundary_is_rank_deficient(human):
    chain, env = human
    rb = ws.ray_boundary(chain, directions=12)
    x = np.random.default_rng(3).uniform(chain.lower, chain.upper, (12, 21))
    interior = np.array([ws.rank_deficiency(chain, v) for v in x])
    assert np.median(rb.deficiency) < 1e-3 < np.median(interior)


@pytest.mark.xfail(reason="known gap: joint-space sampling of the 21-DOF chain stays "
                          "4-20 cm inside the ray-maximisation boundary in some directions",
                   strict=False)
def test_21dof_singular_and_sampled_boundaries_agree(human):
    chain, env = human
    rb = ws.ray_boundary(chain, directions=24)
    assert distance_to_points(rb.points, env.vertices).max() < 0.02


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
        ws.box_grid((0, 0, 0), (1, 1, 1), resolution=0)
    with pytest.raises(InputError, match="resolution"):
        ws.box_grid((0, 0, 0), (1, 1, 1), resolution=-0.1)
    with pytest.raises(InputError, match="no volume"):
        ws.box_grid((0, 0, 0), (1, 0, 1), resolution=0.1)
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
