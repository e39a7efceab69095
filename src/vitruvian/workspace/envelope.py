"""Reach envelopes (seed §6, Eqs. 10–14; reference workspace.md §1–5).

Two independent constructions of the boundary of the set of points a chain's end point reaches:

* **sampled** (default, fast): dense sampling of joint space — each joint uniform within its
  limits or, with probability ``limit_probability``, exactly at a limit, because the envelope is
  made of postures with joints at limits (workspace.md §3) — voxelised into an occupancy volume
  (closed, holes filled); the boundary is extracted with marching cubes.
* **jacobian**: points where the augmented Jacobian H_q* (Eq. 14) is rank-deficient.  For the
  human chains they are found as the farthest point along rays from the shoulder
  (maximise t subject to x(q) = c + t·d, q within limits): its optimality condition is exactly
  "the free joints' Jacobian columns lie in the plane normal to the multiplier", i.e. the
  rank condition of workspace.md §3.  For small chains (≤ 3 joints) the limit patches of
  workspace.md §4 steps 1–2 are enumerated.
"""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
from scipy import ndimage

from vitruvian.errors import InputError
from vitruvian.workspace.chain import Chain, ChainLike, fibonacci_directions
from vitruvian.workspace.grid import Grid


# --------------------------------------------------------------------------- sampling
def sample_joints(chain: ChainLike, n: int, *, seed: int = 0,
                  limit_probability: float = 0.3) -> np.ndarray:
    """``n`` joint vectors (n, n_joints) [rad]: uniform within the limits, each joint at its
    lower or upper limit with probability ``limit_probability`` (half each)."""
    rng = np.random.default_rng(seed)
    lo, hi = chain.lower, chain.upper
    s = rng.random((n, len(lo)))                        # normalised joint values in [0, 1]
    u = rng.random((n, len(lo)))
    s = np.where(u < limit_probability / 2, 0.0, s)
    s = np.where((u >= limit_probability / 2) & (u < limit_probability), 1.0, s)
    # Synergies (e.g. the same bending at every spine level): in half of the samples the
    # joints of a synergy share one normalised value — the envelope's extremes need the
    # levels to bend together, which independent draws almost never do.
    for group in getattr(chain, "synergies", lambda: [])():
        shared = rng.random(n) < 0.5
        s[np.ix_(shared, group)] = s[shared][:, [group[0]]]
    return lo + s * (hi - lo)


def sample_reach(chain: ChainLike, samples: int, *, seed: int = 0,
                 limit_probability: float = 0.3) -> np.ndarray:
    """End-point positions (samples, dim) [m] of random joint vectors (:func:`sample_joints`)."""
    return chain.fk(sample_joints(chain, samples, seed=seed,
                                  limit_probability=limit_probability))


# --------------------------------------------------------------------------- occupancy
def occupancy_from_points(points: np.ndarray, resolution: float, *,
                          pad: int = 2) -> tuple[Grid, np.ndarray]:
    """Voxelise points at ``resolution`` [m]: occupied cells, closed by one cell and with
    interior holes filled (the reachable set is solid where sampling is sparse)."""
    points = np.atleast_2d(points)
    lo = np.floor(points.min(0) / resolution) * resolution - pad * resolution
    hi = points.max(0) + pad * resolution
    shape = tuple(np.ceil((hi - lo) / resolution).astype(int) + 1)
    grid = Grid(tuple(lo), float(resolution), shape)
    ijk, _ = grid.index(points)
    occ = np.zeros(shape, bool)
    occ[tuple(ijk.T)] = True
    structure = ndimage.generate_binary_structure(len(shape), 1)
    occ = np.pad(occ, 2)
    occ = ndimage.binary_closing(occ, structure, iterations=2, border_value=0)[(slice(2, -2),) * occ.ndim]
    occ = ndimage.binary_fill_holes(occ)
    return grid, occ


def boundary_mask(occ: np.ndarray) -> np.ndarray:
    """Occupied cells with an empty face neighbour."""
    structure = ndimage.generate_binary_structure(occ.ndim, 1)
    return occ & ~ndimage.binary_erosion(occ, structure, border_value=0)


# --------------------------------------------------------------------------- the envelope
@dataclass(frozen=True)
class ReachEnvelope:
    """A reach envelope: occupancy volume, boundary point cloud and boundary mesh.

    Attributes:
        chain: Chain name, e.g. ``"spine,right_arm"``.
        label: Who and how, e.g. ``"male P50, standing"``.
        grid: The occupancy grid.
        occupancy: Reachable cells (grid.shape) — the occupancy volume.
        boundary_points: Sampled end points in boundary cells, the one farthest from the
            anchor per cell (N, dim) [m].
        vertices: Boundary mesh vertices (V, 3) [m] (3-D) or contour points (2-D).
        faces: Triangles (F, 3) (3-D); empty in 2-D.
        anchor: Ray centre (the shoulder) [m].
        token: Hash of the chain and model (cache key).
    """

    chain: str
    label: str
    grid: Grid
    occupancy: np.ndarray = field(repr=False)
    boundary_points: np.ndarray = field(repr=False)
    vertices: np.ndarray = field(repr=False)
    faces: np.ndarray = field(repr=False)
    anchor: np.ndarray = field(repr=False)
    token: str = ""

    def __post_init__(self) -> None:
        for name in ("occupancy", "boundary_points", "vertices", "faces", "anchor"):
            value = np.array(getattr(self, name))
            value.setflags(write=False)
            object.__setattr__(self, name, value)

    def contains(self, points: Any) -> np.ndarray:
        """True where ``points`` (N, dim) [m] fall in a reachable cell."""
        pts = np.atleast_2d(np.asarray(points, float))
        ijk, inside = self.grid.index(pts)
        out = np.zeros(len(pts), bool)
        out[inside] = self.occupancy[tuple(ijk[inside].T)]
        return out

    @property
    def volume(self) -> float:
        """Reachable volume [m³] (area [m²] for planar chains)."""
        return float(self.occupancy.sum() * self.grid.spacing ** self.grid.dim)

    @property
    def bounds(self) -> tuple[np.ndarray, np.ndarray]:
        """Bounding box of the reachable cells [m]."""
        idx = np.argwhere(self.occupancy)
        o, h = np.asarray(self.grid.origin), self.grid.spacing
        return o + h * idx.min(0), o + h * idx.max(0)

    def max_reach(self) -> float:
        """Largest distance from the anchor to a boundary point [m]."""
        return float(np.max(np.linalg.norm(self.boundary_points - self.anchor, axis=1)))

    def export(self, path: str | Path) -> Path:
        """Write the boundary mesh as glb, stl or obj (by suffix) [m]."""
        from vitruvian.io.volume import write_mesh

        return write_mesh(path, self.vertices, self.faces)

    def save(self, path: str | Path) -> Path:
        """Store in an ``.npz`` (see :meth:`load`)."""
        path = Path(path)
        path.parent.mkdir(parents=True, exist_ok=True)
        tmp = path.with_name(path.name + ".tmp.npz")
        np.savez_compressed(tmp, occupancy=self.occupancy, boundary_points=self.boundary_points,
                            vertices=self.vertices, faces=self.faces, anchor=self.anchor,
                            origin=np.asarray(self.grid.origin), spacing=self.grid.spacing,
                            shape=np.asarray(self.grid.shape),
                            meta=np.array([self.chain, self.label, self.token]))
        tmp.replace(path)
        return path

    @classmethod
    def load(cls, path: str | Path) -> "ReachEnvelope":
        """Read an envelope written by :meth:`save`."""
        with np.load(path, allow_pickle=False) as data:
            chain, label, token = (str(s) for s in data["meta"])
            grid = Grid(tuple(data["origin"]), float(data["spacing"]), tuple(data["shape"]))
            return cls(chain, label, grid, data["occupancy"], data["boundary_points"],
                       data["vertices"], data["faces"], data["anchor"], token)


def _mesh(grid: Grid, occ: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    from skimage import measure

    padded = np.pad(occ.astype(float), 1)
    smooth = ndimage.gaussian_filter(padded, 0.7)
    origin = np.asarray(grid.origin) - grid.spacing
    if occ.ndim == 2:
        contours = measure.find_contours(smooth, 0.5)
        pts = np.vstack(contours) * grid.spacing + origin if contours else np.zeros((0, 2))
        return pts, np.zeros((0, 3), int)
    verts, faces, _, _ = measure.marching_cubes(smooth, 0.5, spacing=(grid.spacing,) * 3)
    return verts + origin, faces.astype(np.int64)


def envelope_from_points(points: np.ndarray, *, resolution: float, chain: str = "",
                         label: str = "", anchor: Any = None, token: str = "") -> ReachEnvelope:
    """Build a :class:`ReachEnvelope` from sampled end points (N, dim) [m]."""
    if not (resolution > 0):
        raise InputError(f"resolution must be a positive length in metres; got {resolution!r}.")
    points = np.atleast_2d(points)
    grid, occ = occupancy_from_points(points, resolution)
    anchor = np.zeros(points.shape[1]) if anchor is None else np.asarray(anchor, float)
    # boundary point cloud: per boundary cell, the sample farthest from the anchor
    ijk, _ = grid.index(points)
    cell = np.ravel_multi_index(tuple(ijk.T), grid.shape)
    on = boundary_mask(occ).ravel()[cell]
    d = np.linalg.norm(points - anchor, axis=1)
    sel = np.flatnonzero(on)
    order = sel[np.lexsort((d[sel], cell[sel]))]
    last = np.r_[cell[order][1:] != cell[order][:-1], True]
    boundary = points[order[last]]
    vertices, faces = _mesh(grid, occ)
    return ReachEnvelope(chain, label, grid, occ, boundary, vertices, faces, anchor, token)


def reach_envelope(chain: ChainLike, *, resolution: float = 0.025, samples: int = 100_000,
                   seed: int = 0, limit_probability: float = 0.3, refine: int = 8,
                   refine_samples: int = 4000, scheduler: Any = None,
                   workers: int | None = None, progress: bool = False) -> ReachEnvelope:
    """The sampled reach envelope of ``chain``.

    Args:
        chain: A :class:`~vitruvian.workspace.Chain` (or any :class:`ChainLike`).
        resolution: Voxel size [m].
        samples: Joint-space samples.
        seed: Random seed (results are identical for a seed, whatever the workers).
        limit_probability: Share of joint values put exactly at a limit.
        refine: Boundary-push rounds.
        refine_samples: Outermost samples pushed per round.
        scheduler: None (in process), ``"local"``, ``"threads"`` or a Dask address
            (``tcp://host:8786``): the samples are drawn in chunks of 50 000 through Dask.
        workers: Local Dask workers.
        progress: Show a progress bar.

    Raises:
        InputError: resolution ≤ 0 or samples < 1000.
    """
    if not (resolution > 0):
        raise InputError(f"resolution must be a positive length in metres, e.g. 0.02; got "
                         f"{resolution!r}.")
    if samples < 1000:
        raise InputError(f"samples must be at least 1000; got {samples}.")
    anchor = chain.anchor() if isinstance(chain, Chain) else np.zeros(chain.dim)
    if scheduler is None:
        x = sample_joints(chain, samples, seed=seed, limit_probability=limit_probability)
        points = chain.fk(x)
    else:
        from vitruvian.workspace.execution import run_tasks

        size = 50_000
        jobs = [(chain, min(size, samples - k), seed * 1_000_003 + k // size, limit_probability)
                for k in range(0, samples, size)]
        parts: dict[int, tuple[np.ndarray, np.ndarray]] = {}
        run_tasks(_sample_job, jobs, scheduler=scheduler, workers=workers, progress=progress,
                  on_result=lambda i, r: parts.__setitem__(i, r), label="reach samples")
        x = np.vstack([parts[i][0] for i in range(len(jobs))])
        points = np.vstack([parts[i][1] for i in range(len(jobs))])
    # Boundary push (the sampling oracle's refinement): for the outermost samples (per
    # boundary cell, the one farthest from the anchor), move each joint towards the limit that
    # increases the distance from the anchor (sign of Jᵀ r̂), with a step chosen from a few
    # trial lengths; repeated, the sampled boundary settles on the envelope, where joints sit at
    # limits (workspace.md §3).
    for _ in range(refine):
        idx = _outermost(points, anchor, resolution)
        if len(idx) > refine_samples:
            idx = idx[np.argsort(-np.linalg.norm(points[idx] - anchor, axis=1),
                                 kind="stable")[:refine_samples]]
        xb, pb = x[idx], points[idx]
        r = pb - anchor
        r /= np.maximum(np.linalg.norm(r, axis=1, keepdims=True), 1e-12)
        J = _jacobians(chain, xb)                               # (N, dim, n)
        grad = np.einsum("nd,ndk->nk", r, J)
        best_x, best_p, best_d = xb, pb, np.einsum("nd,nd->n", pb - anchor, r)
        for frac in (0.03, 0.1, 0.3, 1.0):
            target = np.where(grad > 0, chain.upper, chain.lower)
            xn = xb + frac * (target - xb)
            pn = chain.fk(xn)
            dn = np.einsum("nd,nd->n", pn - anchor, r)
            better = dn > best_d
            best_x = np.where(better[:, None], xn, best_x)
            best_p = np.where(better[:, None], pn, best_p)
            best_d = np.where(better, dn, best_d)
        x, points = np.vstack([x, best_x]), np.vstack([points, best_p])
    label = ""
    if isinstance(chain, Chain):
        a = chain.model.anthropometry
        who = f"P{a.percentile:g}" if a.percentile is not None else f"{a.stature:.3f} m"
        label = f"{a.sex} {who}, {chain.posture}"
    token = chain.token() if hasattr(chain, "token") else ""
    return envelope_from_points(points, resolution=resolution, chain=chain.name, label=label,
                                anchor=anchor, token=token)


def _sample_job(chain: ChainLike, n: int, seed: int,
                limit_probability: float) -> tuple[np.ndarray, np.ndarray]:
    x = sample_joints(chain, n, seed=seed, limit_probability=limit_probability)
    return x, chain.fk(x)


def _jacobians(chain: ChainLike, x: np.ndarray) -> np.ndarray:
    if isinstance(chain, Chain):
        from vitruvian.kinematics import position_jacobian

        out = np.empty((len(x), 3, chain.n))
        for k in range(0, len(x), 1000):
            J = position_jacobian(chain.model, chain.full_q(x[k:k + 1000]), chain.point)
            out[k:k + 1000] = np.asarray(J)[..., chain.indices]
        return out
    return np.stack([chain.jacobian(v) for v in x])


def _outermost(points: np.ndarray, anchor: np.ndarray, resolution: float) -> np.ndarray:
    """Indices of the sample farthest from the anchor in each boundary cell."""
    grid, occ = occupancy_from_points(points, resolution)
    ijk, _ = grid.index(points)
    cell = np.ravel_multi_index(tuple(ijk.T), grid.shape)
    on = boundary_mask(occ).ravel()[cell]
    d = np.linalg.norm(points - anchor, axis=1)
    sel = np.flatnonzero(on)
    order = sel[np.lexsort((d[sel], cell[sel]))]
    last = np.r_[cell[order][1:] != cell[order][:-1], True]
    return order[last]


# --------------------------------------------------------------------------- Jacobian rank
def augmented_jacobian(jacobian: np.ndarray, q: np.ndarray, lower: np.ndarray,
                       upper: np.ndarray) -> np.ndarray:
    """H_q* of seed Eq. 14, ((dim + n) × 2n), at joint values ``q`` [rad].

    ``q_i = a_i + b_i sin λ_i`` (Eq. 11) gives λ_i = asin((q_i − a_i)/b_i) and
    ∂q/∂λ = diag(b_i cos λ_i)."""
    q = np.asarray(q, float)
    a, b = (upper + lower) / 2, (upper - lower) / 2
    lam = np.arcsin(np.clip((q - a) / b, -1.0, 1.0))
    d, n = jacobian.shape
    H = np.zeros((d + n, 2 * n))
    H[:d, :n] = jacobian
    H[d:, :n] = np.eye(n)
    H[d:, n:] = -np.diag(b * np.cos(lam))
    return H


def rank_deficiency(chain: ChainLike, q: np.ndarray) -> float:
    """σ_min / σ_max of the augmented Jacobian (0 on the singular set, workspace.md §3)."""
    H = augmented_jacobian(chain.jacobian(q), q, chain.lower, chain.upper)
    s = np.linalg.svd(H, compute_uv=False)
    return float(s[-1] / s[0])


@dataclass(frozen=True)
class SingularBoundary:
    """Boundary points from the rank deficiency of H_q*.

    Attributes:
        points: Boundary points (N, dim) [m].
        q: Their postures (N, n) [rad].
        deficiency: σ_min/σ_max of H_q* at each (≈ 0).
        directions: Ray directions (3-D ray method) or patch ids.
    """

    points: np.ndarray
    q: np.ndarray
    deficiency: np.ndarray
    directions: np.ndarray


def _ray_solver(chain: Chain) -> Any:
    import casadi

    from vitruvian.kinematics import position

    n = chain.n
    x = casadi.SX.sym("x", n)
    t = casadi.SX.sym("t")
    par = casadi.SX.sym("p", 6)                  # centre, direction
    q = casadi.SX(chain.base.reshape(-1, 1))
    for k, i in enumerate(chain.indices):
        q[int(i)] = x[k]
    tip = position(chain.model, q, chain.point)
    g = tip - par[:3] - t * par[3:]
    nlp = {"x": casadi.vertcat(x, t), "p": par, "f": -t, "g": g}
    opts = {"ipopt.print_level": 0, "print_time": False, "ipopt.sb": "yes",
            "ipopt.max_iter": 200, "ipopt.tol": 1e-8, "error_on_fail": False}
    return casadi.nlpsol("vt_reach_ray", "ipopt", nlp, opts)


def ray_boundary(chain: Chain, envelope: ReachEnvelope | None = None, *,
                 directions: int | np.ndarray = 200, seed_points: np.ndarray | None = None,
                 seed_q: np.ndarray | None = None) -> SingularBoundary:
    """Jacobian-singularity boundary of a human chain by ray maximisation.

    For each direction d, maximise t subject to x(q) = c + t·d (c the shoulder) and the joint
    limits.  At the optimum the Lagrange condition Φ_qᵀ v = 0 over the joints not at a limit
    holds with v ≠ 0, which is the rank deficiency of H_q* (workspace.md §3); the returned
    ``deficiency`` checks it numerically.  Starts come from joint samples whose end point lies
    closest to the ray, so the solves are independent (deterministic, parallel-safe).

    Args:
        chain: The chain.
        envelope: Unused except for its anchor (default: the shoulder).
        directions: Number of spiral directions, or an (N, 3) array of unit vectors.
        seed_q: Joint samples for the starts (default 20 000 :func:`sample_joints`).
    """
    dirs = fibonacci_directions(directions) if np.isscalar(directions) else \
        np.asarray(directions, float)
    centre = chain.anchor() if envelope is None else np.asarray(envelope.anchor)
    if seed_q is None:
        seed_q = sample_joints(chain, 20_000, seed=12345)
    seed_points = chain.fk(seed_q) if seed_points is None else seed_points
    rel = seed_points - centre
    dist = np.linalg.norm(rel, axis=1)
    unit = rel / np.maximum(dist, 1e-12)[:, None]
    solver = _ray_solver(chain)
    lbx = np.r_[chain.lower, 0.0]
    ubx = np.r_[chain.upper, 5.0]
    points, qs, defs = [], [], []
    for d in dirs:
        score = unit @ d
        k = int(np.argmax(score * np.minimum(dist, 2.0) + 2.0 * score))
        x0 = np.r_[seed_q[k], max(float(rel[k] @ d), 0.01)]
        out = solver(x0=x0, p=np.r_[centre, d], lbx=lbx, ubx=ubx, lbg=0, ubg=0)
        x = np.clip(out["x"].full().ravel()[:-1], chain.lower, chain.upper)
        points.append(chain.fk(x[None])[0])
        qs.append(x)
        defs.append(rank_deficiency(chain, x))
    return SingularBoundary(np.array(points), np.array(qs), np.array(defs), dirs)


def limit_patches(chain: ChainLike, *, per_joint: int = 200,
                  envelope: ReachEnvelope | None = None,
                  tolerance_cells: float = 1.5) -> SingularBoundary:
    """Candidate boundary patches of a small chain (workspace.md §4 steps 1–2, 4): every
    set S of joints at a limit (each at lower or upper) leaving ``dim − 1`` or fewer free
    joints, the free joints swept over their ranges; with ``envelope``, only the points within
    ``tolerance_cells`` cells of its empty region (the outer boundary) are kept.

    Interior (type I) singularities with no joint at a limit are not enumerated here; for the
    planar 2R arm with q2 ∈ [0, …] the type-I arc (q2 = 0) is a limit patch.
    """
    n = len(chain.lower)
    if n > 6:
        raise InputError(f"limit-patch enumeration is for small chains (≤ 6 joints); this "
                         f"one has {n}. Use ray_boundary for the human chains.")
    lo, hi = chain.lower, chain.upper
    pts, qs, ids = [], [], []
    patch = 0
    for n_free in range(0, chain.dim):
        for free in itertools.combinations(range(n), n_free):
            held = [i for i in range(n) if i not in free]
            for sides in itertools.product((0, 1), repeat=len(held)):
                axes = [np.linspace(lo[i], hi[i], per_joint) for i in free]
                grid = np.stack([m.ravel() for m in np.meshgrid(*axes, indexing="ij")], 1) \
                    if free else np.zeros((1, 0))
                x = np.empty((len(grid), n))
                x[:, list(free)] = grid
                for i, s in zip(held, sides):
                    x[:, i] = hi[i] if s else lo[i]
                pts.append(chain.fk(x))
                qs.append(x)
                ids.append(np.full(len(x), patch))
                patch += 1
    points, q, pid = np.vstack(pts), np.vstack(qs), np.concatenate(ids)
    if envelope is not None:
        empty = ~envelope.occupancy
        dist = ndimage.distance_transform_edt(~empty)   # cells to the nearest empty cell
        ijk, inside = envelope.grid.index(points)
        near = np.ones(len(points), bool)
        near[inside] = dist[tuple(ijk[inside].T)] <= tolerance_cells
        points, q, pid = points[near], q[near], pid[near]
    defs = np.array([rank_deficiency(chain, x) for x in q[:: max(1, len(q) // 500)]])
    return SingularBoundary(points, q, defs, pid)


def distance_to_points(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """For each point of ``a``, the distance to the nearest point of ``b`` [m]."""
    from scipy.spatial import cKDTree

    return cKDTree(b).query(a)[0]


def analytic_2r_boundary(L1: float, L2: float, q1: tuple[float, float], q2_upper: float,
                         n: int = 2000) -> np.ndarray:
    """Closed-form boundary of a planar 2R arm with q1 ∈ q1, q2 ∈ [0, q2_upper]
    (workspace.md §5) as (≈4n, 2) points [m]."""
    t1 = np.linspace(q1[0], q1[1], n)
    t2 = np.linspace(0.0, q2_upper, n)
    r_in = math.sqrt(L1 ** 2 + L2 ** 2 + 2 * L1 * L2 * math.cos(q2_upper))
    # inner arc: q2 at its limit, q1 free; its angular position is shifted by atan2
    shift = math.atan2(L2 * math.sin(q2_upper), L1 + L2 * math.cos(q2_upper))
    arcs = [np.c_[(L1 + L2) * np.cos(t1), (L1 + L2) * np.sin(t1)],
            np.c_[r_in * np.cos(t1 + shift), r_in * np.sin(t1 + shift)]]
    for a in q1:
        arcs.append(np.c_[L1 * math.cos(a) + L2 * np.cos(a + t2),
                          L1 * math.sin(a) + L2 * np.sin(a + t2)])
    return np.vstack(arcs)


def planar_2r_area(L1: float, L2: float, q1: tuple[float, float], q2_upper: float) -> float:
    """Exact reachable area [m²] (workspace.md §5)."""
    return 0.5 * (q1[1] - q1[0]) * ((L1 + L2) ** 2 - (L1 ** 2 + L2 ** 2
                                                     + 2 * L1 * L2 * math.cos(q2_upper)))
