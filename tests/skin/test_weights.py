"""Automatic skin weights: a partition of unity with at most four local influences."""

from __future__ import annotations

import numpy as np
import pytest

from tests.skin.conftest import BODIES


@pytest.mark.parametrize("name", list(BODIES))
def test_weights_are_non_negative_at_most_four_and_sum_to_one(bodies, name):
    _, skin = bodies[name]
    assert skin.weights.shape == (skin.n_vertices, 4) and skin.joints.shape == (skin.n_vertices, 4)
    assert np.all(skin.weights >= 0)
    np.testing.assert_allclose(skin.weights.sum(axis=1), 1.0, atol=1e-12)
    assert np.all((skin.joints >= 0) & (skin.joints < len(skin.segment_names)))
    # influences with weight are distinct bones
    for k in range(4):
        for j in range(k + 1, 4):
            both = (skin.weights[:, k] > 0) & (skin.weights[:, j] > 0)
            assert not np.any(skin.joints[both, k] == skin.joints[both, j])


def _bone_lines(model, poses):
    """Independent bone lines: joint centre → tip for every segment; the pelvis between the
    two hip-joint centres."""
    out = []
    for seg in model.segments:
        T = poses[seg.name]
        if seg.name == "pelvis":
            out.append((poses["right_thigh"][:3, 3], poses["left_thigh"][:3, 3]))
        else:
            out.append((T[:3, 3], T[:3, :3] @ seg.tip + T[:3, 3]))
    return out


@pytest.mark.parametrize("name", list(BODIES))
def test_each_vertex_is_dominated_by_one_of_its_two_nearest_segments(bodies, name):
    import vitruvian as vt

    model, skin = bodies[name]
    poses = vt.kinematics.segment_poses(model, skin.q_bind)
    v = skin.vertices
    dist = np.empty((len(v), len(model.segments)))
    for j, (a, b) in enumerate(_bone_lines(model, poses)):
        d = b - a
        t = np.clip((v - a) @ d / max(d @ d, 1e-18), 0, 1)
        dist[:, j] = np.linalg.norm(v - (a + t[:, None] * d), axis=1)
    nearest_two = np.argsort(dist, axis=1)[:, :2]
    dominant = skin.dominant_segment()
    ok = (nearest_two == dominant[:, None]).any(axis=1)
    # Where a slim bone passes close to a wide body (the upper-arm line runs 14 cm from the
    # side of the chest, 16 cm from the spine line) or three bone lines meet (the wrist), the
    # nearest bone *line* is not the segment the skin belongs to; bone-heat with the
    # segments' own primitives (the visibility test of Baran & Popović) is right there.
    # Limbs, hands and feet: ≥ 98.5 %; the whole body: ≥ 95 % (measured: docs/skin.md).
    names = np.array(skin.segment_names)[dominant]
    limb = np.array([n.startswith(("right_", "left_")) and not n.endswith("clavicle")
                     for n in names])
    assert ok[limb].mean() >= 0.985, ok[limb].mean()
    assert ok.mean() >= 0.95, (ok.mean(), [skin.segment_names[i] for i in dominant[~ok][:5]])
