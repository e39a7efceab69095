"""The avatar: the skinned body (from :mod:`vitruvian.skin`, or capsules per segment when the
skin is unavailable), split into coloured regions, plus the skeleton and landmark overlays.

The body mesh is uploaded once, at the bind posture; a new posture only sends the bone poses
``T_world_segment(q)`` (the browser does the skinning), so an update is a few kilobytes.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass
from typing import Any, Literal

import numpy as np

from vitruvian.geometry import quaternion_from_matrix
from vitruvian.kinematics import landmark_positions, segment_poses
from vitruvian.model import Model

BodyStyle = Literal["solid", "wireframe", "textured"]
SKIN_RGB = (222, 184, 158)
CLAY_RGB = (196, 186, 176)
_FINGERS = ("index", "middle", "ring", "little", "thumb")


@dataclass(frozen=True)
class BodyMesh:
    """A body surface bound to the model's segments (bind-pose vertices, 4 weights each)."""

    vertices: np.ndarray        # (n, 3) [m] at the bind posture
    faces: np.ndarray           # (m, 3)
    joints: np.ndarray          # (n, 4) segment indices
    weights: np.ndarray         # (n, 4)
    bind_poses: np.ndarray      # (n_segments, 4, 4) T_world_segment at the bind posture
    source: str                 # "skin" or "capsules"


def _all_poses(model: Model, q: np.ndarray) -> np.ndarray:
    poses = segment_poses(model, q)
    return np.stack([np.asarray(poses[name]) for name in model.segment_names])


def _capsule(a: np.ndarray, b: np.ndarray, radius: float, n_around: int = 14,
             n_cap: int = 5) -> tuple[np.ndarray, np.ndarray]:
    """A closed capsule mesh from a to b (world), radius [m]."""
    axis = b - a
    length = float(np.linalg.norm(axis))
    z = axis / length if length > 1e-9 else np.array([0.0, 0.0, 1.0])
    helper = np.array([1.0, 0, 0]) if abs(z[0]) < 0.9 else np.array([0, 1.0, 0])
    x = np.cross(z, helper)
    x /= np.linalg.norm(x)
    y = np.cross(z, x)
    rings = []
    # bottom cap (around a), then top cap (around b): latitude from -90° to +90°
    for k in range(n_cap + 1):
        phi = -np.pi / 2 + (np.pi / 2) * k / n_cap
        rings.append((a, phi))
    for k in range(n_cap + 1):
        phi = (np.pi / 2) * k / n_cap
        rings.append((b, phi))
    theta = np.linspace(0, 2 * np.pi, n_around, endpoint=False)
    verts = []
    for centre, phi in rings:
        r, h = radius * np.cos(phi), radius * np.sin(phi)
        ring = centre + h * z + r * (np.cos(theta)[:, None] * x + np.sin(theta)[:, None] * y)
        verts.append(ring)
    v = np.concatenate(verts)
    faces = []
    for i in range(len(rings) - 1):
        for j in range(n_around):
            a0, a1 = i * n_around + j, i * n_around + (j + 1) % n_around
            b0, b1 = a0 + n_around, a1 + n_around
            faces += [(a0, a1, b1), (a0, b1, b0)]
    return v, np.array(faces)


def capsule_body(model: Model) -> BodyMesh:
    """The fallback body: a capsule per segment (radius ``seg.radius``, to ``seg.tip``),
    bound rigidly to its segment."""
    poses = _all_poses(model, model.neutral)
    vs, fs, js = [], [], []
    offset = 0
    for k, seg in enumerate(model.segments):
        T = poses[k]
        tip = np.asarray(seg.tip, float)
        radius = float(seg.radius)
        if np.linalg.norm(tip) < 1e-6:
            tip = np.array([0.0, 0.0, radius * 0.5])
        radius = min(radius, 0.45 * max(float(np.linalg.norm(tip)), 0.02))
        a = T[:3, 3]
        b = T[:3, :3] @ tip + T[:3, 3]
        v, f = _capsule(a, b, radius)
        vs.append(v)
        fs.append(f + offset)
        js.append(np.full(len(v), k))
        offset += len(v)
    joints = np.zeros((offset, 4), dtype=np.int64)
    joints[:, 0] = np.concatenate(js)
    weights = np.zeros((offset, 4))
    weights[:, 0] = 1.0
    return BodyMesh(np.concatenate(vs), np.concatenate(fs), joints, weights, poses, "capsules")


def skin_body(model: Model) -> BodyMesh | None:
    """The anthropometric skin of :mod:`vitruvian.skin` (cached on disk), or None when the
    skin package or its optional dependencies are unavailable."""
    try:
        from vitruvian import skin as _skin

        built = _skin.build_skin(model, cache=True)
    except (ImportError, ValueError, RuntimeError, OSError, AttributeError):
        return None
    if tuple(built.segment_names) != tuple(model.segment_names):
        return None
    return BodyMesh(np.asarray(built.vertices), np.asarray(built.faces),
                    np.asarray(built.joints), np.asarray(built.weights),
                    np.asarray(built.bind_poses), "skin")


def body_mesh(model: Model, *, prefer: Literal["skin", "capsules"] = "skin") -> BodyMesh:
    """The best available body mesh for ``model``."""
    if prefer == "skin":
        mesh = skin_body(model)
        if mesh is not None:
            return mesh
    return capsule_body(model)


def region_of_segments(model: Model) -> dict[str, str]:
    """Colour region of each segment: fingers join their hand; the others are their own."""
    regions = {}
    for name in model.segment_names:
        side = name.split("_", 1)[0]
        if side in ("right", "left") and any(f"_{f}_" in name for f in _FINGERS):
            regions[name] = f"{side}_hand"
        else:
            regions[name] = name
    return regions


def segment_discomfort(model: Model, q: np.ndarray,
                       free: np.ndarray | None = None) -> dict[str, float]:
    """A 0–1 discomfort level per segment: the worst DOF of its proximal joint, combining the
    normalised distance from neutral and the joint-limit penalty (Abdel-Malek et al. 2006, §3.3
    terms). With
    ``free`` (DOF indices), only those DOFs count (the ones the posture problem moves)."""
    from vitruvian.measures import joint_limit_penalty

    q = np.asarray(q, float)
    span = model.upper - model.lower
    displacement = np.abs(q - model.neutral) / span
    penalty = np.asarray(joint_limit_penalty(model, q), float).ravel()
    level = np.clip(np.maximum(2.0 * displacement, penalty), 0.0, 1.0)
    if free is not None:
        mask = np.zeros(model.n_dof, bool)
        mask[np.asarray(free, int)] = True
        level = np.where(mask, level, 0.0)
    return {seg.name: float(level[members].max())
            for seg, members in zip(model.segments, _joint_members(model), strict=False)}


_MEMBERS: dict[int, list[np.ndarray]] = {}


def _joint_members(model: Model) -> list[np.ndarray]:
    """For each segment, the DOF indices of its proximal joint (cached per model)."""
    key = id(model)
    if key not in _MEMBERS:
        joint_of = [d.joint for d in model.dofs]
        _MEMBERS[key] = [np.array([i for i, j in enumerate(joint_of)
                                   if j == joint_of[seg.parent_dof]]) for seg in model.segments]
    return _MEMBERS[key]


def heat_rgb(level: float) -> tuple[int, int, int]:
    """Green (comfortable) → amber → red (at a limit)."""
    stops = np.array([[80, 170, 110], [236, 190, 70], [214, 72, 60]], float)
    t = float(np.clip(level, 0, 1)) * 2
    i = min(int(t), 1)
    c = stops[i] + (stops[i + 1] - stops[i]) * (t - i)
    red, green, blue = (int(np.rint(x)) for x in c)
    return red, green, blue


def _set_bones(handle: Any, bones: np.ndarray, wxyz: np.ndarray, position: np.ndarray) -> None:
    """Send the poses of a skinned mesh's bones (``wxyz[b]``, ``position[b]`` for the mesh's
    bone slots ``b`` in ``bones``): through :func:`_send_bones_unchecked` while this viser has
    the internals it needs, else through viser's public bone setters."""
    try:
        _send_bones_unchecked(handle, bones, wxyz, position)
    except (AttributeError, ImportError, TypeError, IndexError):   # viser's internals changed
        send_bones_public(handle, bones, wxyz, position)


def send_bones_public(handle: Any, bones: np.ndarray, wxyz: np.ndarray,
                      position: np.ndarray) -> None:
    """Send bone poses through viser's public setters (``handle.bones[i].wxyz`` and
    ``.position``); unchanged poses are skipped with an exact comparison first."""
    for slot, b in enumerate(bones):
        bone = handle.bones[slot]
        w, p = wxyz[b], position[b]
        if not np.array_equal(bone.wxyz, w):
            bone.wxyz = w
        if not np.array_equal(bone.position, p):
            bone.position = p


def _send_bones_unchecked(handle: Any, bones: np.ndarray, wxyz: np.ndarray,
                          position: np.ndarray) -> None:
    """The one use of viser internals in the viewer (viser 1.1): send bone poses without the
    public setters' per-call validation.

    What has no public equivalent: a batched (or unchecked) bone-pose write. viser 1.1 offers
    only ``MeshSkinnedHandle.bones[i].wxyz = ...`` / ``.position = ...``, one value at a time,
    each cast, compared with ``np.allclose`` and queued separately (30–140 µs a call). The
    avatar has ~140 bone slots over its colour regions, so a posture costs ~280 calls: with
    the public setters an avatar update took 108 ms (median) against 28 ms here, measured on
    the loaded 2-core CI machine. This writes the bone state and queues the same
    ``SetBoneOrientationMessage`` / ``SetBonePositionMessage`` that the setters queue, after
    the same removed-mesh check. :func:`_set_bones` falls back to :func:`send_bones_public`
    if these names change; tests check both paths give the same bone poses.
    """
    from viser import _messages

    first = handle.bones[0]._impl
    if first.mesh_impl.removed:                 # as viser's own setters refuse
        raise RuntimeError("Cannot assign a bone pose on a removed skinned mesh.")
    queue = first.mesh_impl.api._queue_scene_message
    for slot, b in enumerate(bones):
        impl = handle.bones[slot]._impl
        w, p = wxyz[b], position[b]
        if not np.array_equal(impl.wxyz, w):
            impl.wxyz[:] = w
            queue(_messages.SetBoneOrientationMessage(
                impl.name, impl.bone_index,
                (float(w[0]), float(w[1]), float(w[2]), float(w[3]))))
        if not np.array_equal(impl.position, p):
            impl.position[:] = p
            queue(_messages.SetBonePositionMessage(
                impl.name, impl.bone_index, (float(p[0]), float(p[1]), float(p[2]))))


class BodyView:
    """The avatar drawn in a viser scene: draws ``(model, q)``, ``update(q)`` re-poses it.

    It never owns the posture: call :meth:`update` with each new one.
    """

    def __init__(self, server: Any, model: Model, q: np.ndarray, *, name: str = "/body",
                 mesh: BodyMesh | None = None, style: BodyStyle = "textured",
                 discomfort_colours: bool = True, skeleton: bool = False,
                 landmarks: bool = False) -> None:
        self.server, self.model, self.name = server, model, name
        self.mesh = mesh if mesh is not None else body_mesh(model)
        self.style: BodyStyle = style
        self.discomfort_colours = discomfort_colours
        self.free: np.ndarray | None = None      # DOFs whose discomfort is coloured
        self._q = np.asarray(q, float)
        self._regions = self._split()
        self._handles: list[tuple[Any, np.ndarray, str]] = []
        self._overrides: dict[str, tuple[int, int, int]] = {}
        self._on_click: Callable[[Any], None] | None = None
        self._skeleton = None
        self._landmarks = None
        self._show_skeleton, self._show_landmarks = skeleton, landmarks
        self._draw_mesh()
        self.update(self._q)

    # ---------------------------------------------------------------- mesh regions
    def _split(self) -> list[tuple[str, np.ndarray, np.ndarray, np.ndarray, np.ndarray]]:
        mesh = self.mesh
        region_of = region_of_segments(self.model)
        names = self.model.segment_names
        dominant = mesh.joints[np.arange(len(mesh.joints)), np.argmax(mesh.weights, axis=1)]
        vertex_region = np.array([region_of[names[s]] for s in dominant])
        face_region = vertex_region[mesh.faces[:, 0]]
        out = []
        for region in dict.fromkeys(region_of.values()):
            faces = mesh.faces[face_region == region]
            if len(faces) == 0:
                continue
            used = np.unique(faces)
            remap = np.full(len(mesh.vertices), -1)
            remap[used] = np.arange(len(used))
            joints, weights = mesh.joints[used], np.array(mesh.weights[used], float)
            weights[weights < 0.06] = 0.0            # fewer bones per region to update
            weights /= weights.sum(axis=1, keepdims=True)
            bones = np.unique(joints[weights > 0])
            local = np.zeros((len(used), len(bones)))
            bone_slot = {b: i for i, b in enumerate(bones)}
            for c in range(4):
                for b in bones:
                    sel = joints[:, c] == b
                    local[sel, bone_slot[b]] += weights[sel, c]
            out.append((region, mesh.vertices[used], remap[faces], bones, local))
        return out

    # ---------------------------------------------------------------- public state
    @property
    def q(self) -> np.ndarray:
        """The posture shown now (n_dof,) [rad or m]."""
        return self._q

    @property
    def regions(self) -> tuple[str, ...]:
        """The colour regions of the avatar (a segment, or a hand with its fingers)."""
        return tuple(region for region, *_ in self._regions)

    def base_rgb(self) -> tuple[int, int, int]:
        """The avatar's own colour in the current style (skin tone or clay)."""
        return SKIN_RGB if self.style == "textured" else CLAY_RGB

    def region_colour(self, region: str) -> tuple[int, int, int]:
        """The colour a region is drawn in now (RGB 0–255).

        Raises:
            KeyError: no region of that name (see :attr:`regions`).
        """
        for handle, _, name in self._handles:
            if name == region:
                red, green, blue = (int(c) for c in handle.color)
                return red, green, blue
        raise KeyError(f"no avatar region named {region!r}; see BodyView.regions.")

    def set_region_colours(self, colours: Mapping[str, tuple[int, int, int]]) -> None:
        """Draw these regions in these colours (RGB 0–255) instead of the avatar's own or
        discomfort colours, until called again; an empty mapping gives them back."""
        self._overrides = dict(colours)
        with self.server.atomic():
            self._colour(self._q)

    def on_click(self, callback: Callable[[Any], None] | None) -> None:
        """Call ``callback(event)`` (viser's click event, with ``ray_origin`` and
        ``ray_direction``) when the body is clicked; kept when the mesh is redrawn."""
        self._on_click = callback
        self._bind_clicks()

    def _bind_clicks(self) -> None:
        callback = self._on_click
        if callback is None:
            return
        for handle, _, _ in self._handles:
            handle.on_click(callback)

    def _draw_mesh(self) -> None:
        for handle, _, _ in self._handles:
            handle.remove()
        self._handles = []
        bind = self.mesh.bind_poses
        for region, vertices, faces, bones, weights in self._regions:
            handle = self.server.scene.add_mesh_skinned(
                f"{self.name}/skin/{region}", vertices.astype(np.float32),
                faces.astype(np.uint32),
                bone_wxyzs=quaternion_from_matrix(bind[bones, :3, :3]),
                bone_positions=bind[bones, :3, 3],
                skin_weights=weights.astype(np.float32),
                color=self.base_rgb(), wireframe=self.style == "wireframe",
                material="standard", flat_shading=False, side="front",
                cast_shadow=True, receive_shadow=0.3)
            self._handles.append((handle, bones, region))
        self._bind_clicks()

    def set_style(self, style: BodyStyle) -> None:
        if style != self.style:
            self.style = style
            self._draw_mesh()
            self.update(self._q)

    def set_discomfort_colours(self, on: bool) -> None:
        self.discomfort_colours = bool(on)
        self.update(self._q)

    def set_skeleton(self, on: bool) -> None:
        self._show_skeleton = bool(on)
        self.update(self._q)

    def set_landmarks(self, on: bool) -> None:
        self._show_landmarks = bool(on)
        self.update(self._q)

    # ---------------------------------------------------------------- posture
    def update(self, q: Any) -> None:
        """Re-pose the avatar at ``q`` (a State or an array (n_dof,))."""
        q = np.asarray(getattr(q, "q", q), float)
        self._q = q
        poses = _all_poses(self.model, q)
        wxyz = quaternion_from_matrix(poses[:, :3, :3])
        position = poses[:, :3, 3]
        with self.server.atomic():
            for handle, bones, _ in self._handles:
                _set_bones(handle, bones, wxyz, position)
            self._colour(q)
            self._draw_overlays(q, poses)

    def _colour(self, q: np.ndarray) -> None:
        """Colour each region: an override, else its discomfort level at ``q``, else the
        avatar's own colour."""
        colours = segment_discomfort(self.model, q, self.free) if self.discomfort_colours \
            else None
        region_level: dict[str, float] = {}
        if colours is not None:
            region_of = region_of_segments(self.model)
            for seg, level in colours.items():
                r = region_of[seg]
                region_level[r] = max(region_level.get(r, 0.0), level)
        for handle, _, region in self._handles:
            override = self._overrides.get(region)
            if override is not None:
                handle.color = override
            elif colours is not None and self.style != "wireframe" and \
                    region_level.get(region, 0.0) > 0.0:
                rgb = heat_rgb(region_level.get(region, 0.0))
                base = np.array(self.base_rgb(), float)
                mixed = tuple(int(x) for x in 0.45 * base + 0.55 * np.array(rgb))
                handle.color = mixed
            else:
                handle.color = self.base_rgb()

    def _draw_overlays(self, q: np.ndarray, poses: np.ndarray) -> None:
        model = self.model
        if self._show_skeleton:
            starts, ends = [], []
            for k, seg in enumerate(model.segments):
                T = poses[k]
                starts.append(T[:3, 3])
                ends.append(T[:3, :3] @ np.asarray(seg.tip) + T[:3, 3])
            pts = np.stack([np.array(starts), np.array(ends)], axis=1).astype(np.float32)
            if self._skeleton is None:
                self._skeleton = self.server.scene.add_line_segments(
                    f"{self.name}/skeleton", pts, colors=(30, 60, 120), thickness=3.0,
                    thickness_units="screen")
            else:
                self._skeleton.points = pts
        elif self._skeleton is not None:
            self._skeleton.remove()
            self._skeleton = None
        if self._show_landmarks:
            lm = np.stack([np.asarray(p, float) for p in landmark_positions(model, q).values()])
            if self._landmarks is None:
                self._landmarks = self.server.scene.add_point_cloud(
                    f"{self.name}/landmarks", lm.astype(np.float32),
                    colors=(40, 90, 220), point_size=0.018, point_shape="circle")
            else:
                self._landmarks.points = lm.astype(np.float32)
        elif self._landmarks is not None:
            self._landmarks.remove()
            self._landmarks = None

    def remove(self) -> None:
        for handle, _, _ in self._handles:
            handle.remove()
        self._handles = []
        for h in (self._skeleton, self._landmarks):
            if h is not None:
                h.remove()
        self._skeleton = self._landmarks = None
