r"""Automatic skin weights by bone-heat diffusion (Baran & Popović 2007).

For every bone j, the weights :math:`w_j` solve the screened Poisson problem on the surface

.. math:: (K + M H)\, w_j = M H\, p_j,

with :math:`K` the cotangent stiffness matrix, :math:`M` the lumped (barycentric) vertex areas,
:math:`H = \mathrm{diag}(c / d_i^2)` the heat a vertex receives from its nearest bone at
distance :math:`d_i` (c = 1, Baran & Popović), and :math:`p_j` the indicator of the vertices
whose nearest bone is j. "Nearest" is decided by the segment's own skin primitives (the field
of :meth:`BodyShape.segment_distances`), which plays the role of Baran & Popović's visibility
test: a point on the chest is nearer the upper-arm *bone* line than the spine, but it lies on
the torso's surface. The matrix is factorised once and solved for all bones together; then
each vertex keeps its 4 largest weights, renormalised to sum to 1.
"""

from __future__ import annotations

import numpy as np
import scipy.sparse as sp
from scipy.sparse.linalg import splu

from vitruvian.model import Model
from vitruvian.skin.shape import BodyShape

MAX_INFLUENCES = 4


def bone_segments(model: Model, poses: dict[str, np.ndarray]) -> tuple[np.ndarray, np.ndarray]:
    """Each segment's bone as a line segment (start, end), shape (n_segments, 3) each [m].

    The bone runs from the segment origin (its proximal joint) to its ``tip``; the pelvis bone
    is the line between the two hip-joint centres.
    """
    starts, ends = [], []
    for seg in model.segments:
        T = poses[seg.name]
        if seg.name == "pelvis":
            a = poses["right_thigh"][:3, 3]
            b = poses["left_thigh"][:3, 3]
        else:
            a = T[:3, 3]
            b = T[:3, :3] @ seg.tip + T[:3, 3]
        starts.append(a)
        ends.append(b)
    return np.array(starts), np.array(ends)


def point_segment_distances(points: np.ndarray, starts: np.ndarray,
                            ends: np.ndarray) -> np.ndarray:
    """Distances (n_points, n_segments) [m] from points to line segments."""
    d = ends - starts
    L2 = np.maximum(np.einsum("ij,ij->i", d, d), 1e-18)
    rel = points[:, None, :] - starts[None, :, :]
    t = np.clip(np.einsum("nij,ij->ni", rel, d) / L2, 0.0, 1.0)
    closest = starts[None, :, :] + t[..., None] * d[None, :, :]
    return np.linalg.norm(points[:, None, :] - closest, axis=2)


def tree_neighbourhood(model: Model, bones: np.ndarray, depth: int = 3) -> np.ndarray:
    """Mask (len(bones), len(bones)): bone j may influence vertices owned by bone i when j is
    i itself or an ancestor or descendant of i at most ``depth`` generations away."""
    names = list(model.segment_names)
    parent = {s.name: s.parent_segment for s in model.segments}

    def ancestors(name):
        out, cur = [], parent[name]
        while cur is not None and len(out) < depth:
            out.append(cur)
            cur = parent[cur]
        return out

    chosen = [names[b] for b in bones]
    up = {a: set(ancestors(a)) for a in chosen}
    mask = np.eye(len(bones), dtype=bool)
    for i, a in enumerate(chosen):
        for j, b in enumerate(chosen):
            if b in up[a] or a in up[b]:
                mask[i, j] = True
    return mask


def cotangent_laplacian(vertices: np.ndarray, faces: np.ndarray):
    """Cotangent stiffness K (positive semi-definite) and lumped vertex areas M [m^2]."""
    n = len(vertices)
    K_rows, K_cols, K_vals = [], [], []
    a, b, c = (vertices[faces[:, i]] for i in range(3))
    area2 = np.linalg.norm(np.cross(b - a, c - a), axis=1)
    for i, j, k in ((0, 1, 2), (1, 2, 0), (2, 0, 1)):
        pi, pj, pk = vertices[faces[:, i]], vertices[faces[:, j]], vertices[faces[:, k]]
        u, v = pi - pk, pj - pk
        cot = np.einsum("ij,ij->i", u, v) / np.maximum(np.linalg.norm(np.cross(u, v), axis=1),
                                                       1e-18)
        w = 0.5 * cot
        K_rows += [faces[:, i], faces[:, j], faces[:, i], faces[:, j]]
        K_cols += [faces[:, j], faces[:, i], faces[:, i], faces[:, j]]
        K_vals += [-w, -w, w, w]
    K = sp.coo_matrix((np.concatenate(K_vals), (np.concatenate(K_rows),
                                                np.concatenate(K_cols))), shape=(n, n)).tocsc()
    M = np.zeros(n)
    for i in range(3):
        np.add.at(M, faces[:, i], area2 / 6.0)
    return K, M


def bone_heat_weights(vertices: np.ndarray, faces: np.ndarray, model: Model,
                      shape: BodyShape, *, heat: float = 1.0,
                      min_weight: float = 0.01) -> tuple[np.ndarray, np.ndarray]:
    """Skin weights for ``vertices`` at the bind posture of ``shape``.

    Args:
        vertices: Bind-pose vertices, shape (n, 3) [m]. faces: (m, 3) triangles.
        model: The model (its segments are the bones, in ``model.segments`` order).
        shape: The body shape the mesh came from (nearest-bone attribution, bind poses).
        heat: Baran & Popović's constant c (dimensionless).
        min_weight: Influences below this fraction of the vertex's largest are dropped.

    Returns:
        (joints, weights): shape (n, 4) segment indices and (n, 4) weights, non-negative,
        rows summing to 1, sorted by decreasing weight; unused slots have weight 0.
    """
    names = list(model.segment_names)
    n = len(vertices)
    seg_field = shape.segment_distances(vertices, names)              # (n, B)
    nearest = np.argmin(seg_field, axis=1)
    starts, ends = bone_segments(model, shape.poses)
    bone_d = point_segment_distances(vertices, starts, ends)          # (n, B)
    d = np.maximum(bone_d[np.arange(n), nearest], 2e-3)
    Hdiag = heat / d ** 2
    K, M = cotangent_laplacian(vertices, faces)
    A = (K + sp.diags(M * Hdiag)).tocsc()
    lu = splu(A, permc_spec="COLAMD")
    # Only bones that own vertices get a right-hand side; others keep weight 0.
    owners = np.unique(nearest)
    P = np.zeros((n, len(owners)))
    P[np.arange(n), np.searchsorted(owners, nearest)] = 1.0
    W = lu.solve(M[:, None] * Hdiag[:, None] * P)
    W = np.clip(W, 0.0, None)
    # Locality: a vertex is influenced only by its own bone's kin in the skeleton tree
    # (parent, grandparent, children, grandchildren), so that heat leaking from a raised arm
    # cannot drag the chest, nor one thigh the other.
    W *= tree_neighbourhood(model, owners)[np.searchsorted(owners, nearest)]
    top = np.argsort(-W, axis=1)[:, :MAX_INFLUENCES]
    w = np.take_along_axis(W, top, axis=1)
    w[w < min_weight * w[:, :1]] = 0.0
    total = w.sum(axis=1, keepdims=True)
    # A vertex with no heat at all (should not happen) follows its nearest bone rigidly.
    empty = total[:, 0] <= 0
    w[empty] = [1.0, 0.0, 0.0, 0.0]
    top[empty, 0] = np.searchsorted(owners, nearest[empty])
    w /= w.sum(axis=1, keepdims=True)
    joints = owners[top]
    return joints.astype(np.int64), w
