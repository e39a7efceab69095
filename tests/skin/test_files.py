"""glTF 2.0 (Khronos validator, re-read with pygltflib and trimesh), OBJ and STL files."""

from __future__ import annotations

import json
import shutil
import subprocess
from pathlib import Path

import numpy as np
import pytest

import vitruvian as vt
from tests.skin.conftest import posture
from vitruvian.io.gltf import C, read_motion, write_glb
from vitruvian.io.mesh_files import write_obj, write_stl

ROOT = Path(__file__).resolve().parents[2]
VALIDATOR = ROOT / "tools" / "gltf-validator"
POSTURES = ROOT / "examples" / "postures"


def validate(path: Path) -> dict:
    node = shutil.which("node")
    if node is None:
        pytest.skip("node is not installed: the Khronos glTF validator cannot run")
    if not (VALIDATOR / "node_modules" / "gltf-validator").exists():
        pytest.fail("the glTF validator is missing: run "
                    "'npm ci --prefix tools/gltf-validator' (make install does)")
    out = subprocess.run([node, str(VALIDATOR / "validate.js"), str(path)], capture_output=True,
                         text=True, timeout=120, check=False)
    assert out.returncode in (0, 1), out.stderr
    return json.loads(out.stdout)


def _posed_from_gltf(path: Path) -> np.ndarray:
    """Skin the mesh of a .glb with its own nodes, inverse bind matrices and weights."""
    pygltflib = pytest.importorskip("pygltflib")
    gltf = pygltflib.GLTF2().load(str(path))
    blob = gltf.binary_blob()

    def array(index, dtype, width):
        acc = gltf.accessors[index]
        view = gltf.bufferViews[acc.bufferView]
        start = view.byteOffset + (acc.byteOffset or 0)
        count = acc.count * width
        return np.frombuffer(blob, dtype=dtype, count=count, offset=start).reshape(acc.count, -1)

    prim = gltf.meshes[0].primitives[0]
    V = array(prim.attributes.POSITION, np.float32, 3).astype(float)
    J = array(prim.attributes.JOINTS_0, np.uint8, 4).astype(int)
    W = array(prim.attributes.WEIGHTS_0, np.float32, 4).astype(float)
    skin = gltf.skins[0]
    IBM = array(skin.inverseBindMatrices, np.float32, 16).reshape(-1, 4, 4).transpose(0, 2, 1)

    def local(node):
        from scipy.spatial.transform import Rotation

        T = np.eye(4)
        T[:3, :3] = Rotation.from_quat(node.rotation or [0, 0, 0, 1]).as_matrix()
        T[:3, 3] = node.translation or [0, 0, 0]
        return T

    parent = {c: i for i, n in enumerate(gltf.nodes) for c in (n.children or [])}
    glob = {}

    def world(i):
        if i not in glob:
            glob[i] = (world(parent[i]) if i in parent else np.eye(4)) @ local(gltf.nodes[i])
        return glob[i]

    M = np.stack([world(j) @ IBM[k] for k, j in enumerate(skin.joints)])
    blended = np.einsum("nk,nkij->nij", W, M[J])
    return np.einsum("nij,nj->ni", blended[:, :3, :3], V) + blended[:, :3, 3]


def test_glb_passes_the_khronos_validator_and_round_trips(male50, tmp_path):
    model, skin = male50
    state = vt.io.read_posture(model, POSTURES / "cockpit.json")
    path = write_glb(tmp_path / "cockpit.glb", model, skin, state)
    report = validate(path)
    assert report["issues"]["numErrors"] == 0, report["issues"]["messages"][:5]
    assert report["info"]["hasSkins"] and report["info"]["totalVertexCount"] == skin.n_vertices
    # re-read (pygltflib): same counts, same posed vertices (glTF axes → world) to 1e-5 m
    pygltflib = pytest.importorskip("pygltflib")
    gltf = pygltflib.GLTF2().load(str(path))
    assert gltf.accessors[gltf.meshes[0].primitives[0].attributes.POSITION].count == skin.n_vertices
    assert len(gltf.skins[0].joints) == len(model.segments)
    assert {n.name for n in gltf.nodes} >= set(model.segment_names)
    posed = _posed_from_gltf(path) @ C          # back to x anterior, y left, z up
    np.testing.assert_allclose(posed, skin.pose(model, state, method="lbs"), atol=1e-5)


def test_glb_loads_in_trimesh(male50, tmp_path):
    trimesh = pytest.importorskip("trimesh")
    model, skin = male50
    path = write_glb(tmp_path / "bind.glb", model, skin)
    scene = trimesh.load(str(path), force="scene")
    mesh = next(iter(scene.geometry.values()))
    assert len(mesh.vertices) == skin.n_vertices and len(mesh.faces) == skin.n_faces


def test_glb_animation_from_a_motion_file(male50, tmp_path):
    model, skin = male50
    frames = [{"joints": {"right_elbow_flexion": a, "right_shoulder_flexion": a / 2}}
              for a in np.linspace(0.1, 1.5, 6)]
    motion = tmp_path / "motion.json"
    motion.write_text(json.dumps({"fps": 10, "frames": frames}))
    times, Q = read_motion(model, motion)
    np.testing.assert_allclose(times, np.arange(6) / 10)
    path = write_glb(tmp_path / "motion.glb", model, skin, motion=(times, Q))
    report = validate(path)
    assert report["issues"]["numErrors"] == 0, report["issues"]["messages"][:5]
    assert report["info"]["animationCount"] == 1


def test_obj_and_stl_round_trip_through_trimesh(male50, tmp_path):
    trimesh = pytest.importorskip("trimesh")
    model, skin = male50
    v = skin.pose(model, posture(model, skin, right_elbow_flexion=90), method="dqs")
    obj = trimesh.load(str(write_obj(tmp_path / "s.obj", v, skin.faces)), process=False)
    stl = trimesh.load(str(write_stl(tmp_path / "s.stl", v, skin.faces)))
    assert len(obj.vertices) == skin.n_vertices and len(obj.faces) == skin.n_faces
    np.testing.assert_allclose(obj.vertices, v, atol=1e-6)
    assert len(stl.faces) == skin.n_faces and stl.is_watertight
    assert stl.volume == pytest.approx(obj.volume, rel=1e-4)


def test_motion_file_errors_name_the_problem(male50, tmp_path):
    from vitruvian.errors import InputError

    model, _ = male50
    bad = tmp_path / "bad.json"
    bad.write_text(json.dumps({"frames": []}))
    with pytest.raises(InputError, match="non-empty list"):
        read_motion(model, bad)
    bad.write_text(json.dumps({"times": [0, 0], "frames": [{"joints": {}}, {"joints": {}}]}))
    with pytest.raises(InputError, match="strictly increasing"):
        read_motion(model, bad)
