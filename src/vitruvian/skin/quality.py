"""Mesh-quality measures used by the tests and the docs: self-intersections, inverted
triangles and edge stretch of a deformed skin."""

from __future__ import annotations

import numpy as np


def edges(faces: np.ndarray) -> np.ndarray:
    """Unique undirected edges (k, 2) of a triangle mesh."""
    e = np.sort(np.concatenate([faces[:, [0, 1]], faces[:, [1, 2]], faces[:, [2, 0]]]), axis=1)
    return np.unique(e, axis=0)


def edge_stretch(rest: np.ndarray, posed: np.ndarray, faces: np.ndarray) -> np.ndarray:
    """Posed over rest length of every edge (dimensionless; 1 = unchanged)."""
    e = edges(faces)
    L0 = np.linalg.norm(rest[e[:, 0]] - rest[e[:, 1]], axis=1)
    L1 = np.linalg.norm(posed[e[:, 0]] - posed[e[:, 1]], axis=1)
    return L1 / np.maximum(L0, 1e-12)


def face_normals(vertices: np.ndarray, faces: np.ndarray) -> np.ndarray:
    a, b, c = (vertices[faces[:, i]] for i in range(3))
    n = np.cross(b - a, c - a)
    return n / np.maximum(np.linalg.norm(n, axis=1, keepdims=True), 1e-30)


def inverted_faces(rest: np.ndarray, posed: np.ndarray, faces: np.ndarray,
                   rotations: np.ndarray) -> np.ndarray:
    """Faces whose posed normal points against their rest normal carried by the skinning.

    Args:
        rest, posed: Vertices (n, 3) [m] before and after deformation.
        faces: Triangles (m, 3).
        rotations: Per-face rotation (m, 3, 3) that carries the rest frame (e.g. the skinning
            rotation of the face's dominant bone).

    Returns:
        Indices of inverted faces (posed normal · rotated rest normal < 0).
    """
    n0 = np.einsum("fij,fj->fi", rotations, face_normals(rest, faces))
    n1 = face_normals(posed, faces)
    return np.nonzero(np.einsum("ij,ij->i", n0, n1) < 0)[0]


def _segment_hits_triangle(p, q, a, b, c, eps=1e-12):
    """Vectorised: does segment p→q cross triangle abc (strictly inside both)?"""
    d = q - p
    e1, e2 = b - a, c - a
    h = np.cross(d, e2)
    det = np.einsum("ij,ij->i", e1, h)
    ok = np.abs(det) > eps
    inv = np.where(ok, 1.0 / np.where(ok, det, 1.0), 0.0)
    s = p - a
    u = inv * np.einsum("ij,ij->i", s, h)
    qv = np.cross(s, e1)
    v = inv * np.einsum("ij,ij->i", d, qv)
    t = inv * np.einsum("ij,ij->i", e2, qv)
    tol = 1e-9
    return ok & (u > tol) & (v > tol) & (u + v < 1 - tol) & (t > tol) & (t < 1 - tol)


def _candidate_pairs(tri: np.ndarray) -> np.ndarray:
    """Face pairs (k, 2) whose bounding boxes share a cell of a uniform hash grid."""
    lo, hi = tri.min(axis=1), tri.max(axis=1)
    edge = np.linalg.norm(tri[:, 1] - tri[:, 0], axis=1)
    h = 2.0 * float(np.median(edge))
    c_lo = np.floor(lo / h).astype(np.int64)
    c_hi = np.floor(hi / h).astype(np.int64)
    span = c_hi - c_lo + 1
    count = span.prod(axis=1)
    face = np.repeat(np.arange(len(tri)), count)
    # enumerate the cells of each face's box
    start = np.repeat(np.cumsum(count) - count, count)
    local = np.arange(len(face)) - start
    sp = span[face]
    ix = local % sp[:, 0]
    iy = (local // sp[:, 0]) % sp[:, 1]
    iz = local // (sp[:, 0] * sp[:, 1])
    cell = c_lo[face] + np.column_stack([ix, iy, iz])
    cell -= cell.min(axis=0)
    dims = cell.max(axis=0) + 1
    key = (cell[:, 0] * dims[1] + cell[:, 1]) * dims[2] + cell[:, 2]
    order = np.argsort(key, kind="stable")
    key, face = key[order], face[order]
    starts = np.flatnonzero(np.r_[True, key[1:] != key[:-1]])
    sizes = np.diff(np.r_[starts, len(key)])
    out = []
    for size in np.unique(sizes):
        if size < 2:
            continue
        groups = starts[sizes == size]
        i, j = np.triu_indices(size, k=1)
        out.append(np.column_stack([face[groups[:, None] + i[None, :]].ravel(),
                                    face[groups[:, None] + j[None, :]].ravel()]))
    if not out:
        return np.zeros((0, 2), dtype=np.int64)
    pairs = np.sort(np.concatenate(out), axis=1)
    return np.unique(pairs, axis=0)


def self_intersections(vertices: np.ndarray, faces: np.ndarray) -> np.ndarray:
    """Pairs of non-adjacent faces (k, 2) that intersect each other.

    Candidates are faces whose bounding boxes share a cell of a uniform grid (twice the median
    edge); an edge of one face crossing the interior of the other counts as an intersection.
    """
    tri = vertices[faces]
    pairs = _candidate_pairs(tri)
    if len(pairs) == 0:
        return pairs
    fa, fb = faces[pairs[:, 0]], faces[pairs[:, 1]]
    shared = (fa[:, :, None] == fb[:, None, :]).any(axis=(1, 2))
    pairs = pairs[~shared]
    hit = np.zeros(len(pairs), bool)
    for first, second in ((0, 1), (1, 0)):
        A = tri[pairs[:, first]]
        T = tri[pairs[:, second]]
        for i, j in ((0, 1), (1, 2), (2, 0)):
            hit |= _segment_hits_triangle(A[:, i], A[:, j], T[:, 0], T[:, 1], T[:, 2])
    return pairs[hit]


def blended_face_rotations(joints: np.ndarray, weights: np.ndarray, faces: np.ndarray,
                           S: np.ndarray) -> np.ndarray:
    """Per-face rotation (m, 3, 3): the normalised blend of the bones' rotation quaternions
    with the mean weights of the face's vertices (the face's local frame after skinning)."""
    from vitruvian.geometry import quaternion_from_matrix

    q = quaternion_from_matrix(S[:, :3, :3])                        # (B, 4)
    n_bones = len(S)
    W = np.zeros((len(joints), n_bones))
    np.put_along_axis(W, joints, weights, axis=1)
    Wf = W[faces].mean(axis=1)                                 # (m, B)
    dom = np.argmax(Wf, axis=1)
    sign = np.where(q @ q.T < 0, -1.0, 1.0)                    # (B, B) hemisphere vs dominant
    r = np.einsum("fb,fb,bi->fi", Wf, sign[dom], q)
    r /= np.linalg.norm(r, axis=1, keepdims=True)
    w, x, y, z = r.T
    return np.stack([
        np.stack([1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)], -1),
        np.stack([2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)], -1),
        np.stack([2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)], -1),
    ], 1)


def vertex_adjacency(faces: np.ndarray, n_vertices: int):
    """Row-normalised uniform adjacency (sparse, n × n) of a triangle mesh."""
    import scipy.sparse as sp

    i = np.concatenate([faces[:, 0], faces[:, 1], faces[:, 2], faces[:, 1], faces[:, 2],
                        faces[:, 0]])
    j = np.concatenate([faces[:, 1], faces[:, 2], faces[:, 0], faces[:, 0], faces[:, 1],
                        faces[:, 2]])
    A = sp.coo_matrix((np.ones(len(i)), (i, j)), shape=(n_vertices, n_vertices)).tocsr()
    A.data[:] = 1.0
    deg = np.asarray(A.sum(axis=1)).ravel()
    return sp.diags(1.0 / np.maximum(deg, 1)) @ A, A


def cross_section_area(vertices: np.ndarray, faces: np.ndarray, point: np.ndarray,
                       normal: np.ndarray, max_radius: float) -> float:
    """Area [m^2] enclosed by the mesh's section with a plane, within ``max_radius`` of
    ``point`` (e.g. one limb). The section segments are oriented by the outward face normals
    and summed with the shoelace formula, so the result is exact for the triangle mesh."""
    n = np.asarray(normal, float)
    n = n / np.linalg.norm(n)
    p0 = np.asarray(point, float)
    tri = vertices[faces]
    s = (tri - p0) @ n                                          # (m, 3) signed heights
    crossing = (s.min(1) < 0) & (s.max(1) > 0)
    tri, s = tri[crossing], s[crossing]
    fn = np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0])
    edge_points = []
    for i, j in ((0, 1), (1, 2), (2, 0)):
        cut = (s[:, i] * s[:, j]) < 0
        t = np.where(cut, s[:, i] / np.where(cut, s[:, i] - s[:, j], 1.0), np.nan)
        edge_points.append(tri[:, i] + t[:, None] * (tri[:, j] - tri[:, i]))
    pts = np.stack(edge_points, 1)                              # (k, 3 edges, 3)
    ok = ~np.isnan(pts[:, :, 0])
    keep = ok.sum(1) == 2
    pts, ok, fn = pts[keep], ok[keep], fn[keep]
    a = np.where(ok[:, :1], pts[:, 0], pts[:, 1])
    b = np.where(ok[:, 2:3], pts[:, 2], pts[:, 1])
    # orient each segment along n × face normal (counter-clockwise about n)
    direction = np.cross(n, fn)
    flip = np.einsum("ij,ij->i", b - a, direction) < 0
    a, b = np.where(flip[:, None], b, a), np.where(flip[:, None], a, b)
    mid = 0.5 * (a + b) - p0
    near = np.linalg.norm(mid - (mid @ n)[:, None] * n, axis=1) < max_radius
    a, b = a[near] - p0, b[near] - p0
    return float(0.5 * np.einsum("ij,j->i", np.cross(a, b), n).sum())
