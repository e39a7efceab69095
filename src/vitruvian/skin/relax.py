"""Crease relaxation: untangle the triangles that skinning folds over at extreme flexion.

Linear-blend and dual-quaternion skinning both squeeze the inner side of a strongly flexed
joint (elbow 145°, knee 140°, a fist) until a few triangles fold over. :func:`relax_creases`
finds the inverted triangles (posed normal against the face's skinned rest normal), grows that
region by two vertex rings and smooths only there (uniform Laplacian, damped), until no
triangle is inverted or the iteration budget is spent, and returns the iterate with the fewest
inverted triangles. Vertices elsewhere do not move.
"""

from __future__ import annotations

import numpy as np

from vitruvian.skin.quality import blended_face_rotations, inverted_faces, vertex_adjacency


def relax_creases(rest: np.ndarray, posed: np.ndarray, faces: np.ndarray, joints: np.ndarray,
                  weights: np.ndarray, S: np.ndarray, *, iterations: int = 60,
                  rings: int = 2, step: float = 0.5) -> tuple[np.ndarray, int]:
    """Relax inverted regions of a posed skin.

    Args:
        rest, posed: Bind-pose and posed vertices (n, 3) [m].
        faces: Triangles (m, 3). joints, weights: Skin influences (n, 4).
        S: Skinning transforms (B, 4, 4).
        iterations: Maximum smoothing passes.
        rings: Vertex rings added around the inverted triangles.
        step: Smoothing step 0–1 per pass.

    Returns:
        (vertices (n, 3) [m], number of triangles still inverted).
    """
    R = blended_face_rotations(joints, weights, faces, S)
    bad = inverted_faces(rest, posed, faces, R)
    if len(bad) == 0:
        return posed, 0
    P, A = vertex_adjacency(faces, len(rest))
    v = posed.copy()
    best, best_count = posed, len(bad)
    for _ in range(iterations):
        region = np.zeros(len(rest), bool)
        region[faces[bad].ravel()] = True
        for _ in range(rings):
            region |= (A @ region.astype(float)) > 0
        idx = np.nonzero(region)[0]
        v[idx] = (1 - step) * v[idx] + step * (P[idx] @ v)
        bad = inverted_faces(rest, v, faces, R)
        if len(bad) < best_count:
            best, best_count = v.copy(), len(bad)
        if len(bad) == 0:
            break
    # Smoothing can also fold a tight region (the fingers of a fist onto the palm): keep the
    # iterate with the fewest inverted triangles.
    return best, best_count
