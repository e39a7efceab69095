"""The captured-trial layer without a browser: marker tracks read from a `mocap ik` motion
file, the geometry of a frame, and the scene nodes following the motion player."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

pytest.importorskip("viser", reason="the viewer needs viser (vitruvian[viewer])")

from vitruvian.io.markers import read_markers
from vitruvian.io.model_file import write_json
from vitruvian.mocap.ik import marker_ik, motion_dict
from vitruvian.mocap.markerset import read_marker_set
from vitruvian.mocap.scaling import scale_to_static
from vitruvian.viewer.mocap_layer import MocapLayer, read_marker_tracks
from vitruvian.viewer.playback import MotionPlayer, load_motion

DATA = Path(__file__).resolve().parents[1] / "data" / "mocap_adl"


@pytest.fixture(scope="module")
def server():
    import viser

    s = viser.ViserServer(host="127.0.0.1", port=0, verbose=False)
    yield s
    s.stop()


@pytest.fixture(scope="module")
def captured(tmp_path_factory):
    the_set = read_marker_set("ue_adl_upper_limb")
    static = read_markers(DATA / "ADL001_static_cut.csv.gz")
    subject = scale_to_static(the_set, static.names, static.positions, sex="female",
                              stature=1.702, body_mass=96.0)
    trial = read_markers(DATA / "ADL001FR1_cut.csv.gz").slice_time(0.0, 0.3)
    positions = np.array(trial.positions)
    positions[2, trial.names.index("RHAN2")] = np.nan          # a gap in frame 2
    result = marker_ik(subject.model, subject.marker_set, trial.names, positions,
                       times=trial.time, initial=subject.static_q)
    path = tmp_path_factory.mktemp("mocap") / "fr1.json"
    write_json(path, motion_dict(subject.model, result))
    return subject, result, path


def test_tracks_read_back_the_ik_result(captured):
    _, result, path = captured
    tracks = read_marker_tracks(path)
    assert tracks is not None and tracks.names == result.names
    np.testing.assert_allclose(tracks.virtual, result.virtual)
    np.testing.assert_allclose(tracks.errors, result.errors, equal_nan=True)
    measured, virtual, segments = tracks.geometry(2)
    assert len(measured) == len(result.names) - 1 and len(virtual) == len(result.names)
    # Each error line joins a measured marker to its virtual one; its length is the error.
    lengths = np.linalg.norm(segments[:, 1] - segments[:, 0], axis=1)
    np.testing.assert_allclose(np.sort(lengths), np.sort(result.errors[2][
        np.isfinite(result.errors[2])]), atol=1e-6)


def test_a_predicted_motion_has_no_tracks(tmp_path):
    path = write_json(tmp_path / "m.json", {"frames": [{"t": 0.0, "joints": {}}]})
    assert read_marker_tracks(path) is None


def test_layer_follows_the_player(server, captured):
    subject, result, path = captured
    tracks = read_marker_tracks(path)
    layer = MocapLayer(server, tracks, name="/test_mocap")
    shown: list[np.ndarray] = []
    player = MotionPlayer(load_motion(path), subject.model, shown.append)
    layer.follow(player)
    player.seek(result.times[3])
    assert layer.j == 3
    measured, virtual, segments = tracks.geometry(3)
    # viser keeps the points in float16 (about 0.1 mm at these distances)
    drawn = layer.shown()
    np.testing.assert_allclose(drawn["measured"], measured, atol=5e-4)
    np.testing.assert_allclose(drawn["virtual"], virtual, atol=5e-4)
    np.testing.assert_allclose(drawn["errors"], segments, atol=5e-4)
    player.seek(result.times[2])                  # one marker fewer: the cloud is rebuilt
    assert len(layer.shown()["measured"]) == len(result.names) - 1
    np.testing.assert_allclose(shown[-1], result.q[2], atol=1e-12)
    layer.set_visible(False)
    assert layer.shown() == {}
    layer.set_visible(True)
    assert set(layer.shown()) == {"measured", "virtual", "errors"}
    layer.remove()
    player.close()
