"""Workspace layers of the viewer (Abdel-Malek et al. 2006, §6–7): the reach envelope as a
translucent surface and
the zone volume (discomfort, effort or joint displacement) cut by three sliding planes.

Both are :class:`~vitruvian.viewer.scene.Layer` objects (``update(model, q)``, ``remove()``),
added with :meth:`vitruvian.viewer.ViewerApp.add_layer`; they live in world coordinates [m].

The zone planes are drawn as textured quads, one texel block per voxel, grey
``round(255·(1 − v))`` (white = least, black = most; :func:`vitruvian.workspace.gray_levels`).
Unreachable voxels are either left out (transparent) or drawn red. Each plane is split into
rectangles that hold only opaque texels, so the three crossing planes never hide one another
behind see-through texels (the browser writes depth even where a texel is transparent).
"""

from __future__ import annotations

import threading
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np

from vitruvian.errors import InputError, MissingDependency
from vitruvian.model import Model

ENVELOPE_RGB = (70, 135, 215)
ENVELOPE_OPACITY = 0.28
#: The chains the viewer offers (the 21-DOF chain of Abdel-Malek et al. 2006, either arm).
ENVELOPE_CHAINS = {"right arm + spine": "spine,right_arm", "left arm + spine": "spine,left_arm",
                   "right arm": "right_arm", "left arm": "left_arm"}

#: Zone planes: name -> (cut axis, in-plane axis along the image columns, along the rows).
PLANES: dict[str, tuple[int, int, int]] = {"xy": (2, 0, 1), "xz": (1, 0, 2), "yz": (0, 1, 2)}
PLANE_RGB = {"xy": (40, 90, 220), "xz": (30, 160, 70), "yz": (215, 60, 50)}
UNREACHABLE_RGBA = (214, 48, 39, 255)
UNREACHABLE_MODES = ("transparent", "red")
_AXES = "xyz"


# --------------------------------------------------------------------------- envelope
def display_mesh(vertices: np.ndarray, faces: np.ndarray, *, smoothing: int = 40,
                 max_faces: int = 20_000) -> tuple[np.ndarray, np.ndarray]:
    """The envelope surface as drawn: Taubin-smoothed (λ = 0.5, μ = −0.53; it does not
    shrink the surface, so the envelope keeps its extent within a fraction of a voxel) and,
    when the optional ``fast_simplification`` package is installed (the skin extra),
    decimated to about ``max_faces`` triangles (a translucent surface is costly to draw in
    software-rendered browsers). Vertices [m]."""
    import scipy.sparse as sp

    v = np.asarray(vertices, float)
    f = np.asarray(faces, np.int64)
    if len(f) == 0 or len(v) == 0:
        return v.astype(np.float32), f.astype(np.uint32)
    n = len(v)
    i = np.concatenate([f[:, 0], f[:, 1], f[:, 2], f[:, 1], f[:, 2], f[:, 0]])
    j = np.concatenate([f[:, 1], f[:, 2], f[:, 0], f[:, 0], f[:, 1], f[:, 2]])
    A = sp.coo_matrix((np.ones(len(i)), (i, j)), shape=(n, n)).tocsr()
    A.data[:] = 1.0                                   # each neighbour once
    degree = np.asarray(A.sum(axis=1)).ravel()
    W = sp.diags(1.0 / np.maximum(degree, 1.0)) @ A
    for _ in range(int(smoothing)):
        v = v + 0.5 * (W @ v - v)
        v = v - 0.53 * (W @ v - v)
    if len(f) > max_faces:
        try:
            import fast_simplification
        except ImportError:
            pass
        else:
            v, f = fast_simplification.simplify(v.astype(np.float32), f.astype(np.int32),
                                                target_reduction=1.0 - max_faces / len(f))
    return np.asarray(v, np.float32), np.asarray(f, np.uint32)


class EnvelopeLayer:
    """The reach envelope of a chain, drawn as a translucent surface.

    The envelope is the sampled one of :func:`vitruvian.workspace.cached_envelope` for
    ``chain`` of the current body, with the DOFs outside the chain held at ``base`` (the
    task's initial posture, so a seated task gets the seated envelope where the body sits).
    It is computed on a background thread the first time (≈ 2–5 s), then read from the reach
    library's cache on disk, and rebuilt whenever the body or the base posture changes.

    Args:
        server: The viser server.
        chain: DOF groups, e.g. ``"spine,right_arm"`` (see :data:`ENVELOPE_CHAINS`).
        base: The base posture (n_dof,) [rad or m], or a callable returning it; None = the
            model's neutral (standing) posture.
        on_change: Called (no arguments) when the surface is drawn or its status changes.
        on_error: Called with a message when the envelope cannot be built.
    """

    def __init__(self, server: Any, *, chain: str = "spine,right_arm",
                 base: np.ndarray | Callable[[], np.ndarray] | None = None,
                 name: str = "/workspace/reach_envelope", color: tuple[int, int, int] =
                 ENVELOPE_RGB, opacity: float = ENVELOPE_OPACITY,
                 on_change: Callable[[], None] | None = None,
                 on_error: Callable[[str], None] | None = None) -> None:
        self.server, self.name = server, name
        self.chain = chain
        self.color, self.opacity = color, float(opacity)
        self._base = base
        self.on_change = on_change or (lambda: None)
        self.on_error = on_error or (lambda message: None)
        self.handle: Any = None
        self.envelope: Any = None            # the drawn ReachEnvelope
        self.mesh: tuple[np.ndarray, np.ndarray] | None = None     # as drawn (display_mesh)
        self.token = ""                       # chain token of the drawn (or pending) envelope
        self.status = "waiting for a body"
        self.state = "computing"              # "computing", "ready" or "error"
        self.visible = True
        self._model: Model | None = None
        self._key: tuple | None = None
        self._generation = 0
        self._lock = threading.Lock()
        self._ready = threading.Event()
        self._removed = False

    # ---------------------------------------------------------------- layer
    def update(self, model: Model, q: np.ndarray | None = None) -> None:
        """Follow the body: rebuild when the model, the chain or the base posture changed
        (``q`` is not used: the envelope does not move with the posture)."""
        base = self._base_posture(model)
        key = (id(model), self.chain, base.tobytes())
        if key == self._key or self._removed:
            return
        self._key, self._model = key, model
        from vitruvian.workspace import chain_from_spec

        try:
            # posture "task" as in vitruvian.workspace.recipe_from_task: a zones run of the
            # same task then shares this envelope in the cache
            chain = chain_from_spec(model, self.chain, base=base, posture="task")
        except (InputError, KeyError, ValueError) as err:
            self._fail(f"reach envelope: {err}")
            return
        token = chain.token()
        if token == self.token:
            return
        self.token = token
        self._start(chain)

    def remove(self) -> None:
        self._removed = True
        with self._lock:
            self._generation += 1
            if self.handle is not None:
                self.handle.remove()
                self.handle = None

    # ---------------------------------------------------------------- controls
    def set_chain(self, chain: str) -> None:
        """Show another chain's envelope, e.g. ``"spine,left_arm"``."""
        if chain == self.chain:
            return
        self.chain = chain
        self._key = None
        if self._model is not None:
            self.update(self._model)

    def set_visible(self, visible: bool) -> None:
        self.visible = bool(visible)
        if self.handle is not None:
            self.handle.visible = self.visible

    def wait(self, timeout: float = 120.0) -> bool:
        """Block until the current envelope is drawn (tests); False on timeout or error."""
        return self._ready.wait(timeout) and self.handle is not None

    @property
    def vertices(self) -> np.ndarray:
        """Drawn surface vertices (V, 3) [m, world] (empty before the first envelope)."""
        return np.zeros((0, 3)) if self.envelope is None else np.asarray(self.envelope.vertices)

    @property
    def faces(self) -> np.ndarray:
        return np.zeros((0, 3), int) if self.envelope is None else np.asarray(self.envelope.faces)

    # ---------------------------------------------------------------- work
    def _base_posture(self, model: Model) -> np.ndarray:
        base = self._base() if callable(self._base) else self._base
        base = model.neutral if base is None else np.asarray(base, float)
        if base.shape != (model.n_dof,):
            return np.asarray(model.neutral, float)
        return np.ascontiguousarray(base, dtype=float)

    def _start(self, chain: Any) -> None:
        with self._lock:
            self._generation += 1
            generation = self._generation
            self._ready.clear()
            self.state = "computing"
            self.status = f"computing the {chain.name} envelope…"
        self.on_change()
        thread = threading.Thread(target=self._compute, args=(chain, generation),
                                  name="vitruvian-envelope", daemon=True)
        thread.start()

    def _compute(self, chain: Any, generation: int) -> None:
        from vitruvian.workspace import cached_envelope

        try:
            env = cached_envelope(chain)
        except ImportError as err:               # scikit-image meshes a new envelope
            if generation == self._generation:
                self._fail(str(MissingDependency("the reach envelope", "workspace", err)))
            return
        except (InputError, ValueError, RuntimeError, OSError, MemoryError) as err:
            if generation == self._generation:
                self._fail(f"reach envelope of {chain.name}: {err}")
            return
        with self._lock:
            if generation != self._generation or self._removed:
                return                         # a newer body or chain was asked for
            vertices, faces = self.mesh = display_mesh(env.vertices, env.faces)
            old, self.handle = self.handle, None
            if len(faces):
                self.handle = self.server.scene.add_mesh_simple(
                    self.name, vertices, faces, color=self.color, opacity=self.opacity,
                    side="front", flat_shading=False, cast_shadow=False,
                    receive_shadow=False, visible=self.visible)
            elif old is not None:
                old.remove()
            self.envelope = env
            a = chain.model.anthropometry
            who = f"P{a.percentile:g}" if a.percentile is not None else f"{a.stature:.2f} m"
            self.status = (f"{env.chain} · {a.sex} {who} in the task's posture · "
                           f"{env.volume:.2f} m³ · max reach {env.max_reach():.2f} m")
            self.state = "ready"
            self._ready.set()
        self.on_change()

    def _fail(self, message: str) -> None:
        self.status, self.state = message, "error"
        self._ready.set()
        self.on_error(message)
        self.on_change()


# --------------------------------------------------------------------------- zones
def load_zone_volume(directory: str | Path) -> Any:
    """Read a zones output directory (``vitruvian zones TASK -o DIR``) for the viewer.

    Raises:
        InputError: the directory is missing or holds no valid ``zones.npz``.
    """
    from vitruvian.workspace import load_zones

    path = Path(str(directory).strip()).expanduser()
    if not path.is_dir():
        raise InputError(f"zones directory {str(path)!r} does not exist; give the folder "
                         f"written by 'vitruvian zones TASK -o DIR'.")
    try:
        volume = load_zones(path)
    except InputError:
        raise
    except (OSError, ValueError, KeyError) as err:
        raise InputError(f"zones directory {str(path)!r}: zones.npz is not a zones file "
                         f"({err}); write it again with 'vitruvian zones'.") from err
    if np.asarray(volume.status).ndim != 3:
        raise InputError(f"zones directory {str(path)!r}: expected a 3-D volume, got shape "
                         f"{np.asarray(volume.status).shape}.")
    return volume


def rectangles(mask: np.ndarray) -> list[tuple[int, int, int, int]]:
    """Cover the True cells of a 2-D mask with disjoint rectangles ``(r0, r1, c0, c1)``
    (end-exclusive): runs along each row, merged with identical runs of the next rows."""
    mask = np.asarray(mask, bool)
    out: list[tuple[int, int, int, int]] = []
    open_runs: dict[tuple[int, int], int] = {}          # (c0, c1) -> first row
    for r in range(mask.shape[0] + 1):
        runs = set()
        if r < mask.shape[0]:
            row = np.r_[False, mask[r], False].astype(np.int8)
            edges = np.flatnonzero(np.diff(row))
            runs = {(int(a), int(b)) for a, b in zip(edges[::2], edges[1::2], strict=True)}
        for run in list(open_runs):
            if run not in runs:
                out.append((open_runs.pop(run), r, run[0], run[1]))
        for run in runs:
            open_runs.setdefault(run, r)
    return sorted(out)


class ZoneLayer:
    """A zone volume cut by three axis-aligned planes (XY, XZ, YZ) the user slides.

    Args:
        server: The viser server.
        volume: A :class:`vitruvian.workspace.ZoneVolume` (:func:`load_zone_volume`).
        measure: ``discomfort``, ``effort`` or ``joint_displacement``.
        cuts: ``{plane: position [m]}`` along the cut axis (XY cuts z, XZ cuts y, YZ cuts x);
            default the middle of the grid.
        unreachable: ``transparent`` (left out) or ``red``.
        source: Where the volume came from (shown in the panel).
    """

    def __init__(self, server: Any, volume: Any, *, measure: str = "discomfort",
                 cuts: dict[str, float] | None = None, unreachable: str = "transparent",
                 name: str = "/workspace/zones", source: str = "") -> None:
        from vitruvian.workspace import MEASURES

        self.server, self.volume, self.name, self.source = server, volume, name, source
        self.measures = tuple(MEASURES)
        self.grid = volume.grid
        self.shape = tuple(int(n) for n in self.grid.shape)
        self.h = float(self.grid.spacing)
        self.origin = np.asarray(self.grid.origin, float)
        self.status = np.asarray(volume.status)
        self._check_measure(measure)
        self._check_unreachable(unreachable)
        # the measure drawn from (_active) and the one published to readers (measure): the
        # latter changes only once every plane shows the new measure
        self._active = measure
        self.measure = measure
        self.unreachable = unreachable
        self.visible = True
        self.index = {p: self.shape[PLANES[p][0]] // 2 for p in PLANES}
        self.shown = {p: True for p in PLANES}
        # one texel block per voxel: about 256 texels along the longer side
        self.texels = int(np.clip(256 // max(self.shape), 1, 16))
        self.quads: dict[str, list[tuple[Any, tuple[int, int, int, int]]]] = \
            {p: [] for p in PLANES}
        self.outlines: dict[str, Any] = {}
        self._lock = threading.RLock()
        for plane, value in (cuts or {}).items():
            self.index[self._plane(plane)] = self._to_index(plane, value)
        self._draw_all()

    # ---------------------------------------------------------------- queries
    def cut(self, plane: str) -> float:
        """Position [m] of ``plane`` along its cut axis (a grid node)."""
        axis = PLANES[self._plane(plane)][0]
        return float(self.origin[axis] + self.h * self.index[plane])

    def cut_range(self, plane: str) -> tuple[float, float]:
        """First and last node along the cut axis of ``plane`` [m]."""
        axis = PLANES[self._plane(plane)][0]
        return float(self.origin[axis]), float(self.origin[axis] + self.h *
                                               (self.shape[axis] - 1))

    def slice_gray(self, plane: str, index: int | None = None) -> tuple[np.ndarray, np.ndarray]:
        """Grey levels and the reachable mask of a plane, as image rows × columns
        (rows along the plane's second axis, columns along its first)."""
        axis, _, _ = PLANES[self._plane(plane)]
        k = self.index[plane] if index is None else int(index)
        gray = np.take(np.asarray(self.volume.gray[self._active]), k, axis=axis).T
        reached = np.take(self.status, k, axis=axis).T == 1
        return gray, reached

    def slice_rgba(self, plane: str, index: int | None = None) -> np.ndarray:
        """The plane's colours, one RGBA pixel per voxel (rows × columns, see
        :meth:`slice_gray`): grey where reached; transparent or red elsewhere."""
        gray, reached = self.slice_gray(plane, index)
        rgba = np.zeros(gray.shape + (4,), np.uint8)
        rgba[..., :3] = gray[..., None]
        rgba[..., 3] = 255
        if self.unreachable == "red":
            rgba[~reached] = UNREACHABLE_RGBA
        else:
            rgba[~reached] = 0
        return rgba

    def value_range(self) -> tuple[float, float]:
        """Smallest and largest raw value of the measure over the reached voxels."""
        values = np.asarray(self.volume.values[self._active])[self.status == 1]
        return (float(values.min()), float(values.max())) if values.size else (0.0, 0.0)

    # ---------------------------------------------------------------- controls
    def set_measure(self, measure: str) -> None:
        self._check_measure(measure)
        with self._lock:
            if measure != self._active:
                self._active = measure
                self._draw_all()
            self.measure = measure

    def set_unreachable(self, mode: str) -> None:
        self._check_unreachable(mode)
        if mode != self.unreachable:
            self.unreachable = mode
            self._draw_all()

    def set_cut(self, plane: str, value: float) -> float:
        """Move ``plane`` to the grid node nearest ``value`` [m]; returns where it went."""
        k = self._to_index(plane, value)
        if k != self.index[plane]:
            self.index[plane] = k
            self._draw_plane(plane)
        return self.cut(plane)

    def set_index(self, plane: str, k: int) -> None:
        axis = PLANES[self._plane(plane)][0]
        self.set_cut(plane, self.origin[axis] + self.h * int(k))

    def show_plane(self, plane: str, on: bool) -> None:
        self.shown[self._plane(plane)] = bool(on)
        self._draw_plane(plane)

    def set_visible(self, visible: bool) -> None:
        self.visible = bool(visible)
        self._draw_all()

    def update(self, model: Model, q: np.ndarray) -> None:
        """Zones are fixed in the world: nothing follows the posture."""

    def remove(self) -> None:
        with self._lock:
            for plane in PLANES:
                self._clear(plane)

    # ---------------------------------------------------------------- drawing
    def _draw_all(self) -> None:
        with self._lock, self.server.atomic():
            for plane in PLANES:
                self._draw_plane(plane)

    def _clear(self, plane: str) -> None:
        for handle, _ in self.quads[plane]:
            handle.remove()
        self.quads[plane] = []
        outline = self.outlines.pop(plane, None)
        if outline is not None:
            outline.remove()

    def _draw_plane(self, plane: str) -> None:
        with self._lock, self.server.atomic():
            self._clear(plane)
            if not (self.visible and self.shown[plane]):
                return
            axis, col_axis, row_axis = PLANES[plane]
            R = np.zeros((3, 3))
            R[col_axis, 0] = R[row_axis, 1] = 1.0
            R[:, 2] = np.cross(R[:, 0], R[:, 1])
            from vitruvian.geometry import quaternion_from_matrix

            wxyz = quaternion_from_matrix(R)
            rgba = self.slice_rgba(plane)
            cut = self.cut(plane)
            s = self.texels
            h, o = self.h, self.origin
            for k, (r0, r1, c0, c1) in enumerate(rectangles(rgba[..., 3] > 0)):
                image = np.repeat(np.repeat(rgba[r0:r1, c0:c1], s, axis=0), s, axis=1)
                centre = np.zeros(3)
                centre[axis] = cut
                centre[col_axis] = o[col_axis] + h * (c0 + c1 - 1) / 2
                centre[row_axis] = o[row_axis] + h * (r0 + r1 - 1) / 2
                handle = self.server.scene.add_image(
                    f"{self.name}/{plane}/{k}", image, render_width=h * (c1 - c0),
                    render_height=h * (r1 - r0), format="png", cast_shadow=False,
                    receive_shadow=False, wxyz=wxyz, position=centre)
                self.quads[plane].append((handle, (r0, r1, c0, c1)))
            self.outlines[plane] = self.server.scene.add_line_segments(
                f"{self.name}/{plane}_outline", self._outline(plane),
                colors=PLANE_RGB[plane], thickness=2.0,
                thickness_units="screen")

    def _outline(self, plane: str) -> np.ndarray:
        """The plane's full extent (all voxels, reachable or not) as 4 segments [m]."""
        axis, a, b = PLANES[plane]
        lo = self.origin - self.h / 2
        hi = self.origin + self.h * (np.asarray(self.shape) - 0.5)
        corners = []
        for u, v in ((0, 0), (1, 0), (1, 1), (0, 1)):
            p = np.zeros(3)
            p[axis] = self.cut(plane)
            p[a] = (lo, hi)[u][a]
            p[b] = (lo, hi)[v][b]
            corners.append(p)
        return np.array([[corners[i], corners[(i + 1) % 4]] for i in range(4)], np.float32)

    # ---------------------------------------------------------------- checks
    def _plane(self, plane: str) -> str:
        if plane not in PLANES:
            raise InputError(f"zone plane {plane!r} is not known; expected one of "
                             f"{', '.join(PLANES)}.")
        return plane

    def _to_index(self, plane: str, value: Any) -> int:
        axis = PLANES[self._plane(plane)][0]
        try:
            v = float(value)
        except (TypeError, ValueError) as err:
            raise InputError(f"{plane.upper()} plane position: expected a number [m], got "
                             f"{value!r}.") from err
        if not np.isfinite(v):
            raise InputError(f"{plane.upper()} plane position: expected a finite number [m], "
                             f"got {value!r}.")
        k = int(np.rint((v - self.origin[axis]) / self.h))
        return int(np.clip(k, 0, self.shape[axis] - 1))

    def _check_measure(self, measure: str) -> None:
        if measure not in self.measures:
            raise InputError(f"zone measure {measure!r} is not known; expected one of "
                             f"{', '.join(self.measures)}.")

    @staticmethod
    def _check_unreachable(mode: str) -> None:
        if mode not in UNREACHABLE_MODES:
            raise InputError(f"unreachable voxels {mode!r}: expected one of "
                             f"{', '.join(UNREACHABLE_MODES)}.")


__all__ = [
    "ENVELOPE_CHAINS",
    "PLANES",
    "EnvelopeLayer",
    "ZoneLayer",
    "load_zone_volume",
    "rectangles",
]
