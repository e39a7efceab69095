"""The :class:`Skin`: a watertight body mesh bound to the skeleton, and how to build and pose it."""

from __future__ import annotations

import hashlib
import json
import os
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from vitruvian.errors import InputError, ModelError
from vitruvian.model import Model
from vitruvian.skin import deform as _deform
from vitruvian.skin import mesh as _mesh
from vitruvian.skin.shape import body_shape
from vitruvian.skin.weights import bone_heat_weights

SKIN_VERSION = 7            # bump when the shape or the pipeline changes (invalidates caches)
DEFAULT_TARGET_FACES = 30_000


def _frozen(a: Any, dtype=None) -> np.ndarray:
    a = np.array(a, dtype=dtype)
    a.setflags(write=False)
    return a


@dataclass(frozen=True, eq=False)
class Skin:
    """A skinned body mesh at its bind posture.

    Attributes:
        vertices: Bind-pose vertices, shape (n, 3) [m], world frame.
        faces: Triangles (m, 3), counter-clockwise seen from outside.
        joints: Influencing segments per vertex, shape (n, 4), indices into ``segment_names``.
        weights: Skin weights (n, 4), non-negative, rows summing to 1.
        segment_names: The bones (the model's segments, in model order).
        q_bind: Bind posture, shape (n_dof,), [rad or m].
        bind_poses: ``T_world_segment`` at the bind posture, shape (B, 4, 4).
    """

    vertices: np.ndarray
    faces: np.ndarray
    joints: np.ndarray
    weights: np.ndarray
    segment_names: tuple[str, ...]
    q_bind: np.ndarray
    bind_poses: np.ndarray

    def __post_init__(self) -> None:
        for name, dtype in (("vertices", float), ("faces", np.int64), ("joints", np.int64),
                            ("weights", float), ("q_bind", float), ("bind_poses", float)):
            object.__setattr__(self, name, _frozen(getattr(self, name), dtype))
        n = len(self.vertices)
        if self.joints.shape != (n, 4) or self.weights.shape != (n, 4):
            raise ModelError(f"skin joints/weights have shapes {self.joints.shape} and "
                             f"{self.weights.shape}; expected ({n}, 4) each.")

    @property
    def n_vertices(self) -> int:
        return len(self.vertices)

    @property
    def n_faces(self) -> int:
        return len(self.faces)

    @property
    def bind_inverse(self) -> np.ndarray:
        return np.linalg.inv(self.bind_poses)

    def segment_poses(self, model: Model, q: Any) -> np.ndarray:
        """``T_world_segment(q)`` for every bone, shape (B, 4, 4)."""
        from vitruvian.kinematics import segment_poses

        q = _as_q(model, q)
        poses = segment_poses(model, q)
        return np.stack([poses[name] for name in self.segment_names])

    def pose(self, model: Model, q: Any, *, method: _deform.Method = "lbs",
             relax: bool = False) -> np.ndarray:
        """Vertices (n, 3) [m] of the skin at posture ``q`` (a State or an array (n_dof,)).

        Args:
            model: The model the skin was built for.
            q: Joint values [rad or m] or a :class:`~vitruvian.model.State`.
            method: ``"lbs"`` (linear blend) or ``"dqs"`` (dual quaternion).
            relax: Untangle triangles folded over in strongly flexed creases
                (:func:`vitruvian.skin.relax.relax_creases`); slower (up to ~0.5 s).
        """
        S = _deform.skinning_transforms(self.bind_inverse, self.segment_poses(model, q))
        if method == "lbs":
            v = _deform.lbs(self.vertices, self.joints, self.weights, S)
        elif method == "dqs":
            v = _deform.dqs(self.vertices, self.joints, self.weights, S)
        else:
            raise InputError(f"skinning method {method!r} is not known; choose 'lbs' or 'dqs'.")
        if relax:
            from vitruvian.skin.relax import relax_creases

            v, _ = relax_creases(self.vertices, v, self.faces, self.joints, self.weights, S)
        return v

    def dominant_segment(self) -> np.ndarray:
        """Index of each vertex's largest-weight bone, shape (n,)."""
        return self.joints[np.arange(self.n_vertices), np.argmax(self.weights, axis=1)]

    def to_npz(self, path: str | Path) -> Path:
        path = Path(path)
        path.parent.mkdir(parents=True, exist_ok=True)
        np.savez_compressed(path, vertices=self.vertices, faces=self.faces, joints=self.joints,
                            weights=self.weights, q_bind=self.q_bind,
                            bind_poses=self.bind_poses,
                            segment_names=np.array(self.segment_names))
        return path

    @classmethod
    def from_npz(cls, path: str | Path) -> Skin:
        with np.load(path) as data:
            return cls(data["vertices"], data["faces"], data["joints"], data["weights"],
                       tuple(str(s) for s in data["segment_names"]), data["q_bind"],
                       data["bind_poses"])


def _as_q(model: Model, q: Any) -> np.ndarray:
    q = getattr(q, "q", q)
    q = np.asarray(q, dtype=float)
    if q.shape != (model.n_dof,):
        raise InputError(f"posture q has shape {q.shape}; expected ({model.n_dof},) joint values "
                         f"[rad or m] in Model.dof_names order.")
    return q


def _cache_key(model: Model, voxel: float, target_faces: int) -> str:
    body = model.anthropometry
    data = {"v": SKIN_VERSION, "sex": body.sex, "H": round(body.stature, 6),
            "m": round(body.body_mass, 4), "hl": round(body.hand_length, 6),
            "hb": round(body.hand_breadth, 6), "voxel": round(voxel, 7), "faces": target_faces,
            "segments": [(s.name, [round(float(x), 6) for x in s.tip]) for s in model.segments]}
    return hashlib.sha1(json.dumps(data, sort_keys=True).encode()).hexdigest()[:16]


def default_cache_dir() -> Path:
    """``$VITRUVIAN_CACHE`` or ``~/.cache/vitruvian``: where built skins are kept."""
    return Path(os.environ.get("VITRUVIAN_CACHE", Path.home() / ".cache" / "vitruvian"))


def build_skin(model: Model, *, voxel: float | None = None,
               target_faces: int = DEFAULT_TARGET_FACES, smoothing: int = 8,
               cache: bool | str | Path = False) -> Skin:
    """Generate the skin of ``model``: implicit body → marching cubes → Taubin smoothing →
    quadric decimation → bone-heat weights.

    Args:
        model: The body (any sex, percentile or stature/mass).
        voxel: Marching-cubes grid spacing [m]; default stature / 450 (3.9 mm at 1.755 m).
        target_faces: Triangle count after decimation (10k–50k is sensible).
        smoothing: Taubin smoothing iterations before decimation.
        cache: ``True`` to reuse a skin cached in :func:`default_cache_dir`, or a folder.

    Returns:
        The :class:`Skin` at the bind posture (:func:`vitruvian.skin.shape.bind_posture`).

    Raises:
        ModelError: if the surface comes out non-manifold (it should not).
        MissingDependency: without scikit-image or fast-simplification.
    """
    H = model.anthropometry.stature
    voxel = H / 450.0 if voxel is None else float(voxel)
    if not 1e-4 <= voxel <= 0.05:
        raise InputError(f"voxel {voxel} m is outside 0.0001–0.05 m; the default is stature/450.")
    if not 1000 <= target_faces <= 2_000_000:
        raise InputError(f"target_faces {target_faces} is outside 1000–2,000,000.")
    cache_file = None
    if cache:
        folder = default_cache_dir() if cache is True else Path(cache)
        cache_file = folder / f"skin-{_cache_key(model, voxel, target_faces)}.npz"
        if cache_file.exists():
            try:
                return Skin.from_npz(cache_file)
            except (OSError, ValueError, KeyError):
                pass
    shape = body_shape(model)
    v, f = _mesh.polygonise(shape, voxel)
    v, f = _mesh.largest_component(v, f)
    v = _mesh.taubin(v, f, smoothing)
    dense_v, dense_f = v, f
    for attempt in range(5):
        # Quadric decimation very rarely pinches an edge (over-shared); a slightly different
        # target count avoids it.
        v, f = _mesh.decimate(dense_v, dense_f, int(target_faces * (1 + 0.02 * attempt)))
        v, f = _mesh.largest_component(v, f)
        closed, boundary, over = _mesh.edge_topology(f)
        if closed:
            break
    v = _mesh.taubin(v, f, 2)
    if not closed:
        raise ModelError(f"the generated skin is not a closed manifold ({boundary} boundary and "
                         f"{over} over-shared edges); try another voxel size.")
    joints, weights = bone_heat_weights(v, f, model, shape)
    segments = list(model.segment_names)
    skin = Skin(v, f, joints, weights, tuple(segments), shape.q_bind,
                np.stack([shape.poses[s] for s in segments]))
    if cache_file is not None:
        skin.to_npz(cache_file)
    return skin
