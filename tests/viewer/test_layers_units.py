"""Viewer layers without a browser: zone planes' geometry and textures, the envelope surface
and its rebuild on a new body, motion playback arithmetic, motion task files and the serve
command's new options."""

from __future__ import annotations

import json

import numpy as np
import pytest

pytest.importorskip("viser", reason="the viewer needs viser (vitruvian[viewer])")

import vitruvian as vt
from vitruvian.errors import InputError, VitruvianError
from vitruvian.kinematics import landmark_positions
from vitruvian.viewer.layers import (
    PLANES,
    EnvelopeLayer,
    ZoneLayer,
    display_mesh,
    load_zone_volume,
    rectangles,
)
from vitruvian.viewer.playback import MotionPlayer, default_joint, load_motion, plot_data
from vitruvian.workspace import Grid, ZoneVolume
from vitruvian.workspace.zones import gray_levels


@pytest.fixture(scope="module")
def server():
    import viser

    s = viser.ViserServer(host="127.0.0.1", port=0, verbose=False)
    yield s
    s.stop()


def synthetic_volume(shape=(6, 5, 4), h=0.1, origin=(0.2, -0.5, 0.7)) -> ZoneVolume:
    """A zone volume whose values grow with x + 2y + 3z; a corner unreachable."""
    grid = Grid(origin, h, shape)
    i, j, k = np.meshgrid(*[np.arange(n) for n in shape], indexing="ij")
    status = np.ones(shape, np.int8)
    status[0, 0, :] = 0
    status[-1, -1, -1] = 2
    values, gray = {}, {}
    for m, scale in (("discomfort", 1.0), ("effort", 2.0), ("joint_displacement", 3.0)):
        v = (1.0 + i + 2 * j + 3 * k) * scale
        v = np.where(status == 1, v, np.nan)
        values[m] = v
        gray[m] = gray_levels(np.nan_to_num(v), status == 1)
    return ZoneVolume(grid, status, values, gray)


def test_rectangles_cover_a_mask_exactly_and_do_not_overlap():
    rng = np.random.default_rng(5)
    for _ in range(20):
        mask = rng.random((rng.integers(1, 12), rng.integers(1, 12))) < 0.6
        cover = np.zeros(mask.shape, int)
        for r0, r1, c0, c1 in rectangles(mask):
            cover[r0:r1, c0:c1] += 1
        np.testing.assert_array_equal(cover, mask.astype(int))


def test_zone_quads_sit_on_their_voxels_with_the_voxels_grey_levels(server):
    zv = synthetic_volume()
    layer = ZoneLayer(server, zv, name="/test/zones")
    try:
        import viser.transforms as tf

        nodes = zv.grid.points().reshape(*zv.grid.shape, 3)
        s = layer.texels
        for plane, (axis, col_axis, row_axis) in PLANES.items():
            quads = layer.quads[plane]
            assert quads, f"no quads drawn for the {plane} plane"
            covered = 0
            for handle, (r0, r1, c0, c1) in quads:
                R = tf.SO3(np.asarray(handle.wxyz)).as_matrix()
                p = np.asarray(handle.position)
                assert p[axis] == pytest.approx(layer.cut(plane))
                image = np.asarray(handle.image)
                for r in range(r0, r1):
                    for c in range(c0, c1):
                        # texel centre of voxel (r, c) in the image's local frame
                        # (x along the columns, y along the rows; see ViserImage)
                        local = np.array([(c - (c0 + c1 - 1) / 2) * layer.h,
                                          (r - (r0 + r1 - 1) / 2) * layer.h, 0.0])
                        ijk = [0, 0, 0]
                        ijk[axis], ijk[col_axis], ijk[row_axis] = layer.index[plane], c, r
                        np.testing.assert_allclose(R @ local + p, nodes[tuple(ijk)], atol=1e-9)
                        texel = image[(r - r0) * s + s // 2, (c - c0) * s + s // 2]
                        g = zv.gray["discomfort"][tuple(ijk)]
                        assert zv.status[tuple(ijk)] == 1
                        np.testing.assert_array_equal(texel, (g, g, g, 255))
                        covered += 1
            _, reached = layer.slice_gray(plane)
            assert covered == int(reached.sum())        # every reached voxel, nothing else
    finally:
        layer.remove()


def test_zone_cuts_snap_to_voxels_and_bad_values_are_refused(server):
    zv = synthetic_volume()
    layer = ZoneLayer(server, zv, name="/test/zones2", cuts={"xy": 0.9})
    try:
        assert layer.cut("xy") == pytest.approx(0.9)
        assert layer.set_cut("xy", 0.86) == pytest.approx(0.9)     # nearest node
        assert layer.set_cut("xy", 5.0) == pytest.approx(1.0)      # last node
        before = [h.position[1] for h, _ in layer.quads["xz"]]
        layer.set_cut("xz", -0.4)
        assert all(h.position[1] == pytest.approx(-0.4) for h, _ in layer.quads["xz"])
        assert before != [h.position[1] for h, _ in layer.quads["xz"]]
        layer.set_measure("effort")
        gray, _ = layer.slice_gray("xy")
        np.testing.assert_array_equal(gray, zv.gray["effort"][:, :, layer.index["xy"]].T)
        layer.set_unreachable("red")
        rgba = layer.slice_rgba("xy", 0)
        assert tuple(rgba[0, 0]) == (214, 48, 39, 255)             # status 0 at (0, 0, k)
        assert len(layer.quads["xy"]) == 1                          # one opaque rectangle
        with pytest.raises(InputError, match="discomfort, effort, joint_displacement"):
            layer.set_measure("comfort")
        with pytest.raises(InputError, match="xy, xz, yz"):
            layer.set_cut("zz", 0.1)
        with pytest.raises(InputError, match="finite number"):
            layer.set_cut("xy", float("nan"))
        with pytest.raises(InputError, match="transparent, red"):
            layer.set_unreachable("blue")
    finally:
        layer.remove()


def test_loading_a_zones_folder_that_is_not_one_says_so(tmp_path):
    with pytest.raises(InputError, match="does not exist"):
        load_zone_volume(tmp_path / "nowhere")
    with pytest.raises(InputError, match="zones.npz"):
        load_zone_volume(tmp_path)
    (tmp_path / "zones.npz").write_bytes(b"not a zip")
    with pytest.raises(InputError, match="not a zones file"):
        load_zone_volume(tmp_path)


def test_the_displayed_envelope_surface_keeps_its_extent():
    from skimage import measure

    h, radius = 0.025, 0.6                                   # [m]
    x = np.arange(-0.8, 0.8 + h / 2, h)
    X, Y, Z = np.meshgrid(x, x, x, indexing="ij")
    occupancy = (radius ** 2 >= X ** 2 + Y ** 2 + Z ** 2).astype(float)
    v, f, _, _ = measure.marching_cubes(occupancy, 0.5, spacing=(h, h, h))
    v += x[0]
    shown, faces = display_mesh(v, f, max_faces=5000)
    r = np.linalg.norm(shown, axis=1)
    assert abs(np.median(r) - radius) < h / 2               # no shrinking
    assert np.all(np.abs(r - radius) < 1.5 * h)
    assert len(faces) <= max(5000 * 1.2, len(f)) and faces.max() < len(shown)


def test_the_envelope_layer_is_rebuilt_when_the_body_changes(server):
    big = vt.Model.from_anthropometry(sex="male", percentile=95)
    small = vt.Model.from_anthropometry(sex="female", percentile=5)
    layer = EnvelopeLayer(server, chain="right_arm", name="/test/envelope")
    try:
        layer.update(big, big.neutral)
        assert layer.wait(120), layer.status
        first, reach_big = layer.token, np.ptp(layer.vertices, axis=0)
        layer.update(big, big.neutral)                        # same body: nothing to do
        assert layer.token == first
        layer.update(small, small.neutral)
        assert layer.wait(120), layer.status
        assert layer.token != first
        assert np.all(np.ptp(layer.vertices, axis=0) < reach_big)   # a smaller envelope
        tip = landmark_positions(small, small.neutral)["right_index_tip"]
        assert layer.envelope.contains([tip])[0]
        right_y = layer.vertices[:, 1].mean()
        layer.set_chain("left_arm")
        assert layer.wait(120)
        assert layer.vertices[:, 1].mean() > right_y + 0.2           # the left side (+y)
        layer.set_chain("spine,no_arm")
        assert "no_arm" in layer.status
    finally:
        layer.remove()


# --------------------------------------------------------------------------- motion
@pytest.fixture(scope="module")
def motion_file(tmp_path_factory):
    from typer.testing import CliRunner

    from vitruvian.cli import app

    out = tmp_path_factory.mktemp("motion")
    task = out / "reach.yaml"
    task.write_text("human: {sex: male, percentile: 50}\nfree: [spine, right_arm]\n"
                    "targets:\n  - {point: right_index_tip, position: [0.45, -0.25, 1.20]}\n"
                    "duration: 0.8\ntime_steps: 11\n")
    result = CliRunner().invoke(app, ["motion", str(task), "-o", str(out / "m.json")])
    assert result.exit_code in (0, 1), result.output
    return out / "m.json"


def test_playback_poses_the_body_at_the_files_frames_and_between_them(motion_file):
    model = vt.Model.from_anthropometry()
    shown = []
    data = json.loads(motion_file.read_text())
    player = MotionPlayer(load_motion(motion_file), model, shown.append)
    frames = data["frames"]
    for j in (0, 4, len(frames) - 1):
        t = frames[j]["t"]
        player.seek(t)
        expected = [frames[j]["joints"][d] for d in model.dof_names]
        np.testing.assert_allclose(shown[-1], expected, atol=1e-12)
        tip = landmark_positions(model, player.q)["right_index_tip"]
        np.testing.assert_allclose(tip, frames[j]["landmarks"]["right_index_tip"], atol=1e-6)
    t = 0.5 * (frames[2]["t"] + frames[3]["t"])
    player.seek(t)
    np.testing.assert_allclose(player.posture(t), 0.5 * (player.posture_at_frame(2) +
                                                         player.posture_at_frame(3)))
    assert player.seek(99.0) == pytest.approx(frames[-1]["t"])       # clipped to the end
    _, tau, marker = plot_data(player)
    np.testing.assert_allclose(tau, [f["torques"][player.joint] for f in frames])
    assert np.isfinite(marker).sum() == 1 and marker[-1] == tau[-1]
    assert not player.joint.startswith("pelvis")
    assert default_joint(player.motion, model) == player.joint
    assert player.body_mismatch < 1e-6


def test_playing_runs_the_clock_and_stops_at_the_end(motion_file):
    model = vt.Model.from_anthropometry()
    player = MotionPlayer(load_motion(motion_file), model, lambda q: None)
    player.set_speed(4.0)
    player.play()
    import time

    end = time.time() + 10
    while player.playing and time.time() < end:
        time.sleep(0.02)
    assert not player.playing and player.t == pytest.approx(player.end)
    with pytest.raises(InputError, match="positive"):
        player.set_speed(0)
    player.close()


def test_bad_motion_files_are_refused_with_the_reason(tmp_path, motion_file):
    with pytest.raises(InputError, match="does not exist"):
        load_motion(tmp_path / "none.json")
    (tmp_path / "bad.json").write_text("{")
    with pytest.raises(InputError, match="not valid JSON"):
        load_motion(tmp_path / "bad.json")
    (tmp_path / "task.json").write_text('{"targets": []}')
    with pytest.raises(InputError, match="frames"):
        load_motion(tmp_path / "task.json")
    data = json.loads(motion_file.read_text())
    data["frames"] = data["frames"][:1]
    (tmp_path / "one.json").write_text(json.dumps(data))
    with pytest.raises(InputError, match="at least 2"):
        load_motion(tmp_path / "one.json")
    data = json.loads(motion_file.read_text())
    data["dof_names"] = ["tail_wag"] + data["dof_names"][1:]
    (tmp_path / "dofs.json").write_text(json.dumps(data))
    with pytest.raises(VitruvianError, match="tail_wag"):
        MotionPlayer(load_motion(tmp_path / "dofs.json"), vt.Model.from_anthropometry(),
                     lambda q: None)


def test_a_motion_task_file_is_a_task_for_the_viewer():
    from vitruvian.viewer.session import posture_task_data

    data = {"human": {"sex": "female", "percentile": 5},
            "targets": [{"point": "right_index_tip", "position": [0.4, -0.2, 1.1]}],
            "duration": 1.0, "time_steps": 21, "dynamics": {"loads": [{"mass": 2,
                                                                       "at": "right_palm"}]}}
    out = posture_task_data(data)
    assert "duration" not in out and "dynamics" not in out
    assert out["free"] == ["spine", "right_arm"]             # the motion task's default
    from vitruvian.posture.taskfile import parse_task

    parse_task(out)
    with pytest.raises(InputError, match="time_steps"):
        posture_task_data({**data, "time_steps": "many"}, "task file 'x.yaml'")
    from pathlib import Path

    from vitruvian.viewer.session import task_data

    example = Path(__file__).resolve().parents[2] / "examples" / "motion" / "reach_21dof.yaml"
    loaded, base = task_data(example)                 # `vitruvian serve MOTION_TASK`
    assert "time_steps" not in loaded and base == example.parent


def test_serve_has_the_layer_options_and_refuses_bad_files_before_starting(tmp_path):
    from typer.testing import CliRunner

    from vitruvian.cli import app

    runner = CliRunner()
    result = runner.invoke(app, ["serve", "--help"])
    for option in ("--envelope", "--zones", "--motion"):
        assert option in result.output
    result = runner.invoke(app, ["serve", "--zones", str(tmp_path / "none")])
    assert result.exit_code == 2 and "does not exist" in result.output
    (tmp_path / "m.json").write_text("[]")
    result = runner.invoke(app, ["serve", "--motion", str(tmp_path / "m.json")])
    assert result.exit_code == 2 and "frames" in result.output
