"""glTF 2.0 binary (``.glb``) export of the skinned avatar: skeleton, skin, mesh, material,
posture or animation.

Layout of the file:

* one node per segment (named as the segment), parented as ``Segment.parent_segment``; their
  local translation/rotation give the exported posture (or the first animation frame);
* one skinned mesh node (``vitruvian_skin``) at the scene root: POSITION, NORMAL, TEXCOORD_0,
  JOINTS_0 / WEIGHTS_0 (4 influences), inverse bind matrices at the skin's bind posture;
* a skin-tone metallic-roughness material with an embedded procedural texture (PNG);
* with a motion: one animation, LINEAR rotation/translation channels per segment node.

Frames: glTF is y-up with the asset's front along +z, in metres. A world point
``(x anterior, y left, z up)`` is written as ``(y, z, x)``: the avatar faces +z and stands on
y = 0. Written with numpy only (no glTF library).
"""

from __future__ import annotations

import json
import math
import struct
from pathlib import Path
from typing import Any

import numpy as np

from vitruvian.errors import InputError
from vitruvian.geometry import quaternion_from_matrix
from vitruvian.model import Model

# world (x anterior, y left, z up) → glTF (x = left, y = up, z = front)
C = np.array([[0.0, 1.0, 0.0], [0.0, 0.0, 1.0], [1.0, 0.0, 0.0]])
C4 = np.eye(4)
C4[:3, :3] = C

FLOAT, UBYTE, USHORT, UINT = 5126, 5121, 5123, 5125
ARRAY_BUFFER, ELEMENT_ARRAY_BUFFER = 34962, 34963


def to_gltf_frame(T_world: np.ndarray) -> np.ndarray:
    """A world pose (..., 4, 4) expressed in glTF axes: ``C T C^T``."""
    return C4 @ T_world @ C4.T


def quaternion_xyzw(R: np.ndarray) -> np.ndarray:
    """Unit quaternions (..., 4) in glTF order (x, y, z, w) of rotations (..., 3, 3)."""
    q = quaternion_from_matrix(R)                   # (w, x, y, z), w ≥ 0
    return np.concatenate([q[..., 1:], q[..., :1]], axis=-1)


class _Buffer:
    def __init__(self) -> None:
        self.data = bytearray()
        self.views: list[dict] = []
        self.accessors: list[dict] = []

    def view(self, raw: bytes, target: int | None = None) -> int:
        while len(self.data) % 4:
            self.data.append(0)
        view = {"buffer": 0, "byteOffset": len(self.data), "byteLength": len(raw)}
        if target is not None:
            view["target"] = target
        self.data.extend(raw)
        self.views.append(view)
        return len(self.views) - 1

    def accessor(self, array: np.ndarray, component: int, kind: str, *,
                 target: int | None = None, bounds: bool = False) -> int:
        dtype = {FLOAT: np.float32, UBYTE: np.uint8, USHORT: np.uint16, UINT: np.uint32}[component]
        arr = np.ascontiguousarray(array, dtype=dtype)
        view = self.view(arr.tobytes(), target)
        acc: dict[str, Any] = {"bufferView": view, "componentType": component,
                               "count": int(arr.shape[0]), "type": kind}
        if bounds:
            flat = arr.reshape(arr.shape[0], -1)
            acc["min"] = [float(x) if component == FLOAT else int(x) for x in flat.min(0)]
            acc["max"] = [float(x) if component == FLOAT else int(x) for x in flat.max(0)]
        self.accessors.append(acc)
        return len(self.accessors) - 1


def _normalised_float32_weights(weights: np.ndarray) -> np.ndarray:
    w = np.asarray(weights, dtype=np.float32).copy()
    w /= w.sum(axis=1, keepdims=True)
    rest = w[:, 1:].sum(axis=1, dtype=np.float32)
    w[:, 0] = np.float32(1.0) - rest
    return w


def _local_transforms(model: Model, poses: dict[str, np.ndarray]):
    """Local (translation, rotation xyzw) of every segment node in glTF axes."""
    trans, rots = [], []
    for seg in model.segments:
        G = to_gltf_frame(poses[seg.name])
        if seg.parent_segment is not None:
            G = np.linalg.inv(to_gltf_frame(poses[seg.parent_segment])) @ G
        trans.append(G[..., :3, 3])
        rots.append(quaternion_xyzw(G[..., :3, :3]))
    return trans, rots


def gltf_document(model: Model, skin, q: Any = None, *, motion: tuple[np.ndarray, np.ndarray]
                  | None = None, texture_size: int = 256) -> tuple[dict, bytes]:
    """The glTF JSON and binary buffer for ``skin`` at posture ``q`` (or an animation).

    Args:
        model: The model ``skin`` was built for.
        skin: A :class:`vitruvian.skin.Skin`.
        q: Posture [rad or m] (State or array); default the skin's bind posture.
        motion: ``(times (k,) [s], q (k, n_dof))`` for an animation (overrides ``q``).
        texture_size: Side of the embedded texture [px].
    """
    from vitruvian.kinematics import segment_poses
    from vitruvian.render.material import SKIN, texture_image
    from vitruvian.render.raster import png_bytes, vertex_normals

    if skin.segment_names != model.segment_names:
        raise InputError("the skin was built for another model (its segments differ).")
    names = list(model.segment_names)
    index = {n: i for i, n in enumerate(names)}
    if motion is not None:
        times, Q = motion
        q0 = Q[0]
    else:
        q0 = skin.q_bind if q is None else np.asarray(getattr(q, "q", q), float)
    buf = _Buffer()

    # ---------------------------------------------------------------- mesh
    V = skin.vertices @ C.T
    N = vertex_normals(skin.vertices, skin.faces) @ C.T
    uv = np.column_stack([(skin.vertices[:, 1] + 0.7 * skin.vertices[:, 0]) * 4.0,
                          -skin.vertices[:, 2] * 4.0])                 # 25 cm texture tiles
    attributes = {
        "POSITION": buf.accessor(V, FLOAT, "VEC3", target=ARRAY_BUFFER, bounds=True),
        "NORMAL": buf.accessor(N, FLOAT, "VEC3", target=ARRAY_BUFFER),
        "TEXCOORD_0": buf.accessor(uv, FLOAT, "VEC2", target=ARRAY_BUFFER),
        "JOINTS_0": buf.accessor(np.where(skin.weights > 0, skin.joints, 0),
                                 UBYTE if len(names) < 256 else USHORT, "VEC4",
                                 target=ARRAY_BUFFER),
        "WEIGHTS_0": buf.accessor(_normalised_float32_weights(skin.weights), FLOAT, "VEC4",
                                  target=ARRAY_BUFFER),
    }
    indices = buf.accessor(skin.faces.reshape(-1), UINT, "SCALAR", target=ELEMENT_ARRAY_BUFFER)
    ibm = np.linalg.inv(to_gltf_frame(skin.bind_poses))                 # (B, 4, 4)
    ibm_acc = buf.accessor(np.transpose(ibm, (0, 2, 1)).reshape(len(names), 16), FLOAT, "MAT4")
    image_view = buf.view(png_bytes(texture_image(texture_size)))

    # ---------------------------------------------------------------- nodes
    poses0 = segment_poses(model, q0)
    trans, rots = _local_transforms(model, poses0)
    nodes: list[dict] = []
    for i, seg in enumerate(model.segments):
        node: dict[str, Any] = {"name": seg.name,
                                "translation": [float(x) for x in trans[i]],
                                "rotation": [float(x) for x in rots[i]]}
        children = [index[s.name] for s in model.segments if s.parent_segment == seg.name]
        if children:
            node["children"] = children
        nodes.append(node)
    roots = [index[s.name] for s in model.segments if s.parent_segment is None]
    mesh_node = len(nodes)
    nodes.append({"name": "vitruvian_skin", "mesh": 0, "skin": 0})
    base = SKIN.base_color
    lin = [float(c / 12.92 if c <= 0.04045 else ((c + 0.055) / 1.055) ** 2.4) for c in base]
    doc: dict[str, Any] = {
        "asset": {"version": "2.0", "generator": "vitruvian (vitruvian.io.gltf)"},
        "scene": 0,
        "scenes": [{"name": model.name, "nodes": [*roots, mesh_node]}],
        "nodes": nodes,
        "meshes": [{"name": "skin", "primitives": [{"attributes": attributes,
                                                    "indices": indices, "material": 0,
                                                    "mode": 4}]}],
        "skins": [{"name": "skeleton", "inverseBindMatrices": ibm_acc,
                   "joints": list(range(len(names))), "skeleton": roots[0]}],
        "materials": [{"name": "skin", "pbrMetallicRoughness": {
            "baseColorFactor": [1.0, 1.0, 1.0, 1.0],
            "baseColorTexture": {"index": 0}, "metallicFactor": 0.0,
            "roughnessFactor": SKIN.roughness}, "doubleSided": False,
            "extras": {"baseColorLinear": lin}}],
        "textures": [{"sampler": 0, "source": 0}],
        "samplers": [{"magFilter": 9729, "minFilter": 9987, "wrapS": 10497, "wrapT": 10497}],
        "images": [{"name": "skin_texture", "bufferView": image_view, "mimeType": "image/png"}],
    }

    # ---------------------------------------------------------------- animation
    if motion is not None:
        times, Q = motion
        poses = segment_poses(model, Q)                                  # (k, 4, 4) each
        trans, rots = _local_transforms(model, poses)
        t_acc = buf.accessor(np.asarray(times, float), FLOAT, "SCALAR", bounds=True)
        samplers, channels = [], []
        for i in range(len(names)):
            r = rots[i].copy()
            # keep consecutive quaternions in one hemisphere for smooth interpolation
            for k in range(1, len(r)):
                if np.dot(r[k], r[k - 1]) < 0:
                    r[k] = -r[k]
            samplers.append({"input": t_acc, "output": buf.accessor(r, FLOAT, "VEC4"),
                             "interpolation": "LINEAR"})
            channels.append({"sampler": len(samplers) - 1,
                             "target": {"node": i, "path": "rotation"}})
            if np.ptp(trans[i], axis=0).max() > 1e-9:
                samplers.append({"input": t_acc, "output": buf.accessor(trans[i], FLOAT, "VEC3"),
                                 "interpolation": "LINEAR"})
                channels.append({"sampler": len(samplers) - 1,
                                 "target": {"node": i, "path": "translation"}})
        doc["animations"] = [{"name": "motion", "samplers": samplers, "channels": channels}]

    doc["accessors"] = buf.accessors
    doc["bufferViews"] = buf.views
    while len(buf.data) % 4:
        buf.data.append(0)
    doc["buffers"] = [{"byteLength": len(buf.data)}]
    return doc, bytes(buf.data)


def write_glb(path: str | Path, model: Model, skin, q: Any = None, *,
              motion: tuple[np.ndarray, np.ndarray] | None = None) -> Path:
    """Write the avatar as a binary glTF 2.0 file (see the module docstring).

    Args:
        path: Output ``.glb`` file.
        model: The model. skin: Its :class:`vitruvian.skin.Skin`.
        q: Posture [rad or m] (State or array); default the bind posture.
        motion: ``(times (k,) [s], q (k, n_dof))`` to add an animation.

    Returns:
        The path written.
    """
    doc, binary = gltf_document(model, skin, q, motion=motion)
    text = json.dumps(doc, separators=(",", ":")).encode("utf-8")
    text += b" " * (-len(text) % 4)
    binary += b"\x00" * (-len(binary) % 4)
    total = 12 + 8 + len(text) + 8 + len(binary)
    out = (struct.pack("<4sII", b"glTF", 2, total) + struct.pack("<I4s", len(text), b"JSON")
           + text + struct.pack("<I4s", len(binary), b"BIN\x00") + binary)
    from vitruvian.io.atomic import write_bytes_atomic

    return write_bytes_atomic(Path(path), out)


def read_motion(model: Model, path: str | Path) -> tuple[np.ndarray, np.ndarray]:
    """Read a motion file into ``(times (k,) [s], q (k, n_dof))``.

    Accepted layouts (JSON): ``{"times": [...], "frames": [{"joints": {...}}, ...]}``,
    ``{"fps": 30, "frames": [...]}``, frames carrying their own ``"time"``/``"t"``, or
    ``{"dof_names": [...], "times": [...], "q": [[...], ...]}``. Joints left out stay neutral.
    A file written by ``vitruvian motion`` (frames with ``t``, ``joints`` and ``landmarks``)
    is read as it is, and its landmarks are checked against ``model``'s kinematics.

    Raises:
        InputError: the layout is wrong (which field, what was found), or the file's landmarks
            are more than 0.1 mm from where ``model`` puts them (the motion was predicted for
            another body: the message names the landmark, the distance and the frame).
    """
    from vitruvian.io.model_file import read_json

    data = read_json(path, what="motion file")
    where = f"motion file {str(path)!r}"
    if not isinstance(data, dict):
        raise InputError(f"{where}: expected a JSON object with 'frames' or 'q'.")
    if "q" in data:
        names = data.get("dof_names", list(model.dof_names))
        Q = np.asarray(data["q"], float)
        if Q.ndim != 2 or Q.shape[1] != len(names):
            raise InputError(f"{where}: 'q' has shape {Q.shape}; expected (frames, "
                             f"{len(names)}) matching 'dof_names'.")
        full = np.tile(model.neutral, (len(Q), 1))
        for j, name in enumerate(names):
            full[:, model.dof_index(name)] = Q[:, j]
        Q = full
        count = len(Q)
        frames_t = None
    else:
        frames = data.get("frames")
        if not isinstance(frames, list) or not frames:
            raise InputError(f"{where}: 'frames' must be a non-empty list of "
                             '{"joints": {...}} objects.')
        Q = np.array([model.state_from_joints((f or {}).get("joints", {}), clamp=True,
                                              where=f"{where} frame {k}").q
                      for k, f in enumerate(frames)])
        count = len(frames)
        frames_t = [f.get("time", f.get("t")) for f in frames if isinstance(f, dict)]
    if "times" in data:
        times = np.asarray(data["times"], float)
    elif frames_t is not None and all(t is not None for t in frames_t) and len(frames_t) == count:
        times = np.asarray(frames_t, float)
    else:
        try:
            fps = float(data.get("fps", 30.0))
        except (TypeError, ValueError) as err:
            raise InputError(f"{where}: fps {data.get('fps')!r} is not a number.") from err
        if not (math.isfinite(fps) and 0 < fps <= MAX_FPS):
            raise InputError(f"{where}: fps {fps} is outside the allowed range 0–{MAX_FPS:g} "
                             "(frames per second).")
        times = np.arange(count) / fps
    if count > MAX_FRAMES:
        raise InputError(f"{where}: {count} frames; at most {MAX_FRAMES} are allowed.")
    if not np.all(np.isfinite(Q)):
        raise InputError(f"{where}: the joint values must be finite numbers.")
    if times.shape != (count,) or not np.all(np.isfinite(times)) or np.any(np.diff(times) <= 0):
        raise InputError(f"{where}: times must be {count} strictly increasing values [s].")
    if "q" not in data:
        _check_landmarks(model, data["frames"], Q, where)
    return times, Q


#: Bounds of an animation read from a motion file: frame rate [1/s] and number of frames.
MAX_FPS, MAX_FRAMES = 10_000.0, 100_000

# a motion's landmarks and this body's kinematics of its joint values agree to this [m]
LANDMARK_TOLERANCE = 1e-4


def _check_landmarks(model: Model, frames: list, Q: np.ndarray, where: str) -> None:
    """A motion file of ``vitruvian motion`` carries each frame's landmarks [m]: they must be
    where ``model`` puts them at the frame's joint values, else the motion was predicted for
    another body (or its joints were clamped to this body's limits)."""
    from vitruvian.kinematics import Kinematics

    rows = [k for k, f in enumerate(frames) if isinstance(f, dict)
            and isinstance(f.get("landmarks"), dict) and f["landmarks"]]
    if not rows:
        return
    kin = Kinematics(model, Q[rows])
    worst = (0.0, "", 0)
    for j, k in enumerate(rows):
        for name, value in frames[k]["landmarks"].items():
            if not model.has_landmark(name):
                raise InputError(f"{where} frame {k}: landmark {name!r} is not on this body; "
                                 f"the motion was made with another model (pass its --model).")
            try:
                point = np.asarray(value, dtype=float).reshape(3)
            except (TypeError, ValueError) as err:
                raise InputError(f"{where} frame {k}: landmark {name!r} is {value!r}; expected "
                                 f"[x, y, z] [m].") from err
            error = float(np.linalg.norm(np.asarray(kin.position(name))[j] - point))
            if error > worst[0]:
                worst = (error, name, k)
    error, name, k = worst
    if error > LANDMARK_TOLERANCE:
        raise InputError(
            f"{where}: its landmarks do not match this body ({name} is {error * 1000:.1f} mm "
            f"away at frame {k}, more than {LANDMARK_TOLERANCE * 1000:g} mm): the motion was "
            f"predicted for another body. Export with the human of its task (--sex, "
            f"--percentile, --stature, --mass) or its --model.")
