"""The viewer's three parts and their interfaces: the session (no viser) edits the task as the
panel asks, the avatar's bone poses are the segment poses on both of its paths to viser, and
the panel reaches nothing but the controls protocol."""

from __future__ import annotations

import ast
from pathlib import Path

import numpy as np
import pytest

pytest.importorskip("viser", reason="the viewer needs viser (vitruvian[viewer])")

import vitruvian as vt  # noqa: E402
from vitruvian.geometry import quaternion_from_matrix  # noqa: E402
from vitruvian.kinematics import landmark_positions, segment_poses  # noqa: E402
from vitruvian.viewer import IKSession  # noqa: E402
from vitruvian.viewer.body import (  # noqa: E402
    BodyView,
    _set_bones,
    capsule_body,
    send_bones_public,
)

VIEWER = Path(vt.__file__).parent / "viewer"
TASK = {"human": {"sex": "female", "percentile": 50}, "free": ["spine", "right_arm"],
        "targets": [{"point": "right_index_tip", "position": [0.40, -0.30, 1.10]}]}


def _imports(path: Path) -> set[str]:
    tree = ast.parse(path.read_text())
    names: set[str] = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            names |= {a.name for a in node.names}
        elif isinstance(node, ast.ImportFrom) and node.module:
            names.add(node.module)
    return names


def test_the_session_part_imports_no_viser_and_nothing_that_draws():
    imported = _imports(VIEWER / "session.py")
    assert not {m for m in imported if m.split(".")[0] == "viser"}
    drawing = {"vitruvian.viewer.scene", "vitruvian.viewer.body", "vitruvian.viewer.panel",
               "vitruvian.viewer.app", "vitruvian.viewer._deps"}
    assert not imported & drawing


@pytest.mark.parametrize("module", ["panel.py", "tabs.py", "assessment.py"])
def test_the_panel_uses_only_public_members_of_the_controls(module):
    """No `app.session`, no `app._x`, no `body._x`: the tabs see ViewerControls only."""
    tree = ast.parse((VIEWER / module).read_text())
    reached = []
    for node in ast.walk(tree):
        if isinstance(node, ast.Attribute):
            base = node.value
            owner = base.attr if isinstance(base, ast.Attribute) else getattr(base, "id", "")
            if owner in ("app", "body") and (node.attr.startswith("_") or node.attr in
                                             ("session", "scene")):
                reached.append(f"{owner}.{node.attr} (line {node.lineno})")
    assert reached == []
    assert not {m for m in _imports(VIEWER / module)
                if m in ("vitruvian.viewer.app", "vitruvian.viewer.session")
                and module != "panel.py"}


@pytest.fixture(scope="module")
def server():
    import viser

    s = viser.ViserServer(host="127.0.0.1", port=0, verbose=False)
    yield s
    s.stop()


def test_both_bone_paths_send_the_segment_poses_and_refuse_a_removed_mesh(server):
    """The viewer's one use of viser internals (unchecked bone writes) leaves the same bone
    state as viser's public setters, and both refuse a removed mesh."""
    from viser.transforms import SO3

    model = vt.Model.from_anthropometry()
    q = np.random.default_rng(7).uniform(model.lower, model.upper)
    poses = segment_poses(model, q)
    R = np.stack([np.asarray(poses[n])[:3, :3] for n in model.segment_names])
    p = np.stack([np.asarray(poses[n])[:3, 3] for n in model.segment_names])
    wxyz = quaternion_from_matrix(R)
    bones = np.array([0, 3, 5])
    for k, send in enumerate((_set_bones, send_bones_public)):
        handle = server.scene.add_mesh_skinned(
            f"/test/bones{k}", np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0]], np.float32),
            np.array([[0, 1, 2]], np.uint32), bone_wxyzs=np.tile([1.0, 0, 0, 0], (3, 1)),
            bone_positions=np.zeros((3, 3)), skin_weights=np.eye(3, dtype=np.float32))
        send(handle, bones, wxyz, p)
        for slot, b in enumerate(bones):
            np.testing.assert_allclose(SO3(handle.bones[slot].wxyz).as_matrix(), R[b],
                                       atol=1e-12)
            np.testing.assert_allclose(handle.bones[slot].position, p[b], atol=1e-12)
        handle.remove()
        with pytest.raises(RuntimeError, match="removed"):
            send(handle, bones, np.roll(wxyz, 1, axis=0), p + 1.0)


def test_region_colours_stay_through_new_postures_and_then_give_way(server):
    model = vt.Model.from_anthropometry()
    body = BodyView(server, model, model.neutral, mesh=capsule_body(model), name="/test/body",
                    discomfort_colours=False)
    try:
        assert "right_upper_arm" in body.regions
        body.set_region_colours({"right_upper_arm": (10, 20, 30)})
        assert body.region_colour("right_upper_arm") == (10, 20, 30)
        q = np.array(model.neutral)
        q[model.dof_index("right_shoulder_flexion")] = 1.2
        body.update(q)
        np.testing.assert_array_equal(body.q, q)
        assert body.region_colour("right_upper_arm") == (10, 20, 30)
        assert body.region_colour("left_upper_arm") == body.base_rgb()
        body.set_region_colours({})
        assert body.region_colour("right_upper_arm") == body.base_rgb()
        with pytest.raises(KeyError, match="regions"):
            body.region_colour("tail")
    finally:
        body.remove()


def test_session_edits_add_a_hot_point_where_the_landmark_is_and_free_its_arm():
    session = IKSession(TASK)
    try:
        assert session.wait_idle(120)
        q = np.array(session.q)
        where = landmark_positions(session.model, q)["left_index_tip"]
        hand = np.asarray(segment_poses(session.model, q)["right_hand"])[:3, :3]
        session.add_target("left_index_tip")
        session.set_orientation("right_hand", True)
        assert session.wait_idle(120)
        assert "left_arm" in session.task.spec.free
        np.testing.assert_allclose(session.targets["left_index_tip"], where, atol=1e-5)
        (orientation,) = session.task.problem.orientations
        assert orientation.segment == "right_hand"
        np.testing.assert_allclose(orientation.direction, hand @ (0.0, 0.0, -1.0), atol=1e-5)
        session.remove_target("left_index_tip")
        session.set_orientation("right_hand", False)
        session.set_mode("standard")
        assert session.wait_idle(120)
        assert set(session.targets) == {"right_index_tip"}
        assert session.last is not None and session.last.solver == "dls"
        with pytest.raises(vt.errors.InputError, match="landmark"):
            session.add_target("no_such_point")
        with pytest.raises(vt.errors.InputError, match="mode"):
            session.set_mode("fast")
    finally:
        session.close()
